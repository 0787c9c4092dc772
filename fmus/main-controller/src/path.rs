//! Leader paths (thesis §4.1.2): built-in shapes and waypoint files, resampled into waypoints at
//! a spacing (0.03 m default). All poses are the leader end effector in the leader base frame.

use crate::pose::{Pose, pose_from_p_quat, pose_from_p_rpy};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::path::Path;

/// Thesis waypoint spacing (m), §4.1.2.
pub const DEFAULT_SPACING_M: f64 = 0.03;

/// Shortest segment accepted between two waypoints (m): a pure rotation in place has no path
/// length to schedule a speed on.
pub const MIN_SEGMENT_M: f64 = 1e-6;

/// Most waypoints one resampled path may have. A million is 30 km of path at the thesis
/// spacing of 0.03 m (a scan is a few metres: a few hundred waypoints), about 60 MB of poses:
/// far above any real path, low enough that a tiny spacing or a huge length in a parameter or
/// scenario file is refused instead of allocating until the process aborts.
pub const MAX_PATH_SAMPLES: usize = 1_000_000;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PathError {
    #[error("{source_name}:{line}: {message}")]
    Csv {
        source_name: String,
        line: usize,
        message: String,
    },
    #[error("cannot read waypoint file {path}: {message}")]
    Io { path: String, message: String },
    #[error("{0}")]
    Shape(String),
}

/// A leader path before resampling.
#[derive(Debug, Clone, PartialEq)]
pub enum PathShape {
    /// Straight line; the orientation is interpolated on SO(3) (slerp) from start to end.
    Line { start: Pose, end: Pose },
    /// The start pose carried rigidly about `axis` (unit, base frame) through `center_m` by
    /// `angle_rad` (right-hand rule): position and orientation turn together, so a tool pointing
    /// at the centre keeps pointing at it. A full circle is `angle_rad = 2π`.
    Arc {
        start: Pose,
        center_m: Vector3<f64>,
        axis: Unit<Vector3<f64>>,
        angle_rad: f64,
    },
    /// Straight segments through the given poses (each kept as a waypoint).
    Polyline { vertices: Vec<Pose> },
}

impl PathShape {
    /// First pose of the path.
    pub fn start(&self) -> Pose {
        match self {
            PathShape::Line { start, .. } | PathShape::Arc { start, .. } => *start,
            PathShape::Polyline { vertices } => vertices[0],
        }
    }

    /// Waypoints at most `spacing_m` apart (equal spacing within each straight piece or arc),
    /// first and last pose included.
    pub fn resample(&self, spacing_m: f64) -> Result<Vec<Pose>, PathError> {
        if !(spacing_m.is_finite() && spacing_m > 0.0) {
            return Err(PathError::Shape(format!(
                "waypoint spacing must be > 0 m, got {spacing_m}"
            )));
        }
        match self {
            PathShape::Line { start, end } => {
                let mut out = vec![*start];
                push_line(&mut out, start, end, spacing_m)?;
                Ok(out)
            }
            PathShape::Polyline { vertices } => {
                if vertices.len() < 2 {
                    return Err(PathError::Shape(
                        "a waypoint path needs at least two poses".into(),
                    ));
                }
                let mut out = vec![vertices[0]];
                for (i, pair) in vertices.windows(2).enumerate() {
                    push_line(&mut out, &pair[0], &pair[1], spacing_m).map_err(|e| {
                        PathError::Shape(format!("waypoints {} → {}: {e}", i + 1, i + 2))
                    })?;
                }
                Ok(out)
            }
            PathShape::Arc {
                start,
                center_m,
                axis,
                angle_rad,
            } => {
                let offset = start.translation.vector - center_m;
                let radius_m = (offset - axis.as_ref() * axis.dot(&offset)).norm();
                let length_m = radius_m * angle_rad.abs();
                if !(angle_rad.is_finite() && length_m.is_finite() && length_m >= MIN_SEGMENT_M) {
                    return Err(PathError::Shape(format!(
                        "arc of radius {radius_m} m and angle {angle_rad} rad has no finite path length"
                    )));
                }
                let n = sample_count(length_m, spacing_m, 1)?;
                let to_center = Translation3::from(*center_m);
                let from_center = Translation3::from(-center_m);
                Ok((0..=n)
                    .map(|k| {
                        let turn =
                            UnitQuaternion::from_axis_angle(axis, angle_rad * k as f64 / n as f64);
                        Isometry3::from_parts(to_center, turn) * from_center * start
                    })
                    .collect())
            }
        }
    }
}

