//! Probe-volume weighting along a beam: which stretch of the beam one measurement averages over.
//!
//! A lidar measurement at focal distance `f` is `v_los = ∫ W(s) d·V(p + (f + s) d) ds` with
//! `∫ W = 1`. We evaluate it by quadrature with nodes `s_k` and weights `w_k` (sum 1), prepared
//! once per focus point, so a measurement costs `nodes` field evaluations and nothing else.

use crate::error::LidarError;

/// How one measurement averages the wind along its beam.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ProbeVolume {
    /// An ideal point measurement at the focus point (the paper's assumption for fitting).
    Point,
    /// Pulsed lidar (WindCube class, OpenFAST's lidar module): range gate `range_gate_m` (ΔR,
    /// e.g. 30 m) and a Gaussian pulse of full width at half maximum `pulse_fwhm_m`. Weighting
    /// (Banakh & Smalikho; Cariou 2013):
    /// `W(s) = [erf((s + ΔR/2)/r_p) − erf((s − ΔR/2)/r_p)] / (2ΔR)`, `r_p = Δl / (2√ln2)`.
    Pulsed {
        /// Range-gate length ΔR, m.
        range_gate_m: f64,
        /// Pulse full width at half maximum Δl, m.
        pulse_fwhm_m: f64,
    },
    /// Continuous-wave lidar (ZephIR class) focused at `f`: Lorentzian weighting
    /// `W(s) = (Γ/π) / (Γ² + s²)` with half width `Γ = λ f² / (π a²)`, which grows with the
    /// square of the focal distance.
    ContinuousWave {
        /// Laser wavelength λ, m (1.565e-6 for common fibre lasers).
        wavelength_m: f64,
        /// Effective beam radius at the lens a, m (about 0.028 m).
        beam_radius_m: f64,
    },
}

/// The pulsed weighting is cut where it has fallen to below 1e-5 of its peak: `ΔR/2 + 3 r_p`.
const PULSED_TAIL_RADII: f64 = 3.0;
/// The Lorentzian has heavy tails: it is cut at ±20 Γ (96.8 % of its mass) and renormalised.
const LORENTZIAN_HALF_WIDTHS: f64 = 20.0;
/// Nodes never go behind the lidar: the window starts at `−(1 − margin) f`.
const BEHIND_LIDAR_MARGIN: f64 = 0.01;

impl ProbeVolume {
    /// Checks that the parameters are finite and positive.
    pub fn validate(&self) -> Result<(), LidarError> {
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(LidarError::InvalidParameter {
                    field,
                    value,
                    expected: "finite and > 0",
                })
            }
        };
        match *self {
            ProbeVolume::Point => Ok(()),
            ProbeVolume::Pulsed {
                range_gate_m,
                pulse_fwhm_m,
            } => {
                positive("range_gate_m", range_gate_m)?;
                positive("pulse_fwhm_m", pulse_fwhm_m)
            }
            ProbeVolume::ContinuousWave {
                wavelength_m,
                beam_radius_m,
            } => {
                positive("wavelength_m", wavelength_m)?;
                positive("beam_radius_m", beam_radius_m)
            }
        }
    }

    /// Nodes per measurement this volume needs with `nodes` requested (1 for a point).
    pub(crate) fn node_count(&self, nodes: usize) -> usize {
        match self {
            ProbeVolume::Point => 1,
            _ => nodes,
        }
    }

    /// Fills `offsets_m` (along the beam, relative to the focus) and `weights` (sum 1) for a
    /// measurement focused at `focal_distance_m`. Both slices have `node_count` entries.
    pub(crate) fn fill_nodes(
        &self,
        focal_distance_m: f64,
        offsets_m: &mut [f64],
        weights: &mut [f64],
    ) {
        let n = offsets_m.len();
        let behind = -(1.0 - BEHIND_LIDAR_MARGIN) * focal_distance_m;
        match *self {
            ProbeVolume::Point => {
                offsets_m[0] = 0.0;
                weights[0] = 1.0;
            }
            ProbeVolume::Pulsed {
                range_gate_m,
                pulse_fwhm_m,
            } => {
                let r_p = pulse_fwhm_m / (2.0 * std::f64::consts::LN_2.sqrt());
                let half = 0.5 * range_gate_m + PULSED_TAIL_RADII * r_p;
                let lo = (-half).max(behind);
                let h = (half - lo) / n as f64;
                // Midpoint rule on a smooth, compactly cut weighting.
                for k in 0..n {
                    let s = lo + (k as f64 + 0.5) * h;
                    offsets_m[k] = s;
                    weights[k] = libm::erf((s + 0.5 * range_gate_m) / r_p)
                        - libm::erf((s - 0.5 * range_gate_m) / r_p);
                }
                normalise(weights);
            }
            ProbeVolume::ContinuousWave {
                wavelength_m,
                beam_radius_m,
            } => {
                let gamma = wavelength_m * focal_distance_m * focal_distance_m
                    / (std::f64::consts::PI * beam_radius_m * beam_radius_m);
                let hi = LORENTZIAN_HALF_WIDTHS * gamma;
                let lo = (-hi).max(behind);
                // With s = Γ tan θ the Lorentzian weight is uniform in θ, so equal weights at
                // midpoints in θ resolve the sharp peak and the long tails alike.
                let (t_lo, t_hi) = ((lo / gamma).atan(), (hi / gamma).atan());
                let h = (t_hi - t_lo) / n as f64;
                for k in 0..n {
                    offsets_m[k] = gamma * (t_lo + (k as f64 + 0.5) * h).tan();
                    weights[k] = 1.0 / n as f64;
                }
            }
        }
    }
}

