//! Spatial (6-D) algebra in the base frame, after Featherstone, "Rigid Body Dynamics
//! Algorithms" (2008), in Pinocchio's [linear; angular] order.
//!
//! Every vector here is expressed in base-frame axes and taken at the base-frame origin, so
//! quantities of different bodies add without any coordinate transform: that is why the
//! algorithms work in the base frame (Pinocchio's "WORLD" convention).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Spatial motion (twist or spatial acceleration) at the base origin: `lin` in m/s (or m/s²),
/// `ang` in rad/s (or rad/s²), base axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    pub lin: Vector3<f64>,
    pub ang: Vector3<f64>,
}

/// Spatial force (wrench) at the base origin: `lin` force in N, `ang` moment in N m, base axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    pub lin: Vector3<f64>,
    pub ang: Vector3<f64>,
}

impl Motion {
    pub const ZERO: Motion = Motion {
        lin: Vector3::new(0.0, 0.0, 0.0),
        ang: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline(always)]
    pub fn new(lin: Vector3<f64>, ang: Vector3<f64>) -> Self {
        Self { lin, ang }
    }

    #[inline(always)]
    pub fn scaled(&self, k: f64) -> Motion {
        Motion::new(self.lin * k, self.ang * k)
    }

    #[inline(always)]
    pub fn add(&self, o: &Motion) -> Motion {
        Motion::new(self.lin + o.lin, self.ang + o.ang)
    }

    /// Motion cross product `self × m` (derivative of `m` moving with velocity `self`).
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion::new(
            self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            self.ang.cross(&m.ang),
        )
    }

    /// Force cross product `self ×* f`.
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            lin: self.ang.cross(&f.lin),
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
        }
    }

    /// Power pairing `self · f` (W per unit rate).
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }

    pub fn to_vector6(self) -> Vector6<f64> {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }
}

impl Force {
    pub const ZERO: Force = Force {
        lin: Vector3::new(0.0, 0.0, 0.0),
        ang: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline(always)]
    pub fn add(&self, o: &Force) -> Force {
        Force {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }

    #[inline(always)]
    pub fn scaled(&self, k: f64) -> Force {
        Force {
            lin: self.lin * k,
            ang: self.ang * k,
        }
    }

    pub fn to_vector6(self) -> Vector6<f64> {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }
}

/// Skew-symmetric matrix `[v]` with `[v] w = v × w`.
#[inline(always)]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rigid-body spatial inertia about the base origin in base axes: mass `mass_kg`, first moment
/// `first_moment_kg_m = m c` (c: centre of mass in the base frame) and rotational inertia
/// `inertia_about_origin_kg_m2` = I_c − m \[c\]². Bodies add by adding the three fields.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RigidInertia {
    pub mass_kg: f64,
    pub first_moment_kg_m: Vector3<f64>,
    pub inertia_about_origin_kg_m2: Matrix3<f64>,
}

impl RigidInertia {
    pub const ZERO: RigidInertia = RigidInertia {
        mass_kg: 0.0,
        first_moment_kg_m: Vector3::new(0.0, 0.0, 0.0),
        inertia_about_origin_kg_m2: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// A body given in its own frame (mass, centre of mass, inertia about the centre of mass),
    /// whose frame has rotation `r` and origin `p` in the base frame.
    #[inline(always)]
    pub fn from_body(
        mass_kg: f64,
        com_in_body_m: &Vector3<f64>,
        inertia_about_com_in_body_kg_m2: &Matrix3<f64>,
        r: &Matrix3<f64>,
        p: &Vector3<f64>,
    ) -> Self {
        let c = r * com_in_body_m + p;
        let i_c = r * inertia_about_com_in_body_kg_m2 * r.transpose();
        let i_o = i_c + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * mass_kg;
        Self {
            mass_kg,
            first_moment_kg_m: c * mass_kg,
            inertia_about_origin_kg_m2: i_o,
        }
    }

    #[inline(always)]
    pub fn add_assign(&mut self, o: &RigidInertia) {
        self.mass_kg += o.mass_kg;
        self.first_moment_kg_m += o.first_moment_kg_m;
        self.inertia_about_origin_kg_m2 += o.inertia_about_origin_kg_m2;
    }

    /// Momentum `I v`.
    #[inline(always)]
    pub fn apply(&self, v: &Motion) -> Force {
        let h = &self.first_moment_kg_m;
        Force {
            lin: v.lin * self.mass_kg - h.cross(&v.ang),
            ang: self.inertia_about_origin_kg_m2 * v.ang + h.cross(&v.lin),
        }
    }

    /// The same inertia as a symmetric block matrix (for articulated-body inertias).
    #[inline(always)]
    pub fn to_symmetric(&self) -> SymmetricSpatialInertia {
        SymmetricSpatialInertia {
            lin_lin: Matrix3::identity() * self.mass_kg,
            lin_ang: -skew(&self.first_moment_kg_m),
            ang_ang: self.inertia_about_origin_kg_m2,
        }
    }

    /// Dense 6×6 form in [linear; angular] order.
    pub fn to_matrix6(&self) -> Matrix6<f64> {
        self.to_symmetric().to_matrix6()
    }
}

/// General symmetric 6×6 spatial inertia (articulated-body inertia) as 3×3 blocks:
/// force = `lin_lin` v + `lin_ang` ω, moment = `lin_angᵀ` v + `ang_ang` ω.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SymmetricSpatialInertia {
    pub lin_lin: Matrix3<f64>,
    pub lin_ang: Matrix3<f64>,
    pub ang_ang: Matrix3<f64>,
}

