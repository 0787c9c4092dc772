//! Plots of recorded signals against time, PNG and SVG, drawn like the thesis's figures: a title
//! in words, units on both axes (lengths that are errors in mm, angles in degrees), the legend
//! in words under the title, limits dashed and labelled, the vertical axis set by the data.
//!
//! Both files of a figure draw the same decimated points ([`super::decimate::min_max_runs`]),
//! clipped to the data frame; see [`Stroke`] for why the PNG's strokes are single segments.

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
pub const SIZE_PX: (u32, u32) = (1200, 700);

/// The leader's curves, in every plot (and for the 3-D view): Okabe-Ito blue, #0072B2.
pub const LEADER_COLOUR: RGBColor = RGBColor(0x00, 0x72, 0xB2);
/// The follower's curves, in every plot (and for the 3-D view): Okabe-Ito vermillion, #D55E00.
pub const FOLLOWER_COLOUR: RGBColor = RGBColor(0xD5, 0x5E, 0x00);
/// The other curves' colours in order: the rest of the Okabe-Ito palette (readable with the
/// common colour-vision deficiencies), without its yellow (faint on white). A plot of several
/// signals of one arm (joints, x/y/z) takes these first, then the leader's and follower's.
pub const OTHER_COLOURS: [RGBColor; 5] = [
    RGBColor(0x00, 0x9E, 0x73), // bluish green
    RGBColor(0xCC, 0x79, 0xA7), // reddish purple
    RGBColor(0x00, 0x00, 0x00), // black
    RGBColor(0xE6, 0x9F, 0x00), // orange
    RGBColor(0x56, 0xB4, 0xE9), // sky blue
];
/// Limits: dashed dark grey, apart from the curves' palette.
pub const LIMIT_COLOUR: RGBColor = RGBColor(0x55, 0x55, 0x55);

/// Outer margin and the axes' label areas, px.
const MARGIN: i32 = 12;
const X_LABEL_AREA: i32 = 50;
const Y_LABEL_AREA: i32 = 90;
/// Width of the curves, px.
const LINE_WIDTH: u32 = 2;
/// Dashes (identical curves, limits): on and off, px.
const DASH: (f64, f64) = (10.0, 6.0);
/// A limit is drawn when it lies within this fraction of the data's span beyond the data (the
/// data then fill at least two thirds of the height); farther, the legend names it off scale.
const LIMIT_NEAR: f64 = 0.5;
/// Two curves closer than this fraction of the vertical axis' span are "identical".
const IDENTICAL: f64 = 1e-9;

/// A plot name in words: `leader_joint_torques` → `Leader joint torques`.
pub fn title_from_name(name: &str) -> String {
    let words = name.replace(['_', '-'], " ");
    let mut chars = words.chars();
    match chars.next() {
        Some(c) => c.to_uppercase().chain(chars).collect(),
        None => words,
    }
}

/// Whether a series label is a recorded signal's name (`component.variable`, or `A - B` of two)
/// rather than words (a sweep's metric and axis values).
fn is_signal_name(label: &str) -> bool {
    let one = |s: &str| {
        let Some((c, v)) = s.split_once('.') else {
            return false;
        };
        let ident = |t: &str| {
            !t.is_empty()
                && t.chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || "_[]".contains(ch))
        };
        ident(c) && ident(v)
    };
    match label.split_once(" - ") {
        Some((a, b)) => one(a) && one(b),
        None => one(label),
    }
}

/// How a signal's array index reads.
#[derive(Clone, Copy, PartialEq)]
enum Index {
    /// `tau[3]` → `, joint 3`.
    Joint,
    /// `ref_v[1]` → ` x`.
    Xyz,
}

/// Variable names (without a `leader_`/`follower_` prefix and index) in words: the one table of
/// the plots' legend names. A name not listed reads with spaces for `_`.
const WORDS: &[(&str, &str, Option<Index>)] = &[
    ("position_error", "position error", None),
    ("orientation_error", "orientation error", None),
    ("total_error", "total error", None),
    ("path_deviation", "path deviation", None),
    ("residual_position", "position residual", None),
    ("residual_orientation", "orientation residual", None),
    ("manipulability", "manipulability", None),
    ("manipulability_sqrt", "manipulability (sqrt)", None),
    ("speed_target", "speed target", None),
    ("progress", "progress", None),
    ("ref_p", "reference position", Some(Index::Xyz)),
    ("ref_v", "reference velocity", Some(Index::Xyz)),
    ("ref_a", "reference acceleration", Some(Index::Xyz)),
    ("tool_p", "tool position", Some(Index::Xyz)),
    ("tool_p_world", "tool position", Some(Index::Xyz)),
    ("tau", "torque", Some(Index::Joint)),
    ("q", "angle", Some(Index::Joint)),
    ("q_des", "desired angle", Some(Index::Joint)),
    ("dq", "velocity", Some(Index::Joint)),
    (
        "beam_distance_error",
        "source-detector distance error",
        None,
    ),
    ("beam_axis_angle_error", "axis angle error", None),
    ("beam_isocentre_offset", "isocentre offset", None),
    (
        "beam_isocentre_offset_planned",
        "planned isocentre offset",
        None,
    ),
    ("min_distance_robot_robot", "arm to arm", None),
    ("min_distance_robot_environment", "arms to scene", None),
    ("clearance", "clearance", None),
    ("speed_scale", "speed scale", None),
];

/// Differences with a name of their own.
const DIFFERENCE_WORDS: &[(&str, &str, &str)] = &[(
    "beam_isocentre_offset",
    "beam_isocentre_offset_planned",
    "isocentre offset beyond plan",
)];

/// The arm a signal belongs to (`leader`, `follower`) and its variable without that prefix.
fn role_of<'a>(component: &str, variable: &'a str) -> (Option<&'static str>, &'a str) {
    for role in ["leader", "follower"] {
        if let Some(rest) = variable
            .strip_prefix(role)
            .and_then(|r| r.strip_prefix('_'))
        {
            return (Some(role), rest);
        }
        if component.starts_with(role) {
            return (Some(role), variable);
        }
    }
    (None, variable)
}

