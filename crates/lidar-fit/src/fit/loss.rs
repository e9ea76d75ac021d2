//! Robust losses, applied by iteratively reweighted least squares (IRLS).

use serde::{Deserialize, Serialize};

/// The loss `ρ` applied to each residual `r` (LOS speed, m/s) with scale `k`
/// (`FitConfig::loss_scale_mps`). All three equal `r²` for `|r| ≪ k`, as in SciPy's
/// `least_squares` (there scaled by ½).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Loss {
    /// Plain least squares, `ρ = r²` (the paper's Eq. 10).
    #[default]
    Linear,
    /// Huber: `r²` for `|r| ≤ k`, `2k|r| − k²` beyond.
    Huber,
    /// Soft-L1 (pseudo-Huber): `2k² (√(1 + (r/k)²) − 1)`.
    SoftL1,
}

impl Loss {
    /// `ρ(r)`.
    #[inline]
    pub(crate) fn rho(self, r: f64, k: f64) -> f64 {
        match self {
            Loss::Linear => r * r,
            Loss::Huber => {
                let a = r.abs();
                if a <= k { r * r } else { 2.0 * k * a - k * k }
            }
            Loss::SoftL1 => {
                let z = r / k;
                2.0 * k * k * ((1.0 + z * z).sqrt() - 1.0)
            }
        }
    }

    /// The IRLS weight `ρ'(r) / (2r)`: the Gauss–Newton step on `Σ w r²` with these weights
    /// has the gradient of `Σ ρ` exactly, so an accepted step decreases the robust cost.
    #[inline]
    pub(crate) fn weight(self, r: f64, k: f64) -> f64 {
        match self {
            Loss::Linear => 1.0,
            Loss::Huber => {
                let a = r.abs();
                if a <= k { 1.0 } else { k / a }
            }
            Loss::SoftL1 => {
                let z = r / k;
                1.0 / (1.0 + z * z).sqrt()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weight_is_half_the_derivative_over_r() {
        for loss in [Loss::Linear, Loss::Huber, Loss::SoftL1] {
            for r in [-3.0, -0.2, 0.05, 0.4, 2.5] {
                let h = 1e-6;
                let d = (loss.rho(r + h, 0.3) - loss.rho(r - h, 0.3)) / (2.0 * h);
                assert!(
                    (d / (2.0 * r) - loss.weight(r, 0.3)).abs() < 1e-6,
                    "{loss:?} {r}"
                );
            }
        }
    }
}
