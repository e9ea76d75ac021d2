//! The study's wake-centre estimation: lidar-fit's estimator ([`lidar_fit::CentreEstimator`],
//! the wake test, frames, centre rule and averaging) per turbine, set up from `[lidar]`
//! ([`estimator_config`]) and fed from the simulator's measurements. `wakesteer serve` runs the
//! same estimator on the scans a farm's lidars send.

use lidar_fit::{CentreEstimator, EstimatorConfig, FitConfig, Lidar, Reference, Scan};
use wake_dyn_sim::{Measurements, Simulation};

use crate::config::LidarSection;
use crate::error::Result;

/// The estimator settings of `[lidar]` for a rotor of diameter `rotor_diameter_m`: lidar-fit's
/// fit defaults for the rotor with `[lidar] gaussians`, and the section's rule, frame, flow
/// time constant, wake test and averaging window.
pub fn estimator_config(lidar: &LidarSection, rotor_diameter_m: f64) -> Result<EstimatorConfig> {
    let mut fit = FitConfig::for_rotor(rotor_diameter_m);
    fit.gaussians = lidar.gaussians;
    Ok(EstimatorConfig {
        fit,
        rule: lidar.centre_rule,
        frame: lidar.frame,
        scan_period_s: lidar.scan_period_s,
        flow_time_constant_s: lidar.flow_time_constant_s,
        min_deficit_fraction: lidar.min_deficit_fraction,
        averaging_scans: lidar.averaging_scans()?,
    })
}

/// The wake-centre estimator of every turbine.
#[derive(Debug, Clone)]
pub struct WakeEstimator {
    turbines: Vec<CentreEstimator>,
}

impl WakeEstimator {
    /// One estimator per turbine of `sim`, for its rotor ([`estimator_config`]).
    pub fn new(sim: &Simulation, lidar: &LidarSection) -> Result<Self> {
        let farm = sim.farm();
        let turbines = (0..farm.len())
            .map(|k| {
                let config = estimator_config(lidar, farm.turbine(k).rotor_diameter_m)?;
                Ok(CentreEstimator::new(config)?)
            })
            .collect::<Result<_>>()?;
        Ok(Self { turbines })
    }

    /// Fits turbine `k`'s scan if it is fresh ([`lidar_fit::CentreEstimator::update`]).
    /// `reference_direction_deg` is the direction whose frame the centre is given in (the one
    /// the set-point is given in); `expected_m` the set-point, used by the nearest-set-point
    /// rule (and by tracking until the first estimate). Returns the single-scan estimate,
    /// `None` for a dropout or no fresh scan; a caller error of the fitter (a malformed scan: a
    /// bug in the wiring, not a measurement outcome) is an error.
    pub fn update(
        &mut self,
        sim: &Simulation,
        k: usize,
        reference_direction_deg: f64,
        expected_m: f64,
    ) -> Result<Option<f64>> {
        self.update_from(
            sim.measurements(),
            sim.lidar(k),
            k,
            reference_direction_deg,
            expected_m,
        )
    }

    /// [`WakeEstimator::update`] on measurements other than the simulator's own (the closed
    /// loop hands on a copy with the injected faults, `crate::faults`); `lidar` is turbine
    /// `k`'s lidar, whose focus points the scan was taken at.
    pub fn update_from(
        &mut self,
        measurements: &Measurements,
        lidar: Option<&Lidar>,
        k: usize,
        reference_direction_deg: f64,
        expected_m: f64,
    ) -> Result<Option<f64>> {
        let Some(scan) = measurements.lidars.get(k) else {
            return Ok(None);
        };
        let Some(lidar) = lidar.filter(|_| scan.fresh) else {
            return Ok(None);
        };
        let turbine = &measurements.turbines[k];
        let scan = Scan {
            focus_points_lidar_m: lidar.focus_points_lidar_m(),
            vlos_mps: &scan.vlos_mps,
            nacelle_direction_deg: turbine.nacelle_direction_deg,
            flow_direction_deg: turbine.local_wind_direction_deg,
        };
        let reference = Reference {
            direction_deg: reference_direction_deg,
            expected_m,
        };
        Ok(self.turbines[k].update(&scan, reference)?)
    }

    /// Turbine `k`'s fresh scans that gave no estimate.
    pub fn dropouts(&self, k: usize) -> usize {
        self.turbines[k].dropouts()
    }

    /// Turbine `k`'s fresh scans seen.
    pub fn scans(&self, k: usize) -> usize {
        self.turbines[k].scans()
    }

    /// The averaged estimate of turbine `k` (m; [`lidar_fit::CentreEstimator::estimate_m`]).
    pub fn estimate_m(&self, k: usize) -> Option<f64> {
        self.turbines[k].estimate_m()
    }

    /// The averaged estimate of turbine `k` in `frame` (m;
    /// [`lidar_fit::CentreEstimator::estimate_in_m`]: the same scans' centres in either frame).
    pub fn estimate_in_m(&self, k: usize, frame: lidar_fit::Frame) -> Option<f64> {
        self.turbines[k].estimate_in_m(frame)
    }

    /// The low-passed measured flow direction of turbine `k` whose axis its `flow` frame
    /// measures from (deg; NaN before its first scan).
    pub fn flow_axis_deg(&self, k: usize) -> f64 {
        self.turbines[k].flow_axis_deg()
    }

    /// The latest single-scan estimate of turbine `k` (m; NaN if it failed).
    pub fn raw_m(&self, k: usize) -> f64 {
        self.turbines[k].raw_m()
    }
}

#[cfg(test)]
mod tests {
    /// lidar-fit writes out farm-controller's angle wrap (it depends on no project crate); the
    /// estimator's flow axis low-passes through it, so the two must agree bit for bit.
    #[test]
    fn the_estimators_angle_wrap_is_farm_controllers() {
        let mut x = -1000.0_f64;
        while x <= 1000.0 {
            for v in [x, x + 1e-13, x - 1e-13, -x * 1e-15] {
                assert_eq!(
                    lidar_fit::estimate::wrap_180(v).to_bits(),
                    farm_controller::angle::wrap_180(v).to_bits(),
                    "{v}"
                );
            }
            x += 0.37;
        }
        for v in [
            -1e-300, 1e-300, -0.0, 180.0, -180.0, 540.0, -540.0, 1e9, -1e9,
        ] {
            assert_eq!(
                lidar_fit::estimate::wrap_180(v).to_bits(),
                farm_controller::angle::wrap_180(v).to_bits(),
                "{v}"
            );
        }
    }
}
