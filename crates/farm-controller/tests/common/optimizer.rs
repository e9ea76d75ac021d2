//! A stand-in re-optimiser for the adaptive-feedforward tests: a farm whose power is quadratic
//! in each turbine's distance from a smooth optimum γ*(direction, gain) — the yawed turbines'
//! γ* = 25°/√k + 0.5·(direction − 270°), the others 0 — with the curvature of the study's 3×3
//! (its ~8 % steering gain over 25° of yaw on 6 turbines: 2.1e-5 per deg² per turbine). It
//! allocates nothing, and can be told to fail.
#![allow(dead_code)]

use farm_controller::adapt::SetpointOptimizer;
use farm_controller::angle::wrap_180;

/// Farm power at the optimum (W).
pub const OPTIMUM_POWER_W: f64 = 3.0e7;
/// Relative power lost per deg² of one turbine's yaw error.
pub const CURVATURE_PER_DEG2: f64 = 2.1e-5;

/// How the stand-in misbehaves, if at all.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    None,
    Error,
    NanYaw,
    NanPower,
}

#[derive(Debug)]
pub struct StandInError;

impl std::fmt::Display for StandInError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the stand-in optimiser was told to fail")
    }
}

impl std::error::Error for StandInError {}

/// The stand-in farm.
#[derive(Debug, Clone)]
pub struct QuadraticFarm {
    /// Per turbine, whether it is steered.
    pub yawed: Vec<bool>,
    pub failure: Failure,
    /// Calls of `optimise`.
    pub optimisations: usize,
}

impl QuadraticFarm {
    /// The 3×3: rows 1–2 steered, row 3 not.
    pub fn three_by_three() -> Self {
        Self {
            yawed: (0..9).map(|k| k < 6).collect(),
            failure: Failure::None,
            optimisations: 0,
        }
    }

    /// Turbine `k`'s optimal yaw (deg) against the true direction `direction_deg`.
    pub fn optimum_deg(&self, k: usize, direction_deg: f64, gain: f64) -> f64 {
        if self.yawed[k] {
            25.0 / gain.sqrt() + 0.5 * wrap_180(direction_deg - 270.0)
        } else {
            0.0
        }
    }

    /// The farm power (W) of the true yaws `yaw_deg`.
    pub fn power_w(&self, direction_deg: f64, gain: f64, yaw_deg: &[f64]) -> f64 {
        let loss: f64 = yaw_deg
            .iter()
            .enumerate()
            .map(|(k, y)| (y - self.optimum_deg(k, direction_deg, gain)).powi(2))
            .sum();
        OPTIMUM_POWER_W * (1.0 - CURVATURE_PER_DEG2 * loss)
    }
}

impl SetpointOptimizer for QuadraticFarm {
    type Error = StandInError;

    fn optimise(
        &mut self,
        direction_deg: f64,
        _offset_deg: f64,
        deflection_gain: f64,
        yaw_deg: &mut [f64],
    ) -> Result<f64, StandInError> {
        self.optimisations += 1;
        if self.failure == Failure::Error {
            return Err(StandInError);
        }
        for (k, y) in yaw_deg.iter_mut().enumerate() {
            *y = self.optimum_deg(k, direction_deg, deflection_gain);
        }
        if self.failure == Failure::NanYaw {
            yaw_deg[1] = f64::NAN;
        }
        Ok(if self.failure == Failure::NanPower {
            f64::NAN
        } else {
            self.power_w(direction_deg, deflection_gain, yaw_deg)
        })
    }

    fn farm_power_w(
        &mut self,
        direction_deg: f64,
        deflection_gain: f64,
        yaw_deg: &[f64],
    ) -> Result<f64, StandInError> {
        Ok(self.power_w(direction_deg, deflection_gain, yaw_deg))
    }
}
