//! The sweep's plots, PNG and SVG: metrics against one axis (`[[plot]]`) and a metric over two
//! axes as coloured cells (`[[heatmap]]`).
//!
//! **Curves.** A `[[plot]]` draws one curve per metric and per combination of the values of the
//! other axes, except the axes zipped with `x` (the same `group`): those change with `x` and
//! split nothing (a mass multiplier zipped with the payload it scales is one curve). Every point
//! is drawn as a marker, so a curve of one point is visible; points are joined by lines, except
//! along a `random` axis (a Monte-Carlo sample is a cloud, not a curve). Cases without a value
//! leave a gap.
//!
//! **Units from names.** The axis labels and the legend take the unit from the name's suffix:
//! `_mm` mm, `_um` µm, `_m` m, `_deg` deg, `_rad` rad, `_s` s, `_kg` kg, `_Nm` N m,
//! `_Nms_per_rad` N m s/rad, `_mps` m/s, `_mps2` m/s², `_pct` %; names that are ratios by what
//! they say (`…share`, `…ratio`, `…multiplier`, `…fraction`, `within_…`, `finished`,
//! `reachable`, `saturated`) get 1. So `friction_Nms_per_rad` is labelled "friction (N m s/rad)"
//! and a torque metric should be named `…_Nm`. A name with neither is labelled without a unit.
//!
//! **Reference series.** A metric or derived value whose name starts with `thesis_` is drawn as
//! the thesis's numbers beside ours: black, dashed, hollow markers, "thesis: …" in the legend.
//! A `[[derived]]` expression over the axis values gives them, e.g. Table 5.1's column as
//! `(mass_multiplier == 0.5) * 29.5 + (mass_multiplier == 1) * 43 + …`.
//!
//! **Heat maps.** One file per combination of the other axes' values (e.g. one per base
//! height), all on one colour scale (the smallest and largest value over every finished run of
//! the sweep) shown by a colour bar with the metric's name and unit; a run that did not finish
//! is a grey cell named by its status; the best cell of each map is outlined.

use super::Plan;
use super::spec::{HeatmapSpec, PlotSpec};
use super::table::{Row, Status};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Pixels of every sweep figure (PNG and SVG).
pub const SIZE_PX: (u32, u32) = (1000, 650);

/// Name suffixes and the units they stand for, longest first where one ends another.
const UNIT_SUFFIXES: [(&str, &str); 12] = [
    ("_Nms_per_rad", "N m s/rad"),
    ("_mps2", "m/s²"),
    ("_mps", "m/s"),
    ("_Nm", "N m"),
    ("_mm", "mm"),
    ("_um", "µm"),
    ("_deg", "deg"),
    ("_rad", "rad"),
    ("_pct", "%"),
    ("_kg", "kg"),
    ("_m", "m"),
    ("_s", "s"),
];

/// Words that make a name a ratio (unit 1).
const DIMENSIONLESS: [&str; 8] = [
    "share",
    "ratio",
    "multiplier",
    "fraction",
    "within",
    "finished",
    "reachable",
    "saturated",
];

/// The prefix of a reference series (the thesis's numbers).
pub const REFERENCE_PREFIX: &str = "thesis_";

/// A name in words and its unit: `friction_Nms_per_rad` → ("friction", Some("N m s/rad")),
/// `follower_torque_share` → ("follower torque share", Some("1")), `manip_min` → ("manip min",
/// None). A reference series' prefix is dropped.
pub fn words_and_unit(name: &str) -> (String, Option<&'static str>) {
    let name = name.strip_prefix(REFERENCE_PREFIX).unwrap_or(name);
    for (suffix, unit) in UNIT_SUFFIXES {
        if let Some(stem) = name.strip_suffix(suffix)
            && !stem.is_empty()
        {
            return (stem.replace('_', " "), Some(unit));
        }
    }
    let dimensionless = name
        .split('_')
        .any(|w| DIMENSIONLESS.contains(&w.to_ascii_lowercase().as_str()));
    (
        name.replace('_', " "),
        if dimensionless { Some("1") } else { None },
    )
}