/// A signal's variable split into base name and 1-based index: `tau[3]` → (`tau`, Some(3)).
fn split_index(variable: &str) -> (&str, Option<&str>) {
    match variable.split_once('[') {
        Some((base, rest)) => (base, rest.strip_suffix(']')),
        None => (variable, None),
    }
}

/// A signal name in words for a legend: `main.leader_position_error` → `leader position error`,
/// `leader_jc.tau[3]` → `leader torque, joint 3`, `leader_tg.ref_v[1]` → `leader reference
/// velocity x`. Labels that are no signal names (words already) are kept.
pub fn readable_name(label: &str) -> String {
    if !is_signal_name(label) {
        return label.to_string();
    }
    if let Some((a, b)) = label.split_once(" - ") {
        let var = |s: &str| s.split_once('.').map_or(s, |(_, v)| v).to_string();
        let (va, vb) = (var(a), var(b));
        for (x, y, words) in DIFFERENCE_WORDS {
            if (va.as_str(), vb.as_str()) == (*x, *y) {
                return (*words).to_string();
            }
        }
        return format!("{} minus {}", readable_name(a), readable_name(b));
    }
    let (component, variable) = label.split_once('.').unwrap_or(("", label));
    let (role, variable) = role_of(component, variable);
    let (base, index) = split_index(variable);
    let (words, kind) = WORDS
        .iter()
        .find(|(name, ..)| *name == base)
        .map_or((base.replace('_', " "), None), |(_, w, k)| {
            ((*w).to_string(), *k)
        });
    let index = match (index, kind) {
        (None, _) => String::new(),
        (Some(k), Some(Index::Joint)) => format!(", joint {k}"),
        (Some("1"), Some(Index::Xyz)) => " x".into(),
        (Some("2"), Some(Index::Xyz)) => " y".into(),
        (Some("3"), Some(Index::Xyz)) => " z".into(),
        (Some(k), _) => format!(" {k}"),
    };
    match role {
        Some(r) => format!("{r} {words}{index}"),
        None => format!("{words}{index}"),
    }
}

/// The unit a series is drawn in and the factor from its recorded unit: angles in degrees,
/// small lengths (errors, deviations, residuals, offsets, distances; differences) in mm when
/// every length of the figure is one (a figure never mixes m and mm), others as recorded.
fn display_units(series: &[Series]) -> Vec<(f64, Option<String>)> {
    let small_length = |s: &Series| {
        let l = s.label.to_ascii_lowercase();
        l.contains(" - ")
            || [
                "error",
                "deviation",
                "residual",
                "offset",
                "distance",
                "clearance",
            ]
            .iter()
            .any(|w| l.contains(w))
    };
    let metres_in_mm = series
        .iter()
        .filter(|s| s.unit.as_deref() == Some("m"))
        .all(small_length);
    series
        .iter()
        .map(|s| match s.unit.as_deref() {
            Some("rad") => (180.0 / std::f64::consts::PI, Some("deg".to_string())),
            Some("m") if metres_in_mm => (1e3, Some("mm".to_string())),
            u => (1.0, u.map(str::to_string)),
        })
        .collect()
}

/// The distinct units of a list in order, `1` when there are none.
fn unit_list<'a>(units: impl Iterator<Item = Option<&'a str>>) -> String {
    let mut list: Vec<&str> = Vec::new();
    for u in units.flatten() {
        if !list.contains(&u) {
            list.push(u);
        }
    }
    if list.is_empty() {
        list.push("1");
    }
    list.join(", ")
}

/// The vertical axis label: `quantity (unit, unit)`, the units the series are drawn in (mm for
/// position errors, deg for angles; `1` when none has one); `quantity` defaults to `value`.
pub fn y_label(quantity: Option<&str>, series: &[Series]) -> String {
    let units = display_units(series);
    format!(
        "{} ({})",
        quantity.unwrap_or("value"),
        unit_list(units.iter().map(|(_, u)| u.as_deref()))
    )
}

/// A figure's axis label in the units drawn: a label ending in the recorded units (`position
/// error (m)`) gets the drawn ones (`position error (mm)`); others are kept.
fn drawn_y_label(label: &str, series: &[Series], units: &[(f64, Option<String>)]) -> String {
    let recorded = format!(" ({})", unit_list(series.iter().map(|s| s.unit.as_deref())));
    let drawn = format!(" ({})", unit_list(units.iter().map(|(_, u)| u.as_deref())));
    match label.strip_suffix(&recorded) {
        Some(quantity) if recorded != drawn => format!("{quantity}{drawn}"),
        _ => label.to_string(),
    }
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

/// One curve as drawn: decimated, in the drawn unit.
struct Curve {
    /// The legend's text.
    text: String,
    colour: RGBColor,
    /// Dashed over the curve it is identical to.
    dashed: bool,
    /// Runs of (x, y) samples in time order; a gap (non-finite samples) between runs.
    runs: Vec<Vec<(f64, f64)>>,
}

/// A figure made ready to draw, shared by its PNG and its SVG: both draw these same points.
struct Prepared {
    title: String,
    x_label: String,
    y_label: String,
    x_axis: (f64, f64),
    y_axis: (f64, f64),
    curves: Vec<Curve>,
    /// Limits within the axis: value (drawn unit) and label.
    limits: Vec<(f64, String)>,
    /// Legend lines for limits off the scale.
    off_scale: Vec<String>,
}

/// A drawn figure's geometry, px, inclusive bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelRect {
    pub left: i32,
    pub top: i32,
    pub right: i32,
    pub bottom: i32,
}

impl PixelRect {
    pub fn contains(&self, x: i32, y: i32) -> bool {
        (self.left..=self.right).contains(&x) && (self.top..=self.bottom).contains(&y)
    }
}

