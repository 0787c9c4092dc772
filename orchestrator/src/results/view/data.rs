//! The page's data: the arms per frame, the scene's geometry, the tool paths and the error and
//! beam-quality curves, as one JSON document whose number arrays are little-endian Float32
//! in base64 (a quarter of the size of decimal text, decoded by the page in one call).

use super::frames::{self, FrameTimes, RobotFrames};
use super::input::{ViewInput, ViewRobot};
use super::table::Table;
use crate::results::decimate::min_max_indices;
use rigid_body::nalgebra::{Point3, Vector3};
use serde::Serialize;

/// Most points of one drawn tool path (a stride over the rows beyond it: paths are smooth).
pub const MAX_PATH_POINTS: usize = 3000;

/// Most time buckets of one curve; each keeps its minimum and maximum, so peaks survive.
pub const MAX_CURVE_BUCKETS: usize = 1000;

/// The scan's position tolerance (SPEC: within 1 mm of where they should be), m.
pub const POSITION_TOLERANCE_M: f64 = 1e-3;

/// Colours of the robots, in order (leader orange, follower blue, then others).
const ROBOT_COLOURS: [&str; 6] = [
    "#e8742c", "#2f6fd6", "#3aa655", "#a23ad6", "#d6c12f", "#d63a6a",
];

#[derive(Serialize)]
pub struct PageData {
    pub title: String,
    pub frame_count: usize,
    /// s, base64 Float32.
    pub frame_times_s: String,
    pub robots: Vec<RobotData>,
    /// Indices into `robots` of the beam's source (leader) and detector (follower).
    pub beam: Option<[usize; 2]>,
    /// Per frame 1 where the MainController's `beam_defined` says the beam geometry holds, 0
    /// where not (base64 Float32); absent when not recorded (the beam is then always drawn).
    pub beam_defined: Option<String>,
    pub environment: Option<EnvironmentData>,
    pub panels: Vec<Panel>,
    /// Why some part is missing (shown on the page).
    pub notes: Vec<String>,
}

#[derive(Serialize)]
pub struct RobotData {
    pub label: String,
    pub component: String,
    pub robot: String,
    pub colour: &'static str,
    pub link_radius_m: f64,
    pub points_per_frame: usize,
    pub elbow_point: usize,
    pub wrist_point: usize,
    /// Per frame: points (x y z, m, world) then the tool quaternion (x y z w), base64 Float32.
    pub frames: String,
    /// x y z per point, m, world, base64 Float32.
    pub actual_path_world_m: String,
    pub intended_path_world_m: Option<String>,
    /// The columns the intended path comes from.
    pub intended_path_source: Option<String>,
}

#[derive(Serialize)]
pub struct EnvironmentData {
    pub isocentre_world_m: Option<[f64; 3]>,
    pub floor_z_world_m: Option<f64>,
    pub boxes: Vec<BoxData>,
    pub capsules: Vec<CapsuleData>,
}

#[derive(Serialize)]
pub struct BoxData {
    pub name: String,
    pub center_world_m: [f64; 3],
    pub size_m: [f64; 3],
    pub rpy_world_rad: [f64; 3],
}

#[derive(Serialize)]
pub struct CapsuleData {
    pub name: String,
    pub a_world_m: [f64; 3],
    pub b_world_m: [f64; 3],
    pub radius_m: f64,
}

/// One chart beside the scene: curves sharing a unit, limits as dashed labelled lines.
#[derive(Serialize)]
pub struct Panel {
    pub title: String,
    pub unit: String,
    pub curves: Vec<Curve>,
    pub limits: Vec<Limit>,
}

#[derive(Serialize)]
pub struct Curve {
    pub label: String,
    /// s, base64 Float32.
    pub t: String,
    /// In the panel's unit, base64 Float32.
    pub v: String,
}

#[derive(Serialize)]
pub struct Limit {
    pub value: f64,
    pub label: String,
}

