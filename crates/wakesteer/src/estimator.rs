//! Wake-centre estimation from the simulated nacelle lidars: one lidar-fit [`Fitter`] per
//! turbine, the centre picked by the configured rule, then a moving average.

use lidar_fit::{FitConfig, Fitter, wind_angle_in_lidar_frame_deg};
use wake_dyn_sim::Simulation;

use crate::config::{CentreRuleChoice, LidarSection};
use crate::error::Result;

/// A boxcar mean over the last `capacity` valid samples, allocated once.
#[derive(Debug, Clone)]
struct MovingMean {
    samples: Vec<f64>,
    next: usize,
    filled: usize,
}

impl MovingMean {
    fn new(capacity: usize) -> Self {
        Self {
            samples: vec![0.0; capacity.max(1)],
            next: 0,
            filled: 0,
        }
    }

    fn push(&mut self, x: f64) {
        self.samples[self.next] = x;
        self.next = (self.next + 1) % self.samples.len();
        self.filled = (self.filled + 1).min(self.samples.len());
    }

    fn mean(&self) -> Option<f64> {
        (self.filled > 0).then(|| {
            let sum: f64 = if self.filled == self.samples.len() {
                self.samples.iter().sum()
            } else {
                // Not yet wrapped: the valid samples are the first `filled`.
                self.samples[..self.filled].iter().sum()
            };
            sum / self.filled as f64
        })
    }
}

/// The wake-centre estimator of every turbine.
#[derive(Debug, Clone)]
pub struct WakeEstimator {
    fitters: Vec<Fitter>,
    means: Vec<MovingMean>,
    rule: CentreRuleChoice,
    /// Latest single-scan estimate per turbine (m); NaN when the scan gave none.
    raw_m: Vec<f64>,
}

impl WakeEstimator {
    /// One fitter per turbine of `sim`, with lidar-fit's defaults for its rotor.
    pub fn new(sim: &Simulation, lidar: &LidarSection) -> Result<Self> {
        let n = sim.farm().len();
        let capacity = (lidar.averaging_s / lidar.scan_period_s).round() as usize;
        let mut fitters = Vec::with_capacity(n);
        for k in 0..n {
            let mut config = FitConfig::for_rotor(sim.farm().turbine(k).rotor_diameter_m);
            config.gaussians = lidar.gaussians;
            fitters.push(Fitter::new(config)?);
        }
        Ok(Self {
            fitters,
            means: vec![MovingMean::new(capacity); n],
            rule: lidar.centre_rule,
            raw_m: vec![f64::NAN; n],
        })
    }

    /// Fits turbine `k`'s scan if it is fresh. `reference_direction_deg` is the direction
    /// whose frame the centre is given in (the one the set-point is given in); `expected_m` the
    /// set-point, used by the nearest-set-point rule. Returns the single-scan estimate.
    pub fn update(
        &mut self,
        sim: &Simulation,
        k: usize,
        reference_direction_deg: f64,
        expected_m: f64,
    ) -> Option<f64> {
        let scan = sim.measurements().lidars.get(k)?;
        if !scan.fresh {
            return None;
        }
        let lidar = sim.lidar(k)?;
        let angle = wind_angle_in_lidar_frame_deg(
            reference_direction_deg,
            sim.measurements().turbines[k].nacelle_direction_deg,
        );
        let centre =
            match self.fitters[k].fit_los(lidar.focus_points_lidar_m(), &scan.vlos_mps, angle) {
                Ok(fit) => match self.rule {
                    CentreRuleChoice::WeightedMean => Some(fit.weighted_centre_m),
                    CentreRuleChoice::NearestSetpoint => fit
                        .profile
                        .nearest_centre_m(expected_m, self.fitters[k].config().min_deficit_mps)
                        .or(Some(fit.weighted_centre_m)),
                },
                // No wake detected or no convergence: a dropout, which the controller handles.
                Err(_) => None,
            };
        let centre = centre.filter(|c| c.is_finite());
        self.raw_m[k] = centre.unwrap_or(f64::NAN);
        if let Some(c) = centre {
            self.means[k].push(c);
        }
        centre
    }

    /// The averaged estimate of turbine `k` (m), if any scan has succeeded.
    pub fn estimate_m(&self, k: usize) -> Option<f64> {
        self.means[k].mean()
    }

    /// The latest single-scan estimate of turbine `k` (m; NaN if it failed).
    pub fn raw_m(&self, k: usize) -> f64 {
        self.raw_m[k]
    }
}

#[cfg(test)]
mod tests {
    use super::MovingMean;

    #[test]
    fn moving_mean_forgets_old_samples() {
        let mut m = MovingMean::new(3);
        assert_eq!(m.mean(), None);
        m.push(1.0);
        assert_eq!(m.mean(), Some(1.0));
        for x in [2.0, 3.0, 4.0] {
            m.push(x);
        }
        assert_eq!(m.mean(), Some(3.0));
    }
}
