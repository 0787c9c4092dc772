//! Damped least-squares solves with a 6 × 7 Jacobian, fixed-size so nothing allocates: every
//! solve is J̃ᵀ (J̃ J̃ᵀ + λ² I₆)⁻¹ r with a 6 × 6 Cholesky factorisation. Robots with fewer than
//! 7 joints leave the unused columns zero; they then get zero joint entries.

use rigid_body::nalgebra::{Cholesky, DMatrix, Matrix6, SMatrix, SVector, U6, Vector6};

/// Largest number of moving joints a chain may have (docs/interfaces.md).
pub const MAX_DOF: usize = rigid_body::MAX_JOINTS;

/// Geometric Jacobian, rows [linear (m/s); angular (rad/s)] per rad/s, base-aligned axes at the
/// tool point; columns beyond the robot's dof are zero.
pub type Jacobian = SMatrix<f64, 6, MAX_DOF>;
/// Joint-space vector (rad, rad/s or rad/s²), entries beyond the robot's dof are zero.
pub type JointVector = SVector<f64, MAX_DOF>;

/// Copies a 6 × dof rigid-body Jacobian into the fixed-size form.
pub fn fixed_jacobian(j: &DMatrix<f64>, out: &mut Jacobian) {
    out.fill(0.0);
    for c in 0..j.ncols().min(MAX_DOF) {
        for r in 0..6 {
            out[(r, c)] = j[(r, c)];
        }
    }
}

/// Δq = J̃ᵀ (J̃ J̃ᵀ + λ² I)⁻¹ r, the minimiser of ‖r − J̃ Δq‖² + λ²‖Δq‖², which lies in the row
/// space of J̃ (no null-space component: the minimum-norm correction). Also returns the 6-vector
/// y = (J̃ J̃ᵀ + λ² I)⁻¹ r. None when the 6 × 6 system is not positive definite (λ = 0 at a
/// singularity).
pub fn damped_solve(
    j: &Jacobian,
    r: &Vector6<f64>,
    lambda2: f64,
) -> Option<(JointVector, Vector6<f64>)> {
    damped_solve_with(j, &(j * j.transpose()), r, lambda2)
}

/// [`damped_solve`] with J Jᵀ already computed (`jjt`).
fn damped_solve_with(
    j: &Jacobian,
    jjt: &Matrix6<f64>,
    r: &Vector6<f64>,
    lambda2: f64,
) -> Option<(JointVector, Vector6<f64>)> {
    let a = jjt + Matrix6::identity() * lambda2;
    let y = a.cholesky()?.solve(r);
    Some((j.transpose() * y, y))
}

/// Singularity-robust pseudo-inverse settings: damping grows smoothly from 0 as the smallest
/// singular value σ_min of J falls below `singular_threshold` (Chiaverini / Maciejewski):
/// λ² = λ_max² (1 − (σ_min / ε)²) for σ_min < ε, else 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinvDamping {
    /// ε, in the Jacobian's units (m per rad for the linear rows).
    pub singular_threshold: f64,
    /// λ_max.
    pub max_damping: f64,
}

impl Default for PinvDamping {
    fn default() -> Self {
        PinvDamping {
            singular_threshold: 1e-3,
            max_damping: 1e-2,
        }
    }
}

impl PinvDamping {
    /// λ² for J (from the eigenvalues σ² of J Jᵀ; fixed-size, no allocation).
    pub fn lambda2(&self, j: &Jacobian) -> f64 {
        self.lambda2_of(&(j * j.transpose()))
    }

    /// λ² from `jjt` = J Jᵀ. Away from singularities (the usual case) a Cholesky factorisation
    /// of J Jᵀ − ε² I succeeds, which says σ²_min > ε² and λ² = 0, for a fraction of the cost
    /// of the eigenvalues; only when it fails is σ²_min computed.
    fn lambda2_of(&self, jjt: &Matrix6<f64>) -> f64 {
        let eps2 = self.singular_threshold * self.singular_threshold;
        if (jjt - Matrix6::identity() * eps2).cholesky().is_some() {
            return 0.0;
        }
        let sigma2_min = jjt.symmetric_eigenvalues().min().max(0.0);
        if sigma2_min >= eps2 {
            0.0
        } else {
            self.max_damping * self.max_damping * (1.0 - sigma2_min / eps2)
        }
    }

    /// (J⁺ x, y) with J⁺ = Jᵀ(J Jᵀ + λ² I)⁻¹ and y = (J Jᵀ + λ² I)⁻¹ x. Falls back to λ_max when
    /// the factorisation fails. For several right-hand sides with one J use [`Self::factor`].
    pub fn apply(&self, j: &Jacobian, x: &Vector6<f64>) -> (JointVector, Vector6<f64>) {
        self.factor(j).apply(x)
    }

