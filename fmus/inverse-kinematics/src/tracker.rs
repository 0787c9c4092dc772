//! The InverseKinematics block's logic, free of FMI: one reference sample (pose, twist,
//! acceleration) at time t → joint positions, velocities (both methods) and accelerations,
//! warm-started from the committed history.
//!
//! # Why the two velocity methods agree here (and did not in the thesis, §4.4.2)
//! For a redundant arm (Panda, 7 joints for a 6-D pose) every pose has a one-parameter family
//! of solutions. q̇ = J⁺ẋ picks the minimum-norm joint velocity: its integral curve q*(t)
//! satisfies FK(q*(t)) = x(t) and moves along the family in one particular way. A position
//! solver started from the previous solution q_{n−1} lands somewhere on the family near it; its
//! null-space drift per step is O(h²) (the curvature of the path in joint space), so the
//! numerical derivative of its q_n differs from J⁺ẋ by O(v² h) — systematically, not as noise.
//! Here the warm start is a predictor along the J⁺ẋ flow (Adams–Bashforth 3 on the committed
//! J⁺ẋ values) and the corrections are minimum-norm (row space of J, see
//! [`crate::solver`]), so q_n follows q*(t) to O(h⁴) per step and the derivative method
//! matches J⁺ẋ to its own truncation error. That method is a fourth-order backward
//! difference (the derivative at t of the polynomial through q_des at t and the last four
//! committed samples; on equal steps h it is (25q − 48q₁ + 36q₂ − 16q₃ + 3q₄)/(12h), error
//! h⁴/5·q⁽⁵⁾): the second-order one's h²/3·q''' alone is about 1.2e-6 rad/s at 0.5 m/s and
//! 1 ms steps on a sideways line, more than the whole disagreement it is meant to show.
//!
//! The thesis's 35× gap has further likely causes on the velocity side, all avoided here:
//! feeding Euler-angle (roll-pitch-yaw) rates as the angular part of ẋ where the geometric
//! Jacobian needs the angular velocity ω (they differ by the configuration-dependent matrix
//! E(rpy), ω = E ṙpy); row-order mismatch (MATLAB's `geometricJacobian` puts the angular rows
//! first, [ω; v], while ẋ is usually assembled [v; ω]); and a Jacobian of another frame or
//! reference point (body-fixed axes instead of base-aligned ones, or the velocity of a frame
//! origin other than the tool point: v_tool = v_o + ω × (p_tool − p_o)). We use the
//! base-aligned Jacobian at the tool point, rows [v; ω], with ω from the TrajectoryGenerator.

use std::sync::Arc;

use rigid_body::RobotModel;
use rigid_body::nalgebra::{Vector3, Vector6};

use crate::pinv::{DampedPinv, Jacobian, JointVector, MAX_DOF, PinvDamping};
use crate::pose::TargetPose;
use crate::solver::{PositionSolver, SolveReport, SolverSettings};

/// Which joint velocity drives `dq_des`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VelocityMethod {
    /// q̇ = J⁺ [v; ω] (eq. 4.12), exact for the reference twist; the default.
    Pinv,
    /// Backward difference of q_des (fourth order once four samples are committed).
    Derivative,
}

impl VelocityMethod {
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "pinv" => Some(VelocityMethod::Pinv),
            "derivative" => Some(VelocityMethod::Derivative),
            _ => None,
        }
    }
}

/// Where the first configuration comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitialConfiguration {
    /// Solved from the first reference pose, starting from the seed (thesis §4.1.4).
    Solve,
    /// The seed itself (clamped into the limits), whatever its pose.
    Given,
}

impl InitialConfiguration {
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "solve" => Some(InitialConfiguration::Solve),
            "given" => Some(InitialConfiguration::Given),
            _ => None,
        }
    }
}

/// All settings of the block.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSettings {
    pub solver: SolverSettings,
    /// Iteration limit of a warm-started solve (every step).
    pub max_iterations: usize,
    /// Iteration limit of a solve from the seed or an alternative (initial solve, reset).
    pub max_iterations_initial: usize,
    /// `reachable` is false when the position residual exceeds this, m.
    pub reachable_position_m: f64,
    /// ... or the orientation residual exceeds this, rad.
    pub reachable_orientation_rad: f64,
    /// Thesis §4.4.3: when a warm-started solve is not reachable, retry from the seed and a few
    /// deterministic alternatives and keep the best. Makes q_des jump; off by default.
    pub reset_on_failure: bool,
    pub velocity_method: VelocityMethod,
    pub initial: InitialConfiguration,
    /// Seed of the initial solve (or the initial configuration for `Given`), rad.
    pub q_seed: JointVector,
    pub pinv: PinvDamping,
}

