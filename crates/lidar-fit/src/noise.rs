//! Measurement noise and dropouts, for simulating a lidar. Randomness comes from the caller's
//! `rand::Rng`, so a simulation is reproducible given its seed.

use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};

use crate::error::LidarError;

/// What corrupts a lidar scan: Gaussian noise on every speed, and dropouts (NaN) that are either
/// random or caused by a carrier-to-noise ratio (CNR) that falls with range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseModel {
    /// Standard deviation of the additive Gaussian noise on `v_los`, m/s.
    pub sigma_mps: f64,
    /// Probability that a measurement is lost (NaN) regardless of range.
    pub dropout_probability: f64,
    /// Range-dependent CNR; measurements whose CNR is below its threshold are NaN.
    pub cnr: Option<CnrModel>,
}

/// A far-field CNR model: CNR falls as `1/f²`, i.e. 20 dB per decade of focal distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CnrModel {
    /// CNR at `reference_range_m`, dB.
    pub cnr_at_reference_db: f64,
    /// The range where `cnr_at_reference_db` holds, m.
    pub reference_range_m: f64,
    /// Measurements below this CNR are rejected, dB (e.g. −22 dB for WindCube-class lidars).
    pub threshold_db: f64,
}

impl CnrModel {
    /// CNR at focal distance `focal_distance_m`, dB.
    pub fn cnr_db(&self, focal_distance_m: f64) -> f64 {
        self.cnr_at_reference_db - 20.0 * (focal_distance_m / self.reference_range_m).log10()
    }
}

impl NoiseModel {
    /// No noise and no dropouts.
    pub const NONE: NoiseModel = NoiseModel {
        sigma_mps: 0.0,
        dropout_probability: 0.0,
        cnr: None,
    };

    fn validate(&self) -> Result<(), LidarError> {
        if !(self.sigma_mps.is_finite() && self.sigma_mps >= 0.0) {
            return Err(LidarError::InvalidParameter {
                field: "sigma_mps",
                value: self.sigma_mps,
                expected: "finite and >= 0",
            });
        }
        if !(0.0..=1.0).contains(&self.dropout_probability) {
            return Err(LidarError::InvalidParameter {
                field: "dropout_probability",
                value: self.dropout_probability,
                expected: "in [0, 1]",
            });
        }
        if let Some(c) = self.cnr {
            for (field, value) in [
                ("cnr_at_reference_db", c.cnr_at_reference_db),
                ("threshold_db", c.threshold_db),
            ] {
                if !value.is_finite() {
                    return Err(LidarError::NonFinite {
                        field,
                        index: 0,
                        value,
                    });
                }
            }
            if !(c.reference_range_m.is_finite() && c.reference_range_m > 0.0) {
                return Err(LidarError::InvalidParameter {
                    field: "reference_range_m",
                    value: c.reference_range_m,
                    expected: "finite and > 0",
                });
            }
        }
        Ok(())
    }

    /// Corrupts the clean speeds `vlos_mps` in place; `focal_distances_m` (one per
    /// measurement, e.g. [`crate::Lidar::focal_distances_m`]) drive the CNR dropouts.
    /// Allocation-free. The random stream is consumed identically for every measurement
    /// (one uniform and one normal draw), so results are reproducible per seed.
    pub fn apply<R: Rng + ?Sized>(
        &self,
        focal_distances_m: &[f64],
        rng: &mut R,
        vlos_mps: &mut [f64],
    ) -> Result<(), LidarError> {
        self.validate()?;
        if focal_distances_m.len() != vlos_mps.len() {
            return Err(LidarError::LengthMismatch {
                field: "focal_distances_m",
                expected: vlos_mps.len(),
                found: focal_distances_m.len(),
            });
        }
        for (v, &f) in vlos_mps.iter_mut().zip(focal_distances_m) {
            let dropped = rng.random::<f64>() < self.dropout_probability;
            let z: f64 = StandardNormal.sample(rng);
            let low_cnr = self.cnr.is_some_and(|c| c.cnr_db(f) < c.threshold_db);
            *v = if dropped || low_cnr {
                f64::NAN
            } else {
                *v + self.sigma_mps * z
            };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn noise_statistics_and_reproducibility() {
        let model = NoiseModel {
            sigma_mps: 0.2,
            dropout_probability: 0.1,
            cnr: None,
        };
        let f = vec![300.0; 20_000];
        let mut a = vec![5.0; f.len()];
        let mut b = a.clone();
        model
            .apply(&f, &mut ChaCha8Rng::seed_from_u64(7), &mut a)
            .unwrap();
        model
            .apply(&f, &mut ChaCha8Rng::seed_from_u64(7), &mut b)
            .unwrap();
        assert_eq!(
            a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            b.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        let kept: Vec<f64> = a.iter().copied().filter(|x| x.is_finite()).collect();
        let drop_rate = 1.0 - kept.len() as f64 / a.len() as f64;
        assert!((drop_rate - 0.1).abs() < 0.01, "{drop_rate}");
        let mean = kept.iter().sum::<f64>() / kept.len() as f64;
        let sd = (kept.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / kept.len() as f64).sqrt();
        assert!(
            (mean - 5.0).abs() < 0.01 && (sd - 0.2).abs() < 0.01,
            "{mean} {sd}"
        );
    }

    #[test]
    fn cnr_drops_far_points_only() {
        let model = NoiseModel {
            sigma_mps: 0.0,
            dropout_probability: 0.0,
            cnr: Some(CnrModel {
                cnr_at_reference_db: -10.0,
                reference_range_m: 100.0,
                threshold_db: -22.0,
            }),
        };
        // −10 dB − 20 log10(f/100) < −22 dB  ⇔  f > 100 · 10^0.6 ≈ 398 m.
        let f = [300.0, 390.0, 410.0, 800.0];
        let mut v = [1.0; 4];
        model
            .apply(&f, &mut ChaCha8Rng::seed_from_u64(1), &mut v)
            .unwrap();
        assert_eq!(v.map(f64::is_nan), [false, false, true, true]);
    }

    #[test]
    fn invalid_probability_is_named() {
        let model = NoiseModel {
            dropout_probability: 1.5,
            ..NoiseModel::NONE
        };
        let err = model
            .apply(&[1.0], &mut ChaCha8Rng::seed_from_u64(1), &mut [0.0])
            .unwrap_err();
        assert!(matches!(
            err,
            LidarError::InvalidParameter {
                field: "dropout_probability",
                ..
            }
        ));
    }
}
