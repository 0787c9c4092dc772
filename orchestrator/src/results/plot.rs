//! Plots of recorded signals against time, PNG and SVG, with units on the axes.

use super::select::select_signals;
use crate::system::{Port, ResolvedSystem};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// DejaVu Sans (Bitstream Vera licence, see assets/DejaVuSans-LICENSE.txt), bundled so PNG text
/// needs no system fonts.
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// `--plot name=pattern,pattern`
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotSpec {
    pub name: String,
    pub patterns: Vec<String>,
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
/// matching the same number of signals, paired in order, e.g. a tracking error) or `const:V` (a
/// horizontal line at V, e.g. a limit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlotEntry {
    Signal(Port),
    Difference(Port, Port),
    Constant(f64),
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
            entries.push(PlotEntry::Constant(v));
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

/// Writes `<dir>/<name>.png` and `<dir>/<name>.svg`.
pub fn write_plot(dir: &Path, name: &str, times: &[f64], series: &[Series]) -> Result<(), String> {
    write_xy_plot(dir, name, "time (s)", times, series)
}

/// Writes `<dir>/<name>.png` and `<dir>/<name>.svg` of the series against `xs` (increasing),
/// the horizontal axis described as `x_desc`.
pub fn write_xy_plot(
    dir: &Path,
    name: &str,
    x_desc: &str,
    times: &[f64],
    series: &[Series],
) -> Result<(), String> {
    register_font();
    let png = dir.join(format!("{name}.png"));
    let svg = dir.join(format!("{name}.svg"));
    {
        let root = BitMapBackend::new(&png, (1200, 700)).into_drawing_area();
        draw(&root, name, x_desc, times, series).map_err(|e| format!("{}: {e}", png.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", png.display()))?;
    }
    {
        let root = SVGBackend::new(&svg, (1200, 700)).into_drawing_area();
        draw(&root, name, x_desc, times, series).map_err(|e| format!("{}: {e}", svg.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", svg.display()))?;
    }
    Ok(())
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

fn y_label(series: &[Series]) -> String {
    // Constants (limits) carry no unit of their own: they take the others'.
    let mut units: Vec<&str> = Vec::new();
    for u in series.iter().filter_map(|s| s.unit.as_deref()) {
        if !units.contains(&u) {
            units.push(u);
        }
    }
    if units.is_empty() {
        units.push("1");
    }
    format!("value ({})", units.join(", "))
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    times: &[f64],
    series: &[Series],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (t0, t1) = match (times.first(), times.last()) {
        (Some(a), Some(b)) if b > a => (*a, *b),
        (Some(a), _) => (*a, *a + 1.0),
        _ => (0.0, 1.0),
    };
    let finite = series
        .iter()
        .flat_map(|s| s.values.iter().copied())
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
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 26))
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
        .x_desc(x_desc)
        .y_desc(y_label(series))
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(e)?;
    for (i, s) in series.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let label = match &s.unit {
            Some(u) => format!("{} ({u})", s.label),
            None => s.label.clone(),
        };
        chart
            .draw_series(LineSeries::new(
                // Missing values (a failed run of a sweep, a NaN) leave no point.
                times
                    .iter()
                    .copied()
                    .zip(s.values.iter().copied())
                    .filter(|(_, v)| v.is_finite()),
                color.stroke_width(2),
            ))
            .map_err(e)?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(e)?;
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
}