/// Number of pieces of at most `spacing_m` for `length_m`, if `already` waypoints plus them
/// stay within [`MAX_PATH_SAMPLES`].
fn sample_count(length_m: f64, spacing_m: f64, already: usize) -> Result<usize, PathError> {
    let n = (length_m / spacing_m).ceil().max(1.0);
    let room = MAX_PATH_SAMPLES.saturating_sub(already);
    if !(n.is_finite() && n <= room as f64) {
        return Err(PathError::Shape(format!(
            "a path of {length_m} m at a waypoint spacing of {spacing_m} m needs {n} waypoints, \
             more than MAX_PATH_SAMPLES = {MAX_PATH_SAMPLES}"
        )));
    }
    Ok(n as usize)
}

/// Appends the waypoints after `a` up to and including `b` on the straight line a → b.
fn push_line(out: &mut Vec<Pose>, a: &Pose, b: &Pose, spacing_m: f64) -> Result<(), PathError> {
    let delta = b.translation.vector - a.translation.vector;
    let length_m = delta.norm();
    if !length_m.is_finite() {
        return Err(PathError::Shape(format!(
            "a pose is not finite (the segment is {length_m} m long)"
        )));
    }
    if length_m < MIN_SEGMENT_M {
        return Err(PathError::Shape(format!(
            "consecutive poses are {length_m} m apart (< {MIN_SEGMENT_M} m): a rotation in place has no path length"
        )));
    }
    let n = sample_count(length_m, spacing_m, out.len())?;
    for k in 1..=n {
        let s = k as f64 / n as f64;
        let p = a.translation.vector + delta * s;
        let q = a.rotation.slerp(&b.rotation, s);
        out.push(Isometry3::from_parts(Translation3::from(p), q));
    }
    Ok(())
}

/// Largest waypoint file read (bytes): a million waypoints of seven numbers.
pub const MAX_WAYPOINT_FILE_BYTES: u64 = 128 << 20;

/// Reads a waypoint CSV file (format in [`parse_waypoint_csv`]).
pub fn read_waypoint_csv(path: &Path) -> Result<Vec<Pose>, PathError> {
    let text = rigid_body::user_file::read_regular_file(
        path,
        MAX_WAYPOINT_FILE_BYTES,
        "MAX_WAYPOINT_FILE_BYTES",
    )
    .map_err(|message| PathError::Io {
        path: path.display().to_string(),
        message,
    })?;
    parse_waypoint_csv(&text, &path.display().to_string())
}

