//! Position-level inverse kinematics: Levenberg–Marquardt (damped least squares) on the
//! weighted pose error, with adaptive damping and joint limits enforced by projection.
//!
//! Every step is Δq = J̃ᵀ (J̃ J̃ᵀ + λ² I)⁻¹ W e with J̃ = W J (W = diag of the position and
//! orientation weights), so Δq lies in the row space of J: corrections never add null-space
//! motion to the starting point, which is what keeps the position solution of a redundant arm on
//! the same path as the velocity-level solution J⁺ẋ (see [`crate::tracker`]).
//!
//! Damping: λ² = μ ‖W e‖² + λ²_min (Levenberg–Marquardt with the error-proportional damping of
//! Sugihara 2011), μ halved after an accepted step and multiplied by 4 after a rejected one. So
//! far from the target the step is short and safe, near it the method is Gauss–Newton and
//! converges quadratically.
//!
//! Joint limits: each candidate is clamped into [lower, upper]; a joint that was clamped is
//! locked (its Jacobian column removed) until the gradient points back into the interior.

use std::sync::Arc;

use rigid_body::nalgebra::{Vector3, Vector6};
use rigid_body::{JacobianFrame, RobotModel, Workspace};

use crate::pinv::{Jacobian, JointVector, MAX_DOF, damped_solve, fixed_jacobian};
use crate::pose::{TargetPose, pose_error};

/// Settings of one position solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    /// Weight on the position error (1 per m): the weighted error is [w_p e_p; w_o e_o].
    pub weight_position: f64,
    /// Weight on the orientation error (1 per rad).
    pub weight_orientation: f64,
    /// Converged when ‖[w_p e_p; w_o e_o]‖ is below this (m or rad for unit weights).
    pub tolerance: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            weight_position: 1.0,
            weight_orientation: 1.0,
            tolerance: 1e-10,
        }
    }
}

/// Result of one position solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveReport {
    /// The best configuration found (within the joint limits), rad.
    pub q: JointVector,
    /// ‖[w_p e_p; w_o e_o]‖ at `q`.
    pub weighted_residual: f64,
    /// |p_ref − p(q)|, m.
    pub residual_position_m: f64,
    /// Angle of R_ref R(q)ᵀ, rad.
    pub residual_orientation_rad: f64,
    /// Base-aligned tool Jacobian at `q` (unweighted), as [`PositionSolver::jacobian`] gives
    /// it: the solve has it anyway, so the caller need not run kinematics at `q` again.
    pub jacobian: Jacobian,
    /// Jacobian evaluations (accepted or rejected Levenberg–Marquardt iterations).
    pub iterations: usize,
    /// `weighted_residual < tolerance`.
    pub converged: bool,
}

/// Smallest damping, so the 6 × 6 system stays positive definite at singularities.
const LAMBDA2_MIN: f64 = 1e-14;
/// Below this weighted residual a converged solve is not polished further.
const POLISHED_RESIDUAL: f64 = 1e-14;
/// μ at the start of a solve.
const MU_START: f64 = 1e-2;
/// μ bounds; beyond the upper one the solve has stalled (the target is out of reach).
const MU_MIN: f64 = 1e-8;
const MU_MAX: f64 = 1e8;

/// Position solver of one robot: its model, a kinematics workspace and the joint limits.
#[derive(Clone, Debug)]
pub struct PositionSolver {
    model: Arc<RobotModel>,
    ws: Workspace,
    dof: usize,
    lower_rad: JointVector,
    upper_rad: JointVector,
}

impl PositionSolver {
    /// Panics if the model has more than [`MAX_DOF`] joints (checked by the caller with an
    /// error message: [`crate::tracker::InverseKinematics::new`]).
    pub fn new(model: Arc<RobotModel>) -> Self {
        let dof = model.dof();
        assert!(dof <= MAX_DOF, "{dof} joints, at most {MAX_DOF} supported");
        let mut lower_rad = JointVector::zeros();
        let mut upper_rad = JointVector::zeros();
        for i in 0..dof {
            lower_rad[i] = model.lower_position_limits_rad()[i];
            upper_rad[i] = model.upper_position_limits_rad()[i];
        }
        let ws = model.workspace();
        PositionSolver {
            model,
            ws,
            dof,
            lower_rad,
            upper_rad,
        }
    }

