//! Plots of recorded signals against time, PNG and SVG, drawn like the thesis's figures: a title
//! in words, units on both axes, the legend right of the data, limits dashed and labelled.

use super::select::select_signals;
use crate::system::{Port, ResolvedSystem};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// DejaVu Sans (Bitstream Vera licence, see assets/DejaVuSans-LICENSE.txt), bundled so PNG text
/// needs no system fonts.
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// `--plot name=pattern,pattern` on the command line, or an SSD annotation's `<o:Plot>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotSpec {
    pub name: String,
    pub patterns: Vec<String>,
    /// The title in words; default: the name with spaces for '_'.
    pub title: Option<String>,
    /// What the vertical axis shows, in words (its unit follows from the signals).
    pub y_label: Option<String>,
}

impl std::str::FromStr for PlotSpec {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        let (name, patterns) = text
            .split_once('=')
            .ok_or_else(|| format!("--plot '{text}': expected name=pattern[,pattern...]"))?;
        let name = name.trim();
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_".contains(c))
        {
            return Err(format!(
                "--plot '{text}': the name must be letters, digits, '-' or '_' (it names the files)"
            ));
        }
        let patterns: Vec<String> = patterns
            .split(',')
            .map(|p| p.trim().to_string())
            .filter(|p| !p.is_empty())
            .collect();
        if patterns.is_empty() {
            return Err(format!("--plot '{text}': no signal pattern"));
        }
        Ok(Self {
            name: name.to_string(),
            patterns,
            title: None,
            y_label: None,
        })
    }
}

/// One curve.
pub struct Series {
    pub label: String,
    pub unit: Option<String>,
    pub values: Vec<f64>,
}

/// One entry of a plot's pattern list: signals (a glob), `A - B` (the difference of two globs
/// matching the same number of signals, paired in order, e.g. a tracking error), `limit:V:label`
/// (a dashed horizontal line at V in the signals' unit, labelled, e.g. `limit:0.001:tolerance
/// 1 mm`) or `const:V` (the older form: the same line labelled with its value).
#[derive(Debug, Clone, PartialEq)]
pub enum PlotEntry {
    Signal(Port),
    Difference(Port, Port),
    Limit(f64, String),
}

/// A number as a limit's default label: scientific when tiny or huge.
fn number_label(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// The curves a plot spec asks for.
pub fn resolve_plot(
    system: &ResolvedSystem,
    spec: &PlotSpec,
) -> crate::error::Result<Vec<PlotEntry>> {
    let mut entries = Vec::new();
    for pattern in &spec.patterns {
        if let Some(value) = pattern.strip_prefix("const:") {
            let v: f64 = value.trim().parse().map_err(|_| {
                crate::error::Error::Usage(format!(
                    "plot '{}': '{pattern}' is not const:<number>",
                    spec.name
                ))
            })?;
            entries.push(PlotEntry::Limit(v, number_label(v)));
        } else if let Some(rest) = pattern.strip_prefix("limit:") {
            let (value, label) = rest.split_once(':').unwrap_or((rest, ""));
            let v: f64 = value
                .trim()
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| {
                    crate::error::Error::Usage(format!(
                        "plot '{}': '{pattern}' is not limit:<number>:<label>",
                        spec.name
                    ))
                })?;
            let label = match label.trim() {
                "" => number_label(v),
                l => l.to_string(),
            };
            entries.push(PlotEntry::Limit(v, label));
        } else if let Some((a, b)) = pattern.split_once(" - ") {
            let a = select_signals(system, &[a.trim().to_string()])?;
            let b = select_signals(system, &[b.trim().to_string()])?;
            if a.len() != b.len() {
                return Err(crate::error::Error::Usage(format!(
                    "plot '{}': the two sides of '{pattern}' match {} and {} signals",
                    spec.name,
                    a.len(),
                    b.len()
                )));
            }
            entries.extend(
                a.into_iter()
                    .zip(b)
                    .map(|(x, y)| PlotEntry::Difference(x, y)),
            );
        } else {
            entries.extend(
                select_signals(system, std::slice::from_ref(pattern))?
                    .into_iter()
                    .map(PlotEntry::Signal),
            );
        }
    }
    Ok(entries)
}

