//! The page's data: the arms per frame, the scene's geometry, the tool paths and the error and
//! beam-quality curves, as one JSON document whose number arrays are little-endian Float32
//! in base64 (a quarter of the size of decimal text, decoded by the page in one call).

use super::frames::{self, FrameTimes, RobotFrames};
use super::input::{ViewInput, ViewRobot};
use super::meshes::{self, MeshData};
use super::table::Table;
use crate::results::decimate::min_max_indices;
use crate::results::plot::{FOLLOWER_COLOUR, LEADER_COLOUR, OTHER_COLOURS};
use plotters::style::RGBColor;
use rigid_body::nalgebra::{Point3, Vector3};
use serde::Serialize;
use std::collections::BTreeMap;

/// Most points of one drawn tool path (a stride over the rows beyond it: paths are smooth).
pub const MAX_PATH_POINTS: usize = 3000;

/// Most time buckets of one curve; each keeps its minimum and maximum, so peaks survive.
pub const MAX_CURVE_BUCKETS: usize = 1000;

/// The scan's position tolerance (SPEC: within 1 mm of where they should be), m.
pub const POSITION_TOLERANCE_M: f64 = 1e-3;

/// Colours of the robots: the leader's and the follower's are the plots' (`results::plot`), so a
/// robot has one colour in every figure and the view; other robots take the plots' other colours.
fn robot_colour(index: usize, label: &str) -> String {
    let c = match label {
        "leader" => LEADER_COLOUR,
        "follower" => FOLLOWER_COLOUR,
        _ => OTHER_COLOURS[index % OTHER_COLOURS.len()],
    };
    hex(c)
}

fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// Drawing radius of the link capsules of a robot for which no Safety radii are known (a user's
/// URDF without a Safety component), m: a drawing aid, not a collision model.
pub const DEFAULT_LINK_RADIUS_M: f64 = 0.05;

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
    /// The link meshes of each shipped robot drawn (once per robot type), by robot name.
    pub meshes: BTreeMap<String, Vec<MeshData>>,
    pub panels: Vec<Panel>,
    /// Why some part is missing (shown on the page).
    pub notes: Vec<String>,
}

#[derive(Serialize)]
pub struct RobotData {
    pub label: String,
    pub component: String,
    pub robot: String,
    pub colour: String,
    /// Key into `PageData::meshes`; `None`: no meshes (a user's URDF), the capsules are the arm.
    pub mesh_set: Option<String>,
    pub capsules: Capsules,
    pub points_per_frame: usize,
    pub elbow_point: usize,
    pub wrist_point: usize,
    /// Per frame: points (x y z, m, world) then the tool quaternion (x y z w), base64 Float32.
    pub frames: String,
    /// Per frame: the world orientation of the base frame and of each joint frame (`dof + 1`
    /// quaternions x y z w, base64 Float32); positions are the frame's first `dof + 1` points.
    pub frame_rotations: String,
    /// x y z per point, m, world, base64 Float32.
    pub actual_path_world_m: String,
    pub intended_path_world_m: Option<String>,
    /// The columns the intended path comes from.
    pub intended_path_source: Option<String>,
}

