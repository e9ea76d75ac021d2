//! The meandering frame (issue 11; the idea of DWM, Larsen et al. 2008, Wind Energy 11:377,
//! and FAST.Farm, Jonkman et al. 2017): the wake centre moves with the *wake-scale*
//! turbulence, and the wake about it is the instantaneous one, narrower than the steady
//! model, whose time mean over the meandering is that steady (time-averaged) model.
//!
//! FLORIS's Gaussian was calibrated on time-averaged LES wakes, which already contain the
//! meandering. A Gaussian of width σ_i whose centre wanders with a Gaussian displacement of
//! standard deviation σ_m averages to a Gaussian of width √(σ_i² + σ_m²) and peak
//! A·σ_i/√(σ_i² + σ_m²). So the instantaneous wake takes
//!
//! - σ_i² = max(σ_y² − σ_m(x)², (σ_y/2)²) (the floor keeps it a wake where σ_m ≈ σ_y),
//! - peak C·σ_y/σ_i (≤ 1),
//!
//! and its time mean is C·exp(−y²/(2σ_y²)), the steady deficit (the mean is linear in the
//! deficit; putting σ_i into FLORIS's C formula would not be, and its square root goes
//! negative near x₀). σ_z, the deflection and the added TI keep the steady model.
//!
//! σ_m(x), the standard deviation of the chain's lateral position x downstream, is derived
//! here from the simulator's own wake-scale field: virtual OPs released over the whole field
//! are carried exactly as the chains carry theirs, and the spread of their lateral positions
//! is recorded against the distance they have travelled.

use floris_core::wake::velocity::VelocitySlice;
use floris_core::wake::velocity::gauss::GaussSlice;

use crate::turbulence::TurbulenceField;

/// Releases per side of the grid of virtual OPs (32² = 1024 trajectories).
const RELEASES_PER_SIDE: usize = 32;
/// Spacing of the σ_m table along the wake (m).
const TABLE_STEP_M: f64 = 20.0;

/// σ_m(x): the meander standard deviation against the downstream distance.
#[derive(Debug, Clone, PartialEq)]
pub struct MeanderProfile {
    step_m: f64,
    /// σ_m at 0, step, 2·step, … (m); beyond the last entry the last value holds.
    sigma_m: Vec<f64>,
}

impl MeanderProfile {
    /// Derives σ_m(x) up to `max_distance_m` from the wake-scale part of `field`, for OPs
    /// that move at `op_speed_mps` along the mean wind plus the field's (u', v') while the
    /// frozen field itself travels at `field_speed_mps` (Taylor), in steps of `dt_s`.
    pub fn derive(
        field: &TurbulenceField,
        op_speed_mps: f64,
        field_speed_mps: f64,
        max_distance_m: f64,
        dt_s: f64,
    ) -> Self {
        let (nx, ny) = field.shape();
        let extent = [nx as f64 * field.spacing_m(), ny as f64 * field.spacing_m()];
        let levels = (max_distance_m / TABLE_STEP_M).ceil() as usize + 1;
        let (mut sum, mut sum2, mut count) =
            (vec![0.0; levels], vec![0.0; levels], vec![0usize; levels]);
        let steps = (max_distance_m / (op_speed_mps * dt_s)).ceil() as usize + 2;
        for i in 0..RELEASES_PER_SIDE {
            for j in 0..RELEASES_PER_SIDE {
                // Position in the field's frame, and the ground-frame along/lateral offsets.
                let r0 = [
                    (i as f64 + 0.5) * extent[0] / RELEASES_PER_SIDE as f64,
                    (j as f64 + 0.5) * extent[1] / RELEASES_PER_SIDE as f64,
                ];
                let mut r = r0;
                let (mut along, mut lateral) = (0.0f64, 0.0f64);
                let mut next = 1usize;
                for _ in 0..steps {
                    let (u, v) = field.sample_meander(r);
                    let step = [(op_speed_mps - field_speed_mps + u) * dt_s, v * dt_s];
                    r = [r[0] + step[0], r[1] + step[1]];
                    let (a0, l0) = (along, lateral);
                    along += (field_speed_mps * dt_s) + step[0];
                    lateral += step[1];
                    // Record at every table level crossed in this step (linear in between).
                    while next < levels && next as f64 * TABLE_STEP_M <= along {
                        let x = next as f64 * TABLE_STEP_M;
                        let w = if along > a0 {
                            (x - a0) / (along - a0)
                        } else {
                            1.0
                        };
                        let y = l0 + w * (lateral - l0);
                        sum[next] += y;
                        sum2[next] += y * y;
                        count[next] += 1;
                        next += 1;
                    }
                    if next >= levels {
                        break;
                    }
                }
            }
        }
        let mut sigma_m = vec![0.0; levels];
        let mut last = 0.0;
        for k in 1..levels {
            if count[k] > 1 {
                let n = count[k] as f64;
                let mean = sum[k] / n;
                last = (sum2[k] / n - mean * mean).max(0.0).sqrt();
            }
            sigma_m[k] = last;
        }
        Self {
            step_m: TABLE_STEP_M,
            sigma_m,
        }
    }

    /// σ_m at `distance_m` downstream (m), linear between table entries.
    #[inline]
    pub fn sigma_m(&self, distance_m: f64) -> f64 {
        let f = (distance_m / self.step_m).max(0.0);
        let k = f as usize;
        if k + 1 >= self.sigma_m.len() {
            return *self.sigma_m.last().unwrap_or(&0.0);
        }
        let w = f - k as f64;
        self.sigma_m[k] + w * (self.sigma_m[k + 1] - self.sigma_m[k])
    }

