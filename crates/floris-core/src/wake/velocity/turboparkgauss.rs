//! FLORIS 4.7's `turboparkgauss` velocity deficit (`core/wake_velocity/turboparkgauss.py`):
//! TurbOPark with a Gaussian profile (Pedersen et al. 2022, J. Phys. Conf. Ser. 2265 022063).
//!
//! With `ct` FLORIS's `ct_i`, TI the source's turbulence intensity and x = dx/D:
//!
//! - `α = 1.5·TI`, `β = 0.8·TI/sqrt(ct)` (Frandsen's constants);
//! - `ε = 0.25·sqrt(min(½(1 + sqrt(1−ct))/sqrt(1−ct), 3))` (the initial width, saturated at 3
//!   as Ørsted's code does);
//! - `σ/D = ε + A·TI/β·(s(x) − s(0) − ln((s(x)+1)·α / ((s(0)+1)·(α+βx))))`,
//!   `s(x) = sqrt((α+βx)² + 1)`;
//! - amplitude `C = 1 − sqrt(clip(1 − ct/(8(σ/D)²), 0, 1))`, deficit fraction
//!   `C·exp(−r²/(2σ²))` with r the distance from the **undeflected** hub axis (FLORIS's model
//!   ignores the deflection field); with `include_mirror_wake`, the hypot of that and the same
//!   Gaussian about the ground image of the hub, `z_hub` below the ground (FLORIS's `z + z_i`),
//!   downstream only (`dx ≥ 0.001 m`).

use crate::error::Result;
use crate::wake::{WakeSource, check_param};

use super::VelocityDeficit;
use super::jensen::NUM_EPS;

/// Parameters of the `turboparkgauss` velocity model; the defaults are FLORIS's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct TurboparkGaussVelocityDeficit {
    /// Wake-expansion calibration constant.
    #[serde(rename = "A")]
    pub a: f64,
    /// Adds the ground's image wake.
    pub include_mirror_wake: bool,
}

impl Default for TurboparkGaussVelocityDeficit {
    fn default() -> Self {
        Self {
            a: 0.04,
            include_mirror_wake: true,
        }
    }
}

impl TurboparkGaussVelocityDeficit {
    pub(crate) fn validate(&self) -> Result<()> {
        check_param("wake_velocity_parameters.turboparkgauss", "A", self.a)
    }

    /// σ (m) at `dx_m` downstream.
    #[inline]
    fn sigma_m(&self, p: &TurboparkGaussPrepared, dx_m: f64) -> f64 {
        let x_d = dx_m / p.diameter_m;
        let ab = p.alpha + p.beta * x_d;
        let s = (ab * ab + 1.0).sqrt();
        let added =
            p.a_ti_over_beta * (s - p.s0 - (((s + 1.0) * p.alpha) / ((p.s0 + 1.0) * ab)).ln());
        (p.initial_width + added) * p.diameter_m
    }
}

/// Per-source quantities of the `turboparkgauss` model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurboparkGaussPrepared {
    /// Rotor diameter (m).
    pub diameter_m: f64,
    /// FLORIS's `ct_i`.
    pub ct: f64,
    /// α = 1.5·TI.
    pub alpha: f64,
    /// β = 0.8·TI/sqrt(ct).
    pub beta: f64,
    /// `A·TI/β`.
    pub a_ti_over_beta: f64,
    /// `sqrt(1 + α²)`.
    pub s0: f64,
    /// ε, the initial width over D.
    pub initial_width: f64,
    /// Twice the hub height (m): a point `dz` above the hub is `dz + 2·z_hub` above the image.
    pub two_hub_m: f64,
}

/// A cross-section of the `turboparkgauss` wake.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurboparkGaussSlice {
    /// Amplitude C.
    pub amplitude: f64,
    /// `1/(2σ²)`.
    pub inv_2s2: f64,
    /// See [`TurboparkGaussPrepared::two_hub_m`].
    pub two_hub_m: f64,
    /// Whether the image wake is added.
    pub mirror: bool,
}

impl VelocityDeficit for TurboparkGaussVelocityDeficit {
    type Prepared = TurboparkGaussPrepared;
    type Slice = TurboparkGaussSlice;