impl IkSettings {
    /// Defaults of the modelDescription, with the Panda 'ready' pose as the seed.
    pub fn panda_defaults() -> Self {
        use std::f64::consts::PI;
        IkSettings {
            solver: SolverSettings::default(),
            max_iterations: 100,
            max_iterations_initial: 1000,
            reachable_position_m: 1e-6,
            reachable_orientation_rad: 1e-5,
            reset_on_failure: false,
            velocity_method: VelocityMethod::Pinv,
            initial: InitialConfiguration::Solve,
            q_seed: JointVector::from_column_slice(&[
                0.0,
                -PI / 4.0,
                0.0,
                -3.0 * PI / 4.0,
                0.0,
                PI / 2.0,
                PI / 4.0,
            ]),
            pinv: PinvDamping::default(),
        }
    }
}

/// One reference sample, base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    pub pose: TargetPose,
    /// [v (m/s); ω (rad/s)], ω the angular velocity (not Euler-angle rates).
    pub twist: Vector6<f64>,
    /// [a (m/s²); α (rad/s²)] of the tool point.
    pub acceleration: Vector6<f64>,
}

/// Everything the block outputs for one reference sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkOutputs {
    /// rad; always within the joint limits.
    pub q_des: JointVector,
    /// rad/s, by the selected method.
    pub dq_des: JointVector,
    /// rad/s²: J⁺(ẍ − J̇q̇) + (I − J⁺J) J̇ᵀ (J Jᵀ)⁻¹ ẋ, the time derivative of J⁺ẋ.
    pub ddq_des: JointVector,
    /// rad/s, backward difference of q_des: fourth order from the fifth sample of a path on,
    /// lower before (module docs).
    pub dq_des_derivative: JointVector,
    /// rad/s, J⁺ [v; ω].
    pub dq_des_pinv: JointVector,
    pub residual_position_m: f64,
    pub residual_orientation_rad: f64,
    /// det(J Jᵀ) (thesis §4.1.3), m⁶-ish mixed units.
    pub manipulability: f64,
    /// √det(J Jᵀ) (Yoshikawa).
    pub manipulability_sqrt: f64,
    pub reachable: bool,
    /// Levenberg–Marquardt iterations of this sample (all solves).
    pub iterations: usize,
    /// A reset (solve from the seed or an alternative) produced q_des.
    pub reset: bool,
}

/// A committed sample of the solution path.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Sample {
    t_s: f64,
    q: JointVector,
    dq_pinv: JointVector,
    /// The path starts (initial solve) or jumps (reset) here: neither the predictor nor the
    /// backward difference reaches past this sample.
    starts_path: bool,
}

/// Error building the block's logic.
#[derive(Clone, Debug, PartialEq)]
pub struct SetupError(pub String);

impl std::fmt::Display for SetupError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SetupError {}

/// Committed samples kept: four for the fourth-order backward difference (the Adams–Bashforth 3
/// predictor uses three).
const HISTORY: usize = 4;
/// Highest order of the backward difference (previous samples it uses).
const MAX_DIFFERENCE_ORDER: usize = HISTORY;
/// Numbers per sample in [`InverseKinematics::history_numbers`]: t, q, dq_pinv, starts_path.
const SAMPLE_NUMBERS: usize = 2 + 2 * MAX_DOF;
/// Length of [`InverseKinematics::history_numbers`].
pub const HISTORY_NUMBERS: usize = 1 + HISTORY * SAMPLE_NUMBERS;

/// The stateful inverse kinematics of one robot.
#[derive(Clone, Debug)]
pub struct InverseKinematics {
    solver: PositionSolver,
    settings: IkSettings,
    /// history[0] is the latest committed sample, history[1] the one before, ...
    history: [Sample; HISTORY],
    history_len: usize,
}