/// Where a figure was drawn: its data frame and axes (so a test can map values to pixels: x from
/// `x_axis.0` at `frame.left` to `x_axis.1` at `frame.right`, y from `y_axis.0` at
/// `frame.bottom` to `y_axis.1` at `frame.top`), the legend's box and the curves' colours.
#[derive(Debug, Clone)]
pub struct Layout {
    pub frame: PixelRect,
    pub legend: PixelRect,
    pub x_axis: (f64, f64),
    /// In the drawn unit (see `y_label`).
    pub y_axis: (f64, f64),
    pub y_label: String,
    /// Per series: legend text and colour.
    pub legend_entries: Vec<(String, RGBColor)>,
    /// Limits drawn (drawn unit), and the legend's lines for those off scale.
    pub limits: Vec<f64>,
    pub off_scale: Vec<String>,
}

/// A figure rasterized in memory, as its PNG is.
pub struct Raster {
    pub width: u32,
    pub height: u32,
    /// Row-major RGB, 3 bytes per pixel.
    pub rgb: Vec<u8>,
    pub layout: Layout,
}

impl Raster {
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let k = 3 * (y as usize * self.width as usize + x as usize);
        [self.rgb[k], self.rgb[k + 1], self.rgb[k + 2]]
    }
}

/// The data frame's width for a figure `width` px wide: the decimation's bucket count.
fn frame_width(width: u32) -> usize {
    (width as i32 - 2 * MARGIN - Y_LABEL_AREA).max(1) as usize
}

/// The colours of a figure's series: the leader's and the follower's own when each arm has at
/// most one series in it, the others' from [`OTHER_COLOURS`]; for several series of one arm
/// (joints, x/y/z) the palette in order.
fn colours(series: &[Series]) -> Vec<RGBColor> {
    let roles: Vec<Option<&str>> = series
        .iter()
        .map(|s| {
            if !is_signal_name(&s.label) || s.label.contains(" - ") {
                return None;
            }
            let (c, v) = s.label.split_once('.').unwrap_or(("", &s.label));
            role_of(c, v).0
        })
        .collect();
    let count = |r: &str| roles.iter().filter(|x| **x == Some(r)).count();
    let by_role = count("leader") <= 1 && count("follower") <= 1;
    let mut others = OTHER_COLOURS
        .iter()
        .chain([LEADER_COLOUR, FOLLOWER_COLOUR].iter())
        .copied()
        .cycle();
    roles
        .iter()
        .map(|r| match r {
            Some("leader") if by_role => LEADER_COLOUR,
            Some("follower") if by_role => FOLLOWER_COLOUR,
            _ => others.next().unwrap_or(LEADER_COLOUR),
        })
        .collect()
}

/// A number as a tick or limit label: at most 6 significant digits without trailing zeros.
fn short_number(v: f64) -> String {
    let text = format!("{v:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

/// A number rounded to `digits` significant digits, plain (no exponent) unless tiny or huge.
fn significant(v: f64, digits: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&magnitude) {
        let text = format!("{:.*e}", (digits - 1).max(0) as usize, v);
        return match text.split_once('e') {
            Some((m, x)) if m.contains('.') => {
                format!("{}e{x}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => text,
        };
    }
    let decimals = digits - 1 - magnitude;
    if decimals < 0 {
        let unit = 10f64.powi(-decimals);
        return format!("{}", (v / unit).round() * unit);
    }
    let decimals = decimals as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The smallest finite value and the largest of a sequence.
fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.filter(|v| v.is_finite()).fold(None, |r, v| match r {
        None => Some((v, v)),
        Some((l, h)) => Some((v.min(l), v.max(h))),
    })
}

/// The vertical axis for data spanning `data` (none: no finite value) and `limits`: the data's
/// range with the limits near it (see [`LIMIT_NEAR`]), 5 % margin; which limits are in it.
fn y_axis(data: Option<(f64, f64)>, limits: &[f64]) -> ((f64, f64), Vec<bool>) {
    let Some((lo, hi)) = data else {
        let range = finite_range(limits.iter().copied()).unwrap_or((-1.0, 1.0));
        return (pad(range), vec![true; limits.len()]);
    };
    let scale = lo.abs().max(hi.abs());
    let span = if hi - lo > 1e-9 * scale && hi > lo {
        hi - lo
    } else if scale > 0.0 {
        0.2 * scale
    } else {
        2.0
    };
    let near: Vec<bool> = limits
        .iter()
        .map(|&v| v >= lo - LIMIT_NEAR * span && v <= hi + LIMIT_NEAR * span)
        .collect();
    let (mut a, mut b) = (lo, hi);
    for (&v, _) in limits.iter().zip(&near).filter(|(_, n)| **n) {
        a = a.min(v);
        b = b.max(v);
    }
    (pad((a, b)), near)
}

/// A range with 5 % margin on both sides; a flat one widened around its value.
fn pad((lo, hi): (f64, f64)) -> (f64, f64) {
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= 1e-9 * scale || hi <= lo {
        let w = if scale > 0.0 { 0.1 * scale } else { 1.0 };
        return (lo - w, hi + w);
    }
    let m = 0.05 * (hi - lo);
    (lo - m, hi + m)
}

/// Whether two series are the same to within `tolerance` (their gaps at the same samples).
fn identical(a: &[f64], b: &[f64], tolerance: f64) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            (x.is_finite() && y.is_finite() && (x - y).abs() <= tolerance)
                || (!x.is_finite() && !y.is_finite() && (x == y || (x.is_nan() && y.is_nan())))
        })
}