    pub fn model(&self) -> &Arc<RobotModel> {
        &self.model
    }

    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Kinematics workspace (its results reflect the last call of this solver).
    pub fn workspace_mut(&mut self) -> &mut Workspace {
        &mut self.ws
    }

    pub fn lower_limits_rad(&self) -> &JointVector {
        &self.lower_rad
    }

    pub fn upper_limits_rad(&self) -> &JointVector {
        &self.upper_rad
    }

    /// Projects `q` into the joint limits (entries beyond the dof set to 0); returns a mask of
    /// the joints that were moved.
    pub fn clamp(&self, q: &mut JointVector) -> [bool; MAX_DOF] {
        let mut clamped = [false; MAX_DOF];
        for i in 0..MAX_DOF {
            if i >= self.dof {
                q[i] = 0.0;
            } else if q[i] < self.lower_rad[i] {
                q[i] = self.lower_rad[i];
                clamped[i] = true;
            } else if q[i] > self.upper_rad[i] {
                q[i] = self.upper_rad[i];
                clamped[i] = true;
            }
        }
        clamped
    }

    /// Pose error [p_ref − p; log(R_ref Rᵀ)] (m, rad; base frame) of the tool at `q`.
    pub fn pose_error(&mut self, q: &JointVector, target: &TargetPose) -> Vector6<f64> {
        rigid_body::forward_kinematics(&self.model, &mut self.ws, &q.as_slice()[..self.dof]);
        pose_error(
            target,
            self.ws.tool_position_in_base_m(),
            self.ws.tool_rotation_in_base(),
        )
    }

    /// Pose error at `q` (as [`Self::pose_error`]) and the Jacobian at `q` into `jacobian`
    /// (as [`Self::jacobian`]) from one kinematics pass: the Jacobian's forward kinematics
    /// leaves the tool pose in the workspace.
    fn pose_error_and_jacobian(
        &mut self,
        q: &JointVector,
        target: &TargetPose,
        jacobian: &mut Jacobian,
    ) -> Vector6<f64> {
        self.jacobian(q, jacobian);
        pose_error(
            target,
            self.ws.tool_position_in_base_m(),
            self.ws.tool_rotation_in_base(),
        )
    }

    /// Base-aligned tool Jacobian at `q` into `out` (also leaves FK at `q` in the workspace).
    pub fn jacobian(&mut self, q: &JointVector, out: &mut Jacobian) {
        let j = rigid_body::tool_jacobian(
            &self.model,
            &mut self.ws,
            &q.as_slice()[..self.dof],
            JacobianFrame::BaseAligned,
        );
        fixed_jacobian(j, out);
    }

    /// Tool origin (m) and rotation in the base frame at `q`.
    pub fn tool_pose(&mut self, q: &JointVector) -> TargetPose {
        rigid_body::forward_kinematics(&self.model, &mut self.ws, &q.as_slice()[..self.dof]);
        let pose = self.ws.tool_pose_in_base();
        TargetPose {
            position_m: pose.translation.vector,
            rotation: pose.rotation,
        }
    }

