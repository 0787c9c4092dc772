//! The sweep's plots (src/sweep/plot.rs), drawn into memory and read back pixel by pixel, and
//! written by a sweep plan (no run): a one-point curve is drawn (its marker), an axis zipped with
//! x does not split the curve, every axis label carries a unit from the name, a `thesis_*`
//! metric is drawn as a black reference series, heat maps of one sweep share one colour scale
//! and show it in a colour bar.

use orchestrator::sweep::key::CaseKey;
use orchestrator::sweep::plot::{
    Curve, HeatmapData, PALETTE, REFERENCE_COLOUR, SIZE_PX, axis_label, colour_range, curves,
    draw_heatmap, draw_xy, ramp, scale_position, words_and_unit, y_label,
};
use orchestrator::sweep::table::{Row, Status};
use orchestrator::sweep::{Source, plan};
use plotters::prelude::*;
use std::collections::BTreeMap;

fn row(index: usize, values: &[(&str, &str)], metrics: &[(&str, f64)], status: Status) -> Row {
    Row {
        key: CaseKey::from_text(&format!("{index}")),
        index,
        values: values
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
        status,
        exit_code: Some(0),
        message: String::new(),
        wall_time_s: 0.1,
        metrics: metrics
            .iter()
            .map(|(k, v)| (k.to_string(), Some(*v)))
            .collect::<BTreeMap<_, _>>(),
        system: String::new(),
        settings: String::new(),
        metric_defs: String::new(),
        signals: Vec::new(),
        run_message: String::new(),
        run_dir: None,
    }
}

/// Draws with `draw` into an RGB buffer of the sweep figures' size.
fn raster(draw: impl Fn(&DrawingArea<BitMapBackend, plotters::coord::Shift>)) -> Vec<u8> {
    let (w, h) = SIZE_PX;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&root);
        root.present().unwrap();
    }
    buf
}

fn count(buf: &[u8], c: RGBColor) -> usize {
    buf.chunks(3).filter(|p| p == &[c.0, c.1, c.2]).count()
}

/// Pixels of colour `c` in the column range [x0, x1).
fn count_in_columns(buf: &[u8], c: RGBColor, x0: u32, x1: u32) -> usize {
    let (w, _) = SIZE_PX;
    buf.chunks(3)
        .enumerate()
        .filter(|(k, p)| {
            let x = (*k as u32) % w;
            (x0..x1).contains(&x) && *p == [c.0, c.1, c.2]
        })
        .count()
}

#[test]
fn sweep_plot_units_come_from_the_names() {
    assert_eq!(axis_label("friction_Nms_per_rad"), "friction (N m s/rad)");
    assert_eq!(axis_label("base_x_m"), "base x (m)");
    assert_eq!(axis_label("total_error_max_mm"), "total error max (mm)");
    assert_eq!(axis_label("inertial_effect_Nm"), "inertial effect (N m)");
    assert_eq!(axis_label("end_time_s"), "end time (s)");
    assert_eq!(axis_label("jc_payload_kg"), "jc payload (kg)");
    assert_eq!(axis_label("mass_multiplier"), "mass multiplier (1)");
    assert_eq!(
        axis_label("follower_feedforward_share"),
        "follower feedforward share (1)"
    );
    assert_eq!(axis_label("within_1mm"), "within 1mm (1)");
    // no unit in the name: no unit made up
    assert_eq!(axis_label("manip_min"), "manip min");
    // the reference prefix is not part of the quantity
    assert_eq!(
        words_and_unit("thesis_inertial_effect_Nm"),
        ("inertial effect".to_string(), Some("N m"))
    );
    assert_eq!(
        y_label(&[
            "inertial_effect_Nm".to_string(),
            "thesis_inertial_effect_Nm".to_string()
        ]),
        "inertial effect (N m)"
    );
    assert_eq!(
        y_label(&[
            "f_feedforward_share".to_string(),
            "f_torque_share".to_string()
        ]),
        "f feedforward share, f torque share (1)"
    );
}