pub(crate) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bundled file is a valid TTF; a failure would only lose text in PNGs.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A horizontal line across the plot: dashed and labelled with its text (a limit, a tolerance).
#[derive(Debug, Clone, PartialEq)]
pub struct Limit {
    /// In the plotted signals' unit.
    pub value: f64,
    pub label: String,
}

/// One figure: what is drawn and how it is labelled.
pub struct Figure<'a> {
    /// File stem: `<dir>/<name>.png` and `.svg`.
    pub name: String,
    /// In words.
    pub title: String,
    /// The horizontal axis, with its unit (`time (s)`).
    pub x_label: String,
    /// The vertical axis, with its unit.
    pub y_label: String,
    /// Increasing.
    pub xs: &'a [f64],
    pub series: Vec<Series>,
    pub limits: Vec<Limit>,
}

/// Figure size, px (PNG) and user units (SVG).
const SIZE_PX: (u32, u32) = (1200, 700);

/// A plot name in words: `leader_joint_torques` → `Leader joint torques`.
pub fn title_from_name(name: &str) -> String {
    let words = name.replace(['_', '-'], " ");
    let mut chars = words.chars();
    match chars.next() {
        Some(c) => c.to_uppercase().chain(chars).collect(),
        None => words,
    }
}

/// The vertical axis label: `quantity (unit, unit)`, the units of the series in order
/// (`1` when none has one); `quantity` defaults to `value`.
pub fn y_label(quantity: Option<&str>, series: &[Series]) -> String {
    let mut units: Vec<&str> = Vec::new();
    for u in series.iter().filter_map(|s| s.unit.as_deref()) {
        if !units.contains(&u) {
            units.push(u);
        }
    }
    if units.is_empty() {
        units.push("1");
    }
    format!("{} ({})", quantity.unwrap_or("value"), units.join(", "))
}

/// Writes `<dir>/<name>.png` and `<dir>/<name>.svg` of the series against `xs` (increasing),
/// the horizontal axis described as `x_desc` (a sweep's plots).
pub fn write_xy_plot(
    dir: &Path,
    name: &str,
    x_desc: &str,
    xs: &[f64],
    series: &[Series],
) -> Result<(), String> {
    let figure = Figure {
        name: name.to_string(),
        title: title_from_name(name),
        x_label: x_desc.to_string(),
        y_label: y_label(None, series),
        xs,
        series: series
            .iter()
            .map(|s| Series {
                label: s.label.clone(),
                unit: s.unit.clone(),
                values: s.values.clone(),
            })
            .collect(),
        limits: Vec::new(),
    };
    write_figures(dir, std::slice::from_ref(&figure))
        .into_iter()
        .collect()
}

/// Writes every figure as PNG and SVG, the files drawn in parallel threads (one per core; each
/// file is independent). One result per figure, in order.
pub fn write_figures(dir: &Path, figures: &[Figure]) -> Vec<Result<(), String>> {
    register_font();
    let files = figures.len() * 2;
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(files.max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut outcomes: Vec<(usize, Result<(), String>)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if k >= files {
                            break done;
                        }
                        let figure = &figures[k / 2];
                        let result = if k.is_multiple_of(2) {
                            let path = dir.join(format!("{}.png", figure.name));
                            let root = BitMapBackend::new(&path, SIZE_PX).into_drawing_area();
                            draw(&root, figure)
                                .and_then(|()| root.present().map_err(|e| e.to_string()))
                                .map_err(|e| format!("{}: {e}", path.display()))
                        } else {
                            let path = dir.join(format!("{}.svg", figure.name));
                            let root = SVGBackend::new(&path, SIZE_PX).into_drawing_area();
                            draw(&root, figure)
                                .and_then(|()| root.present().map_err(|e| e.to_string()))
                                .map_err(|e| format!("{}: {e}", path.display()))
                        };
                        done.push((k, result));
                    }
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| {
                h.join()
                    .unwrap_or_else(|_| vec![(usize::MAX, Err("a plot thread panicked".into()))])
            })
            .collect()
    });
    outcomes.sort_by_key(|(k, _)| *k);
    let mut results: Vec<Result<(), String>> = figures.iter().map(|_| Ok(())).collect();
    for (k, r) in outcomes {
        if let Err(m) = r {
            let i = (k / 2).min(results.len().saturating_sub(1));
            if let Some(slot) = results.get_mut(i)
                && slot.is_ok()
            {
                *slot = Err(m);
            }
        }
    }
    results
}

