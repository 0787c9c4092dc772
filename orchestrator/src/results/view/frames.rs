//! The arms at each displayed frame: forward kinematics of the recorded joint angles, done here
//! once so the page only draws. Each robot's points per frame, world frame (m): its base origin,
//! every joint frame origin, the flange origin and the tool origin, then the tool orientation.

use super::input::ViewRobot;
use super::table::Table;
use rigid_body::nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use rigid_body::{ChainSpec, RobotModel, RobotSpec};

/// Displayed frames per second of simulated time.
pub const FRAMES_PER_SIMULATED_SECOND: f64 = 60.0;

/// Most frames one view holds (5 min of simulated time at 60 frames/s); a longer run is shown
/// at a lower frame rate.
pub const MAX_VIEW_FRAMES: usize = 18_000;

/// The shipped robots' descriptions, embedded so a view needs neither the FMUs nor the repo.
pub(super) const SHIPPED_URDFS: [(&str, &str); 3] = [
    ("panda", include_str!("../../../../robots/panda.urdf")),
    (
        "kinova_gen3",
        include_str!("../../../../robots/kinova_gen3.urdf"),
    ),
    ("ur10", include_str!("../../../../robots/ur10.urdf")),
];

/// The model of one robot as its plant's parameters describe it.
pub fn robot_model(robot: &ViewRobot) -> Result<RobotModel, String> {
    let spec = RobotSpec {
        robot: robot.robot.clone(),
        urdf_path: robot.urdf_path.clone(),
        base_link: robot.base_link.clone(),
        tip_link: robot.tip_link.clone(),
        base_p_world_m: robot.base_p_world_m,
        base_rpy_world_rad: robot.base_rpy_world_rad,
        tool_p_flange_m: robot.tool_p_flange_m,
        tool_rpy_flange_rad: robot.tool_rpy_flange_rad,
        ..RobotSpec::default()
    };
    let name = &robot.component;
    let options = spec
        .model_options()
        .map_err(|e| format!("component {name}: {e}"))?;
    let model = if spec.urdf_path.is_empty() {
        let shipped = rigid_body::shipped_robot(&spec.robot)
            .ok_or_else(|| format!("component {name}: unknown robot \"{}\"", spec.robot))?;
        let text = SHIPPED_URDFS
            .iter()
            .find(|(n, _)| *n == shipped.name)
            .map(|(_, t)| *t)
            .ok_or_else(|| format!("component {name}: no description of \"{}\"", spec.robot))?;
        RobotModel::from_urdf_str(text, shipped.file_name, &shipped.chain(), &options)
    } else {
        RobotModel::from_urdf_file(
            std::path::Path::new(&spec.urdf_path),
            &ChainSpec::new(&spec.base_link, &spec.tip_link),
            &options,
        )
    };
    model.map_err(|e| format!("component {name}: {e}"))
}

/// The displayed frames: their times (s) and, for each, the nearest recorded row.
pub struct FrameTimes {
    pub times_s: Vec<f64>,
    pub rows: Vec<usize>,
}

/// Frames every 1/60 s of simulated time from the first row to the last (fewer when the run is
/// longer than [`MAX_VIEW_FRAMES`] allows), each shown at the nearest recorded row.
pub fn frame_times(row_times_s: &[f64]) -> FrameTimes {
    let (Some(&t0), Some(&t1)) = (row_times_s.first(), row_times_s.last()) else {
        return FrameTimes {
            times_s: Vec::new(),
            rows: Vec::new(),
        };
    };
    let span = (t1 - t0).max(0.0);
    let wanted = (span * FRAMES_PER_SIMULATED_SECOND).floor() as usize + 1;
    let count = wanted.clamp(1, MAX_VIEW_FRAMES);
    let mut times_s = Vec::with_capacity(count + 1);
    let mut rows = Vec::with_capacity(count + 1);
    let mut row = 0;
    for k in 0..count {
        let t = if count == 1 {
            t0
        } else {
            t0 + span * k as f64 / (count - 1) as f64
        };
        while row + 1 < row_times_s.len()
            && (row_times_s[row + 1] - t).abs() <= (row_times_s[row] - t).abs()
        {
            row += 1;
        }
        times_s.push(row_times_s[row]);
        rows.push(row);
    }
    FrameTimes { times_s, rows }
}