/// An axis label: the name in words with its unit, `friction (N m s/rad)`.
pub fn axis_label(name: &str) -> String {
    match words_and_unit(name) {
        (w, Some(u)) => format!("{w} ({u})"),
        (w, None) => w,
    }
}

/// Is this metric the thesis's numbers (drawn as a reference)?
pub fn is_reference(name: &str) -> bool {
    name.starts_with(REFERENCE_PREFIX)
}

/// The vertical axis label of a plot of these metrics: the quantity in words and the unit(s).
/// Several metrics of one quantity (ours and the thesis's) share its words; others are listed.
pub fn y_label(metrics: &[String]) -> String {
    let mut words: Vec<String> = Vec::new();
    let mut units: Vec<&str> = Vec::new();
    for m in metrics {
        let (w, u) = words_and_unit(m);
        if !words.contains(&w) {
            words.push(w);
        }
        if let Some(u) = u
            && !units.contains(&u)
        {
            units.push(u);
        }
    }
    let quantity = words.join(", ");
    if units.is_empty() {
        quantity
    } else {
        format!("{quantity} ({})", units.join(", "))
    }
}

/// `name=value` of a row's axis, in words with the unit: `base z = 0.65 m`.
fn value_text(name: &str, value: &str) -> String {
    match words_and_unit(name) {
        (w, Some(u)) if u != "1" => format!("{w} = {value} {u}"),
        (w, _) => format!("{w} = {value}"),
    }
}

/// One curve of a plot: points in the order of x, NaN for a case without a value.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// The thesis's numbers: drawn dashed and black with hollow markers.
    pub reference: bool,
    /// Consecutive points joined by a line (not along a random axis).
    pub joined: bool,
}

/// The curves of a plot: one per metric in `y` and per combination of the values of the axes
/// in `split` (the axes neither `x` nor zipped with it), each point (x, metric) of a row.
pub fn curves(
    x: &str,
    y: &[String],
    split: &[String],
    joined: bool,
    rows: &[Row],
) -> Result<Vec<Curve>, String> {
    let x_of = |r: &Row| -> Result<f64, String> {
        let text = r.values.get(x).cloned().unwrap_or_default();
        text.parse::<f64>()
            .map_err(|_| format!("plot against '{x}': its value '{text}' is not a number"))
    };
    let group_of = |r: &Row| -> String {
        split
            .iter()
            .map(|n| value_text(n, r.values.get(n).map(String::as_str).unwrap_or("")))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut groups: Vec<String> = Vec::new();
    for r in rows {
        x_of(r)?;
        let g = group_of(r);
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    let mut out = Vec::new();
    for metric in y {
        let reference = is_reference(metric);
        for g in &groups {
            let mut points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| group_of(r) == *g)
                .map(|r| {
                    let v = r.metrics.get(metric).copied().flatten();
                    (x_of(r).unwrap_or(f64::NAN), v.unwrap_or(f64::NAN))
                })
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let words = words_and_unit(metric).0;
            let name = if reference {
                format!("thesis: {words}")
            } else {
                words
            };
            let label = if g.is_empty() || (reference && groups.len() > 1) {
                name
            } else {
                format!("{name} ({g})")
            };
            // The thesis's numbers depend on x alone: one curve of them, not one per group.
            if reference && out.iter().any(|c: &Curve| c.reference && c.label == label) {
                continue;
            }
            out.push(Curve {
                label,
                points,
                reference,
                joined,
            });
        }
    }
    Ok(out)
}

/// Colours of the curves (Okabe-Ito, readable by colour-blind readers), in turn.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 94, 240),
];

/// The colour of a reference series.
pub const REFERENCE_COLOUR: RGBColor = RGBColor(0, 0, 0);

/// The colour of each curve, in order: the palette in turn, black for references.
pub fn curve_colours(curves: &[Curve]) -> Vec<RGBColor> {
    let mut k = 0;
    curves
        .iter()
        .map(|c| {
            if c.reference {
                REFERENCE_COLOUR
            } else {
                k += 1;
                PALETTE[(k - 1) % PALETTE.len()]
            }
        })
        .collect()
}