    #[inline]
    fn prepare(&self, s: &WakeSource) -> TurboparkGaussPrepared {
        let ct = s.thrust_coefficient;
        let ti = s.turbulence_intensity;
        let alpha = 1.5 * ti;
        let beta = 0.8 * ti / ct.sqrt();
        let sqrt_1_ct = (1.0 - ct).sqrt();
        TurboparkGaussPrepared {
            diameter_m: s.rotor_diameter_m,
            ct,
            alpha,
            beta,
            a_ti_over_beta: self.a * ti / beta,
            s0: (1.0 + alpha * alpha).sqrt(),
            initial_width: 0.25 * (0.5 * (1.0 + sqrt_1_ct) / sqrt_1_ct).min(3.0).sqrt(),
            two_hub_m: 2.0 * s.hub_height_m,
        }
    }

    #[inline]
    fn slice(&self, p: &TurboparkGaussPrepared, dx_m: f64) -> Option<TurboparkGaussSlice> {
        if dx_m.is_nan() || dx_m < NUM_EPS {
            return None;
        }
        let sigma = self.sigma_m(p, dx_m);
        let s_d = sigma / p.diameter_m;
        Some(TurboparkGaussSlice {
            amplitude: 1.0 - (1.0 - p.ct / (8.0 * s_d * s_d)).clamp(0.0, 1.0).sqrt(),
            inv_2s2: 1.0 / (2.0 * sigma * sigma),
            two_hub_m: p.two_hub_m,
            mirror: self.include_mirror_wake,
        })
    }

    #[inline]
    fn slice_fraction(&self, s: &TurboparkGaussSlice, dy_m: f64, dz_m: f64) -> f64 {
        let dy2 = dy_m * dy_m;
        let real = s.amplitude * (-(dy2 + dz_m * dz_m) * s.inv_2s2).exp();
        let f = if s.mirror {
            let dzi = dz_m + s.two_hub_m;
            let image = s.amplitude * (-(dy2 + dzi * dzi) * s.inv_2s2).exp();
            real.hypot(image)
        } else {
            real
        };
        // FLORIS's `nan_to_num` (ct = 0 gives 0/0 in β).
        if f.is_nan() { 0.0 } else { f }
    }

    #[inline]
    fn negligible_at(
        &self,
        p: &TurboparkGaussPrepared,
        dx_m: f64,
        nearest_dy_m: f64,
        ln_inv: f64,
    ) -> bool {
        if dx_m.is_nan() || dx_m < NUM_EPS {
            return true;
        }
        let sigma = self.sigma_m(p, dx_m);
        // C ≤ 1 and each Gaussian ≤ exp(−dy²/(2σ²)), so the hypot is ≤ √2 of that.
        nearest_dy_m * nearest_dy_m / (2.0 * sigma * sigma) > ln_inv + std::f64::consts::LN_2
    }

    #[inline]
    fn slice_negligible(&self, s: &TurboparkGaussSlice, nearest_dy_m: f64, ln_inv: f64) -> bool {
        nearest_dy_m * nearest_dy_m * s.inv_2s2 > ln_inv + std::f64::consts::LN_2
    }

    /// σ ≤ ε·D + max(A, 0)·(TI + 2/3)·dx: with a = α + β·x and s = sqrt(a² + 1), dσ/d(dx) =
    /// A·TI·(a/(s + 1) + 1/a) and a/(s + 1) < 1, 1/a ≤ 1/α = 1/(1.5·TI). ε grows with ct (and
    /// saturates at 0.25·√3), the slope with TI; the fraction is ≤ √2·exp(−dy²/(2σ²)) as in
    /// [`Self::slice_negligible`].
    #[inline]
    fn lateral_reach(&self, p: &TurboparkGaussPrepared, ln_inv: f64) -> super::LateralReach {
        let ti = p.alpha / 1.5;
        super::LateralReach::gaussian(
            p.initial_width * p.diameter_m,
            self.a.max(0.0) * (ti + 2.0 / 3.0),
            ln_inv,
            std::f64::consts::LN_2,
        )
    }
}