fn normalise(weights: &mut [f64]) {
    let total: f64 = weights.iter().sum();
    for w in weights {
        *w /= total;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nodes(p: ProbeVolume, f: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let n = p.node_count(n);
        let (mut s, mut w) = (vec![0.0; n], vec![0.0; n]);
        p.fill_nodes(f, &mut s, &mut w);
        (s, w)
    }

    #[test]
    fn pulsed_weights_are_symmetric_and_sum_to_one() {
        let p = ProbeVolume::Pulsed {
            range_gate_m: 30.0,
            pulse_fwhm_m: 30.0,
        };
        let (s, w) = nodes(p, 500.0, 41);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let mean: f64 = s.iter().zip(&w).map(|(s, w)| s * w).sum();
        assert!(mean.abs() < 1e-9, "centroid {mean}");
        // A linear field along the beam is averaged to its value at the focus.
        let avg: f64 = s.iter().zip(&w).map(|(s, w)| (2.0 + 0.01 * s) * w).sum();
        assert!((avg - 2.0).abs() < 1e-9);
    }

    #[test]
    fn lorentzian_half_width_grows_with_focus_squared() {
        let p = ProbeVolume::ContinuousWave {
            wavelength_m: 1.565e-6,
            beam_radius_m: 0.028,
        };
        // The weight within ±Γ of the focus is (π/2) over the θ-width of the cut window; at
        // f = 100 m the window is cut short behind the focus (at −0.99 f, not −20 Γ).
        for f in [50.0, 100.0] {
            let gamma = 1.565e-6 * f * f / (std::f64::consts::PI * 0.028 * 0.028);
            let (s, w) = nodes(p, f, 2000);
            let inner: f64 = s
                .iter()
                .zip(&w)
                .filter(|(s, _)| s.abs() <= gamma)
                .map(|(_, w)| w)
                .sum();
            let lo = (-20.0 * gamma).max(-0.99 * f);
            let expected = std::f64::consts::FRAC_PI_2 / (20f64.atan() - (lo / gamma).atan());
            assert!(
                (inner - expected).abs() < 2e-3,
                "f {f}: {inner} vs {expected}"
            );
        }
    }

    #[test]
    fn invalid_parameters_are_named() {
        let p = ProbeVolume::Pulsed {
            range_gate_m: 0.0,
            pulse_fwhm_m: 30.0,
        };
        assert!(matches!(
            p.validate(),
            Err(LidarError::InvalidParameter {
                field: "range_gate_m",
                ..
            })
        ));
    }
}
