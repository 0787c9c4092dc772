//! Metrics against one axis: a curve per metric and per combination of the other axes' values.

use super::Plan;
use super::spec::PlotSpec;
use super::table::Row;
use crate::results::Series;
use crate::results::plot::write_xy_plot;
use std::path::PathBuf;

/// Writes `<out>/<name>.png` and `.svg`; returns their paths.
pub fn write(plan: &Plan, spec: &PlotSpec, rows: &[Row]) -> Result<Vec<PathBuf>, String> {
    let names = plan.axis_names();
    if !names.contains(&spec.x) {
        return Err(format!(
            "{}: plot x = '{}' is no axis (axes: {})",
            plan.sweep.file.display(),
            spec.x,
            names.join(", ")
        ));
    }
    let x_of = |r: &Row| -> Result<f64, String> {
        let text = r.values.get(&spec.x).cloned().unwrap_or_default();
        text.parse::<f64>().map_err(|_| {
            format!(
                "{}: plot against '{}': its value '{text}' is not a number",
                plan.sweep.file.display(),
                spec.x
            )
        })
    };
    let mut xs: Vec<f64> = Vec::new();
    for r in rows {
        let x = x_of(r)?;
        if !xs.contains(&x) {
            xs.push(x);
        }
    }
    xs.sort_by(f64::total_cmp);
    // One curve per metric and per combination of the other axes.
    let others: Vec<&String> = names.iter().filter(|n| **n != spec.x).collect();
    let group_of = |r: &Row| -> String {
        others
            .iter()
            .map(|n| format!("{n}={}", r.values.get(*n).map(String::as_str).unwrap_or("")))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut groups: Vec<String> = Vec::new();
    for r in rows {
        let g = group_of(r);
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    let mut series = Vec::new();
    for y in &spec.y {
        for g in &groups {
            let mut values = vec![f64::NAN; xs.len()];
            for r in rows.iter().filter(|r| group_of(r) == *g) {
                let k = xs.iter().position(|x| *x == x_of(r).unwrap_or(f64::NAN));
                if let Some(k) = k {
                    values[k] = r.metrics.get(y).copied().flatten().unwrap_or(f64::NAN);
                }
            }
            let label = if g.is_empty() {
                y.clone()
            } else {
                format!("{y} ({g})")
            };
            series.push(Series {
                label,
                unit: None,
                values,
            });
        }
    }
    let name = spec
        .name
        .clone()
        .unwrap_or_else(|| format!("{}_vs_{}", spec.y.join("_"), spec.x));
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let out = plan.out_dir();
    write_xy_plot(out, &safe, &spec.x, &xs, &series)?;
    Ok(vec![
        out.join(format!("{safe}.png")),
        out.join(format!("{safe}.svg")),
    ])
}