/// One robot's drawn points at every frame.
pub struct RobotFrames {
    /// Points per frame: base, `dof` joint frames, flange, tool.
    pub points_per_frame: usize,
    /// Index among the points of the elbow (joint 4, or the middle joint) and the wrist (the
    /// last-but-one joint): the points the headless test finds in the screenshot.
    pub elbow_point: usize,
    pub wrist_point: usize,
    /// Per frame: the points' world positions (m, x y z each), then the tool orientation in the
    /// world (unit quaternion x y z w, three.js order).
    pub data: Vec<f32>,
    /// Per frame: the orientation in the world of the base frame and of each joint frame
    /// (`dof + 1` unit quaternions x y z w): the frames the link meshes move with.
    pub rotations: Vec<f32>,
}

/// Forward kinematics of the recorded `q[i]` at every frame.
pub fn robot_frames(
    robot: &ViewRobot,
    model: &RobotModel,
    table: &Table,
    frames: &FrameTimes,
) -> Result<RobotFrames, String> {
    let dof = model.dof();
    let prefix = format!("{}.q", robot.component);
    let q_columns = table.vector(&prefix, dof).ok_or_else(|| {
        format!(
            "results.csv has not all of {prefix}[1]..{prefix}[{dof}] (record them: --signals '{prefix}[*]')"
        )
    })?;
    let base: Isometry3<f64> = model.options().base_pose_in_world;
    let points_per_frame = dof + 3;
    let mut data = Vec::with_capacity(frames.rows.len() * (points_per_frame * 3 + 4));
    let mut rotations = Vec::with_capacity(frames.rows.len() * (dof + 1) * 4);
    let quaternion = |rotations: &mut Vec<f32>, r: &UnitQuaternion<f64>| {
        rotations.extend([r.i as f32, r.j as f32, r.k as f32, r.w as f32]);
    };
    let mut ws = model.workspace();
    let mut q = vec![0.0; dof];
    let push = |data: &mut Vec<f32>, p: Vector3<f64>| {
        data.extend([p.x as f32, p.y as f32, p.z as f32]);
    };
    for &row in &frames.rows {
        for (qi, column) in q.iter_mut().zip(&q_columns) {
            *qi = column[row];
        }
        if q.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "{prefix}[*] is not a number at t = {} s",
                table.times_s[row]
            ));
        }
        rigid_body::forward_kinematics(model, &mut ws, &q);
        push(&mut data, base.translation.vector);
        quaternion(&mut rotations, &base.rotation);
        for j in 0..dof {
            // A point (rotated and translated), not a free vector.
            let link = ws.link_pose_in_base(j);
            let p = Point3::from(link.translation.vector);
            push(&mut data, (base * p).coords);
            quaternion(&mut rotations, &(base.rotation * link.rotation));
        }
        push(&mut data, ws.flange_pose_in_world(model).translation.vector);
        let tool = ws.tool_pose_in_world(model);
        push(&mut data, tool.translation.vector);
        let r = tool.rotation;
        data.extend([r.i as f32, r.j as f32, r.k as f32, r.w as f32]);
    }
    let elbow_joint = if dof >= 4 { 3 } else { dof / 2 };
    Ok(RobotFrames {
        points_per_frame,
        elbow_point: 1 + elbow_joint,
        wrist_point: 1 + dof.saturating_sub(2),
        data,
        rotations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_follow_the_rows_at_60_per_second() {
        let rows: Vec<f64> = (0..=1000).map(|k| k as f64 * 1e-3).collect();
        let f = frame_times(&rows);
        // 1 s at 60 frames/s: 61 frames, the first and last rows included.
        assert_eq!(f.times_s.len(), 61);
        assert_eq!(f.rows[0], 0);
        assert_eq!(*f.rows.last().unwrap(), 1000);
        // The frame at 0.5 s is the row at 0.5 s (rows every 1 ms, so within half a row).
        assert!((f.times_s[30] - 0.5).abs() <= 0.5e-3);
    }

    #[test]
    fn long_runs_are_bounded() {
        let rows: Vec<f64> = (0..=100_000).map(|k| k as f64 * 0.01).collect();
        assert_eq!(frame_times(&rows).times_s.len(), MAX_VIEW_FRAMES);
        assert!(frame_times(&[]).times_s.is_empty());
    }
}
