//! What a yaw search maximises: the farm power at one condition ([`FarmEvaluator`]), or its
//! expectation over an uncertain wind direction ([`ExpectedPower`]).
//!
//! [`ExpectedPower`] is FLORIS 4.7's `UncertainFlorisModel` with its default sample points and
//! `fix_yaw_to_nominal_direction = True`: the direction is sampled at the nominal θ plus
//! `s ∈ {−2σ, −σ, 0, σ, 2σ}` with weights `exp(−s²/(2σ²))` normalised to sum 1, and the
//! nacelles stay where the nominal set-points put them, so at sample `s` turbine k runs at yaw
//! `γ_k + s` (the nacelle direction θ − γ is the same in every sample). FLORIS also rounds the
//! direction and the yaws to `wd_resolution` and `yaw_resolution` before sampling; no rounding
//! is done here, which is FLORIS's definition whenever the nominal direction and the yaws lie
//! on those resolutions (as a test's FLORIS reference is made: `scripts/gen_robust_refs.py`).

use crate::error::{FlorisError, Result};
use crate::flow::FlowConditions;
use crate::solver::FarmEvaluator;

/// A function of the yaw set-points (W) that an optimiser maximises.
///
/// Clones are independent workers: the searches evaluate candidates in parallel, one clone each.
pub trait Objective: Clone + Send {
    /// The objective at `yaw_deg` (input order, FLORIS sign), solved afresh.
    fn value_w(&mut self, yaw_deg: &[f64]) -> Result<f64>;
    /// The same value (the same bits) as [`Objective::value_w`], re-using what this worker solved
    /// for the turbines that the yaws changed since its last call do not reach
    /// ([`FarmEvaluator::farm_power_w_reusing_wakes`]).
    fn value_w_reusing(&mut self, yaw_deg: &[f64]) -> Result<f64>;
}

impl Objective for FarmEvaluator {
    fn value_w(&mut self, yaw_deg: &[f64]) -> Result<f64> {
        self.farm_power_w(yaw_deg)
    }
    fn value_w_reusing(&mut self, yaw_deg: &[f64]) -> Result<f64> {
        self.farm_power_w_reusing_wakes(yaw_deg)
    }
}

/// One sampled direction of [`ExpectedPower`].
#[derive(Debug, Clone)]
struct Sample {
    offset_deg: f64,
    weight: f64,
    evaluator: FarmEvaluator,
}

/// The expected farm power over a Gaussian wind-direction uncertainty of standard deviation σ,
/// as FLORIS 4.7's `UncertainFlorisModel` defines it with `fix_yaw_to_nominal_direction = True`
/// (module documentation). σ = 0 is the farm power at the nominal direction (one sample, weight
/// 1); FLORIS refuses σ = 0.
#[derive(Debug, Clone)]
pub struct ExpectedPower {
    samples: Vec<Sample>,
    /// Scratch: the yaws of one sample (no allocation per evaluation).
    shifted_yaw_deg: Vec<f64>,
}

/// FLORIS's default sample points in units of σ.
const SAMPLE_POINTS_SIGMA: [f64; 5] = [-2.0, -1.0, 0.0, 1.0, 2.0];

impl ExpectedPower {
    /// The expectation around the conditions of `ev` (set) for `direction_std_deg` = σ ≥ 0.
    pub fn new(ev: &FarmEvaluator, direction_std_deg: f64) -> Result<Self> {
        let sigma = crate::error::non_negative("direction_std_deg", direction_std_deg)?;
        let nominal = *ev.conditions().ok_or_else(|| FlorisError::InvalidValue {
            field: "conditions".into(),
            value: f64::NAN,
            reason: "call set_conditions before optimising",
        })?;
        let (offsets, weights) = sample_points(sigma);
        let samples = offsets
            .iter()
            .zip(&weights)
            .map(|(&offset_deg, &weight)| {
                let mut evaluator = ev.clone();
                #[allow(clippy::float_cmp, reason = "the nominal sample is exactly 0")]
                if offset_deg != 0.0 {
                    evaluator.set_conditions(&FlowConditions {
                        wind_direction_deg: (nominal.wind_direction_deg + offset_deg)
                            .rem_euclid(360.0),
                        ..nominal
                    })?;
                }
                Ok(Sample {
                    offset_deg,
                    weight,
                    evaluator,
                })
            })
            .collect::<Result<_>>()?;
        Ok(Self {
            samples,
            shifted_yaw_deg: vec![0.0; ev.farm().len()],
        })
    }

    /// The sampled direction offsets (deg) and their weights.
    pub fn samples(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.samples.iter().map(|s| (s.offset_deg, s.weight))
    }

    fn expectation(
        &mut self,
        yaw_deg: &[f64],
        power: impl Fn(&mut FarmEvaluator, &[f64]) -> Result<f64>,
    ) -> Result<f64> {
        let mut sum = 0.0;
        for s in &mut self.samples {
            for (shifted, &y) in self.shifted_yaw_deg.iter_mut().zip(yaw_deg) {
                *shifted = y + s.offset_deg;
            }
            sum += s.weight * power(&mut s.evaluator, &self.shifted_yaw_deg)?;
        }
        Ok(sum)
    }
}

/// FLORIS's default sample points `[−2σ, −σ, 0, σ, 2σ]` and their normalised Gaussian weights;
/// σ = 0 gives the one point 0 with weight 1.
#[allow(clippy::float_cmp, reason = "sigma = 0 exactly means no uncertainty")]
fn sample_points(sigma: f64) -> (Vec<f64>, Vec<f64>) {
    if sigma == 0.0 {
        return (vec![0.0], vec![1.0]);
    }
    let offsets: Vec<f64> = SAMPLE_POINTS_SIGMA.iter().map(|m| m * sigma).collect();
    let gauss: Vec<f64> = offsets
        .iter()
        .map(|s| (-(s * s) / (2.0 * sigma * sigma)).exp())
        .collect();
    let total: f64 = gauss.iter().sum();
    (offsets, gauss.iter().map(|g| g / total).collect())
}

impl Objective for ExpectedPower {
    fn value_w(&mut self, yaw_deg: &[f64]) -> Result<f64> {
        self.expectation(yaw_deg, |ev, yaw| ev.farm_power_w(yaw))
    }
    fn value_w_reusing(&mut self, yaw_deg: &[f64]) -> Result<f64> {
        self.expectation(yaw_deg, |ev, yaw| ev.farm_power_w_reusing_wakes(yaw))
    }
}

#[cfg(test)]
mod tests {
    use super::sample_points;

    #[test]
    fn floris_default_points_and_weights() {
        let (s, w) = sample_points(3.0);
        assert_eq!(s, [-6.0, -3.0, 0.0, 3.0, 6.0]);
        // exp(−2), exp(−1/2), 1, exp(−1/2), exp(−2) over their sum.
        let g = [(-2.0f64).exp(), (-0.5f64).exp(), 1.0];
        let total = 2.0 * g[0] + 2.0 * g[1] + g[2];
        for (i, &gi) in [g[0], g[1], g[2], g[1], g[0]].iter().enumerate() {
            assert!((w[i] - gi / total).abs() < 1e-15, "{w:?}");
        }
        assert_eq!(sample_points(0.0), (vec![0.0], vec![1.0]));
    }
}
