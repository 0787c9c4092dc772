//! A run's metrics from its results.csv: an expression per metric, restricted to a time window
//! or the rows where a condition holds, reduced over time and then over lanes.

use super::expr::{Columns, Expr};
use super::spec::MetricSpec;
use std::path::Path;

/// Most rows read from one run's CSV (a bound on memory: 10 million rows is 10 000 s at 1 ms).
pub const MAX_ROWS: usize = 10_000_000;

/// A recorded run: column names and values (non-numeric cells, such as quoted String outputs,
/// read as NaN), with the time column apart.
pub struct Recorded {
    names: Vec<String>,
    data: Vec<Vec<f64>>,
    time: Vec<f64>,
}

impl Columns for Recorded {
    fn names(&self) -> &[String] {
        &self.names
    }
    fn column(&self, index: usize) -> &[f64] {
        &self.data[index]
    }
    fn time(&self) -> &[f64] {
        &self.time
    }
}

impl Recorded {
    pub fn read(csv_path: &Path) -> Result<Recorded, String> {
        let here = |e: String| format!("{}: {e}", csv_path.display());
        let file = crate::files::open_bounded(
            csv_path,
            crate::results::view::MAX_RESULTS_BYTES,
            "MAX_RESULTS_BYTES",
        )
        .map_err(here)?;
        let mut reader = csv::ReaderBuilder::new().flexible(false).from_reader(file);
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| here(e.to_string()))?
            .iter()
            .map(str::to_owned)
            .collect();
        let Some(time_col) = header.iter().position(|h| h == "time") else {
            return Err(here("no 'time' column".into()));
        };
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
        for (n, record) in reader.records().enumerate() {
            if n >= MAX_ROWS {
                return Err(here(format!("more than the limit of {MAX_ROWS} rows")));
            }
            let record = record.map_err(|e| here(e.to_string()))?;
            for (c, cell) in record.iter().enumerate() {
                columns[c].push(cell.trim().parse::<f64>().unwrap_or(f64::NAN));
            }
        }
        let time = columns.remove(time_col);
        let mut names = header;
        names.remove(time_col);
        Ok(Recorded {
            names,
            data: columns,
            time,
        })
    }

    /// One row of named values at t = 0 (derived numbers evaluate over it).
    pub fn single_row(names: Vec<String>, data: Vec<Vec<f64>>) -> Self {
        Recorded {
            names,
            data,
            time: vec![0.0],
        }
    }

    #[cfg(test)]
    pub fn from_columns(names: Vec<String>, data: Vec<Vec<f64>>, time: Vec<f64>) -> Self {
        Recorded { names, data, time }
    }
}

/// The metric's value on one run, or why there is none.
pub fn evaluate(
    spec: &MetricSpec,
    expr: &Expr,
    when: Option<&Expr>,
    run: &Recorded,
) -> Result<f64, String> {
    let lanes = expr.evaluate(run)?;
    let time = run.time();
    let mut mask: Vec<bool> = time
        .iter()
        .map(|&t| spec.window.is_none_or(|[t0, t1]| t >= t0 && t <= t1))
        .collect();
    if let Some(w) = when {
        let cond = w.evaluate(run)?;
        if cond.len() != 1 {
            return Err(format!(
                "when '{}' gives {} signals; a condition must give one",
                w.text(),
                cond.len()
            ));
        }
        for (m, c) in mask.iter_mut().zip(&cond[0]) {
            *m &= *c != 0.0;
        }
    }
    let rows: Vec<usize> = (0..time.len()).filter(|&i| mask[i]).collect();
    if rows.is_empty() {
        return Err(match (&spec.window, &spec.when) {
            (None, None) => "the run recorded no rows".to_string(),
            _ => "no recorded row lies in the window / meets the condition".to_string(),
        });
    }
    let mut per_lane = Vec::with_capacity(lanes.len());
    for lane in &lanes {
        let v = |i: usize| lane[i];
        let value = match spec.reduce.as_str() {
            "max" => rows.iter().map(|&i| v(i)).fold(f64::NEG_INFINITY, nan_max),
            "min" => rows.iter().map(|&i| v(i)).fold(f64::INFINITY, nan_min),
            "mean" => rows.iter().map(|&i| v(i)).sum::<f64>() / rows.len() as f64,
            "rms" => (rows.iter().map(|&i| v(i) * v(i)).sum::<f64>() / rows.len() as f64).sqrt(),
            "final" => v(*rows.last().expect("nonempty")),
            "first" => v(rows[0]),
            "time_of_max" | "time_of_min" => {
                let better = |a: f64, b: f64| {
                    if spec.reduce == "time_of_max" {
                        a > b
                    } else {
                        a < b
                    }
                };
                let mut best = rows[0];
                for &i in &rows {
                    if v(i).is_nan() {
                        best = i;
                        break;
                    }
                    if better(v(i), v(best)) {
                        best = i;
                    }
                }
                if v(best).is_nan() {
                    f64::NAN
                } else {
                    time[best]
                }
            }
            "at" => {
                let t = spec.at.expect("checked with the spec");
                let (first, last) = (time[rows[0]], time[*rows.last().expect("nonempty")]);
                if !(t >= first && t <= last) {
                    return Err(format!(
                        "at = {t} s lies outside the recorded time [{first}, {last}] s"
                    ));
                }
                let k = rows.partition_point(|&i| time[i] < t);
                let hi = rows[k.min(rows.len() - 1)];
                if time[hi] == t || k == 0 {
                    v(hi)
                } else {
                    let lo = rows[k - 1];
                    let f = (t - time[lo]) / (time[hi] - time[lo]);
                    v(lo) + f * (v(hi) - v(lo))
                }
            }
            other => return Err(format!("unknown reduce '{other}'")),
        };
        per_lane.push(value);
    }
    let combined = match spec.lanes.as_str() {
        "min" => per_lane.iter().copied().fold(f64::INFINITY, nan_min),
        "mean" => per_lane.iter().sum::<f64>() / per_lane.len() as f64,
        "sum" => per_lane.iter().sum(),
        _ => per_lane.iter().copied().fold(f64::NEG_INFINITY, nan_max),
    };
    Ok(combined)
}