impl InverseKinematics {
    pub fn new(model: Arc<RobotModel>, settings: IkSettings) -> Result<Self, SetupError> {
        if model.dof() > MAX_DOF {
            return Err(SetupError(format!(
                "the chain of {} has {} moving joints; at most {MAX_DOF} are supported",
                model.source_name(),
                model.dof()
            )));
        }
        if !(settings.solver.weight_position > 0.0 && settings.solver.weight_orientation > 0.0) {
            return Err(SetupError(format!(
                "weight_position ({}) and weight_orientation ({}) must be > 0",
                settings.solver.weight_position, settings.solver.weight_orientation
            )));
        }
        let solver = PositionSolver::new(model);
        let empty = Sample {
            t_s: 0.0,
            q: JointVector::zeros(),
            dq_pinv: JointVector::zeros(),
            starts_path: true,
        };
        Ok(InverseKinematics {
            solver,
            settings,
            history: [empty; HISTORY],
            history_len: 0,
        })
    }

    pub fn settings(&self) -> &IkSettings {
        &self.settings
    }

    pub fn dof(&self) -> usize {
        self.solver.dof()
    }

    pub fn solver_mut(&mut self) -> &mut PositionSolver {
        &mut self.solver
    }

    /// Forgets the solution path: the next evaluation is an initial solve.
    pub fn clear_history(&mut self) {
        self.history_len = 0;
    }

    /// Number of committed samples kept (0 to 4).
    pub fn history_len(&self) -> usize {
        self.history_len
    }

    /// Latest committed (t (s), q (rad)), if any.
    pub fn last_committed(&self) -> Option<(f64, JointVector)> {
        (self.history_len > 0).then(|| (self.history[0].t_s, self.history[0].q))
    }

    /// Makes `outputs` (computed by [`Self::evaluate`] at `t_s`) part of the solution path that
    /// later evaluations warm-start from and differentiate.
    pub fn commit(&mut self, t_s: f64, outputs: &IkOutputs) {
        let starts_path = self.history_len == 0 || outputs.reset;
        self.history.copy_within(0..HISTORY - 1, 1);
        self.history[0] = Sample {
            t_s,
            q: outputs.q_des,
            dq_pinv: outputs.dq_des_pinv,
            starts_path,
        };
        self.history_len = (self.history_len + 1).min(HISTORY);
    }

    /// Committed samples on the current continuous piece of the path: back to (and
    /// including) the latest initial solve or reset.
    fn path_len(&self) -> usize {
        self.history[..self.history_len]
            .iter()
            .position(|s| s.starts_path)
            .map_or(self.history_len, |i| i + 1)
    }

    /// The history as flat numbers (for FMU state serialisation): len, then per sample
    /// t, q[7], dq_pinv[7], starts_path (0 or 1).
    pub fn history_numbers(&self) -> [f64; HISTORY_NUMBERS] {
        let mut out = [0.0; HISTORY_NUMBERS];
        out[0] = self.history_len as f64;
        for (k, s) in self.history.iter().enumerate() {
            let base = 1 + k * SAMPLE_NUMBERS;
            out[base] = s.t_s;
            out[base + 1..base + 1 + MAX_DOF].copy_from_slice(s.q.as_slice());
            out[base + 1 + MAX_DOF..base + 1 + 2 * MAX_DOF].copy_from_slice(s.dq_pinv.as_slice());
            out[base + 1 + 2 * MAX_DOF] = if s.starts_path { 1.0 } else { 0.0 };
        }
        out
    }

    /// Restores what [`Self::history_numbers`] wrote.
    pub fn set_history_numbers(&mut self, numbers: &[f64; HISTORY_NUMBERS]) {
        self.history_len = (numbers[0] as usize).min(HISTORY);
        for (k, s) in self.history.iter_mut().enumerate() {
            let base = 1 + k * SAMPLE_NUMBERS;
            s.t_s = numbers[base];
            s.q = JointVector::from_column_slice(&numbers[base + 1..base + 1 + MAX_DOF]);
            s.dq_pinv = JointVector::from_column_slice(
                &numbers[base + 1 + MAX_DOF..base + 1 + 2 * MAX_DOF],
            );
            s.starts_path = numbers[base + 1 + 2 * MAX_DOF] != 0.0;
        }
    }