/// The robot's collision volumes as the Safety checks them: a capsule per link between
/// consecutive frame origins (base, joints, flange), the tool capsule from the flange to the tool
/// frame origin, the device sphere at the tool frame origin.
#[derive(Serialize)]
pub struct Capsules {
    /// One radius per link (`dof + 1`), m.
    pub link_radii_m: Vec<f64>,
    pub tool_radius_m: Option<f64>,
    pub device_name: Option<String>,
    pub device_radius_m: Option<f64>,
    /// True when these are the radii a Safety component (or the shipped table it reads) checks;
    /// false for the drawing radius of a robot the Safety knows nothing about.
    pub from_safety: bool,
    /// Where the radii come from, in words (the page's legend).
    pub source: String,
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
    /// CSS colour: the robot's for its curves.
    pub colour: String,
    /// Dashed (a path deviation beside its robot's solid position error).
    pub dashed: bool,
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

/// The capsules of a robot: the Safety component's volumes for it when the system has one, else
/// the shipped robot's table the Safety would use; `notes` gets what the page should say.
fn capsules(robot: &ViewRobot, dof: usize, notes: &mut Vec<String>) -> Capsules {
    let shipped = || {
        scene::shipped_link_radii_m(&robot.robot)
            .filter(|r| robot.urdf_path.is_empty() && r.len() == dof + 1)
            .map(<[f64]>::to_vec)
    };
    let label = &robot.label;
    let Some(s) = &robot.safety else {
        return match shipped() {
            Some(r) => Capsules {
                link_radii_m: r,
                tool_radius_m: None,
                device_name: None,
                device_radius_m: None,
                from_safety: true,
                source: format!("the Safety's link radii of the {}", robot.robot),
            },
            None => Capsules {
                link_radii_m: vec![DEFAULT_LINK_RADIUS_M; dof + 1],
                tool_radius_m: None,
                device_name: None,
                device_radius_m: None,
                from_safety: false,
                source: format!("drawing radius {DEFAULT_LINK_RADIUS_M} m (no Safety radii)"),
            },
        };
    };
    if s.robot != robot.robot || s.urdf_path != robot.urdf_path {
        notes.push(format!(
            "{}: {label}_robot = \"{}\"{} but the plant {} models \"{}\"{}: the capsules are \
             drawn on the plant's arm",
            s.component,
            s.robot,
            if s.urdf_path.is_empty() {
                String::new()
            } else {
                format!(" ({})", s.urdf_path)
            },
            robot.component,
            robot.robot,
            if robot.urdf_path.is_empty() {
                String::new()
            } else {
                format!(" ({})", robot.urdf_path)
            },
        ));
    }
    let (link_radii_m, from_safety, source) = if s.link_radius_m > 0.0 {
        (
            vec![s.link_radius_m; dof + 1],
            true,
            format!(
                "{}.{label}_link_radius = {} m",
                s.component, s.link_radius_m
            ),
        )
    } else if let Some(r) = shipped() {
        (
            r,
            true,
            format!("{}: the {}'s link radii", s.component, robot.robot),
        )
    } else {
        notes.push(format!(
            "{}: the {label}'s URDF collision elements are what it checks; the capsules drawn \
             have the drawing radius {DEFAULT_LINK_RADIUS_M} m",
            s.component
        ));
        (
            vec![DEFAULT_LINK_RADIUS_M; dof + 1],
            false,
            format!("drawing radius {DEFAULT_LINK_RADIUS_M} m"),
        )
    };
    let device = (s.device_radius_m > 0.0).then(|| (s.device_name.clone(), s.device_radius_m));
    Capsules {
        link_radii_m,
        tool_radius_m: Some(s.tool_radius_m),
        device_name: device.as_ref().map(|d| d.0.clone()),
        device_radius_m: device.map(|d| d.1),
        from_safety,
        source,
    }
}

#[allow(clippy::too_many_arguments)]
fn robot_data(
    index: usize,
    robot: &ViewRobot,
    robot_frames: RobotFrames,
    table: &Table,
    main: &str,
    base_pose: &rigid_body::nalgebra::Isometry3<f64>,
    mesh_set: Option<String>,
    capsules: Capsules,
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
        colour: robot_colour(index, &robot.label),
        mesh_set,
        capsules,
        points_per_frame: robot_frames.points_per_frame,
        elbow_point: robot_frames.elbow_point,
        wrist_point: robot_frames.wrist_point,
        frames: base64_f32(robot_frames.data),
        frame_rotations: base64_f32(robot_frames.rotations),
        actual_path_world_m: actual,
        intended_path_world_m: intended,
        intended_path_source: source,
    }
}

/// How a curve is drawn: its CSS colour and whether dashed.
#[derive(Clone)]
struct Style {
    colour: String,
    dashed: bool,
}

fn style(colour: RGBColor, dashed: bool) -> Style {
    Style {
        colour: hex(colour),
        dashed,
    }
}

fn curve(table: &Table, column: &str, label: &str, scale: f64, s: &Style) -> Option<Curve> {
    let values = table.column(column)?;
    // A column with no number (NaN throughout) is no curve: nothing to scale a chart by.
    values
        .iter()
        .any(|v| v.is_finite())
        .then(|| curve_of(table, values, label, scale, s))
}

/// The curve of `a - b` (both recorded), else of `a` alone.
fn difference_curve(
    table: &Table,
    a: &str,
    b: &str,
    label_difference: &str,
    label_a: &str,
    scale: f64,
    s: &Style,
) -> Option<Curve> {
    let va = table.column(a)?;
    let (values, label) = match table.column(b) {
        Some(vb) => (
            va.iter().zip(vb).map(|(x, y)| x - y).collect::<Vec<f64>>(),
            label_difference,
        ),
        None => (va.to_vec(), label_a),
    };
    values
        .iter()
        .any(|v| v.is_finite())
        .then(|| curve_of(table, &values, label, scale, s))
}