/// The drawn figure: units, names, colours, axes, limits and the decimated curves.
fn prepare(figure: &Figure, width: u32) -> Prepared {
    let xs = figure.xs;
    let x_axis = match finite_range(xs.iter().copied()) {
        Some((a, b)) if b > a => (a, b),
        Some((a, _)) => (a, a + 1.0),
        None => (0.0, 1.0),
    };
    let units = display_units(&figure.series);
    // Limits are in the signals' unit: drawn in the first series' drawn unit.
    let limit_factor = units
        .iter()
        .zip(&figure.series)
        .find(|(_, s)| s.unit.is_some())
        .map_or(1.0, |((f, _), _)| *f);
    let limit_unit = units.iter().find_map(|(_, u)| u.clone());
    let data = finite_range(
        figure
            .series
            .iter()
            .zip(&units)
            .flat_map(|(s, (f, _))| s.values.iter().map(move |v| v * f)),
    );
    let limit_values: Vec<f64> = figure
        .limits
        .iter()
        .map(|l| l.value * limit_factor)
        .collect();
    let (y_axis, near) = y_axis(data, &limit_values);
    let mut limits = Vec::new();
    let mut off_scale = Vec::new();
    for ((limit, &value), &near) in figure.limits.iter().zip(&limit_values).zip(&near) {
        // A label that is only the number (const:V) in the drawn unit.
        let label = if limit.label == number_label(limit.value) && limit_factor != 1.0 {
            format!(
                "{} {}",
                short_number(value),
                limit_unit.as_deref().unwrap_or("")
            )
        } else {
            limit.label.clone()
        };
        if near {
            limits.push((value, label));
        } else {
            let (lo, hi) = data.unwrap_or((0.0, 0.0));
            let (side, extreme) = if value > hi { ("≤", hi) } else { ("≥", lo) };
            let unit = limit_unit
                .as_deref()
                .map_or(String::new(), |u| format!(" {u}"));
            off_scale.push(format!(
                "{label}: off scale (data {side} {}{unit})",
                significant(extreme, 2)
            ));
        }
    }
    let span = y_axis.1 - y_axis.0;
    let palette = colours(&figure.series);
    let names: Vec<String> = figure
        .series
        .iter()
        .map(|s| readable_name(&s.label))
        .collect();
    let buckets = frame_width(width);
    let mut curves: Vec<Curve> = Vec::new();
    for (j, s) in figure.series.iter().enumerate() {
        let factor = units[j].0;
        // A curve identical to an earlier one is drawn dashed over it and named so.
        let twin = (0..j).find(|&i| {
            units[i] == units[j]
                && identical(
                    &figure.series[i].values,
                    &s.values,
                    IDENTICAL * span / factor,
                )
        });
        let text = match twin {
            None => names[j].clone(),
            Some(i) => {
                let roles = |k: usize| {
                    let l = &figure.series[k].label;
                    let (c, v) = l.split_once('.').unwrap_or(("", l));
                    let (role, rest) = role_of(c, v);
                    (role, rest.to_string())
                };
                match (roles(i), roles(j)) {
                    ((Some(ri), vi), (Some(rj), vj)) if vi == vj && is_signal_name(&s.label) => {
                        format!("{rj} identical to {ri} (dashed)")
                    }
                    _ => format!("{} identical to {} (dashed)", names[j], names[i]),
                }
            }
        };
        let runs = super::decimate::min_max_runs(xs, &s.values, buckets)
            .into_iter()
            .map(|run| {
                run.into_iter()
                    .map(|k| (xs[k], s.values[k] * factor))
                    .collect()
            })
            .collect();
        curves.push(Curve {
            text,
            colour: palette[j],
            dashed: twin.is_some(),
            runs,
        });
    }
    Prepared {
        title: figure.title.clone(),
        x_label: figure.x_label.clone(),
        y_label: drawn_y_label(&figure.y_label, &figure.series, &units),
        x_axis,
        y_axis,
        curves,
        limits,
        off_scale,
    }
}

/// How curves reach the backend. The bitmap backend fills a wide path as one polygon whose
/// corners are the intersections of the offset edges, without a limit on the inner side of a
/// turn: at a near-reversal (every min/max zigzag) such a corner lies hundreds of pixels away
/// and the polygon draws a spike there (plotters-backend 0.3.7, `rasterizer::polygonize`).
/// So the PNG gets every segment as its own two-point path (a rectangle: no corner at all); SVG
/// renderers join a polyline properly (miter limit), so the SVG keeps whole polylines.
#[derive(Clone, Copy, PartialEq)]
enum Stroke {
    Segments,
    Polyline,
}

