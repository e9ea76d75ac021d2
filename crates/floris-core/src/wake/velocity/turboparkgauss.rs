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
//!
//! σ is concave in dx: dσ/d(dx) = A·TI·s/a with a = α + β·x, s = sqrt(a² + 1), so the slope
//! `A·TI·sqrt(1 + 1/a²)` falls as a grows (A ≥ 0, TI > 0, β > 0). Each source's tangent at
//! [`TANGENT_X_D`] diameters is therefore an upper bound on σ at every distance, affine in dx:
//! the solver's cheap skip test ([`VelocityDeficit::negligible_at`]) takes it instead of σ and
//! so costs no logarithm.

use crate::error::Result;
use crate::wake::{WakeSource, check_param};

use super::VelocityDeficit;
use super::jensen::NUM_EPS;

/// Where (in rotor diameters downstream) the tangent bounding σ touches it: wakes meet rotors
/// several diameters downstream, and from 5 to 60 D the tangent at 20 D is within 5 % of σ at
/// FLORIS's defaults (TI 6 %, ct 0.77), within 12 % over ct 0.05–0.97, TI 1–20 %, A ≤ 0.1. At
/// the rotor it over-estimates σ by a fifth or more, which only sends a few more pairs on to
/// the exact test.
pub const TANGENT_X_D: f64 = 20.0;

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
    /// An upper bound on σ affine in dx, `sigma_bound_at_rotor_m + sigma_bound_per_m·dx` (m),
    /// from σ's tangent at [`TANGENT_X_D`] (see the module documentation); NaN where σ is not
    /// concave or not finite (A < 0, TI ≤ 0, ct ∉ (0, 1)): no bound.
    pub sigma_bound_at_rotor_m: f64,
    /// See [`Self::sigma_bound_at_rotor_m`].
    pub sigma_bound_per_m: f64,
}

impl TurboparkGaussPrepared {
    /// σ (m) at `dx_m` downstream or an upper bound on it: the tangent bound where there is
    /// one (no logarithm), else σ itself.
    #[inline]
    fn sigma_or_bound_m(&self, model: &TurboparkGaussVelocityDeficit, dx_m: f64) -> f64 {
        let bound = self.sigma_bound_at_rotor_m + self.sigma_bound_per_m * dx_m;
        if bound.is_finite() {
            bound
        } else {
            model.sigma_m(self, dx_m)
        }
    }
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
        let mut p = TurboparkGaussPrepared {
            diameter_m: s.rotor_diameter_m,
            ct,
            alpha,
            beta,
            a_ti_over_beta: self.a * ti / beta,
            s0: (1.0 + alpha * alpha).sqrt(),
            initial_width: 0.25 * (0.5 * (1.0 + sqrt_1_ct) / sqrt_1_ct).min(3.0).sqrt(),
            two_hub_m: 2.0 * s.hub_height_m,
            sigma_bound_at_rotor_m: f64::NAN,
            sigma_bound_per_m: f64::NAN,
        };
        // The tangent at x_t (see the module documentation): σ(x_t) + slope·(dx − dx_t), slope
        // A·TI·sqrt(1 + 1/a_t²). Widened by 1e-9 relative and 1 µm, far beyond the rounding of
        // σ as `sigma_m` computes it.
        if self.a >= 0.0 && alpha > 0.0 && beta > 0.0 && beta.is_finite() {
            let dx_t = TANGENT_X_D * p.diameter_m;
            let a_t = alpha + beta * TANGENT_X_D;
            let slope = self.a * ti * (1.0 + 1.0 / (a_t * a_t)).sqrt();
            let at_rotor = self.sigma_m(&p, dx_t) - slope * dx_t;
            if at_rotor.is_finite() && slope.is_finite() {
                p.sigma_bound_at_rotor_m = at_rotor * (1.0 + 1e-9) + 1e-6;
                p.sigma_bound_per_m = slope * (1.0 + 1e-9);
            }
        }
        p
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
            // FLORIS's hypot, as the plain root of the sum of squares (a fraction of hypot's
            // cost, within an ulp of it): both terms lie in [0, 1] (C ≤ 1, each Gaussian ≤ 1),
            // so the squares cannot overflow; they underflow only where both terms are below
            // 1e-154, far under the solver's 1e-12 skip tolerance.
            (real * real + image * image).sqrt()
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
        // A larger σ only makes the test below harder to pass: an upper bound on σ keeps it
        // sound.
        let sigma = p.sigma_or_bound_m(self, dx_m);
        // C ≤ 1 and each Gaussian ≤ exp(−dy²/(2σ²)), so the pair's root is ≤ √2 of that.
        // Multiplied out (no division on the path of every rotor pair): the bound's margin
        // covers the rounding this moves.
        nearest_dy_m * nearest_dy_m > (ln_inv + std::f64::consts::LN_2) * (2.0 * sigma * sigma)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn source(ct: f64, ti: f64) -> WakeSource {
        WakeSource {
            thrust_coefficient: ct,
            turbulence_intensity: ti,
            ..WakeSource::test_126m(0.0, 0.0, 0.0)
        }
    }