/// max that lets a NaN through (a NaN in a signal must show in the metric, not vanish).
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

fn nan_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> MetricSpec {
        toml::from_str(text).unwrap()
    }

    fn run() -> Recorded {
        Recorded::from_columns(
            vec!["jc.tau[1]".into(), "jc.tau[2]".into(), "main.phase".into()],
            vec![
                vec![1.0, -5.0, 2.0, 0.0],
                vec![0.5, 1.0, -3.0, 4.0],
                vec![1.0, 2.0, 2.0, 3.0],
            ],
            vec![0.0, 0.1, 0.2, 0.3],
        )
    }

    fn value(text: &str) -> Result<f64, String> {
        let s = spec(text);
        let e = Expr::parse(&s.expr).unwrap();
        let w = s.when.as_deref().map(|w| Expr::parse(w).unwrap());
        evaluate(&s, &e, w.as_ref(), &run())
    }

    #[test]
    fn reductions_over_time_then_lanes() {
        assert_eq!(value("name='a'\nexpr='|jc.tau[*]|'"), Ok(5.0));
        assert_eq!(value("name='a'\nexpr='jc.tau[*]'\nlanes='min'"), Ok(2.0));
        assert_eq!(value("name='a'\nexpr='jc.tau[1]'\nreduce='min'"), Ok(-5.0));
        assert_eq!(value("name='a'\nexpr='jc.tau[2]'\nreduce='final'"), Ok(4.0));
        assert_eq!(value("name='a'\nexpr='jc.tau[1]'\nreduce='mean'"), Ok(-0.5));
        assert_eq!(
            value("name='a'\nexpr='jc.tau[1]'\nreduce='time_of_min'"),
            Ok(0.1)
        );
        let at = value("name='a'\nexpr='jc.tau[2]'\nreduce='at'\nat=0.25").unwrap();
        assert!((at - 0.5).abs() < 1e-12, "{at}");
    }

    #[test]
    fn windows_and_conditions_restrict_the_rows() {
        assert_eq!(
            value("name='a'\nexpr='jc.tau[1]'\nwindow=[0.15, 0.3]"),
            Ok(2.0)
        );
        assert_eq!(
            value("name='a'\nexpr='jc.tau[2]'\nwhen='main.phase == 2'\nreduce='min'"),
            Ok(-3.0)
        );
        let err = value("name='a'\nexpr='jc.tau[2]'\nwhen='main.phase == 9'").unwrap_err();
        assert!(err.contains("no recorded row"), "{err}");
        let err = value("name='a'\nexpr='jc.tau[2]'\nreduce='at'\nat=2.0").unwrap_err();
        assert!(err.contains("outside the recorded time"), "{err}");
    }

    #[test]
    fn a_nan_shows_in_the_metric() {
        // 0 / 0 in the last row only
        let v = value("name='a'\nexpr='jc.tau[1] * 0 / (main.phase - 3)'").unwrap();
        assert!(v.is_nan(), "{v}");
    }
}