    /// The instantaneous cross-section for a steady one `distance_m` downstream: σ_y
    /// narrowed and the peak raised so that the time mean over the meandering is `steady`.
    #[inline]
    pub fn instantaneous(&self, steady: VelocitySlice, distance_m: f64) -> VelocitySlice {
        match steady {
            VelocitySlice::Gauss(s) => VelocitySlice::Gauss(narrowed(s, self.sigma_m(distance_m))),
            // A model without a lateral Gaussian width keeps its steady form.
            other => other,
        }
    }
}

/// The Gaussian cross-section `s` narrowed for a meander of standard deviation `sigma_m`.
#[inline]
fn narrowed(s: GaussSlice, sigma_m: f64) -> GaussSlice {
    let sy2 = s.sigma_y_m * s.sigma_y_m;
    let si2 = (sy2 - sigma_m * sigma_m).max(0.25 * sy2);
    let si = si2.sqrt();
    GaussSlice {
        sigma_y_m: si,
        amplitude: (s.amplitude * s.sigma_y_m / si).min(1.0),
        inv_2sy2: 1.0 / (2.0 * si2),
        inv_2sz2: s.inv_2sz2,
    }
}

/// σ_y of a Gaussian cross-section (`None` for a model without one).
pub(crate) fn sigma_y_m(slice: &VelocitySlice) -> Option<f64> {
    match slice {
        VelocitySlice::Gauss(s) => Some(s.sigma_y_m),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slice(sigma_y_m: f64, amplitude: f64) -> GaussSlice {
        GaussSlice {
            sigma_y_m,
            amplitude,
            inv_2sy2: 1.0 / (2.0 * sigma_y_m * sigma_y_m),
            inv_2sz2: 1.0 / (2.0 * 60.0 * 60.0),
        }
    }

    proptest::proptest! {
        /// The mean of the narrowed Gaussian over a Gaussian meander of σ_m is the steady
        /// Gaussian wherever the floor does not bind (quadrature over the meander), and the
        /// peak never exceeds 1.
        #[test]
        fn time_mean_of_the_narrowed_wake_is_the_steady_one(
            sigma_y in 30.0..200.0f64,
            ratio in 0.0..0.85f64,
            amplitude in 0.01..0.6f64,
            y in -300.0..300.0f64,
        ) {
            let sigma_m = ratio * sigma_y;
            let s = slice(sigma_y, amplitude);
            let n = narrowed(s, sigma_m);
            proptest::prop_assert!(n.amplitude <= 1.0);
            let unclipped = amplitude * sigma_y / n.sigma_y_m <= 1.0;
            // ∫ A exp(−(y−c)²/(2σ_i²)) φ(c; σ_m) dc by the trapezoid rule over ±8 σ_m.
            let steps = 4000;
            let mean = if sigma_m < 1e-9 {
                n.amplitude * (-(y * y) * n.inv_2sy2).exp()
            } else {
                let h = 16.0 * sigma_m / steps as f64;
                (0..=steps)
                    .map(|i| {
                        let c = -8.0 * sigma_m + i as f64 * h;
                        let w = if i == 0 || i == steps { 0.5 } else { 1.0 };
                        let phi = (-(c * c) / (2.0 * sigma_m * sigma_m)).exp()
                            / (sigma_m * (2.0 * std::f64::consts::PI).sqrt());
                        w * h * phi * n.amplitude * (-((y - c) * (y - c)) * n.inv_2sy2).exp()
                    })
                    .sum::<f64>()
            };
            let steady = amplitude * (-(y * y) * s.inv_2sy2).exp();
            if unclipped {
                proptest::prop_assert!((mean - steady).abs() < 1e-6 + 1e-4 * steady,
                    "mean {mean} steady {steady}");
            } else {
                proptest::prop_assert!(mean < steady + 1e-9);
            }
        }
    }

    #[test]
    fn floor_keeps_half_the_steady_width() {
        let n = narrowed(slice(80.0, 0.2), 200.0);
        assert!((n.sigma_y_m - 40.0).abs() < 1e-12);
        assert!((n.amplitude - 0.4).abs() < 1e-12);
        let n = narrowed(slice(80.0, 0.7), 200.0);
        assert_eq!(n.amplitude, 1.0, "the deficit fraction stays <= 1");
    }

    #[test]
    fn meander_std_grows_from_zero_downstream() {
        let config = crate::TurbulenceConfig::default();
        let field =
            TurbulenceField::generate_with_meander(&config, 0.48, [4000.0, 4000.0], 1, Some(70.0))
                .unwrap();
        let p = MeanderProfile::derive(&field, 8.0, 8.0, 3000.0, 1.0);
        assert_eq!(p.sigma_m(0.0), 0.0);
        let (a, b, c) = (p.sigma_m(300.0), p.sigma_m(1250.0), p.sigma_m(2500.0));
        assert!(0.0 < a && a < b && b < c, "{a} {b} {c}");
        // Frozen turbulence: for short distances the OP keeps its wake-scale v', so the
        // spread grows as σ_v,filtered · x / U.
        let v = field.meander_v_grid().unwrap();
        let sv = (v.iter().map(|&x| f64::from(x).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
        let expected = sv * 300.0 / 8.0;
        assert!((a / expected - 1.0).abs() < 0.15, "{a} vs {expected}");
    }
}