    /// Solves the reference sample at `t_s` from the committed history (which it leaves
    /// unchanged, so evaluating again with other inputs at the same time is harmless).
    pub fn evaluate(&mut self, t_s: f64, reference: &Reference) -> IkOutputs {
        let settings = self.settings;
        let mut iterations = 0;
        let mut reset = false;
        let report = match self.predictor(t_s) {
            None => match settings.initial {
                InitialConfiguration::Given => {
                    let mut q = settings.q_seed;
                    self.solver.clamp(&mut q);
                    self.report_at(&q, &reference.pose)
                }
                InitialConfiguration::Solve => {
                    let (report, used_alternative) =
                        self.solve_from_alternatives(&reference.pose, None, &mut iterations);
                    reset = used_alternative;
                    report
                }
            },
            Some(predicted) => {
                let warm = self.solver.solve(
                    &predicted,
                    &reference.pose,
                    &settings.solver,
                    settings.max_iterations,
                );
                iterations += warm.iterations;
                if settings.reset_on_failure && !self.is_reachable(&warm) {
                    let (report, used_alternative) =
                        self.solve_from_alternatives(&reference.pose, Some(warm), &mut iterations);
                    reset = used_alternative;
                    report
                } else {
                    warm
                }
            }
        };
        self.outputs_at(t_s, reference, &report, iterations, reset)
    }

    fn is_reachable(&self, report: &SolveReport) -> bool {
        report.residual_position_m <= self.settings.reachable_position_m
            && report.residual_orientation_rad <= self.settings.reachable_orientation_rad
    }

    /// Residuals of a configuration that is not solved for.
    fn report_at(&mut self, q: &JointVector, target: &TargetPose) -> SolveReport {
        let s = self.settings.solver;
        self.solver.solve(q, target, &s, 0)
    }

    /// Warm start at `t_s` along the J⁺ẋ flow from the committed J⁺ẋ values of the current
    /// path piece: Adams–Bashforth 3 for equal steps (local error O(h⁴)), variable-step
    /// Adams–Bashforth 2 otherwise or with two samples, explicit Euler with one; None without
    /// history.
    fn predictor(&self, t_s: f64) -> Option<JointVector> {
        let len = self.path_len();
        if len == 0 {
            return None;
        }
        let [s1, s2, s3, _] = &self.history;
        let h = t_s - s1.t_s;
        let h2 = s1.t_s - s2.t_s;
        let h3 = s2.t_s - s3.t_s;
        let equal = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
        let mut q = if h <= 0.0 {
            s1.q
        } else if len >= 3 && equal(h, h2) && equal(h2, h3) {
            s1.q + (s1.dq_pinv * 23.0 - s2.dq_pinv * 16.0 + s3.dq_pinv * 5.0) * (h / 12.0)
        } else if len >= 2 && h2 > 0.0 {
            let r = h / h2;
            s1.q + (s1.dq_pinv * (1.0 + 0.5 * r) - s2.dq_pinv * (0.5 * r)) * h
        } else {
            s1.q + s1.dq_pinv * h
        };
        self.solver.clamp(&mut q);
        Some(q)
    }

    /// Solves from the seed and the deterministic alternatives (seed with joint 1 turned by
    /// ±π/2, the middle of the joint ranges), keeps the lowest weighted residual (`incumbent`
    /// included). Returns whether an alternative (not the incumbent) won.
    fn solve_from_alternatives(
        &mut self,
        target: &TargetPose,
        incumbent: Option<SolveReport>,
        iterations: &mut usize,
    ) -> (SolveReport, bool) {
        let settings = self.settings;
        let mut best = incumbent;
        let mut alternative_won = false;
        for k in 0..4 {
            let mut start = settings.q_seed;
            match k {
                0 => {}
                1 => start[0] += std::f64::consts::FRAC_PI_2,
                2 => start[0] -= std::f64::consts::FRAC_PI_2,
                _ => {
                    for i in 0..self.solver.dof() {
                        let (lo, hi) = (
                            self.solver.lower_limits_rad()[i],
                            self.solver.upper_limits_rad()[i],
                        );
                        start[i] = if lo.is_finite() && hi.is_finite() {
                            0.5 * (lo + hi)
                        } else {
                            0.0
                        };
                    }
                }
            }
            let report = self.solver.solve(
                &start,
                target,
                &settings.solver,
                settings.max_iterations_initial,
            );
            *iterations += report.iterations;
            if best.is_none_or(|b| report.weighted_residual < b.weighted_residual) {
                best = Some(report);
                alternative_won = incumbent.is_some() || k > 0;
            }
            if report.converged && self.is_reachable(&report) {
                break;
            }
        }
        let best = best.expect("at least one solve ran");
        (best, alternative_won)
    }

