//! Manipulability measures of a Jacobian.

use nalgebra::{DMatrix, Matrix6};

/// det(J Jᵀ), the measure the thesis uses (§4.1.3). `j` is 6 × n (any n); with n < 6 the
/// result is 0. Allocation-free for 6-row Jacobians.
pub fn manipulability(j: &DMatrix<f64>) -> f64 {
    if j.nrows() == 6 {
        let mut jjt = Matrix6::<f64>::zeros();
        for c in 0..j.ncols() {
            let col = j.fixed_view::<6, 1>(0, c);
            jjt += col * col.transpose();
        }
        jjt.determinant()
    } else {
        (j * j.transpose()).determinant()
    }
}

/// Yoshikawa's manipulability √det(J Jᵀ) (0 where the determinant rounds below zero).
pub fn manipulability_sqrt(j: &DMatrix<f64>) -> f64 {
    manipulability(j).max(0.0).sqrt()
}