/// A range around the values, 6 % wider on each side; a single value gets ±10 % (±1 at 0).
fn padded(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi > lo {
        let pad = 0.06 * (hi - lo);
        (lo - pad, hi + pad)
    } else {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - pad, hi + pad)
    }
}

/// Draws a plot of curves: title, axis labels, markers at every point, lines between
/// consecutive finite points of joined curves, the legend top left.
pub fn draw_xy<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[Curve],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    crate::results::plot::register_font();
    root.fill(&WHITE).map_err(e)?;
    let all = || curves.iter().flat_map(|c| c.points.iter());
    let (x0, x1) = padded(all().filter(|p| p.1.is_finite()).map(|p| p.0));
    let (y0, y1) = padded(all().map(|p| p.1));
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()
        .map_err(e)?;
    for (c, colour) in curves.iter().zip(curve_colours(curves)) {
        let style = colour.stroke_width(2);
        if c.joined {
            // Runs of consecutive finite points: a missing value leaves a gap.
            let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for &p in &c.points {
                if p.0.is_finite() && p.1.is_finite() {
                    runs.last_mut().expect("one run at least").push(p);
                } else if !runs.last().expect("one run at least").is_empty() {
                    runs.push(Vec::new());
                }
            }
            for run in runs.into_iter().filter(|r| r.len() > 1) {
                if c.reference {
                    chart
                        .draw_series(DashedLineSeries::new(run, 10, 6, style))
                        .map_err(e)?;
                } else {
                    chart.draw_series(LineSeries::new(run, style)).map_err(e)?;
                }
            }
        }
        let finite: Vec<(f64, f64)> = c
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let joined = c.joined;
        let marker = if c.reference {
            colour.stroke_width(2)
        } else {
            colour.filled()
        };
        chart
            .draw_series(finite.iter().map(|&p| Circle::new(p, 4, marker)))
            .map_err(e)?
            .label(c.label.as_str())
            .legend(move |(x, y)| {
                // The line only where the curve has one: a cloud's legend is its marker.
                let line: Vec<(i32, i32)> = if joined {
                    vec![(-4, 0), (16, 0)]
                } else {
                    Vec::new()
                };
                EmptyElement::at((x, y))
                    + PathElement::new(line, style)
                    + Circle::new((6, 0), 4, marker)
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(e)?;
    Ok(())
}

/// A file name from a plot's name: letters, digits, '-' and '_' kept, others '_'.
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

/// A title from a file name: words, the first capitalised.
fn title_of(name: &str) -> String {
    let words = name.replace('_', " ");
    let mut chars = words.chars();
    match chars.next() {
        Some(c) => c.to_uppercase().chain(chars).collect(),
        None => words,
    }
}

/// Draws into `<dir>/<name>.png` and `.svg` with `draw`; returns both paths.
fn write_both(
    dir: &Path,
    name: &str,
    draw: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> Result<(), String>,
    draw_svg: impl Fn(&DrawingArea<SVGBackend, Shift>) -> Result<(), String>,
) -> Result<Vec<PathBuf>, String> {
    let png = dir.join(format!("{name}.png"));
    let svg = dir.join(format!("{name}.svg"));
    {
        let root = BitMapBackend::new(&png, SIZE_PX).into_drawing_area();
        draw(&root).map_err(|e| format!("{}: {e}", png.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", png.display()))?;
    }
    {
        let root = SVGBackend::new(&svg, SIZE_PX).into_drawing_area();
        draw_svg(&root).map_err(|e| format!("{}: {e}", svg.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", svg.display()))?;
    }
    Ok(vec![png, svg])
}

/// The group of each axis of the plan (zipped axes share one), by name.
fn axis_groups(plan: &Plan) -> Vec<(String, Option<String>, bool)> {
    plan.axis_names()
        .into_iter()
        .zip(&plan.sweep.spec.axes)
        .map(|(n, a)| (n, a.group.clone(), a.random.is_some()))
        .collect()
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
    let groups = axis_groups(plan);
    let (x_group, x_random) = groups
        .iter()
        .find(|(n, _, _)| *n == spec.x)
        .map(|(_, g, r)| (g.clone(), *r))
        .unwrap_or((None, false));
    let zipped: Vec<String> = groups
        .iter()
        .filter(|(n, g, _)| *n != spec.x && x_group.is_some() && *g == x_group)
        .map(|(n, _, _)| n.clone())
        .collect();
    let split: Vec<String> = names
        .iter()
        .filter(|n| **n != spec.x && !zipped.contains(n))
        .cloned()
        .collect();
    let curves = curves(&spec.x, &spec.y, &split, !x_random, rows)
        .map_err(|e| format!("{}: {e}", plan.sweep.file.display()))?;
    let name = file_name(
        &spec
            .name
            .clone()
            .unwrap_or_else(|| format!("{}_vs_{}", spec.y.join("_"), spec.x)),
    );
    let mut x_label = axis_label(&spec.x);
    if !zipped.is_empty() {
        let with: Vec<String> = zipped.iter().map(|n| axis_label(n)).collect();
        x_label = format!("{x_label}, zipped with {}", with.join(", "));
    }
    let y_label = y_label(&spec.y);
    let title = title_of(&name);
    write_both(
        plan.out_dir(),
        &name,
        |root| draw_xy(root, &title, &x_label, &y_label, &curves),
        |root| draw_xy(root, &title, &x_label, &y_label, &curves),
    )
}

/// The colour scale of a heat map: the smallest and largest value of `z` over the finished
/// (`ok`) rows of the whole sweep, so that every map of it uses the same colours.
pub fn colour_range(z: &str, rows: &[Row]) -> Option<(f64, f64)> {
    let values = rows
        .iter()
        .filter(|r| r.status == Status::Ok)
        .filter_map(|r| r.metrics.get(z).copied().flatten())
        .filter(|v| v.is_finite());
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    lo.is_finite().then_some((lo, hi))
}

/// A value's place on the scale, 0 (low) to 1 (high); 0.5 when the scale is one value.
pub fn scale_position(z: f64, (lo, hi): (f64, f64)) -> f64 {
    if hi > lo {
        ((z - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    }
}

/// One heat map's cells and labels.
pub struct HeatmapData<'a> {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// What the colour bar shows: the metric in words with its unit.
    pub z_label: String,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// (x, y, z); z NaN for a run that did not finish.
    pub cells: Vec<(f64, f64, f64)>,
    /// Each cell's status (shown in a grey cell).
    pub status: Vec<&'a str>,
    /// The colour scale shared by every map of the sweep ([`colour_range`]).
    pub range: Option<(f64, f64)>,
    /// "max" or "min": which cell is outlined.
    pub best: &'a str,
}

/// Width of the colour bar's area, px.
const BAR_AREA_PX: u32 = 150;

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
    // The axes zipped with x or y change with them and split nothing.
    let groups_of = axis_groups(plan);
    let group_of_axis = |name: &str| {
        groups_of
            .iter()
            .find(|(n, _, _)| n == name)
            .and_then(|(_, g, _)| g.clone())
    };
    let shown = [group_of_axis(&spec.x), group_of_axis(&spec.y)];
    let others: Vec<&String> = names
        .iter()
        .filter(|n| **n != spec.x && **n != spec.y)
        .filter(|n| {
            let g = group_of_axis(n);
            g.is_none() || !shown.contains(&g)
        })
        .collect();
    let group_of = |r: &Row| -> String {
        others
            .iter()
            .map(|n| value_text(n, r.values.get(*n).map(String::as_str).unwrap_or("")))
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
    let base = spec
        .name
        .clone()
        .unwrap_or_else(|| format!("{}_over_{}_{}", spec.z, spec.x, spec.y));
    let range = colour_range(&spec.z, rows);
    let mut written = Vec::new();
    for (gi, g) in groups.iter().enumerate() {
        // A run that did not finish (stopped, failed) shows as a grey cell named by its status:
        // its metric covers only part of the scan.
        let mut cells: Vec<(f64, f64, f64)> = Vec::new();
        let mut status: Vec<&'static str> = Vec::new();
        for r in rows.iter().filter(|r| group_of(r) == *g) {
            let z = match r.status {
                Status::Ok => r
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
        let z_words = words_and_unit(&spec.z).0;
        let data = HeatmapData {
            title: if g.is_empty() {
                z_words
            } else {
                format!("{z_words}, {g}")
            },
            x_label: axis_label(&spec.x),
            y_label: axis_label(&spec.y),
            z_label: axis_label(&spec.z),
            xs,
            ys,
            cells,
            status,
            range,
            best: &spec.best,
        };
        written.extend(write_both(
            plan.out_dir(),
            &name,
            |root| draw_heatmap(root, &data),
            |root| draw_heatmap(root, &data),
        )?);
    }
    Ok(written)
}

/// A number as a cell or colour bar label: three significant digits.
fn short(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let digits = (2 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{v:.digits$}")
}

/// Draws one heat map: unit cells labelled with their value (or status), the best outlined, and
/// the colour bar of the shared scale on the right.
pub fn draw_heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &HeatmapData,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    crate::results::plot::register_font();
    root.fill(&WHITE).map_err(e)?;
    let (w, _) = root.dim_in_pixel();
    let (maps, bar) = root.split_horizontally(w.saturating_sub(BAR_AREA_PX));
    let best = data
        .cells
        .iter()
        .filter(|c| c.2.is_finite())
        .max_by(|a, b| {
            if data.best == "min" {
                b.2.total_cmp(&a.2)
            } else {
                a.2.total_cmp(&b.2)
            }
        })
        .copied();
    let (nx, ny) = (data.xs.len().max(1), data.ys.len().max(1));
    let mut chart = ChartBuilder::on(&maps)
        .caption(&data.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..nx as f64, 0f64..ny as f64)
        .map_err(e)?;
    let (xs_l, ys_l) = (data.xs.clone(), data.ys.clone());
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
        .x_desc(data.x_label.as_str())
        .y_desc(data.y_label.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(e)?;
    for (k, &(x, y, z)) in data.cells.iter().enumerate() {
        let i = data.xs.iter().position(|v| *v == x).unwrap_or(0) as f64;
        let j = data.ys.iter().position(|v| *v == y).unwrap_or(0) as f64;
        let f = data.range.map(|r| scale_position(z, r)).unwrap_or(0.5);
        let color = if z.is_finite() {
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
            short(z)
        } else {
            data.status[k].to_string()
        };
        let text_color = if z.is_finite() && f > 0.6 {
            BLACK
        } else if z.is_finite() {
            WHITE
        } else {
            RGBColor(60, 60, 60)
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
    draw_colour_bar(&bar, &data.z_label, data.range)
}

/// Slices of the colour bar.
const BAR_STEPS: usize = 64;

/// The colour bar: the ramp from the scale's low (bottom) to high (top) end, its values on the
/// right-hand axis, the metric's name and unit beside it.
fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    range: Option<(f64, f64)>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let (lo, hi) = match range {
        Some((lo, hi)) if hi > lo => (lo, hi),
        Some((v, _)) => (v - 0.5 * v.abs().max(1e-9), v + 0.5 * v.abs().max(1e-9)),
        None => (0.0, 1.0),
    };
    let mut chart = ChartBuilder::on(area)
        .margin_top(45)
        .margin_bottom(62)
        .margin_right(8)
        .y_label_area_size(0)
        .right_y_label_area_size(95)
        .build_cartesian_2d(0f64..1f64, lo..hi)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&|v: &f64| short(*v))
        .y_desc(label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    let step = (hi - lo) / BAR_STEPS as f64;
    chart
        .draw_series((0..BAR_STEPS).map(|k| {
            let z0 = lo + k as f64 * step;
            let f = (k as f64 + 0.5) / BAR_STEPS as f64;
            Rectangle::new([(0.0, z0), (1.0, z0 + step)], ramp(f).filled())
        }))
        .map_err(e)?;
    Ok(())
}

/// Dark violet (low) through teal to yellow (high), readable in grey scale too.
pub fn ramp(f: f64) -> RGBColor {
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