/// Little-endian Float32 bytes in standard base64.
pub fn base64_f32(values: impl IntoIterator<Item = f32>) -> String {
    let bytes: Vec<u8> = values.into_iter().flat_map(f32::to_le_bytes).collect();
    base64(&bytes)
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Every `stride`-th index so at most `max` remain, the last one always kept.
fn strided(len: usize, max: usize) -> impl Iterator<Item = usize> {
    let stride = len.div_ceil(max.max(1)).max(1);
    (0..len)
        .step_by(stride)
        .chain((len > 0 && !(len - 1).is_multiple_of(stride)).then(|| len - 1))
}

/// x y z of the rows' points, strided to at most [`MAX_PATH_POINTS`]; rows with a non-finite
/// coordinate are left out.
fn path(columns: &[&[f64]], transform: impl Fn(Vector3<f64>) -> Vector3<f64>) -> String {
    let len = columns[0].len();
    base64_f32(strided(len, MAX_PATH_POINTS).flat_map(|r| {
        let p = Vector3::new(columns[0][r], columns[1][r], columns[2][r]);
        let ok = p.iter().all(|v| v.is_finite());
        let p = transform(p);
        ok.then(|| [p.x as f32, p.y as f32, p.z as f32])
            .into_iter()
            .flatten()
    }))
}

/// The columns the page plots, for [`Table::read`]: each robot's joint angles and tool path,
/// the intended path and the MainController's errors and beam outputs.
pub fn wanted_column(input: &ViewInput, name: &str) -> bool {
    let main = input.main_component.as_deref().unwrap_or("main");
    input.robots.iter().any(|r| {
        name.starts_with(&format!("{}.q[", r.component))
            || name.starts_with(&format!("{}.tool_p_world[", r.component))
            || name.starts_with(&format!("{}_tg.ref_p[", r.label))
            || name.starts_with(&format!("{main}.{}_path_point_world[", r.label))
    }) || name
        .strip_prefix(main)
        .and_then(|rest| rest.strip_prefix('.'))
        .is_some_and(|var| {
            var.ends_with("_position_error")
                || var.ends_with("_path_deviation")
                || var == "total_error"
                || var.starts_with("beam_")
        })
}

fn robot_data(
    index: usize,
    robot: &ViewRobot,
    robot_frames: RobotFrames,
    table: &Table,
    main: &str,
    base_pose: &rigid_body::nalgebra::Isometry3<f64>,
) -> RobotData {
    let actual = match table.vector(&format!("{}.tool_p_world", robot.component), 3) {
        Some(c) => path(&c, |p| p),
        None => {
            // The tool positions of the frames: the plant's world output was not recorded.
            let stride = robot_frames.points_per_frame * 3 + 4;
            let tool = (robot_frames.points_per_frame - 1) * 3;
            base64_f32(
                robot_frames
                    .data
                    .chunks(stride)
                    .flat_map(|f| f[tool..tool + 3].to_vec()),
            )
        }
    };
    let world_path = format!("{main}.{}_path_point_world", robot.label);
    let reference = format!("{}_tg.ref_p", robot.label);
    let (intended, source) = if let Some(c) = table.vector(&world_path, 3) {
        (Some(path(&c, |p| p)), Some(format!("{world_path}[*]")))
    } else if let Some(c) = table.vector(&reference, 3) {
        let to_world = |p: Vector3<f64>| (base_pose * Point3::from(p)).coords;
        (
            Some(path(&c, to_world)),
            Some(format!("{reference}[*] (base frame, to world)")),
        )
    } else {
        (None, None)
    };
    RobotData {
        label: robot.label.clone(),
        component: robot.component.clone(),
        robot: if robot.urdf_path.is_empty() {
            robot.robot.clone()
        } else {
            robot.urdf_path.clone()
        },
        colour: ROBOT_COLOURS[index % ROBOT_COLOURS.len()],
        link_radius_m: frames::link_radius_m(robot),
        points_per_frame: robot_frames.points_per_frame,
        elbow_point: robot_frames.elbow_point,
        wrist_point: robot_frames.wrist_point,
        frames: base64_f32(robot_frames.data),
        actual_path_world_m: actual,
        intended_path_world_m: intended,
        intended_path_source: source,
    }
}

fn curve(table: &Table, column: &str, label: &str, scale: f64) -> Option<Curve> {
    Some(curve_of(table, table.column(column)?, label, scale))
}

/// The curve of `a - b` (both recorded), else of `a` alone.
fn difference_curve(
    table: &Table,
    a: &str,
    b: &str,
    label_difference: &str,
    label_a: &str,
    scale: f64,
) -> Option<Curve> {
    let va = table.column(a)?;
    match table.column(b) {
        Some(vb) => {
            let d: Vec<f64> = va.iter().zip(vb).map(|(x, y)| x - y).collect();
            Some(curve_of(table, &d, label_difference, scale))
        }
        None => Some(curve_of(table, va, label_a, scale)),
    }
}

fn curve_of(table: &Table, values: &[f64], label: &str, scale: f64) -> Curve {
    let kept = min_max_indices(&table.times_s, values, MAX_CURVE_BUCKETS);
    Curve {
        label: label.to_string(),
        t: base64_f32(kept.iter().map(|&i| table.times_s[i] as f32)),
        v: base64_f32(kept.iter().map(|&i| (values[i] * scale) as f32)),
    }
}

/// The charts: tool position errors (mm) with the 1 mm tolerance, beam distances (mm) and the
/// beam axis angle error (deg), each only when its columns were recorded.
fn panels(input: &ViewInput, table: &Table) -> Vec<Panel> {
    let main = input.main_component.as_deref().unwrap_or("main");
    let mm = 1e3;
    let mut errors = Vec::new();
    for r in &input.robots {
        let l = &r.label;
        errors.extend(curve(
            table,
            &format!("{main}.{l}_position_error"),
            &format!("{l} position error"),
            mm,
        ));
        errors.extend(curve(
            table,
            &format!("{main}.{l}_path_deviation"),
            &format!("{l} path deviation"),
            mm,
        ));
    }
    errors.extend(curve(
        table,
        &format!("{main}.total_error"),
        "total error",
        mm,
    ));
    // The approach aims the beam off the isocentre by plan: the error is the offset beyond the
    // plan's (beam_isocentre_offset_planned) when the MainController records it.
    let beam: Vec<Curve> = [
        curve(
            table,
            &format!("{main}.beam_distance_error"),
            "source-detector distance error",
            mm,
        ),
        difference_curve(
            table,
            &format!("{main}.beam_isocentre_offset"),
            &format!("{main}.beam_isocentre_offset_planned"),
            "isocentre offset beyond plan",
            "isocentre offset from the beam",
            mm,
        ),
    ]
    .into_iter()
    .flatten()
    .collect();
    let angle: Vec<Curve> = curve(
        table,
        &format!("{main}.beam_axis_angle_error"),
        "beam axis angle error",
        180.0 / std::f64::consts::PI,
    )
    .into_iter()
    .collect();
    let mut out = Vec::new();
    if !errors.is_empty() {
        out.push(Panel {
            title: "Tool position error".into(),
            unit: "mm".into(),
            curves: errors,
            limits: vec![Limit {
                value: POSITION_TOLERANCE_M * mm,
                label: "tolerance 1 mm".into(),
            }],
        });
    }
    if !beam.is_empty() {
        out.push(Panel {
            title: "Beam geometry error".into(),
            unit: "mm".into(),
            curves: beam,
            limits: vec![Limit {
                value: POSITION_TOLERANCE_M * mm,
                label: "1 mm".into(),
            }],
        });
    }
    if !angle.is_empty() {
        out.push(Panel {
            title: "Beam axis angle error".into(),
            unit: "deg".into(),
            curves: angle,
            // The examples' limit: a 0.1 deg tilt moves the central ray ~1 mm on a detector
            // 0.6 m away.
            limits: vec![Limit {
                value: 0.1,
                label: "limit 0.1 deg".into(),
            }],
        });
    }
    out
}

/// The page data of a run.
pub fn page_data(input: &ViewInput, table: &Table) -> Result<PageData, String> {
    let frame_times: FrameTimes = frames::frame_times(&table.times_s);
    if frame_times.times_s.is_empty() {
        return Err("results.csv has no rows".into());
    }
    let main = input.main_component.as_deref().unwrap_or("main");
    let mut robots = Vec::new();
    for (i, robot) in input.robots.iter().enumerate() {
        let model = frames::robot_model(robot)?;
        let robot_frames = frames::robot_frames(robot, &model, table, &frame_times)?;
        let base = model.options().base_pose_in_world;
        robots.push(robot_data(i, robot, robot_frames, table, main, &base));
    }
    let mut notes = Vec::new();
    let environment = match &input.scenario_text {
        Some(text) => scene::environment_from_scenario(text, &input.scenario_source)?,
        None => {
            if input.main_component.is_some() {
                notes.push(format!(
                    "{}: not the scenario text nor a readable file: no table or patient drawn",
                    input.scenario_source
                ));
            }
            None
        }
    };
    let environment = environment.map(|e| EnvironmentData {
        isocentre_world_m: e.isocentre_world_m,
        floor_z_world_m: e.floor_z_world_m,
        boxes: e
            .boxes
            .into_iter()
            .map(|b| BoxData {
                name: b.name,
                center_world_m: b.center_world_m,
                size_m: b.size_m,
                rpy_world_rad: b.rpy_world_rad,
            })
            .collect(),
        capsules: e
            .capsules
            .into_iter()
            .map(|c| CapsuleData {
                name: c.name,
                a_world_m: c.a_world_m,
                b_world_m: c.b_world_m,
                radius_m: c.radius_m,
            })
            .collect(),
    });
    let source = input.robots.iter().position(|r| r.label == "leader");
    let detector = input.robots.iter().position(|r| r.label == "follower");
    Ok(PageData {
        title: input.system.clone(),
        frame_count: frame_times.times_s.len(),
        frame_times_s: base64_f32(frame_times.times_s.iter().map(|&t| t as f32)),
        robots,
        beam: source.zip(detector).map(|(s, d)| [s, d]),
        beam_defined: table
            .column(&format!("{main}.beam_defined"))
            .map(|c| base64_f32(frame_times.rows.iter().map(|&r| c[r] as f32))),
        environment,
        panels: panels(input, table),
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_examples() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn strides_keep_the_last_point() {
        let kept: Vec<usize> = strided(10, 4).collect();
        assert_eq!(kept, vec![0, 3, 6, 9]);
        let kept: Vec<usize> = strided(11, 4).collect();
        assert_eq!(kept, vec![0, 3, 6, 9, 10]);
        assert_eq!(strided(3, 10).count(), 3);
    }
}
