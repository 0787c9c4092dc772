//! Metrics against one axis: a curve per metric and per combination of the other axes' values.

use super::Plan;
use super::spec::{HeatmapSpec, PlotSpec};
use super::table::Row;
use crate::results::Series;
use crate::results::plot::write_xy_plot;
use plotters::prelude::*;
use std::path::PathBuf;

/// The rows grouped by the values of every axis but `shown`: a row's label (`a=1, b=2`) and
/// the labels in order of first appearance.
fn grouping<'a>(
    names: &'a [String],
    shown: &[&str],
    rows: &[Row],
) -> (impl Fn(&Row) -> String + 'a, Vec<String>) {
    let others: Vec<&'a String> = names
        .iter()
        .filter(|n| !shown.contains(&n.as_str()))
        .collect();
    let group_of = move |r: &Row| -> String {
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
    (group_of, groups)
}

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
    let (group_of, groups) = grouping(&names, &[spec.x.as_str()], rows);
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

fn file_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Writes one heat map per combination of the axes other than x and y.
pub fn write_heatmap(
    plan: &Plan,
    spec: &HeatmapSpec,
    rows: &[Row],
) -> Result<Vec<PathBuf>, String> {
    let names = plan.axis_names();
    for axis in [&spec.x, &spec.y] {
        if !names.contains(axis) {
            return Err(format!(
                "{}: heatmap axis '{axis}' is no axis (axes: {})",
                plan.sweep.file.display(),
                names.join(", ")
            ));
        }
    }
    let number = |r: &Row, axis: &str| -> Result<f64, String> {
        let text = r.values.get(axis).cloned().unwrap_or_default();
        text.parse::<f64>().map_err(|_| {
            format!(
                "{}: heatmap over '{axis}': '{text}' is not a number",
                plan.sweep.file.display()
            )
        })
    };
    let (group_of, groups) = grouping(&names, &[spec.x.as_str(), spec.y.as_str()], rows);
    let base = spec
        .name
        .clone()
        .unwrap_or_else(|| format!("{}_over_{}_{}", spec.z, spec.x, spec.y));
    let mut written = Vec::new();
    for (gi, g) in groups.iter().enumerate() {
        // A run that did not finish (stopped, failed) shows as a grey cell named by its status:
        // its metric covers only part of the scan.
        let mut cells: Vec<(f64, f64, f64)> = Vec::new();
        let mut status: Vec<&'static str> = Vec::new();
        for r in rows.iter().filter(|r| group_of(r) == *g) {
            let z = match r.status {
                super::table::Status::Ok => r
                    .metrics
                    .get(&spec.z)
                    .copied()
                    .flatten()
                    .unwrap_or(f64::NAN),
                _ => f64::NAN,
            };
            cells.push((number(r, &spec.x)?, number(r, &spec.y)?, z));
            status.push(r.status.as_str());
        }
        let mut xs: Vec<f64> = cells.iter().map(|c| c.0).collect();
        let mut ys: Vec<f64> = cells.iter().map(|c| c.1).collect();
        for v in [&mut xs, &mut ys] {
            v.sort_by(f64::total_cmp);
            v.dedup();
        }
        let name = if groups.len() == 1 {
            file_name(&base)
        } else {
            format!("{}_{}", file_name(&base), gi + 1)
        };
        let title = if g.is_empty() {
            spec.z.clone()
        } else {
            format!("{} ({g})", spec.z)
        };
        let out = plan.out_dir();
        let png = out.join(format!("{name}.png"));
        let svg = out.join(format!("{name}.svg"));
        {
            let root = BitMapBackend::new(&png, (900, 700)).into_drawing_area();
            draw_heatmap(&root, &title, spec, &xs, &ys, &cells, &status)
                .map_err(|e| format!("{}: {e}", png.display()))?;
            root.present()
                .map_err(|e| format!("{}: {e}", png.display()))?;
        }
        {
            let root = SVGBackend::new(&svg, (900, 700)).into_drawing_area();
            draw_heatmap(&root, &title, spec, &xs, &ys, &cells, &status)
                .map_err(|e| format!("{}: {e}", svg.display()))?;
            root.present()
                .map_err(|e| format!("{}: {e}", svg.display()))?;
        }
        written.push(png);
        written.push(svg);
    }
    Ok(written)
}

fn draw_heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    spec: &HeatmapSpec,
    xs: &[f64],
    ys: &[f64],
    cells: &[(f64, f64, f64)],
    status: &[&str],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    crate::results::plot::register_font();
    root.fill(&WHITE).map_err(e)?;
    let finite: Vec<f64> = cells
        .iter()
        .map(|c| c.2)
        .filter(|z| z.is_finite())
        .collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let best = cells
        .iter()
        .filter(|c| c.2.is_finite())
        .max_by(|a, b| {
            if spec.best == "min" {
                b.2.total_cmp(&a.2)
            } else {
                a.2.total_cmp(&b.2)
            }
        })
        .copied();
    let (nx, ny) = (xs.len().max(1), ys.len().max(1));
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..nx as f64, 0f64..ny as f64)
        .map_err(e)?;
    let (xs_l, ys_l) = (xs.to_vec(), ys.to_vec());
    // Cells are unit squares: label the cell centres only.
    let centre = |v: f64| (v - v.floor() - 0.5).abs() < 1e-6;
    let x_fmt = move |v: &f64| {
        xs_l.get(v.floor() as usize)
            .filter(|_| centre(*v))
            .map(|x| format!("{x}"))
            .unwrap_or_default()
    };
    let y_fmt = move |v: &f64| {
        ys_l.get(v.floor() as usize)
            .filter(|_| centre(*v))
            .map(|y| format!("{y}"))
            .unwrap_or_default()
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(nx * 2 + 1)
        .y_labels(ny * 2 + 1)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_desc(spec.x.as_str())
        .y_desc(spec.y.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(e)?;
    for (k, &(x, y, z)) in cells.iter().enumerate() {
        let i = xs.iter().position(|v| *v == x).unwrap_or(0) as f64;
        let j = ys.iter().position(|v| *v == y).unwrap_or(0) as f64;
        let color = if z.is_finite() {
            let f = if hi > lo { (z - lo) / (hi - lo) } else { 0.5 };
            ramp(f)
        } else {
            RGBColor(200, 200, 200)
        };
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(i, j), (i + 1.0, j + 1.0)],
                color.filled(),
            )))
            .map_err(e)?;
        let label = if z.is_finite() {
            format!("{z:.3}")
        } else {
            status[k].to_string()
        };
        let text_color = if z.is_finite() && hi > lo && (z - lo) / (hi - lo) > 0.6 {
            BLACK
        } else {
            WHITE
        };
        chart
            .draw_series(std::iter::once(Text::new(
                label,
                (i + 0.3, j + 0.55),
                ("sans-serif", 15).into_font().color(&text_color),
            )))
            .map_err(e)?;
        if best == Some((x, y, z)) {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(i + 0.03, j + 0.03), (i + 0.97, j + 0.97)],
                    RED.stroke_width(4),
                )))
                .map_err(e)?;
        }
    }
    Ok(())
}

/// Dark violet (low) through teal to yellow (high), readable in grey scale too.
fn ramp(f: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 3] = [
        (68.0, 1.0, 84.0),
        (33.0, 145.0, 140.0),
        (253.0, 231.0, 37.0),
    ];
    let f = f.clamp(0.0, 1.0) * 2.0;
    let k = (f.floor() as usize).min(1);
    let t = f - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |u: f64, v: f64| (u + t * (v - u)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}