    /// Velocities, acceleration, manipulability and flags at the solved configuration.
    fn outputs_at(
        &mut self,
        t_s: f64,
        reference: &Reference,
        report: &SolveReport,
        iterations: usize,
        reset: bool,
    ) -> IkOutputs {
        let dof = self.solver.dof();
        let q = report.q;
        // One factorisation of J Jᵀ at q for the velocity, both acceleration terms and the
        // manipulability.
        let pinv = self.settings.pinv.factor(&report.jacobian);
        let manipulability = pinv.manipulability();
        let (dq_pinv, y) = pinv.apply(&reference.twist);
        let dq_derivative = if reset {
            // The path jumped: a difference across the jump is not a velocity.
            dq_pinv
        } else {
            self.backward_difference(t_s, &q).unwrap_or(dq_pinv)
        };
        let dq_des = match self.settings.velocity_method {
            VelocityMethod::Pinv => dq_pinv,
            VelocityMethod::Derivative => dq_derivative,
        };
        let ddq_des = self.acceleration(&dq_des, &pinv, &y, &reference.acceleration);
        let clean = |v: JointVector| {
            let mut v = v;
            for x in v.iter_mut().skip(dof) {
                *x = 0.0;
            }
            v
        };
        IkOutputs {
            q_des: clean(q),
            dq_des: clean(dq_des),
            ddq_des: clean(ddq_des),
            dq_des_derivative: clean(dq_derivative),
            dq_des_pinv: clean(dq_pinv),
            residual_position_m: report.residual_position_m,
            residual_orientation_rad: report.residual_orientation_rad,
            manipulability,
            manipulability_sqrt: manipulability.max(0.0).sqrt(),
            reachable: self.is_reachable(report),
            iterations,
            reset,
        }
    }

    /// dq/dt at `t_s` from q at `t_s` and up to four committed samples of the current path
    /// piece: q̇ ≈ w₀ q + Σ wᵢ qᵢ, the derivative at t₀ = `t_s` of the polynomial through
    /// (t₀, q), (t₁, q₁), …, (t_k, q_k) ([`difference_weights`], exact for any steps).
    /// Order k: error O(hᵏ), on equal steps hᵏ/(k+1)·q⁽ᵏ⁺¹⁾ (k = 4: h⁴/5·q⁽⁵⁾). k is the
    /// number of samples committed since the start or the last reset, at most four, lowered
    /// (down to 2) while the stencil's round-off amplification Σ|wᵢ| exceeds
    /// [`MAX_AMPLIFICATION`]/h₁ (h₁ = t₀ − t₁): on very uneven steps a high-order stencil
    /// amplifies the solver's round-off. None without history or at the time of the last
    /// sample.
    fn backward_difference(&self, t_s: f64, q: &JointVector) -> Option<JointVector> {
        let len = self.path_len();
        if len == 0 {
            return None;
        }
        let h1 = t_s - self.history[0].t_s;
        if h1 <= 0.0 {
            return None;
        }
        // Nodes t₀ = t_s, tᵢ = history[i − 1].t_s, strictly decreasing.
        let mut nodes = [t_s; MAX_DIFFERENCE_ORDER + 1];
        let mut order = 0;
        while order < len.min(MAX_DIFFERENCE_ORDER) && self.history[order].t_s < nodes[order] {
            nodes[order + 1] = self.history[order].t_s;
            order += 1;
        }
        let mut weights = difference_weights(&nodes, order);
        while order > 2 && weights.iter().map(|w| w.abs()).sum::<f64>() * h1 > MAX_AMPLIFICATION {
            order -= 1;
            weights = difference_weights(&nodes, order);
        }
        let mut dq = q * weights[0];
        for (sample, w) in self.history.iter().zip(&weights[1..=order]) {
            dq += sample.q * *w;
        }
        Some(dq)
    }

