//! Spot values measured with Pinocchio 4.1.0 on the same URDFs (FINDINGS.md).

mod common;

use rigid_body::{ModelOptions, gravity_torques};

#[test]
fn panda_gravity_matches_pinocchio_spot_value() {
    let model = common::shipped("panda", &ModelOptions::default());
    let mut ws = model.workspace();
    let q = [
        0.0,
        -std::f64::consts::FRAC_PI_4,
        0.0,
        -3.0 * std::f64::consts::FRAC_PI_4,
        0.0,
        std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_4,
    ];
    let mut g = [0.0; 7];
    gravity_torques(&model, &mut ws, &q, &mut g);
    let expected = [0.0, -1.77, -0.64, 18.57, 0.63, 1.69, 0.0];
    for (got, want) in g.iter().zip(expected) {
        assert!(
            (got - want).abs() < 0.006,
            "g = {g:?}, expected {expected:?}"
        );
    }
}