fn curve_of(table: &Table, values: &[f64], label: &str, scale: f64, s: &Style) -> Curve {
    let kept = min_max_indices(&table.times_s, values, MAX_CURVE_BUCKETS);
    Curve {
        label: label.to_string(),
        colour: s.colour.clone(),
        dashed: s.dashed,
        t: base64_f32(kept.iter().map(|&i| table.times_s[i] as f32)),
        v: base64_f32(kept.iter().map(|&i| (values[i] * scale) as f32)),
    }
}

/// The charts: tool position errors (mm) with the 1 mm tolerance, beam distances (mm) and the
/// beam axis angle error (deg), each only when its columns were recorded; the beam charts only
/// when the view has a beam (a leader and a follower). Each robot's curves in its colour
/// (`colours`, in the order of the robots), the path deviation dashed.
fn panels(input: &ViewInput, table: &Table, colours: &[String], has_beam: bool) -> Vec<Panel> {
    let main = input.main_component.as_deref().unwrap_or("main");
    let mm = 1e3;
    let mut errors = Vec::new();
    for (r, colour) in input.robots.iter().zip(colours) {
        let l = &r.label;
        let solid = Style {
            colour: colour.clone(),
            dashed: false,
        };
        let dashed = Style {
            colour: colour.clone(),
            dashed: true,
        };
        errors.extend(curve(
            table,
            &format!("{main}.{l}_position_error"),
            &format!("{l} position error"),
            mm,
            &solid,
        ));
        errors.extend(curve(
            table,
            &format!("{main}.{l}_path_deviation"),
            &format!("{l} path deviation"),
            mm,
            &dashed,
        ));
    }
    if has_beam {
        // The total error is the beam's (sender and receiver): a one-robot scan has none.
        errors.extend(curve(
            table,
            &format!("{main}.total_error"),
            "total error",
            mm,
            &style(OTHER_COLOURS[2], false),
        ));
    }
    // The approach aims the beam off the isocentre by plan: the error is the offset beyond the
    // plan's (beam_isocentre_offset_planned) when the MainController records it.
    let beam: Vec<Curve> = [
        curve(
            table,
            &format!("{main}.beam_distance_error"),
            "source-detector distance error",
            mm,
            &style(OTHER_COLOURS[0], false),
        ),
        difference_curve(
            table,
            &format!("{main}.beam_isocentre_offset"),
            &format!("{main}.beam_isocentre_offset_planned"),
            "isocentre offset beyond plan",
            "isocentre offset from the beam",
            mm,
            &style(OTHER_COLOURS[1], false),
        ),
    ]
    .into_iter()
    .flatten()
    .filter(|_| has_beam)
    .collect();
    let angle: Vec<Curve> = curve(
        table,
        &format!("{main}.beam_axis_angle_error"),
        "beam axis angle error",
        180.0 / std::f64::consts::PI,
        &style(OTHER_COLOURS[0], false),
    )
    .into_iter()
    .filter(|_| has_beam)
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
    let mut notes = Vec::new();
    let mut mesh_sets = BTreeMap::new();
    for (i, robot) in input.robots.iter().enumerate() {
        let model = frames::robot_model(robot)?;
        let robot_frames = frames::robot_frames(robot, &model, table, &frame_times)?;
        let base = model.options().base_pose_in_world;
        let mesh_set = if robot.urdf_path.is_empty() {
            if !mesh_sets.contains_key(&robot.robot)
                && let Some(m) = meshes::robot_meshes(&robot.robot, &model)?
            {
                mesh_sets.insert(robot.robot.clone(), m);
            }
            mesh_sets
                .contains_key(&robot.robot)
                .then(|| robot.robot.clone())
        } else {
            None
        };
        if mesh_set.is_none() {
            notes.push(format!(
                "{}: no link meshes for {}: drawn as capsules",
                robot.label,
                if robot.urdf_path.is_empty() {
                    &robot.robot
                } else {
                    &robot.urdf_path
                }
            ));
        }
        let capsules = capsules(robot, model.dof(), &mut notes);
        robots.push(robot_data(
            i,
            robot,
            robot_frames,
            table,
            main,
            &base,
            mesh_set,
            capsules,
        ));
    }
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
    let beam = source.zip(detector).map(|(s, d)| [s, d]);
    let colours: Vec<String> = robots.iter().map(|r| r.colour.clone()).collect();
    let panels = panels(input, table, &colours, beam.is_some());
    Ok(PageData {
        title: input.system.clone(),
        frame_count: frame_times.times_s.len(),
        frame_times_s: base64_f32(frame_times.times_s.iter().map(|&t| t as f32)),
        robots,
        beam,
        beam_defined: table
            .column(&format!("{main}.beam_defined"))
            .map(|c| base64_f32(frame_times.rows.iter().map(|&r| c[r] as f32))),
        environment,
        meshes: mesh_sets,
        panels,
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