    /// q̈ = J⁺(ẍ − J̇q̇) + (I − J⁺J) J̇ᵀ y with y = (J Jᵀ)⁻¹ẋ: the exact time derivative of
    /// q̇ = Jᵀ y = J⁺ẋ. The first term alone is the minimum-norm acceleration; the second keeps
    /// the null-space part consistent with the velocity. J̇ (so J̇q̇ and J̇ᵀy) comes from the
    /// columns of J at q ([`jacobian_derivative`]): exact, no kinematics pass. (A central
    /// difference of J along q̇ would cost two kinematics passes and, with ε‖q̇‖∞ = 1e-6 rad,
    /// be ~1e-10 relative off by round-off.)
    fn acceleration(
        &self,
        dq: &JointVector,
        pinv: &DampedPinv<'_>,
        y: &Vector6<f64>,
        reference_acceleration: &Vector6<f64>,
    ) -> JointVector {
        let jacobian_dot = jacobian_derivative(pinv.jacobian(), dq);
        let rhs = reference_acceleration - jacobian_dot * dq;
        let (min_norm, _) = pinv.apply(&rhs);
        if dq.amax() == 0.0 {
            // J̇ = 0: no null-space term.
            return min_norm;
        }
        let jdot_t_y = jacobian_dot.transpose() * y;
        let (range_part, _) = pinv.apply(&(pinv.jacobian() * jdot_t_y));
        min_norm + (jdot_t_y - range_part)
    }
}

/// J̇ = dJ/dt along q̇ of the base-aligned tool-point Jacobian `j` (rad/s per rad/s² … the
/// Jacobian's units per s), from its columns alone, so no kinematics pass: column i of J is
/// the joint's unit twist at the tool point p (base axes), Jᵢ = [vᵢ; ωᵢ], and moves with the
/// links before it, d/dt Jᵢ = Vᵢ ×ₘ Jᵢ + [ωᵢ × ṗ; 0] with Vᵢ = Σ_{k ≤ i} Jₖ q̇ₖ (the link's
/// twist at p; ×ₘ the motion cross product, [v; ω] ×ₘ [v'; ω'] = [ω × v' + v × ω'; ω × ω'])
/// and ṗ = J q̇'s linear part (the reference point moves with the tool). J̇ q̇ is then the
/// tool's classical acceleration at q̈ = 0, rigid-body's `jacobian_derivative_times_qd`
/// (`BaseAligned`) to rounding.
pub(crate) fn jacobian_derivative(j: &Jacobian, dq: &JointVector) -> Jacobian {
    let lin = |c: usize| Vector3::new(j[(0, c)], j[(1, c)], j[(2, c)]);
    let ang = |c: usize| Vector3::new(j[(3, c)], j[(4, c)], j[(5, c)]);
    let tool_velocity = (j * dq).fixed_rows::<3>(0).into_owned();
    let mut twist_lin = Vector3::zeros();
    let mut twist_ang = Vector3::zeros();
    let mut out = Jacobian::zeros();
    for c in 0..MAX_DOF {
        let (v, w) = (lin(c), ang(c));
        twist_lin += v * dq[c];
        twist_ang += w * dq[c];
        let d_lin = twist_ang.cross(&v) + twist_lin.cross(&w) + w.cross(&tool_velocity);
        let d_ang = twist_ang.cross(&w);
        for r in 0..3 {
            out[(r, c)] = d_lin[r];
            out[(r + 3, c)] = d_ang[r];
        }
    }
    out
}

/// Largest round-off amplification Σ|wᵢ|·h₁ a backward-difference stencil may have above
/// second order: equal steps give 4 (k = 2) to 10.7 (k = 4); older steps a tenth of the latest
/// would give 1764 at k = 4.
pub const MAX_AMPLIFICATION: f64 = 100.0;

/// Weights w₀ … w_k of the derivative at `nodes[0]` of the polynomial through the values at
/// `nodes[0..=order]` (distinct times, s): w₀ = Σⱼ 1/(t₀ − tⱼ),
/// wᵢ = Πⱼ≠₀,ᵢ (t₀ − tⱼ) / Πⱼ≠ᵢ (tᵢ − tⱼ). On equal steps h, order 4: (25, −48, 36, −16, 3)/12h.
pub fn difference_weights(
    nodes: &[f64; MAX_DIFFERENCE_ORDER + 1],
    order: usize,
) -> [f64; MAX_DIFFERENCE_ORDER + 1] {
    let t0 = nodes[0];
    let mut weights = [0.0; MAX_DIFFERENCE_ORDER + 1];
    weights[0] = (1..=order).map(|j| 1.0 / (t0 - nodes[j])).sum();
    for i in 1..=order {
        let mut w = 1.0;
        for j in 0..=order {
            if j != i {
                w /= nodes[i] - nodes[j];
                if j != 0 {
                    w *= t0 - nodes[j];
                }
            }
        }
        weights[i] = w;
    }
    weights
}

