//! FLORIS 4.7's `gauss` velocity deficit (`core/wake_velocity/gauss.py`), wind veer 0.
//!
//! With `ct` FLORIS's `ct_i` (already `Ct·cos γ` for the cosine-loss turbine), γ the yaw:
//!
//! - initial widths `σz0 = D/2·sqrt(uR/(U+u0))` with `uR = U·ct/(2(1−sqrt(1−ct)))`,
//!   `u0 = U·sqrt(1−ct)` (U cancels), `σy0 = σz0·cos γ`;
//! - far-wake start `x0 = D·cos γ·(1+sqrt(1−ct)) / (√2·(4α·TI + 2β(1−sqrt(1−ct))))`;
//! - near wake (`0.1 m < dx < x0`): widths blend linearly from `0.501·D·sqrt(ct/2)` to `σ0`;
//!   far wake (`dx ≥ x0`): `σ = k·(dx−x0) + σ0` with `k = ka·TI + kb`;
//! - deficit fraction `C·exp(−(dy−δ)²/(2σy²) − dz²/(2σz²))` with
//!   `C = 1 − sqrt(clip(1 − ct·cos γ·D²/(8σyσz), 0, 1))`.

use crate::error::Result;
use crate::wake::{WakeSource, check_param};

use super::VelocityDeficit;

/// Parameters of the `gauss` velocity model; the defaults are FLORIS's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaussVelocityDeficit {
    /// Near/far-wake boundary: turbulence dependence.
    pub alpha: f64,
    /// Near/far-wake boundary: induction dependence.
    pub beta: f64,
    /// Wake expansion: slope against TI.
    pub ka: f64,
    /// Wake expansion: offset.
    pub kb: f64,
}

impl Default for GaussVelocityDeficit {
    fn default() -> Self {
        Self {
            alpha: 0.58,
            beta: 0.077,
            ka: 0.38,
            kb: 0.004,
        }
    }
}

/// Per-source quantities of the `gauss` velocity model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussPrepared {
    /// Far-wake start, downstream of the hub (m).
    pub x0_m: f64,
    /// Initial lateral width σy0 (m).
    pub sigma_y0_m: f64,
    /// Initial vertical width σz0 (m).
    pub sigma_z0_m: f64,
    /// Width at the rotor in the near-wake blend, `0.501·D·sqrt(ct/2)` (m).
    pub sigma_rotor_m: f64,
    /// Expansion rate k = ka·TI + kb.
    pub k: f64,
    /// `ct·cos γ·D²/8`, the numerator of the amplitude term.
    pub ct_d2_over_8: f64,
}

impl GaussVelocityDeficit {
    pub(crate) fn validate(&self) -> Result<()> {
        for (n, v) in [
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("ka", self.ka),
            ("kb", self.kb),
        ] {
            check_param("wake_velocity_parameters.gauss", n, v)?;
        }
        Ok(())
    }

    #[inline]
    fn sigmas(&self, p: &GaussPrepared, dx_m: f64) -> Option<(f64, f64)> {
        if dx_m >= p.x0_m {
            let grow = p.k * (dx_m - p.x0_m);
            Some((grow + p.sigma_y0_m, grow + p.sigma_z0_m))
        } else if dx_m > 0.1 {
            // FLORIS's near-wake mask is `x > xR + 0.1`: the bump keeps a rotor out of its own wake.
            let up = dx_m / p.x0_m;
            let down = (p.x0_m - dx_m) / p.x0_m;
            Some((
                down * p.sigma_rotor_m + up * p.sigma_y0_m,
                down * p.sigma_rotor_m + up * p.sigma_z0_m,
            ))
        } else {
            None
        }
    }
}

/// A cross-section of the `gauss` wake at one downstream distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussSlice {
    /// Lateral width σy (m).
    pub sigma_y_m: f64,
    /// Amplitude C of the Gaussian (deficit fraction on the wake centre line).
    pub amplitude: f64,
    /// `1/(2σy²)`.
    pub inv_2sy2: f64,
    /// `1/(2σz²)`.
    pub inv_2sz2: f64,
}

impl VelocityDeficit for GaussVelocityDeficit {
    type Prepared = GaussPrepared;
    type Slice = GaussSlice;

    #[inline]
    fn prepare(&self, s: &WakeSource) -> GaussPrepared {
        let ct = s.thrust_coefficient;
        let d = s.rotor_diameter_m;
        // FLORIS flips the yaw sign in this model; only cos γ enters, so the sign is moot.
        let cos_yaw = s.yaw_rad.cos();
        let sqrt_1_ct = (1.0 - ct).sqrt();
        let ur_over_u = ct / (2.0 * (1.0 - sqrt_1_ct));
        let sigma_z0_m = d * 0.5 * (ur_over_u / (1.0 + sqrt_1_ct)).sqrt();
        let sigma_y0_m = sigma_z0_m * cos_yaw;
        let x0_m = d * cos_yaw * (1.0 + sqrt_1_ct)
            / (std::f64::consts::SQRT_2
                * (4.0 * self.alpha * s.turbulence_intensity
                    + 2.0 * self.beta * (1.0 - sqrt_1_ct)));
        GaussPrepared {
            x0_m,
            sigma_y0_m,
            sigma_z0_m,
            sigma_rotor_m: 0.501 * d * (ct / 2.0).sqrt(),
            k: self.ka * s.turbulence_intensity + self.kb,
            ct_d2_over_8: ct * cos_yaw * d * d / 8.0,
        }
    }