impl SymmetricSpatialInertia {
    #[inline(always)]
    pub fn apply(&self, v: &Motion) -> Force {
        Force {
            lin: self.lin_lin * v.lin + self.lin_ang * v.ang,
            ang: self.lin_ang.tr_mul(&v.lin) + self.ang_ang * v.ang,
        }
    }

    #[inline(always)]
    pub fn add_assign(&mut self, o: &SymmetricSpatialInertia) {
        self.lin_lin += o.lin_lin;
        self.lin_ang += o.lin_ang;
        self.ang_ang += o.ang_ang;
    }

    /// `self −= u uᵀ / d` for a force-like column `u`.
    #[inline(always)]
    pub fn sub_rank_one(&mut self, u: &Force, inv_d: f64) {
        let ul = u.lin * inv_d;
        let ua = u.ang * inv_d;
        self.lin_lin -= ul * u.lin.transpose();
        self.lin_ang -= ul * u.ang.transpose();
        self.ang_ang -= ua * u.ang.transpose();
    }

    pub fn to_matrix6(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.lin_lin);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&self.lin_ang);
        m.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&self.lin_ang.transpose());
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.ang_ang);
        m
    }
}

/// 6×6 matrix of `m ×` (motion cross product with `m`).
pub fn motion_cross_matrix(m: &Motion) -> Matrix6<f64> {
    let mut x = Matrix6::zeros();
    let w = skew(&m.ang);
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    x.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&m.lin));
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    x
}

/// 6×6 matrix of `m ×*` (force cross product with `m`) = −(m×)ᵀ.
pub fn force_cross_matrix(m: &Motion) -> Matrix6<f64> {
    -motion_cross_matrix(m).transpose()
}

/// 6×6 matrix of `v ↦ v ×* f` (Featherstone's "×̄*" of Echeandia & Wensing 2021).
pub fn force_cross_bar_matrix(f: &Force) -> Matrix6<f64> {
    let mut x = Matrix6::zeros();
    let sf = skew(&f.lin);
    x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sf));
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-sf));
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-skew(&f.ang)));
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_matrices_match_the_vector_operations() {
        let a = Motion::new(Vector3::new(0.3, -1.0, 2.0), Vector3::new(-0.7, 0.2, 0.5));
        let b = Motion::new(Vector3::new(1.1, 0.4, -0.3), Vector3::new(0.9, -0.6, 0.8));
        let f = Force {
            lin: Vector3::new(2.0, -3.0, 0.5),
            ang: Vector3::new(-1.0, 0.25, 4.0),
        };
        let d1 = motion_cross_matrix(&a) * b.to_vector6() - a.cross_motion(&b).to_vector6();
        let d2 = force_cross_matrix(&a) * f.to_vector6() - a.cross_force(&f).to_vector6();
        let d3 = force_cross_bar_matrix(&f) * a.to_vector6() - a.cross_force(&f).to_vector6();
        assert!(d1.norm() < 1e-14 && d2.norm() < 1e-14 && d3.norm() < 1e-14);
    }

    #[test]
    fn rigid_inertia_apply_equals_dense_form() {
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.5, 1.2).into_inner();
        let i = RigidInertia::from_body(
            2.5,
            &Vector3::new(0.1, -0.2, 0.05),
            &Matrix3::new(0.02, 0.001, 0.0, 0.001, 0.03, -0.002, 0.0, -0.002, 0.04),
            &r,
            &Vector3::new(0.4, 0.1, -0.3),
        );
        let v = Motion::new(Vector3::new(0.3, -1.0, 2.0), Vector3::new(-0.7, 0.2, 0.5));
        let d = i.to_matrix6() * v.to_vector6() - i.apply(&v).to_vector6();
        assert!(d.norm() < 1e-14);
        assert!((i.to_matrix6() - i.to_matrix6().transpose()).norm() < 1e-15);
    }
}
