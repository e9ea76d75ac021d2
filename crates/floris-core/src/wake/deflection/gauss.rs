//! FLORIS 4.7's `gauss` deflection (`core/wake_deflection/gauss.py`), tilt 0; the wind veer
//! narrows the initial lateral width, `σy0 = σz0·cos γ·cos(veer)`.
//!
//! FLORIS evaluates it with the yaw sign flipped (`yaw_i *= -1`); we do the same, so a positive
//! (FLORIS) yaw gives a negative y' offset. With γ' = −γ and `ct` FLORIS's `ct_i`:
//!
//! - `x0 = D·cos γ'·(1+sqrt(1−ct·cos γ')) / (√2·(4α·TI + 2β(1−sqrt(1−ct))))`;
//! - `θ0 = dm·0.3·γ'/cos γ'·(1 − sqrt(1 − ct·cos γ'))`, `δ0 = tan θ0 · x0`;
//! - near wake (`0 ≤ dx ≤ x0`): `δ = dx/x0·δ0 + ad + bd·dx`;
//! - far wake (`dx > x0`): `δ = δ0 + θ0·E0/5.2·sqrt(σy0σz0/(ky kz M0))·ln(…) + ad + bd·dx`.
//!
//! Note the deflection's `x0` and `σz0` differ from the velocity model's (an extra `cos γ` under
//! the square roots): that is FLORIS's code, kept as is.

use crate::error::Result;
use crate::wake::{WakeSource, check_param};

use super::Deflection;

/// `exp(1/12)` and `exp(1/3)`, the constants of E0.
const EXP_1_12: f64 = 1.086904049521229;
const EXP_1_3: f64 = 1.3956124250860895;

/// Parameters of the `gauss` deflection model; the defaults are FLORIS's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaussDeflection {
    /// Lateral offset added to the deflection (m).
    pub ad: f64,
    /// Lateral offset growth per metre downstream.
    pub bd: f64,
    /// Near/far-wake boundary: turbulence dependence.
    pub alpha: f64,
    /// Near/far-wake boundary: induction dependence.
    pub beta: f64,
    /// Wake expansion: slope against TI.
    pub ka: f64,
    /// Wake expansion: offset.
    pub kb: f64,
    /// Deflection multiplier.
    pub dm: f64,
    /// `cos(wind_veer)`: a flow-field quantity FLORIS passes to this model, set by the
    /// evaluator from the conditions (not a YAML parameter).
    #[serde(skip)]
    pub cos_wind_veer: f64,
}

impl Default for GaussDeflection {
    fn default() -> Self {
        Self {
            ad: 0.0,
            bd: 0.0,
            alpha: 0.58,
            beta: 0.077,
            ka: 0.38,
            kb: 0.004,
            dm: 1.0,
            cos_wind_veer: 1.0,
        }
    }
}

/// Per-source quantities of the `gauss` deflection model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussDeflectionPrepared {
    x0_m: f64,
    delta0_m: f64,
    sigma_y0_m: f64,
    sigma_z0_m: f64,
    k: f64,
    sqrt_m0: f64,
    /// `θ0·E0/5.2·sqrt(σy0σz0/(ky kz M0))`.
    far_gain_m: f64,
    ad: f64,
    bd: f64,
}

impl GaussDeflection {
    pub(crate) fn validate(&self) -> Result<()> {
        for (n, v) in [
            ("ad", self.ad),
            ("bd", self.bd),
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("ka", self.ka),
            ("kb", self.kb),
            ("dm", self.dm),
        ] {
            check_param("wake_deflection_parameters.gauss", n, v)?;
        }
        Ok(())
    }
}

impl Deflection for GaussDeflection {
    type Prepared = GaussDeflectionPrepared;

    #[inline]
    fn prepare(&self, s: &WakeSource) -> GaussDeflectionPrepared {
        let ct = s.thrust_coefficient;
        let d = s.rotor_diameter_m;
        let ti = s.turbulence_intensity;
        let yaw = -s.yaw_rad;
        let cos_yaw = yaw.cos();
        let sqrt_1_ct = (1.0 - ct).sqrt();
        let sqrt_1_ct_cos = (1.0 - ct * cos_yaw).sqrt();
        let ur_over_u = ct * cos_yaw / (2.0 * (1.0 - sqrt_1_ct_cos));
        let x0_m = d * (cos_yaw * (1.0 + sqrt_1_ct_cos))
            / (std::f64::consts::SQRT_2
                * (4.0 * self.alpha * ti + 2.0 * self.beta * (1.0 - sqrt_1_ct)));
        let k = self.ka * ti + self.kb;
        let c0 = 1.0 - sqrt_1_ct;
        let m0 = c0 * (2.0 - c0);
        let e0 = c0 * c0 - 3.0 * EXP_1_12 * c0 + 3.0 * EXP_1_3;
        let sigma_z0_m = d * 0.5 * (ur_over_u / (1.0 + sqrt_1_ct)).sqrt();
        let sigma_y0_m = sigma_z0_m * cos_yaw * self.cos_wind_veer;
        let theta_c0 = self.dm * (0.3 * yaw / cos_yaw) * (1.0 - sqrt_1_ct_cos);
        let delta0_m = theta_c0.tan() * x0_m;
        let far_gain_m = theta_c0 * e0 / 5.2 * (sigma_y0_m * sigma_z0_m / (k * k * m0)).sqrt();
        GaussDeflectionPrepared {
            x0_m,
            delta0_m,
            sigma_y0_m,
            sigma_z0_m,
            k,
            sqrt_m0: m0.sqrt(),
            far_gain_m,
            ad: self.ad,
            bd: self.bd,
        }
    }

    #[inline]
    fn deflection_m(&self, p: &GaussDeflectionPrepared, dx_m: f64) -> f64 {
        if dx_m < 0.0 {
            0.0
        } else if dx_m <= p.x0_m {
            dx_m / p.x0_m * p.delta0_m + (p.ad + p.bd * dx_m)
        } else {
            let grow = p.k * (dx_m - p.x0_m);
            let sy = grow + p.sigma_y0_m;
            let sz = grow + p.sigma_z0_m;
            let mid = (sy * sz / (p.sigma_y0_m * p.sigma_z0_m)).sqrt();
            let num = (1.6 + p.sqrt_m0) * (1.6 * mid - p.sqrt_m0);
            let den = (1.6 - p.sqrt_m0) * (1.6 * mid + p.sqrt_m0);
            p.delta0_m + p.far_gain_m * (num / den).ln() + (p.ad + p.bd * dx_m)
        }
    }

    fn deflection_bound_m(&self, p: &GaussDeflectionPrepared, dx_max_m: f64) -> f64 {
        // The core deflection (without ad + bd·dx) grows monotonically in magnitude with dx:
        // linearly in the near wake, through an increasing logarithm in the far wake.
        let dx = dx_max_m.max(0.0);
        let core = self.deflection_m(p, dx) - (p.ad + p.bd * dx);
        core.abs() + p.ad.abs() + p.bd.abs() * dx
    }
}