#[test]
fn sweep_plot_a_curve_of_one_point_is_drawn() {
    let c = vec![Curve {
        label: "inertial effect".into(),
        points: vec![(2.0, 5.0)],
        reference: false,
        joined: true,
    }];
    let buf = raster(|root| draw_xy(root, "one point", "x (1)", "y (N m)", &c).unwrap());
    // a marker (radius 4, filled) in the data area, beside the legend's sample
    assert!(
        count(&buf, PALETTE[0]) > 2 * 40,
        "{}",
        count(&buf, PALETTE[0])
    );
    let nothing = vec![Curve {
        label: "nothing".into(),
        points: vec![(2.0, f64::NAN)],
        reference: false,
        joined: true,
    }];
    let empty = raster(|root| draw_xy(root, "none", "x (1)", "y (N m)", &nothing).unwrap());
    assert!(count(&buf, PALETTE[0]) > count(&empty, PALETTE[0]) + 40);
}

#[test]
fn sweep_plot_zipped_axes_make_one_curve_and_others_split() {
    let rows: Vec<Row> = [(0.5, 0.35, 1.0), (1.0, 0.7, 2.0), (2.0, 1.4, 4.0)]
        .iter()
        .enumerate()
        .map(|(i, (m, p, e))| {
            row(
                i,
                &[("mass", &m.to_string()), ("payload_kg", &p.to_string())],
                &[("effect_Nm", *e), ("thesis_effect_Nm", 2.0 * e)],
                Status::Ok,
            )
        })
        .collect();
    // payload zipped with the mass: nothing splits
    let one = curves(
        "mass",
        &["effect_Nm".into(), "thesis_effect_Nm".into()],
        &[],
        true,
        &rows,
    )
    .unwrap();
    assert_eq!(one.len(), 2);
    assert_eq!(one[0].points, vec![(0.5, 1.0), (1.0, 2.0), (2.0, 4.0)]);
    assert!(!one[0].reference && one[1].reference);
    assert_eq!(one[1].label, "thesis: effect");
    // payload a grid axis of its own: one curve per payload of one point each
    let split = curves(
        "mass",
        &["effect_Nm".into()],
        &["payload_kg".into()],
        true,
        &rows,
    )
    .unwrap();
    assert_eq!(split.len(), 3);
    assert_eq!(split[0].label, "effect (payload = 0.35 kg)");
    assert!(split.iter().all(|c| c.points.len() == 1));
    // ... each drawn (its marker), in its own colour
    let buf = raster(|root| draw_xy(root, "split", "mass (1)", "effect (N m)", &split).unwrap());
    for c in &PALETTE[..3] {
        assert!(count(&buf, *c) > 40, "{c:?}");
    }
}

#[test]
fn sweep_plot_the_thesis_series_is_black_and_dashed() {
    let ours = Curve {
        label: "effect".into(),
        points: vec![(1.0, 1.0), (2.0, 2.0), (3.0, 3.0)],
        reference: false,
        joined: true,
    };
    let thesis = Curve {
        label: "thesis: effect".into(),
        points: vec![(1.0, 1.5), (2.0, 2.5), (3.0, 3.5)],
        reference: true,
        joined: true,
    };
    let with = raster(|root| {
        draw_xy(
            root,
            "t",
            "x (1)",
            "y (N m)",
            &[ours.clone(), thesis.clone()],
        )
        .unwrap()
    });
    let without =
        raster(|root| draw_xy(root, "t", "x (1)", "y (N m)", std::slice::from_ref(&ours)).unwrap());
    let black = count(&with, REFERENCE_COLOUR) - count(&without, REFERENCE_COLOUR);
    assert!(black > 300, "reference pixels: {black}");
    // dashed: fewer pixels than a solid line over the same span would have
    let solid = Curve {
        reference: false,
        label: "solid".into(),
        ..thesis.clone()
    };
    let solid_buf = raster(|root| {
        draw_xy(
            root,
            "t",
            "x (1)",
            "y (N m)",
            &[ours.clone(), solid.clone()],
        )
        .unwrap()
    });
    assert!(black < count(&solid_buf, PALETTE[1]));
}