/// Parses waypoints: a header line naming the columns, then one pose per line, comma separated.
/// Columns: `x,y,z` (m, leader base frame) and either `qw,qx,qy,qz` (unit quaternion, normalised)
/// or `roll,pitch,yaw` (rad, URDF fixed-axis convention). Blank lines and lines starting with `#`
/// are skipped. Errors name the source and line.
pub fn parse_waypoint_csv(text: &str, source_name: &str) -> Result<Vec<Pose>, PathError> {
    let err = |line: usize, message: String| PathError::Csv {
        source_name: source_name.to_string(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (header_line, header) = lines
        .next()
        .ok_or_else(|| err(1, "empty waypoint file".into()))?;
    let names: Vec<String> = header
        .split(',')
        .map(|s| s.trim().to_ascii_lowercase())
        .collect();
    let col = |name: &str| names.iter().position(|n| n == name);
    let xyz = [col("x"), col("y"), col("z")];
    if xyz.iter().any(Option::is_none) {
        return Err(err(
            header_line,
            format!("header `{header}` lacks one of the columns x, y, z"),
        ));
    }
    let quat = [col("qw"), col("qx"), col("qy"), col("qz")];
    let rpy = [col("roll"), col("pitch"), col("yaw")];
    let use_quat = quat.iter().all(Option::is_some);
    if !use_quat && !rpy.iter().all(Option::is_some) {
        return Err(err(
            header_line,
            format!("header `{header}` needs qw,qx,qy,qz or roll,pitch,yaw"),
        ));
    }
    let mut poses = Vec::new();
    for (line_no, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |c: Option<usize>| -> Result<f64, PathError> {
            let c = c.expect("checked above");
            let field = fields.get(c).ok_or_else(|| {
                err(
                    line_no,
                    format!("expected {} columns, found {}", names.len(), fields.len()),
                )
            })?;
            let v: f64 = field.parse().map_err(|_| {
                err(
                    line_no,
                    format!("`{field}` in column `{}` is not a number", names[c]),
                )
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(err(
                    line_no,
                    format!("non-finite value in column `{}`", names[c]),
                ))
            }
        };
        let p = [get(xyz[0])?, get(xyz[1])?, get(xyz[2])?];
        let pose = if use_quat {
            let q = [get(quat[0])?, get(quat[1])?, get(quat[2])?, get(quat[3])?];
            pose_from_p_quat(p, q).ok_or_else(|| err(line_no, "zero quaternion".into()))?
        } else {
            pose_from_p_rpy(p, [get(rpy[0])?, get(rpy[1])?, get(rpy[2])?])
        };
        poses.push(pose);
    }
    if poses.len() < 2 {
        return Err(err(
            header_line,
            format!(
                "a waypoint file needs at least two poses, found {}",
                poses.len()
            ),
        ));
    }
    Ok(poses)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn max_and_min_spacing(w: &[Pose]) -> (f64, f64) {
        let d: Vec<f64> = w
            .windows(2)
            .map(|p| (p[1].translation.vector - p[0].translation.vector).norm())
            .collect();
        (
            d.iter().cloned().fold(0.0, f64::max),
            d.iter().cloned().fold(f64::INFINITY, f64::min),
        )
    }

    #[test]
    fn a_path_needing_more_than_max_path_samples_is_refused_not_allocated() {
        let start = pose_from_p_rpy([0.4, 0.0, 0.4], [PI, 0.0, 0.0]);
        let end = pose_from_p_rpy([0.4, 0.0, 0.5], [PI, 0.0, 0.3]);
        for spacing in [1e-9, 1e-300, f64::MIN_POSITIVE] {
            let e = PathShape::Line { start, end }
                .resample(spacing)
                .unwrap_err();
            assert!(e.to_string().contains("MAX_PATH_SAMPLES"), "{e}");
        }
        // Exactly at the limit is fine: 0.1 m in 999_999 pieces gives 1e6 waypoints.
        let w = PathShape::Line { start, end }
            .resample(0.1 / (MAX_PATH_SAMPLES - 1) as f64 * (1.0 + 1e-9))
            .unwrap();
        assert_eq!(w.len(), MAX_PATH_SAMPLES);
        // Each piece of a polyline counts towards the same total.
        let mid = pose_from_p_rpy([0.4, 0.0, 0.45], [PI, 0.0, 0.0]);
        let vertices = vec![start, mid, end];
        let e = PathShape::Polyline { vertices }
            .resample(0.06 / MAX_PATH_SAMPLES as f64)
            .unwrap_err();
        assert!(e.to_string().contains("MAX_PATH_SAMPLES"), "{e}");
        let arc = PathShape::Arc {
            start,
            center_m: Vector3::new(0.5, 0.0, 0.4),
            axis: Vector3::z_axis(),
            angle_rad: 1e12,
        };
        assert!(
            arc.resample(0.03)
                .unwrap_err()
                .to_string()
                .contains("MAX_PATH_SAMPLES")
        );
    }

    #[test]
    fn non_finite_poses_and_spacings_are_refused() {
        let start = pose_from_p_rpy([f64::INFINITY, 0.0, 0.4], [PI, 0.0, 0.0]);
        let end = pose_from_p_rpy([0.4, 0.0, 0.5], [PI, 0.0, 0.3]);
        let e = PathShape::Line { start, end }.resample(0.03).unwrap_err();
        assert!(e.to_string().contains("not finite"), "{e}");
        let start = pose_from_p_rpy([0.4, 0.0, 0.4], [PI, 0.0, 0.0]);
        for spacing in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(PathShape::Line { start, end }.resample(spacing).is_err());
        }
    }

    #[test]
    fn line_is_resampled_at_equal_spacing_not_above_the_request() {
        let start = pose_from_p_rpy([0.4, 0.0, 0.4], [PI, 0.0, 0.0]);
        let end = pose_from_p_rpy([0.4, 0.0, 0.5], [PI, 0.0, 0.3]);
        let w = PathShape::Line { start, end }.resample(0.03).unwrap();
        assert_eq!(w.len(), 5); // 0.1 m / 0.03 m → 4 segments of 0.025 m
        let (max, min) = max_and_min_spacing(&w);
        assert!((max - 0.025).abs() < 1e-12 && (min - 0.025).abs() < 1e-12);
        assert!(w.last().unwrap().rotation.angle_to(&end.rotation) < 1e-12);
        assert!(
            w[2].rotation
                .angle_to(&start.rotation.slerp(&end.rotation, 0.5))
                < 1e-12
        );
    }

    #[test]
    fn arc_turns_position_and_orientation_about_the_axis() {
        // Tool at 0.3 m from the centre pointing at it (tool z towards the centre).
        let center = Vector3::new(0.5, 0.0, 0.3);
        let start = pose_from_p_rpy([0.5, 0.0, 0.6], [PI, 0.0, 0.0]);
        let shape = PathShape::Arc {
            start,
            center_m: center,
            axis: Vector3::x_axis(),
            angle_rad: PI / 2.0,
        };
        let w = shape.resample(0.03).unwrap();
        let arc_len = 0.3 * PI / 2.0;
        assert_eq!(w.len() - 1, (arc_len / 0.03f64).ceil() as usize);
        for pose in &w {
            let to_center = center - pose.translation.vector;
            assert!((to_center.norm() - 0.3).abs() < 1e-12);
            let tool_z = pose.rotation * Vector3::z();
            assert!(
                (tool_z - to_center.normalize()).norm() < 1e-12,
                "tool keeps pointing at the centre"
            );
        }
        let (max, _) = max_and_min_spacing(&w);
        assert!(max <= 0.03);
    }

    #[test]
    fn circle_closes_on_itself() {
        let start = pose_from_p_rpy([0.5, 0.2, 0.4], [0.0, 0.0, 0.0]);
        let shape = PathShape::Arc {
            start,
            center_m: Vector3::new(0.5, 0.0, 0.4),
            axis: Vector3::z_axis(),
            angle_rad: 2.0 * PI,
        };
        let w = shape.resample(0.03).unwrap();
        assert!((w.last().unwrap().translation.vector - start.translation.vector).norm() < 1e-12);
        assert!(max_and_min_spacing(&w).0 <= 0.03);
    }

    #[test]
    fn polyline_keeps_its_corners() {
        let a = pose_from_p_rpy([0.0, 0.0, 0.0], [0.0; 3]);
        let b = pose_from_p_rpy([0.1, 0.0, 0.0], [0.0; 3]);
        let c = pose_from_p_rpy([0.1, 0.05, 0.0], [0.0; 3]);
        let w = PathShape::Polyline {
            vertices: vec![a, b, c],
        }
        .resample(0.03)
        .unwrap();
        assert!(
            w.iter()
                .any(|p| (p.translation.vector - b.translation.vector).norm() < 1e-12)
        );
        assert_eq!(w.len(), 1 + 4 + 2);
    }

    #[test]
    fn csv_with_rpy_or_quaternion_and_errors_name_the_line() {
        let text =
            "# leader path\nx,y,z,roll,pitch,yaw\n0.4,0,0.4,3.14159,0,0\n0.4,0,0.5,3.14159,0,0\n";
        let w = parse_waypoint_csv(text, "p.csv").unwrap();
        assert_eq!(w.len(), 2);
        let text = "x,y,z,qw,qx,qy,qz\n0,0,0,1,0,0,0\n0,0,0.1,0,2,0,0\n";
        let w = parse_waypoint_csv(text, "q.csv").unwrap();
        assert!(
            (w[1].rotation.i - 1.0).abs() < 1e-12,
            "quaternion normalised"
        );
        let bad = "x,y,z,qw,qx,qy,qz\n0,0,0,1,0,0,0\n0,0,abc,1,0,0,0\n";
        let e = parse_waypoint_csv(bad, "bad.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "bad.csv:3: `abc` in column `z` is not a number"
        );
        let e = parse_waypoint_csv("x,y\n", "h.csv").unwrap_err();
        assert!(e.to_string().starts_with("h.csv:1:"));
    }

    #[test]
    fn rotation_in_place_is_refused() {
        let a = pose_from_p_rpy([0.0; 3], [0.0; 3]);
        let b = pose_from_p_rpy([0.0; 3], [0.0, 0.0, 1.0]);
        assert!(PathShape::Line { start: a, end: b }.resample(0.03).is_err());
    }
}
