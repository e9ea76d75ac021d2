//! The wake pattern of the fit: a free stream minus a sum of Gaussian deficits (paper Eqs. 1–2,
//! 9, written as deficits), in the wind frame.

use serde::{Deserialize, Serialize};

/// Most Gaussian components a fit may use (the paper's N = 2: at most two overlapping wakes).
pub const MAX_GAUSSIANS: usize = 2;

/// One Gaussian deficit `A exp(−(y − μ)² / (2σ²))`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Gaussian {
    /// Deficit amplitude A ≥ 0, m/s.
    pub amplitude_mps: f64,
    /// Centre μ: wind-frame lateral position relative to the lidar, m.
    pub centre_m: f64,
    /// Width σ, m.
    pub sigma_m: f64,
}

impl Gaussian {
    /// The deficit at lateral position `y_m`, m/s.
    pub fn deficit_mps(&self, y_m: f64) -> f64 {
        let z = (y_m - self.centre_m) / self.sigma_m;
        self.amplitude_mps * (-0.5 * z * z).exp()
    }
}

/// The along-wind speed profile `u(y) = U∞ − Σ_j A_j exp(−(y − μ_j)² / (2σ_j²))`; `v = w = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WakeProfile {
    /// Free-stream speed U∞, m/s.
    pub u_inf_mps: f64,
    /// Components; only the first `gaussians` are used.
    pub components: [Gaussian; MAX_GAUSSIANS],
    /// Number of components in use, 1..=[`MAX_GAUSSIANS`].
    pub gaussians: usize,
}

impl WakeProfile {
    /// The components in use.
    pub fn components(&self) -> &[Gaussian] {
        &self.components[..self.gaussians]
    }

    /// Along-wind speed at wind-frame lateral position `y_m`, m/s.
    pub fn speed_mps(&self, y_m: f64) -> f64 {
        self.u_inf_mps
            - self
                .components()
                .iter()
                .map(|g| g.deficit_mps(y_m))
                .sum::<f64>()
    }

    /// The paper's wake centre (Eq. 3) without its 1/N factor: the amplitude-weighted mean of
    /// the component centres, `Σ A_j μ_j / Σ A_j`. `None` when every amplitude is zero.
    pub fn weighted_centre_m(&self) -> Option<f64> {
        let total: f64 = self.components().iter().map(|g| g.amplitude_mps).sum();
        (total > 0.0).then(|| {
            self.components()
                .iter()
                .map(|g| g.amplitude_mps * g.centre_m)
                .sum::<f64>()
                / total
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two() -> WakeProfile {
        WakeProfile {
            u_inf_mps: 8.0,
            components: [
                Gaussian {
                    amplitude_mps: 3.0,
                    centre_m: -100.0,
                    sigma_m: 40.0,
                },
                Gaussian {
                    amplitude_mps: 1.0,
                    centre_m: 100.0,
                    sigma_m: 30.0,
                },
            ],
            gaussians: 2,
        }
    }

    #[test]
    fn eq3_without_one_over_n() {
        // (3 · −100 + 1 · 100) / 4 = −50; with the paper's printed 1/N it would be −25.
        assert_eq!(two().weighted_centre_m(), Some(-50.0));
    }

    #[test]
    fn speed_at_a_centre() {
        let p = two();
        let expected = 8.0 - 3.0 - (-0.5f64 * (200.0f64 / 30.0).powi(2)).exp();
        assert!((p.speed_mps(-100.0) - expected).abs() < 1e-12);
    }
}