    #[inline]
    fn slice(&self, p: &GaussPrepared, dx_m: f64) -> Option<GaussSlice> {
        let (sy, sz) = self.sigmas(p, dx_m)?;
        Some(GaussSlice {
            sigma_y_m: sy,
            amplitude: 1.0 - (1.0 - p.ct_d2_over_8 / (sy * sz)).clamp(0.0, 1.0).sqrt(),
            inv_2sy2: 1.0 / (2.0 * sy * sy),
            inv_2sz2: 1.0 / (2.0 * sz * sz),
        })
    }

    #[inline]
    fn slice_fraction(&self, s: &GaussSlice, dy_m: f64, dz_m: f64) -> f64 {
        let r2 = dy_m * dy_m * s.inv_2sy2 + dz_m * dz_m * s.inv_2sz2;
        s.amplitude * (-r2).exp()
    }

    /// The Gaussian is separable: exp(−a·dy² − c·dz²) = exp(−a·dy²)·exp(−c·dz²), so an n×n
    /// grid costs 2n exponentials instead of n² (results equal to rounding).
    #[inline]
    fn slice_fraction_grid(&self, s: &GaussSlice, dys: &[f64], dzs: &[f64], out: &mut [f64]) {
        const MAX: usize = crate::grid::MAX_TURBINE_GRID_POINTS;
        if dzs.len() > MAX {
            for (iy, &dy) in dys.iter().enumerate() {
                for (iz, &dz) in dzs.iter().enumerate() {
                    out[iy * dzs.len() + iz] = self.slice_fraction(s, dy, dz);
                }
            }
            return;
        }
        let mut ez = [0.0; MAX];
        for (e, &dz) in ez.iter_mut().zip(dzs) {
            *e = (-(dz * dz * s.inv_2sz2)).exp();
        }
        for (iy, &dy) in dys.iter().enumerate() {
            let ey = s.amplitude * (-(dy * dy * s.inv_2sy2)).exp();
            for (iz, e) in ez[..dzs.len()].iter().enumerate() {
                out[iy * dzs.len() + iz] = ey * e;
            }
        }
    }

    #[inline]
    fn negligible_at(&self, p: &GaussPrepared, dx_m: f64, nearest_dy_m: f64, ln_inv: f64) -> bool {
        match self.sigmas(p, dx_m) {
            Some((sy, _)) => nearest_dy_m * nearest_dy_m > ln_inv * (2.0 * sy * sy),
            None => true,
        }
    }

    #[inline]
    fn slice_negligible(&self, s: &GaussSlice, nearest_dy_m: f64, ln_inv_tolerance: f64) -> bool {
        // C ≤ 1 and the vertical factor ≤ 1, so fraction ≤ exp(−dy²/(2σy²)).
        nearest_dy_m * nearest_dy_m * s.inv_2sy2 > ln_inv_tolerance
    }

    /// σy ≤ max(σz0, σ_rotor) + max(k, 0)·dx: the near wake blends σ_rotor into σy0 = σz0·cos γ
    /// ≤ σz0, the far wake grows from σy0 at x0 ≥ 0 with slope k. σz0 = D/(2√2) whatever the
    /// thrust (uR/(U+u0) = ½), σ_rotor grows with ct, the slope bound max(ka, 0)·TI + max(kb, 0)
    /// with TI; the yaw only narrows the wake. Unbounded where ct ∉ (0, 1) (no σz0).
    #[inline]
    fn lateral_reach(&self, p: &GaussPrepared, ln_inv_tolerance: f64) -> super::LateralReach {
        // k = ka·TI + kb, so TI = (k − kb)/ka; rebuild the slope bound from it.
        let ti = if self.ka != 0.0 {
            ((p.k - self.kb) / self.ka).max(0.0)
        } else {
            0.0
        };
        let slope = self.ka.max(0.0) * ti + self.kb.max(0.0);
        let at_rotor = if p.x0_m >= 0.0 && p.x0_m.is_finite() && p.sigma_z0_m.is_finite() {
            p.sigma_z0_m.max(p.sigma_rotor_m)
        } else {
            f64::NAN
        };
        super::LateralReach::gaussian(at_rotor, slope, ln_inv_tolerance, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The separable grid is exactly the product of the two 1-D factors, point by point
    /// (what `slice_fraction` gives differs from it only by rounding).
    #[test]
    fn grid_is_the_separable_product_bit_for_bit() {
        let model = GaussVelocityDeficit::default();
        let slice = GaussSlice {
            sigma_y_m: 60.0,
            amplitude: 0.3,
            inv_2sy2: 1.0 / (2.0 * 60.0 * 60.0),
            inv_2sz2: 1.0 / (2.0 * 55.0 * 55.0),
        };
        let dys = [-61.7, -17.2, 27.3, 80.0];
        for dzs in [
            vec![-44.5, 0.0, 44.5],
            vec![-44.5, 0.1, 44.5 + 1e-9],
            vec![-66.0, -22.0, 22.0, 66.0],
            vec![3.0],
        ] {
            let mut out = vec![0.0; dys.len() * dzs.len()];
            model.slice_fraction_grid(&slice, &dys, &dzs, &mut out);
            for (iy, &dy) in dys.iter().enumerate() {
                for (iz, &dz) in dzs.iter().enumerate() {
                    let ey = slice.amplitude * (-(dy * dy * slice.inv_2sy2)).exp();
                    let ez = (-(dz * dz * slice.inv_2sz2)).exp();
                    assert_eq!(out[iy * dzs.len() + iz].to_bits(), (ey * ez).to_bits());
                }
            }
        }
    }
}