#[cfg(test)]
mod tests {
    use super::*;

    /// J̇ from the Jacobian's columns: J̇q̇ is rigid-body's to rounding, and J̇ is the central
    /// difference of J along q̇ to its truncation and round-off, on a Panda with a tool offset.
    #[test]
    fn jacobian_derivative_matches_rigid_body_and_a_central_difference() {
        let robots = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots");
        let options = rigid_body::ModelOptions {
            tool_offset_in_flange: rigid_body::nalgebra::Isometry3::new(
                Vector3::new(0.02, -0.01, 0.1),
                Vector3::new(0.0, -1.2, 0.4),
            ),
            ..Default::default()
        };
        let model = Arc::new(RobotModel::shipped("panda", &robots, &options).unwrap());
        let mut solver = PositionSolver::new(Arc::clone(&model));
        for k in 0..20 {
            let s = k as f64;
            let q = JointVector::from_fn(|i, _| 1.3 * (0.7 * s + 1.1 * i as f64).sin());
            let dq = JointVector::from_fn(|i, _| 2.0 * (0.3 * s - 0.9 * i as f64).cos());
            let mut j = Jacobian::zeros();
            solver.jacobian(&q, &mut j);
            let jdot = jacobian_derivative(&j, &dq);
            let mut expected = [0.0; 6];
            rigid_body::jacobian_derivative_times_qd(
                &model,
                solver.workspace_mut(),
                q.as_slice(),
                dq.as_slice(),
                rigid_body::JacobianFrame::BaseAligned,
                &mut expected,
            );
            let expected = Vector6::from_column_slice(&expected);
            let jdot_qdot = jdot * dq;
            assert!(
                (jdot_qdot - expected).amax() <= 1e-14 * expected.amax(),
                "{k}: {jdot_qdot} vs {expected}"
            );
            let eps = 1e-5;
            let (mut plus, mut minus) = (Jacobian::zeros(), Jacobian::zeros());
            solver.jacobian(&(q + dq * eps), &mut plus);
            solver.jacobian(&(q - dq * eps), &mut minus);
            let difference = (plus - minus) / (2.0 * eps);
            assert!(
                (jdot - difference).amax() <= 1e-8 * jdot.amax(),
                "{k}: {}",
                (jdot - difference).amax()
            );
        }
    }

    #[test]
    fn difference_weights_are_the_backward_difference_formulas() {
        let h = 1e-3;
        let nodes = [1.0, 1.0 - h, 1.0 - 2.0 * h, 1.0 - 3.0 * h, 1.0 - 4.0 * h];
        let expected: [&[f64]; 4] = [
            &[1.0, -1.0],
            &[1.5, -2.0, 0.5],
            &[11.0 / 6.0, -3.0, 1.5, -1.0 / 3.0],
            &[25.0 / 12.0, -4.0, 3.0, -4.0 / 3.0, 0.25],
        ];
        for (k, want) in expected.iter().enumerate() {
            let w = difference_weights(&nodes, k + 1);
            for (i, x) in want.iter().enumerate() {
                assert!(
                    (w[i] * h - x).abs() < 1e-9,
                    "order {}: w{i} = {}",
                    k + 1,
                    w[i] * h
                );
            }
        }
    }

    #[test]
    fn uneven_steps_differentiate_a_quartic_exactly() {
        let f = |t: f64| 0.3 + t - 2.0 * t * t + 0.5 * t.powi(3) - 0.25 * t.powi(4);
        let df = |t: f64| 1.0 - 4.0 * t + 1.5 * t * t - t.powi(3);
        let nodes = [0.9, 0.8993, 0.8977, 0.897, 0.8952];
        let w = difference_weights(&nodes, 4);
        let estimate: f64 = (0..5).map(|i| w[i] * f(nodes[i])).sum();
        assert!(
            (estimate - df(0.9)).abs() < 1e-8,
            "{estimate} vs {}",
            df(0.9)
        );
    }
}