#[test]
fn sweep_plot_heat_maps_share_one_scale_and_show_it() {
    // two heights: the low one's values are all below the high one's
    let mut rows = Vec::new();
    for (k, (z, base)) in [("0.65", 0.0), ("0.85", 10.0)].iter().enumerate() {
        for (i, x) in ["0", "1"].iter().enumerate() {
            rows.push(row(
                4 * k + i,
                &[("x_m", x), ("z_m", z)],
                &[("manip", base + i as f64)],
                Status::Ok,
            ));
        }
    }
    rows.push(row(
        9,
        &[("x_m", "2"), ("z_m", "0.85")],
        &[("manip", 99.0)],
        Status::Stopped,
    ));
    // the stopped run's value is no part of the scale
    assert_eq!(colour_range("manip", &rows), Some((0.0, 11.0)));
    assert_eq!(scale_position(11.0, (0.0, 11.0)), 1.0);
    assert_eq!(scale_position(0.0, (0.0, 11.0)), 0.0);
    let data = |cells: Vec<(f64, f64, f64)>| HeatmapData {
        title: "manip".into(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        z_label: "manip (1)".into(),
        xs: vec![0.0, 1.0],
        ys: vec![0.0],
        status: vec!["ok"; cells.len()],
        cells,
        range: Some((0.0, 11.0)),
        best: "max",
    };
    let low =
        raster(|root| draw_heatmap(root, &data(vec![(0.0, 0.0, 0.0), (1.0, 0.0, 1.0)])).unwrap());
    let high =
        raster(|root| draw_heatmap(root, &data(vec![(0.0, 0.0, 10.0), (1.0, 0.0, 11.0)])).unwrap());
    let (w, _) = SIZE_PX;
    let maps = w - 150;
    // the low map's cells are the scale's dark end, the high map's its bright end: one scale
    assert!(count_in_columns(&low, ramp(0.0), 0, maps) > 10_000);
    assert_eq!(count_in_columns(&low, ramp(1.0), 0, maps), 0);
    assert!(count_in_columns(&high, ramp(1.0), 0, maps) > 10_000);
    assert_eq!(count_in_columns(&high, ramp(0.0), 0, maps), 0);
    // the colour bar right of the maps shows the whole ramp in both
    for buf in [&low, &high] {
        let low_end = ramp(0.5 / 64.0);
        let high_end = ramp(63.5 / 64.0);
        assert!(count_in_columns(buf, low_end, maps, w) > 50);
        assert!(count_in_columns(buf, high_end, maps, w) > 50);
    }
}

/// A base system the plan can resolve (its names are checked before any case runs): component
/// `a` of an FMU holding only a modelDescription with parameters m, p, h and output y.
fn parameter_system(dir: &std::path::Path) {
    use std::io::Write;
    let sys = dir.join("sys");
    std::fs::create_dir_all(&sys).unwrap();
    let var = |name: &str, vr: u32, causality: &str| {
        let (variability, start) = if causality == "parameter" {
            (" variability=\"fixed\"", " start=\"0\"")
        } else {
            ("", "")
        };
        format!(
            "<ScalarVariable name=\"{name}\" valueReference=\"{vr}\" causality=\"{causality}\"{variability}><Real{start}/></ScalarVariable>"
        )
    };
    let md = format!(
        "<?xml version=\"1.0\"?><fmiModelDescription fmiVersion=\"2.0\" modelName=\"A\" guid=\"{{a}}\"><CoSimulation modelIdentifier=\"A\"/><ModelVariables>{}{}{}{}</ModelVariables><ModelStructure><Outputs><Unknown index=\"4\"/></Outputs></ModelStructure></fmiModelDescription>",
        var("m", 0, "parameter"),
        var("p", 1, "parameter"),
        var("h", 2, "parameter"),
        var("y", 3, "output")
    );
    let mut zip = zip::ZipWriter::new(std::fs::File::create(sys.join("a.fmu")).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(md.as_bytes()).unwrap();
    zip.start_file("binaries/linux64/A.so", options).unwrap(); // never loaded
    zip.finish().unwrap();
    std::fs::write(
        sys.join("SystemStructure.ssd"),
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="t">
  <ssd:System name="t"><ssd:Elements>
    <ssd:Component name="a" source="a.fmu"><ssd:Connectors>
      <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
    </ssd:Connectors></ssd:Component>
  </ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>
"#,
    )
    .unwrap();
}

/// A sweep file read into a plan (its base system resolved, nothing run) and its outputs
/// written from rows made here: the zipped plot is one curve with every point drawn, the heat
/// maps' files exist, every PNG is small.
#[test]
fn sweep_plot_a_plan_writes_the_plots() {
    let dir = tempfile::tempdir().unwrap();
    parameter_system(dir.path());
    let file = dir.path().join("sweep.toml");
    std::fs::write(
        &file,
        r#"system = "sys"
out = "out"
[[axis]]
name = "mass_multiplier"
parameter = "a.m"
values = [0.5, 1.0, 2.0]
group = "g"
[[axis]]
name = "payload_kg"
parameter = "a.p"
values = [0.35, 0.7, 1.4]
group = "g"
[[axis]]
name = "height_m"
parameter = "a.h"
values = [0.1, 0.2]
[[metric]]
name = "effect_Nm"
expr = "a.y"
[[derived]]
name = "thesis_effect_Nm"
expr = "(mass_multiplier == 0.5) * 29.5 + (mass_multiplier == 1) * 43 + (mass_multiplier == 2) * 69"
[[plot]]
x = "mass_multiplier"
y = ["effect_Nm", "thesis_effect_Nm"]
[[heatmap]]
name = "map"
x = "mass_multiplier"
y = "height_m"
z = "effect_Nm"
"#,
    )
    .unwrap();
    let p = plan(&Source {
        file,
        fmu_dirs: Vec::new(),
        out: None,
    })
    .unwrap();
    let mut rows = Vec::new();
    for (k, (m, pl)) in [("0.5", "0.35"), ("1.0", "0.7"), ("2.0", "1.4")]
        .iter()
        .enumerate()
    {
        for (j, h) in ["0.1", "0.2"].iter().enumerate() {
            let mm: f64 = m.parse().unwrap();
            let thesis = [29.5, 43.0, 69.0][k];
            rows.push(row(
                2 * k + j,
                &[("mass_multiplier", m), ("payload_kg", pl), ("height_m", h)],
                &[
                    ("effect_Nm", 20.0 * mm + j as f64),
                    ("thesis_effect_Nm", thesis),
                ],
                Status::Ok,
            ));
        }
    }
    std::fs::create_dir_all(p.out_dir()).unwrap();
    let written = p.write_outputs(&rows).unwrap();
    let names: Vec<String> = written
        .iter()
        .map(|w| w.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for n in [
        "effect_Nm_thesis_effect_Nm_vs_mass_multiplier.png",
        "effect_Nm_thesis_effect_Nm_vs_mass_multiplier.svg",
        "map.png",
        "map.svg",
    ] {
        assert!(names.contains(&n.to_string()), "{names:?}");
    }
    for w in &written {
        let size = std::fs::metadata(w).unwrap().len();
        assert!(size < 200_000, "{}: {size} bytes", w.display());
    }
    let svg = std::fs::read_to_string(
        p.out_dir()
            .join("effect_Nm_thesis_effect_Nm_vs_mass_multiplier.svg"),
    )
    .unwrap();
    // units in both axis labels; payload zipped with the mass: no curve per payload, but one
    // per height (the grid axis); the thesis's numbers once
    assert!(svg.contains("effect (N m)"), "y label");
    assert!(
        svg.contains("mass multiplier (1), zipped with payload (kg)"),
        "x label"
    );
    assert!(svg.contains("effect (height = 0.1 m)"));
    assert!(svg.contains("effect (height = 0.2 m)"));
    assert!(!svg.contains("payload = "));
    assert_eq!(svg.matches("thesis: effect").count(), 1);
    let map = std::fs::read_to_string(p.out_dir().join("map.svg")).unwrap();
    assert!(map.contains("effect (N m)"), "colour bar label");
}
