//! Shared helpers of the integration tests: the shipped robots and a small deterministic RNG.
#![allow(dead_code)]

use std::path::PathBuf;

use rigid_body::{ModelOptions, RobotModel};

pub fn robots_dir() -> PathBuf {
    rigid_body::test_support::repo_robots_dir()
}

pub fn shipped(name: &str, options: &ModelOptions) -> RobotModel {
    RobotModel::shipped(name, &robots_dir(), options).expect("shipped robot loads")
}

pub const ROBOTS: [&str; 3] = ["panda", "kinova_gen3", "ur10"];

/// xorshift64*: reproducible states without a dependency.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// Joint positions inside the limits (±π where a joint is unbounded).
    pub fn q(&mut self, model: &RobotModel) -> Vec<f64> {
        (0..model.dof())
            .map(|i| {
                let lo = model.lower_position_limits_rad()[i].max(-std::f64::consts::PI);
                let hi = model.upper_position_limits_rad()[i].min(std::f64::consts::PI);
                self.range(lo, hi)
            })
            .collect()
    }
    pub fn vec(&mut self, n: usize, amplitude: f64) -> Vec<f64> {
        (0..n).map(|_| self.range(-amplitude, amplitude)).collect()
    }
}