    /// Solves for the tool pose `target` from `start` (clamped into the limits first) with at
    /// most `max_iterations` iterations; returns the best configuration found.
    pub fn solve(
        &mut self,
        start: &JointVector,
        target: &TargetPose,
        settings: &SolverSettings,
        max_iterations: usize,
    ) -> SolveReport {
        let weights = Vector6::new(
            settings.weight_position,
            settings.weight_position,
            settings.weight_position,
            settings.weight_orientation,
            settings.weight_orientation,
            settings.weight_orientation,
        );
        let mut q = *start;
        self.clamp(&mut q);
        // Every evaluated configuration gets its Jacobian with its pose error (the same
        // kinematics pass; a rejected candidate wastes only the Jacobian's columns): the
        // accepted one's is then the next iteration's and, at the end, the caller's.
        let mut jacobian_at_q = Jacobian::zeros();
        let mut candidate_jacobian = Jacobian::zeros();
        let mut error = self.pose_error_and_jacobian(&q, target, &mut jacobian_at_q);
        let mut weighted = error.component_mul(&weights);
        let mut cost = weighted.norm();
        let mut locked = [false; MAX_DOF];
        let mut mu = MU_START;
        let mut iterations = 0;
        // J̃ = W J at q.
        let mut jacobian = Jacobian::zeros();
        let mut need_jacobian = true;
        // One polishing iteration after convergence: a Gauss–Newton step takes a residual
        // just under the tolerance to round-off, so the backward difference of q_des (which
        // amplifies position noise by ~4/h) is not polluted by solver tolerance.
        let mut polished = false;
        while iterations < max_iterations {
            if cost < settings.tolerance {
                if polished || cost < POLISHED_RESIDUAL {
                    break;
                }
                polished = true;
            }
            iterations += 1;
            if need_jacobian {
                jacobian = jacobian_at_q;
                for r in 0..6 {
                    let w = weights[r];
                    jacobian.row_mut(r).scale_mut(w);
                }
                self.unlock_interior_joints(&q, &jacobian, &weighted, &mut locked);
                need_jacobian = false;
            }
            let mut jw = jacobian;
            for (c, &is_locked) in locked.iter().enumerate() {
                if is_locked {
                    jw.column_mut(c).fill(0.0);
                }
            }
            let lambda2 = mu * cost * cost + LAMBDA2_MIN;
            let Some((step, _)) = damped_solve(&jw, &weighted, lambda2) else {
                mu *= 4.0;
                if mu > MU_MAX {
                    break;
                }
                continue;
            };
            let mut candidate = q + step;
            let clamped = self.clamp(&mut candidate);
            let candidate_error =
                self.pose_error_and_jacobian(&candidate, target, &mut candidate_jacobian);
            let candidate_weighted = candidate_error.component_mul(&weights);
            let candidate_cost = candidate_weighted.norm();
            if candidate_cost < cost {
                q = candidate;
                error = candidate_error;
                weighted = candidate_weighted;
                cost = candidate_cost;
                jacobian_at_q = candidate_jacobian;
                for i in 0..MAX_DOF {
                    locked[i] |= clamped[i];
                }
                mu = (mu * 0.5).max(MU_MIN);
                need_jacobian = true;
            } else {
                mu *= 4.0;
                if mu > MU_MAX {
                    break;
                }
            }
        }
        let position = Vector3::new(error[0], error[1], error[2]);
        let orientation = Vector3::new(error[3], error[4], error[5]);
        SolveReport {
            q,
            weighted_residual: cost,
            residual_position_m: position.norm(),
            residual_orientation_rad: orientation.norm(),
            jacobian: jacobian_at_q,
            iterations,
            converged: cost < settings.tolerance,
        }
    }

    /// Unlocks a locked joint when the descent direction J̃ᵀ W e moves it away from its limit.
    fn unlock_interior_joints(
        &self,
        q: &JointVector,
        weighted_jacobian: &Jacobian,
        weighted_error: &Vector6<f64>,
        locked: &mut [bool; MAX_DOF],
    ) {
        let gradient = weighted_jacobian.transpose() * weighted_error;
        for i in 0..self.dof {
            if !locked[i] {
                continue;
            }
            let at_lower = q[i] <= self.lower_rad[i];
            let at_upper = q[i] >= self.upper_rad[i];
            if (at_lower && gradient[i] > 0.0) || (at_upper && gradient[i] < 0.0) {
                locked[i] = false;
            }
        }
    }
}