/// A tick label: zero snapped (ticks carry rounding noise), scientific for tiny or huge ranges,
/// otherwise at most three decimals without trailing zeros.
fn tick_label(v: f64, span: f64, scientific: bool) -> String {
    if v.abs() <= span * 1e-9 {
        return "0".into();
    }
    if scientific {
        return format!("{v:.2e}");
    }
    let text = format!("{v:.3}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The series' legend text: label and unit.
fn legend_text(s: &Series) -> String {
    match &s.unit {
        Some(u) => format!("{} ({u})", s.label),
        None => s.label.clone(),
    }
}

/// Limits' colour: dark red, apart from the curves' palette.
const LIMIT_COLOUR: RGBColor = RGBColor(170, 20, 20);

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, figure: &Figure) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let xs = figure.xs;
    let (t0, t1) = match (xs.first(), xs.last()) {
        (Some(a), Some(b)) if b > a => (*a, *b),
        (Some(a), _) => (*a, *a + 1.0),
        _ => (0.0, 1.0),
    };
    let finite = figure
        .series
        .iter()
        .flat_map(|s| s.values.iter().copied())
        .chain(figure.limits.iter().map(|l| l.value))
        .filter(|v| v.is_finite());
    let (mut lo, mut hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    if hi - lo < 1e-12 {
        let pad = if lo.abs() > 0.0 { lo.abs() * 0.1 } else { 1.0 };
        lo -= pad;
        hi += pad;
    }
    let margin = 0.05 * (hi - lo);
    // The legend right of the data, as wide as its longest entry (at most a third of the figure).
    let legend_font: TextStyle = ("sans-serif", 15).into_font().into();
    let (width, _) = root.dim_in_pixel();
    let widest = figure
        .series
        .iter()
        .map(|s| {
            root.estimate_text_size(&legend_text(s), &legend_font)
                .map_or(200, |(w, _)| w)
        })
        .max()
        .unwrap_or(0);
    let legend_width = if figure.series.is_empty() {
        0
    } else {
        (widest + 80).clamp(120, width / 3)
    };
    let (plot_area, legend_area) = root.split_horizontally(width - legend_width);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(&figure.title, ("sans-serif", 26))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(90)
        .build_cartesian_2d(t0..t1, (lo - margin)..(hi + margin))
        .map_err(e)?;
    // Tiny or huge magnitudes (residuals in m, manipulability) need scientific tick labels.
    let scientific = hi - lo < 1e-2 || lo.abs().max(hi.abs()) >= 1e5;
    let span = hi - lo;
    let y_ticks = move |v: &f64| tick_label(*v, span, scientific);
    chart
        .configure_mesh()
        .y_label_formatter(&y_ticks)
        .x_desc(&figure.x_label)
        .y_desc(&figure.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(e)?;
    // Drawing more points than pixel columns only costs time: min and max per column keep
    // every peak (the data themselves are untouched).
    let columns = chart.plotting_area().dim_in_pixel().0.max(1) as usize;
    for (i, s) in figure.series.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        let kept = crate::results::decimate::min_max_indices(xs, &s.values, columns);
        chart
            .draw_series(LineSeries::new(
                kept.iter().map(|&k| (xs[k], s.values[k])),
                colour.stroke_width(2),
            ))
            .map_err(e)?;
    }
    for limit in &figure.limits {
        chart
            .draw_series(DashedLineSeries::new(
                [(t0, limit.value), (t1, limit.value)],
                10,
                6,
                LIMIT_COLOUR.stroke_width(2),
            ))
            .map_err(e)?;
        let (x, y) = chart.backend_coord(&(t1, limit.value));
        let style = ("sans-serif", 15)
            .into_font()
            .color(&LIMIT_COLOUR)
            .pos(Pos::new(HPos::Right, VPos::Bottom));
        plot_area
            .draw(&Text::new(limit.label.clone(), (x - 6, y - 3), style))
            .map_err(e)?;
    }
    // The legend: a line sample and the text per series, from the top of the data area.
    let top = chart.plotting_area().get_pixel_range().1.start;
    for (i, s) in figure.series.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        let y = top + 10 + 24 * i as i32;
        legend_area
            .draw(&PathElement::new(
                vec![(8, y), (36, y)],
                colour.stroke_width(3),
            ))
            .map_err(e)?;
        legend_area
            .draw(&Text::new(
                legend_text(s),
                (44, y),
                legend_font.pos(Pos::new(HPos::Left, VPos::Center)),
            ))
            .map_err(e)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(80.0, 100.0, false), "80");
        assert_eq!(tick_label(-0.25, 1.0, false), "-0.25");
        assert_eq!(tick_label(3e-21, 2e-5, true), "0");
        assert_eq!(tick_label(-2e-6, 2e-5, true), "-2.00e-6");
    }

    #[test]
    fn plot_specs_parse() {
        let p: PlotSpec = "err=a.x[*] - b.x[*], const:87".parse().unwrap();
        assert_eq!(p.name, "err");
        assert_eq!(
            p.patterns,
            vec!["a.x[*] - b.x[*]".to_string(), "const:87".to_string()]
        );
        assert!("no_equals".parse::<PlotSpec>().is_err());
        assert!("bad name=a".parse::<PlotSpec>().is_err());
    }

    #[test]
    fn titles_and_axis_labels_are_words_with_units() {
        assert_eq!(
            title_from_name("leader_joint_torques"),
            "Leader joint torques"
        );
        let series = |unit: Option<&str>| Series {
            label: "s".into(),
            unit: unit.map(str::to_string),
            values: vec![],
        };
        assert_eq!(
            y_label(Some("torque"), &[series(Some("N.m")), series(Some("N.m"))]),
            "torque (N.m)"
        );
        assert_eq!(y_label(None, &[series(None)]), "value (1)");
    }

    /// The SVG's `<text>` elements as (x, y, text).
    fn svg_texts(svg: &str) -> Vec<(f64, f64, String)> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| {
                let attr = |name: &str| {
                    let at = t.find(&format!(" {name}=\""))? + name.len() + 3;
                    t[at..].split('"').next()?.parse::<f64>().ok()
                };
                let body = t.split_once('>')?.1.split("</text>").next()?.to_string();
                Some((attr("x")?, attr("y")?, body))
            })
            .collect()
    }

    #[test]
    fn limits_are_dashed_and_labelled_and_the_legend_is_outside_the_data() {
        let dir = tempfile::tempdir().unwrap();
        let xs: Vec<f64> = (0..2000).map(|k| k as f64 * 1e-3).collect();
        let figure = Figure {
            name: "err".into(),
            title: "Tool position errors".into(),
            x_label: "time (s)".into(),
            y_label: "position error (m)".into(),
            xs: &xs,
            series: vec![Series {
                label: "main.leader_position_error".into(),
                unit: Some("m".into()),
                values: xs.iter().map(|t| 5e-4 * (1.0 + (t * 9.0).sin())).collect(),
            }],
            limits: vec![Limit {
                value: 1e-3,
                label: "tolerance 1 mm".into(),
            }],
        };
        let results = write_figures(dir.path(), std::slice::from_ref(&figure));
        assert!(results.iter().all(Result::is_ok), "{results:?}");
        assert!(dir.path().join("err.png").is_file());
        let svg = std::fs::read_to_string(dir.path().join("err.svg")).unwrap();
        let texts = svg_texts(&svg);
        let find = |what: &str| texts.iter().find(|t| t.2.contains(what)).cloned();
        assert!(find("Tool position errors").is_some() && find("time (s)").is_some());
        assert!(find("position error (m)").is_some());
        // The dashed limit: many short segments in the limit colour, and its label.
        let dashes = svg.matches("stroke=\"#AA1414\"").count();
        assert!(dashes > 20, "{dashes} limit strokes");
        assert!(find("tolerance 1 mm").is_some());
        // The legend right of every tick label of the x axis (i.e. beyond the data area).
        let legend = find("main.leader_position_error (m)").expect("legend entry");
        let last_tick = find("2").map_or(0.0, |t| t.0);
        assert!(
            legend.0 > last_tick && legend.0 > 0.6 * f64::from(SIZE_PX.0),
            "{legend:?}"
        );
    }
}