    /// The tangent lies above σ at every distance (σ is concave), and within 15 % of it from 5
    /// to 60 diameters, where wakes meet rotors; with A < 0 (σ convex) there is no
    /// bound and the exact σ is used.
    #[test]
    fn tangent_bounds_sigma_from_above_and_closely() {
        for a in [0.0, 0.02, 0.04, 0.1] {
            let model = TurboparkGaussVelocityDeficit {
                a,
                include_mirror_wake: true,
            };
            for ct in [0.05, 0.4, 0.77, 0.97] {
                for ti in [0.01, 0.06, 0.2] {
                    let p = model.prepare(&source(ct, ti));
                    assert!(p.sigma_bound_at_rotor_m.is_finite(), "{a} {ct} {ti}");
                    for k in 0..=4000 {
                        let x_d = 200.0 * k as f64 / 4000.0;
                        let dx = x_d * p.diameter_m;
                        let sigma = model.sigma_m(&p, dx);
                        let bound = p.sigma_or_bound_m(&model, dx);
                        assert!(
                            bound >= sigma,
                            "{a} {ct} {ti} at {x_d} D: {bound} < {sigma}"
                        );
                        if (5.0..=60.0).contains(&x_d) {
                            assert!(
                                bound <= 1.15 * sigma,
                                "{a} {ct} {ti} at {x_d} D: {bound} vs {sigma}"
                            );
                        }
                    }
                }
            }
        }
        let convex = TurboparkGaussVelocityDeficit {
            a: -0.02,
            include_mirror_wake: true,
        };
        let p = convex.prepare(&source(0.77, 0.06));
        assert!(p.sigma_bound_at_rotor_m.is_nan());
        assert_eq!(
            p.sigma_or_bound_m(&convex, 900.0),
            convex.sigma_m(&p, 900.0)
        );
    }

    /// The root of the sum of squares is hypot to within an ulp over the fractions' range.
    #[test]
    fn mirror_root_is_hypot_to_an_ulp() {
        let model = TurboparkGaussVelocityDeficit::default();
        let p = model.prepare(&source(0.77, 0.06));
        let s = model.slice(&p, 7.0 * 126.0).unwrap();
        for iy in -40..=40 {
            for iz in -20..=20 {
                let (dy, dz) = (iy as f64 * 6.3, iz as f64 * 4.5);
                let real = s.amplitude * (-(dy * dy + dz * dz) * s.inv_2s2).exp();
                let dzi = dz + s.two_hub_m;
                let image = s.amplitude * (-(dy * dy + dzi * dzi) * s.inv_2s2).exp();
                let h = real.hypot(image);
                let f = model.slice_fraction(&s, dy, dz);
                assert!((f - h).abs() <= h * f64::EPSILON, "{dy} {dz}: {f} vs {h}");
            }
        }
    }
}