    /// J⁺ of `j`, factorised once: λ² and the Cholesky factor of J Jᵀ + λ² I (with the λ_max
    /// fallback of [`Self::apply`]), so each [`DampedPinv::apply`] is only the two triangular
    /// solves and Jᵀ y, with results identical to [`Self::apply`].
    pub fn factor<'j>(&self, j: &'j Jacobian) -> DampedPinv<'j> {
        let jjt = j * j.transpose();
        let lambda2 = self.lambda2_of(&jjt);
        let mut undamped = lambda2 == 0.0;
        let cholesky = (jjt + Matrix6::identity() * lambda2)
            .cholesky()
            .or_else(|| {
                undamped = false;
                let fallback = (self.max_damping * self.max_damping).max(1e-12);
                (jjt + Matrix6::identity() * fallback).cholesky()
            });
        // With λ² = 0 the factor is that of J Jᵀ itself: det(J Jᵀ) = (Π Lᵢᵢ)² for free.
        let manipulability = match &cholesky {
            Some(l) if undamped => l.determinant(),
            _ => jjt.determinant(),
        };
        DampedPinv {
            j,
            cholesky,
            manipulability,
        }
    }
}

/// The damped pseudo-inverse of one Jacobian, factorised ([`PinvDamping::factor`]).
#[derive(Clone, Debug)]
pub struct DampedPinv<'j> {
    j: &'j Jacobian,
    /// Of J Jᵀ + λ² I; None when even the fallback damping failed (J not finite).
    cholesky: Option<Cholesky<f64, U6>>,
    manipulability: f64,
}

impl DampedPinv<'_> {
    /// (J⁺ x, y) with y = (J Jᵀ + λ² I)⁻¹ x; zeros when the factorisation failed.
    pub fn apply(&self, x: &Vector6<f64>) -> (JointVector, Vector6<f64>) {
        match &self.cholesky {
            Some(l) => {
                let y = l.solve(x);
                (self.j.transpose() * y, y)
            }
            None => (JointVector::zeros(), Vector6::zeros()),
        }
    }

    /// The factorised J.
    pub fn jacobian(&self) -> &Jacobian {
        self.j
    }

    /// det(J Jᵀ) (thesis §4.1.3): from the Cholesky factor when J⁺ is undamped (λ² = 0, away
    /// from singularities), else from an LU factorisation of J Jᵀ. Agrees with
    /// [`rigid_body::manipulability`] to rounding (a different factorisation of the same matrix).
    pub fn manipulability(&self) -> f64 {
        self.manipulability
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undamped_solve_is_the_minimum_norm_solution() {
        let j = Jacobian::from_fn(|r, c| (((r * 7 + c) as f64).powi(2) * 0.37).sin());
        let x = Vector6::new(0.1, -0.2, 0.3, 0.05, 0.0, -0.4);
        let (dq, _) = damped_solve(&j, &x, 0.0).unwrap();
        assert!((j * dq - x).norm() < 1e-12);
        // Minimum norm: orthogonal to the null space, i.e. dq = Jᵀ y for some y.
        let svd = j.transpose().svd(true, false);
        let u = svd.u.unwrap();
        let projected = u * (u.transpose() * dq);
        assert!((projected - dq).norm() < 1e-12);
    }

    #[test]
    fn damping_switches_on_only_near_singularities() {
        let d = PinvDamping::default();
        let mut j = Jacobian::zeros();
        for i in 0..6 {
            j[(i, i)] = 1.0;
        }
        assert_eq!(d.lambda2(&j), 0.0);
        j[(5, 5)] = 0.0;
        assert!((d.lambda2(&j) - 1e-4).abs() < 1e-12);
    }

    /// The Cholesky shortcut gives what the eigenvalues give, on both sides of ε and at it.
    #[test]
    fn lambda2_matches_the_eigenvalue_formula_across_the_threshold() {
        let d = PinvDamping::default();
        let by_eigenvalues = |j: &Jacobian| {
            let sigma2_min = (j * j.transpose()).symmetric_eigenvalues().min().max(0.0);
            let eps2 = d.singular_threshold * d.singular_threshold;
            if sigma2_min >= eps2 {
                0.0
            } else {
                d.max_damping * d.max_damping * (1.0 - sigma2_min / eps2)
            }
        };
        let base = Jacobian::from_fn(|r, c| (((r * 7 + c) as f64).powi(2) * 0.37).sin());
        // Scale the smallest singular direction of J through ε: σ_min from 10 ε down to 0.
        let svd = base.svd(true, true);
        let (u, v_t) = (svd.u.unwrap(), svd.v_t.unwrap());
        for k in 0..=40 {
            let mut sigma = svd.singular_values;
            let smallest = sigma.imin();
            sigma[smallest] = d.singular_threshold * 10.0 * (1.0 - k as f64 / 40.0);
            let j: Jacobian = u * Matrix6::from_diagonal(&sigma) * v_t;
            let (fast, slow) = (d.lambda2(&j), by_eigenvalues(&j));
            // λ² ≤ λ_max² = 1e-4: agree within rounding of the eigenvalue solver at that scale.
            assert!(
                (fast - slow).abs() <= 1e-12 * 1e-4 + 1e-18,
                "k {k}: {fast} vs {slow}"
            );
        }
    }
}