/// Liang-Barsky: the part of the segment `a`-`b` inside `clip` (x0, y0, x1, y1), if any.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    clip: (f64, f64, f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - clip.0),
        (dx, clip.2 - a.0),
        (-dy, a.1 - clip.1),
        (dy, clip.3 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// The polylines of `points` (pixel coordinates) inside `clip`, rounded to pixels, repeated
/// pixels dropped; a single point inside is a polyline of one.
fn clip_polyline(points: &[(f64, f64)], clip: (f64, f64, f64, f64)) -> Vec<Vec<(i32, i32)>> {
    let inside = |p: (f64, f64)| p.0 >= clip.0 && p.0 <= clip.2 && p.1 >= clip.1 && p.1 <= clip.3;
    let px = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    let mut out: Vec<Vec<(i32, i32)>> = Vec::new();
    let mut current: Vec<(i32, i32)> = Vec::new();
    let push = |line: &mut Vec<(i32, i32)>, p: (i32, i32)| {
        if line.last() != Some(&p) {
            line.push(p);
        }
    };
    if points.len() == 1 && inside(points[0]) {
        return vec![vec![px(points[0])]];
    }
    for w in points.windows(2) {
        match clip_segment(w[0], w[1], clip) {
            Some((a, b)) => {
                if current.is_empty() || a != w[0] {
                    if !current.is_empty() {
                        out.push(std::mem::take(&mut current));
                    }
                    push(&mut current, px(a));
                }
                push(&mut current, px(b));
                if b != w[1] {
                    out.push(std::mem::take(&mut current));
                }
            }
            None => {
                if !current.is_empty() {
                    out.push(std::mem::take(&mut current));
                }
            }
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// Dashes along a polyline: the pieces of it that are "on" in the pattern.
fn dashes(line: &[(f64, f64)], (on, off): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut dash: Vec<(f64, f64)> = Vec::new();
    // Position within the pattern and whether the pen is down.
    let (mut left, mut down) = (on, true);
    if let Some(&p) = line.first() {
        dash.push(p);
    }
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let length = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let mut at = 0.0;
        while length - at > left {
            at += left;
            let t = at / length;
            let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            if down {
                dash.push(p);
                out.push(std::mem::take(&mut dash));
            } else {
                dash.push(p);
            }
            down = !down;
            left = if down { on } else { off };
        }
        left -= length - at;
        if down {
            dash.push(b);
        } else {
            dash.clear();
            dash.push(b);
        }
    }
    if down && dash.len() > 1 {
        out.push(dash);
    }
    out
}

/// Draws a polyline of pixel coordinates (absolute) in `colour`.
fn stroke<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    line: &[(i32, i32)],
    colour: RGBColor,
    mode: Stroke,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = colour.stroke_width(LINE_WIDTH);
    match (line.len(), mode) {
        (0, _) => Ok(()),
        // A lone sample (between gaps): a dot twice the line's width (the bitmap's fills are
        // half-open: columns x - 2 ..= x + 1).
        (1, _) => {
            let (x, y) = line[0];
            area.draw(&Rectangle::new(
                [(x - 2, y - 2), (x + 2, y + 2)],
                colour.filled(),
            ))
        }
        (_, Stroke::Polyline) => area.draw(&PathElement::new(line.to_vec(), style)),
        (_, Stroke::Segments) => {
            for w in line.windows(2) {
                area.draw(&PathElement::new(vec![w[0], w[1]], style))?;
            }
            // The joins (and so a peak's own pixel row): a dot of the line's width at each vertex
            // (the bitmap's fills are half-open: rows y - 1 and y).
            for &(x, y) in line {
                area.draw(&Rectangle::new(
                    [(x - 1, y - 1), (x + 1, y + 1)],
                    colour.filled(),
                ))?;
            }
            Ok(())
        }
    }
}

/// A legend line: a sample (solid or dashed, in `colour`) and the text.
struct LegendEntry {
    text: String,
    colour: RGBColor,
    dashed: bool,
    /// Text colour (off-scale limits in the limit colour).
    text_colour: RGBColor,
}

/// Width of a legend entry's line sample and the gaps, px.
const SAMPLE: i32 = 30;
const SAMPLE_GAP: i32 = 8;
const ENTRY_GAP: i32 = 26;
const LEGEND_ROW: i32 = 24;

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Prepared,
    mode: Stroke,
) -> Result<Layout, String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (width, height) = root.dim_in_pixel();
    let (w, h) = (width as i32, height as i32);
    // The title, as large as fits (26 px at most).
    let mut title_size = 26;
    let mut title_font: TextStyle = ("sans-serif", title_size).into_font().into();
    while title_size > 12
        && root
            .estimate_text_size(&figure.title, &title_font)
            .is_ok_and(|(tw, _)| tw as i32 > w - 2 * MARGIN)
    {
        title_size -= 1;
        title_font = ("sans-serif", title_size).into_font().into();
    }
    root.draw(&Text::new(
        figure.title.clone(),
        (w / 2, MARGIN),
        title_font.pos(Pos::new(HPos::Center, VPos::Top)),
    ))
    .map_err(e)?;
    let title_height = root
        .estimate_text_size(&figure.title, &title_font)
        .map_or(30, |(_, th)| th as i32);
    // The legend under the title, entries left to right in rows as wide as the image.
    let legend_font: TextStyle = ("sans-serif", 16).into_font().into();
    let mut entries: Vec<LegendEntry> = figure
        .curves
        .iter()
        .map(|c| LegendEntry {
            text: c.text.clone(),
            colour: c.colour,
            dashed: c.dashed,
            text_colour: BLACK,
        })
        .collect();
    entries.extend(figure.off_scale.iter().map(|t| LegendEntry {
        text: t.clone(),
        colour: LIMIT_COLOUR,
        dashed: true,
        text_colour: LIMIT_COLOUR,
    }));
    let legend_left = MARGIN + Y_LABEL_AREA;
    let legend_right = w - MARGIN;
    let legend_top = MARGIN + title_height + 10;
    let text_width = |t: &str| {
        root.estimate_text_size(t, &legend_font)
            .map_or(8 * t.len() as i32, |(tw, _)| tw as i32)
    };
    let mut placed: Vec<(i32, i32, String, &LegendEntry)> = Vec::new();
    let (mut x, mut row) = (legend_left, 0);
    for entry in &entries {
        // Shortened with an ellipsis if it cannot fit a row alone.
        let room = legend_right - legend_left - SAMPLE - SAMPLE_GAP;
        let mut text = entry.text.clone();
        while text_width(&text) > room && text.chars().count() > 4 {
            let keep = text.chars().count() - 2;
            text = text.chars().take(keep).collect::<String>() + "…";
        }
        let needed = SAMPLE + SAMPLE_GAP + text_width(&text);
        if x > legend_left && x + needed > legend_right {
            x = legend_left;
            row += 1;
        }
        placed.push((x, legend_top + row * LEGEND_ROW, text, entry));
        x += needed + ENTRY_GAP;
    }
    let rows = if entries.is_empty() { 0 } else { row + 1 };
    let legend = PixelRect {
        left: legend_left,
        top: legend_top,
        right: legend_right,
        bottom: legend_top + rows * LEGEND_ROW,
    };
    for (x, y, text, entry) in &placed {
        let yc = y + LEGEND_ROW / 2;
        let sample = [(*x as f64, yc as f64), ((x + SAMPLE) as f64, yc as f64)];
        let pieces = if entry.dashed {
            dashes(&sample, (8.0, 5.0))
        } else {
            vec![sample.to_vec()]
        };
        for piece in pieces {
            let line: Vec<(i32, i32)> = piece
                .iter()
                .map(|p| (p.0.round() as i32, p.1.round() as i32))
                .collect();
            root.draw(&PathElement::new(line, entry.colour.stroke_width(3)))
                .map_err(e)?;
        }
        root.draw(&Text::new(
            text.clone(),
            (x + SAMPLE + SAMPLE_GAP, yc),
            legend_font
                .color(&entry.text_colour)
                .pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(e)?;
    }
    // The chart below the legend.
    let chart_top = legend.bottom + 6 - MARGIN;
    let (_, chart_area) = root.split_vertically(chart_top.clamp(0, h - 1));
    let (t0, t1) = figure.x_axis;
    let (lo, hi) = figure.y_axis;
    let mut chart = ChartBuilder::on(&chart_area)
        .margin(MARGIN as u32)
        .x_label_area_size(X_LABEL_AREA as u32)
        .y_label_area_size(Y_LABEL_AREA as u32)
        .build_cartesian_2d(t0..t1, lo..hi)
        .map_err(e)?;
    let span = hi - lo;
    let y_ticks = move |v: &f64| tick_label(*v, span, lo.abs().max(hi.abs()));
    chart
        .configure_mesh()
        .y_label_formatter(&y_ticks)
        .x_desc(&figure.x_label)
        .y_desc(&figure.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .bold_line_style(RGBColor(210, 210, 210))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(e)?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let frame = PixelRect {
        left: xr.start,
        top: yr.start,
        right: xr.end - 1,
        bottom: yr.end - 1,
    };
    // Values to pixels as plotters maps them; everything clipped to the frame less half a line.
    let (fl, ft, fr, fb) = (
        f64::from(frame.left),
        f64::from(frame.top),
        f64::from(frame.right),
        f64::from(frame.bottom),
    );
    let to_px = |(t, v): (f64, f64)| {
        (
            fl + (fr - fl) * (t - t0) / (t1 - t0),
            fb - (fb - ft) * (v - lo) / (hi - lo),
        )
    };
    let half = f64::from(LINE_WIDTH) / 2.0;
    let clip = (fl + half, ft + half, fr - half, fb - half);
    let screen = chart.plotting_area().strip_coord_spec().use_screen_coord();
    let limit_label_font: TextStyle = ("sans-serif", 15).into_font().into();
    for (value, _) in &figure.limits {
        let line = [to_px((t0, *value)), to_px((t1, *value))];
        for dash in dashes(&line, DASH) {
            for piece in clip_polyline(&dash, clip) {
                stroke(&screen, &piece, LIMIT_COLOUR, mode).map_err(e)?;
            }
        }
    }
    // The curves' pixels (vertices), for placing the limits' labels where they hide least.
    let mut occupied: Vec<(i32, i32)> = Vec::new();
    for curve in &figure.curves {
        for run in &curve.runs {
            let points: Vec<(f64, f64)> = run.iter().map(|&p| to_px(p)).collect();
            let lines = if curve.dashed {
                dashes(&points, DASH)
            } else {
                vec![points]
            };
            for line in lines {
                for piece in clip_polyline(&line, clip) {
                    stroke(&screen, &piece, curve.colour, mode).map_err(e)?;
                    occupied.extend_from_slice(&piece);
                }
            }
        }
    }
    // Limits' labels at an end of their line, above or below it, inside the frame: where the
    // fewest curve points fall under the text (right and above when that is a tie).
    for (value, label) in &figure.limits {
        let (tw, th) = screen
            .estimate_text_size(label, &limit_label_font)
            .map_or((8 * label.len() as i32, 15), |(a, b)| (a as i32, b as i32));
        let y = to_px((t0, *value)).1.round() as i32;
        let candidates = [
            (frame.right - 6 - tw, y - 4 - th),
            (frame.right - 6 - tw, y + 4),
            (frame.left + 6, y - 4 - th),
            (frame.left + 6, y + 4),
        ];
        let inside = |&&(x, top): &&(i32, i32)| {
            top >= frame.top + 2 && top + th <= frame.bottom - 2 && x >= frame.left
        };
        let hidden = |&&(x, top): &&(i32, i32)| {
            occupied
                .iter()
                .filter(|&&(px, py)| {
                    px >= x - 2 && px <= x + tw + 2 && py >= top - 2 && py <= top + th + 2
                })
                .count()
        };
        let (x, top) = candidates
            .iter()
            .filter(inside)
            .min_by_key(hidden)
            .copied()
            .unwrap_or(candidates[0]);
        screen
            .draw(&Text::new(
                label.clone(),
                (x, top),
                limit_label_font
                    .color(&LIMIT_COLOUR)
                    .pos(Pos::new(HPos::Left, VPos::Top)),
            ))
            .map_err(e)?;
    }
    Ok(Layout {
        frame,
        legend,
        x_axis: figure.x_axis,
        y_axis: figure.y_axis,
        y_label: figure.y_label.clone(),
        legend_entries: figure
            .curves
            .iter()
            .map(|c| (c.text.clone(), c.colour))
            .collect(),
        limits: figure.limits.iter().map(|(v, _)| *v).collect(),
        off_scale: figure.off_scale.clone(),
    })
}

/// Draws a figure into memory as its PNG is drawn (same preparation, same backend, same
/// strokes), `size` px.
pub fn render_rgb(figure: &Figure, size: (u32, u32)) -> Result<Raster, String> {
    register_font();
    let prepared = prepare(figure, size.0);
    let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    let layout = {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        let layout = draw(&root, &prepared, Stroke::Segments)?;
        root.present().map_err(|e| e.to_string())?;
        layout
    };
    Ok(Raster {
        width: size.0,
        height: size.1,
        rgb,
        layout,
    })
}

/// Writes every figure as PNG and SVG, the files drawn in parallel threads (one per core; each
/// file is independent). Each figure is prepared (units, axes, decimation) once, by whichever
/// thread comes first: its PNG and SVG draw the same points. One result per figure, in order.
pub fn write_figures(dir: &Path, figures: &[Figure]) -> Vec<Result<(), String>> {
    register_font();
    let files = figures.len() * 2;
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(files.max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let prepared: Vec<std::sync::OnceLock<Prepared>> =
        figures.iter().map(|_| std::sync::OnceLock::new()).collect();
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
                        let ready = prepared[k / 2].get_or_init(|| prepare(figure, SIZE_PX.0));
                        let result = if k.is_multiple_of(2) {
                            let path = dir.join(format!("{}.png", figure.name));
                            let root = BitMapBackend::new(&path, SIZE_PX).into_drawing_area();
                            draw(&root, ready, Stroke::Segments)
                                .and_then(|_| root.present().map_err(|e| e.to_string()))
                                .map_err(|e| format!("{}: {e}", path.display()))
                        } else {
                            let path = dir.join(format!("{}.svg", figure.name));
                            let root = SVGBackend::new(&path, SIZE_PX).into_drawing_area();
                            draw(&root, ready, Stroke::Polyline)
                                .and_then(|_| root.present().map_err(|e| e.to_string()))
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

/// A tick label for an axis spanning `span` with values up to `magnitude`: zero snapped (ticks
/// carry rounding noise), as many decimals as a tenth of the span needs, scientific for tiny or
/// huge values.
fn tick_label(v: f64, span: f64, magnitude: f64) -> String {
    if v.abs() <= span * 1e-9 {
        return "0".into();
    }
    let step = (span / 10.0).max(f64::MIN_POSITIVE);
    let decimals = (1.0 - step.log10().floor()).max(0.0) as usize;
    if magnitude >= 1e5 || decimals > 5 {
        // Significant digits down to a tenth of the step's (trailing zeros dropped).
        let digits = (v.abs().log10().floor() - step.log10().floor() + 2.0).clamp(1.0, 6.0);
        let text = format!("{:.*e}", digits as usize - 1, v);
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = if mantissa.contains('.') {
            mantissa.trim_end_matches('0').trim_end_matches('.')
        } else {
            mantissa
        };
        return format!("{mantissa}e{exponent}");
    }
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(80.0, 100.0, 100.0), "80");
        assert_eq!(tick_label(-0.25, 1.0, 1.0), "-0.25");
        assert_eq!(tick_label(0.0025, 0.053, 0.053), "0.0025");
        assert_eq!(tick_label(3e-21, 2e-5, 2e-5), "0");
        assert_eq!(tick_label(-2e-6, 2e-5, 2e-5), "-2e-6");
        assert_eq!(tick_label(2.5e-6, 2e-5, 2e-5), "2.5e-6");
        assert_eq!(tick_label(4e-12, 6e-12, 6e-12), "4e-12");
        assert_eq!(tick_label(2e5, 1e6, 1e6), "2e5");
    }

    #[test]
    fn significant_digits() {
        assert_eq!(significant(0.046345, 2), "0.046");
        assert_eq!(significant(-0.010583, 2), "-0.011");
        assert_eq!(significant(0.000287, 2), "0.00029");
        assert_eq!(significant(1234.5, 2), "1200");
        assert_eq!(significant(6.2e-15, 2), "6.2e-15");
        assert_eq!(significant(0.0, 2), "0");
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

    fn series(label: &str, unit: Option<&str>, values: Vec<f64>) -> Series {
        Series {
            label: label.into(),
            unit: unit.map(str::to_string),
            values,
        }
    }

    #[test]
    fn titles_and_axis_labels_are_words_with_units() {
        assert_eq!(
            title_from_name("leader_joint_torques"),
            "Leader joint torques"
        );
        let s = |label: &str, unit: Option<&str>| series(label, unit, vec![]);
        assert_eq!(
            y_label(
                Some("torque"),
                &[s("a.tau[1]", Some("N.m")), s("a.tau[2]", Some("N.m"))]
            ),
            "torque (N.m)"
        );
        assert_eq!(y_label(None, &[s("a.b", None)]), "value (1)");
        // Errors in mm, angles in degrees, positions as recorded.
        let errors = [
            s("main.leader_position_error", Some("m")),
            s("main.total_error", Some("m")),
        ];
        assert_eq!(
            y_label(Some("position error"), &errors),
            "position error (mm)"
        );
        assert_eq!(
            y_label(
                Some("angle"),
                &[s("main.beam_axis_angle_error", Some("rad"))]
            ),
            "angle (deg)"
        );
        let positions = [
            s("leader_plant.tool_p_world[1]", Some("m")),
            s("main.leader_position_error", Some("m")),
        ];
        assert_eq!(y_label(Some("position"), &positions), "position (m)");
        // A label made from the recorded units is drawn with the drawn ones.
        let units = display_units(&errors);
        assert_eq!(
            drawn_y_label("position error (m)", &errors, &units),
            "position error (mm)"
        );
        assert_eq!(
            drawn_y_label("position error (mm)", &errors, &units),
            "position error (mm)"
        );
    }

    #[test]
    fn legend_names_are_words() {
        for (signal, words) in [
            ("main.leader_position_error", "leader position error"),
            ("main.follower_path_deviation", "follower path deviation"),
            ("main.total_error", "total error"),
            ("leader_ik.residual_position", "leader position residual"),
            ("follower_jc.tau[3]", "follower torque, joint 3"),
            ("leader_tg.ref_v[2]", "leader reference velocity y"),
            ("leader_plant.tool_p_world[3]", "leader tool position z"),
            ("main.beam_axis_angle_error", "axis angle error"),
            (
                "main.beam_isocentre_offset - main.beam_isocentre_offset_planned",
                "isocentre offset beyond plan",
            ),
            (
                "plant.tool_p[1] - generator.ref_p[1]",
                "tool position x minus reference position x",
            ),
            ("safety.min_distance_robot_robot", "arm to arm"),
            ("plant.some_new_signal[4]", "some new signal 4"),
            // Words already (a sweep's metric and axis values): kept.
            ("max_error (speed=0.1)", "max_error (speed=0.1)"),
        ] {
            assert_eq!(readable_name(signal), words, "{signal}");
        }
    }

    #[test]
    fn the_leader_and_the_follower_have_their_colours() {
        let s = |label: &str| series(label, Some("m"), vec![]);
        assert_eq!(
            colours(&[
                s("main.total_error"),
                s("main.follower_position_error"),
                s("main.leader_position_error"),
            ]),
            vec![OTHER_COLOURS[0], FOLLOWER_COLOUR, LEADER_COLOUR]
        );
        // Several series of one arm: the palette in order, seven distinct colours.
        let joints: Vec<Series> = (1..=7).map(|k| s(&format!("leader_jc.tau[{k}]"))).collect();
        let c = colours(&joints);
        assert_eq!(c[0], OTHER_COLOURS[0]);
        assert!((0..7).all(|i| (0..i).all(|j| c[i] != c[j])));
    }

    #[test]
    fn axes_follow_the_data_and_far_limits_are_named() {
        // Data 0..0.3, a limit at 1: off scale; at 0.4: drawn, in the axis.
        let ((lo, hi), near) = y_axis(Some((0.0, 0.3)), &[1.0, 0.4]);
        assert_eq!(near, vec![false, true]);
        assert!(lo < 0.0 && lo > -0.05 && hi > 0.4 && hi < 0.45, "{lo} {hi}");
        // A flat line: widened around its value.
        let ((lo, hi), _) = y_axis(Some((1.0, 1.0)), &[]);
        assert!(lo < 1.0 && hi > 1.0 && hi - lo < 0.5);
        let ((lo, hi), _) = y_axis(None, &[]);
        assert!(lo < 0.0 && hi > 0.0);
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

    fn errors_figure<'a>(xs: &'a [f64], peak: f64, follower_same: bool) -> Figure<'a> {
        let leader: Vec<f64> = xs
            .iter()
            .map(|t| peak * 0.5 * (1.0 + (t * 9.0).sin()))
            .collect();
        let follower = if follower_same {
            leader.clone()
        } else {
            leader.iter().map(|v| 0.5 * v).collect()
        };
        let series = vec![
            series("main.leader_position_error", Some("m"), leader),
            series("main.follower_position_error", Some("m"), follower),
        ];
        Figure {
            name: "err".into(),
            title: "Tool position errors".into(),
            x_label: "time (s)".into(),
            y_label: y_label(Some("position error"), &series),
            xs,
            series,
            limits: vec![Limit {
                value: 1e-3,
                label: "tolerance 1 mm".into(),
            }],
        }
    }

    #[test]
    fn limits_are_dashed_and_labelled_and_the_legend_is_above_the_data() {
        let dir = tempfile::tempdir().unwrap();
        let xs: Vec<f64> = (0..2000).map(|k| k as f64 * 1e-3).collect();
        let figure = errors_figure(&xs, 0.9e-3, false);
        let results = write_figures(dir.path(), std::slice::from_ref(&figure));
        assert!(results.iter().all(Result::is_ok), "{results:?}");
        assert!(dir.path().join("err.png").is_file());
        let svg = std::fs::read_to_string(dir.path().join("err.svg")).unwrap();
        let texts = svg_texts(&svg);
        let find = |what: &str| texts.iter().find(|t| t.2.contains(what)).cloned();
        assert!(find("Tool position errors").is_some() && find("time (s)").is_some());
        assert!(find("position error (mm)").is_some());
        // The dashed limit: many short segments in the limit colour, and its label.
        let dashes = svg.matches("stroke=\"#555555\"").count();
        assert!(dashes > 20, "{dashes} limit strokes");
        assert!(find("tolerance 1 mm").is_some());
        assert!(svg.contains("stroke=\"#0072B2\"") && svg.contains("stroke=\"#D55E00\""));
        // The legend in words, under the title and above the data frame, inside the image.
        let layout = render_rgb(&figure, SIZE_PX).unwrap().layout;
        let legend = find("leader position error").expect("legend entry");
        assert!(find("follower position error").is_some());
        assert!(
            legend.1 < f64::from(layout.frame.top),
            "{legend:?} {layout:?}"
        );
        assert!(layout.legend.bottom < layout.frame.top);
        assert!(layout.legend.right < SIZE_PX.0 as i32);
        // mm: the axis ends a little above the data's 0.9 mm, the limit 1 mm inside it.
        assert!(layout.y_axis.1 > 1.0 && layout.y_axis.1 < 1.1, "{layout:?}");
        assert_eq!(layout.limits, vec![1.0]);
    }

    #[test]
    fn a_far_limit_is_named_off_scale_and_identical_curves_said_so() {
        let xs: Vec<f64> = (0..2000).map(|k| k as f64 * 1e-3).collect();
        let figure = errors_figure(&xs, 0.2e-3, true);
        let layout = render_rgb(&figure, SIZE_PX).unwrap().layout;
        assert!(layout.limits.is_empty());
        assert_eq!(layout.off_scale.len(), 1);
        assert!(
            layout.off_scale[0] == "tolerance 1 mm: off scale (data ≤ 0.2 mm)",
            "{:?}",
            layout.off_scale
        );
        // The data fill the axis: 0 .. 0.2 mm with margins.
        assert!(layout.y_axis.1 < 0.22, "{layout:?}");
        assert_eq!(layout.legend_entries[0].0, "leader position error");
        assert_eq!(
            layout.legend_entries[1].0,
            "follower identical to leader (dashed)"
        );
    }

    #[test]
    fn clipping_keeps_segments_inside() {
        let clip = (10.0, 10.0, 100.0, 50.0);
        let lines = clip_polyline(
            &[(0.0, 30.0), (50.0, 30.0), (50.0, 1e9), (60.0, 20.0)],
            clip,
        );
        for line in &lines {
            for &(x, y) in line {
                assert!(
                    (10..=100).contains(&x) && (10..=50).contains(&y),
                    "{lines:?}"
                );
            }
        }
        assert_eq!(lines[0], vec![(10, 30), (50, 30), (50, 50)]);
        assert!(clip_segment((0.0, 0.0), (5.0, 5.0), clip).is_none());
        let d = dashes(&[(0.0, 0.0), (32.0, 0.0)], (10.0, 6.0));
        assert_eq!(d.len(), 2);
        assert_eq!(d[0], vec![(0.0, 0.0), (10.0, 0.0)]);
        assert_eq!(d[1], vec![(16.0, 0.0), (26.0, 0.0)]);
    }
}
