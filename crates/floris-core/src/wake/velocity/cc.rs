//! FLORIS 4.7's `cc` velocity deficit, the cumulative Gauss-curl model
//! (`core/wake_velocity/cumulative_gauss_curl.py`; Bay et al. 2022 after Bastankhah et al. 2021).
//!
//! The model is not a sum of independent wakes: a wake's amplitude depends on the amplitudes
//! of the wakes upstream of it at the same point, so it has its own solver
//! (`solver::cc`, FLORIS's `cc_solver`), which calls the scalar functions here. With `ct` the
//! source's thrust coefficient, TI its turbulence intensity (per rotor point, as FLORIS
//! broadcasts it), x̃ = |dx|/D:
//!
//! - width `σ̃ = (a_s·TI + b_s)·x̃ + (c_s1·ct + c_s2)·sqrt(β)`, `β = ½(1+sqrt(1−ct))/sqrt(1−ct)`
//!   ([`CumulativeGaussCurlVelocityDeficit::sigma_tilde`], FLORIS's `wake_expansion`; in rotor
//!   diameters);
//! - super-Gaussian order `n = a_f·exp(b_f·x̃) + c_f`;
//! - the cumulative term `Λ = Σ_m σ̃_m²/(σ̃²+σ̃_m²)·exp(−Δy²/(2(σ̃²+σ̃_m²)))·exp(−Δz²/(2(σ̃²+σ̃_m²)))·C_m/U₀`
//!   over the upstream sources m (solver-side: FLORIS sums m < i−1 and takes Δy, Δz between
//!   the hubs in metres against σ̃ in diameters, and divides C_m by the local free stream U₀;
//!   we keep all three as FLORIS has them);
//! - amplitude `C = (2^(2/n−1) − sqrt(max(0, 2^(4/n−2) − n·ct·cos γ/(16·Γ(2/n)·σ̃^(4/n)·(1−Λ)²))))·(1−Λ)`
//!   ([`CumulativeGaussCurlVelocityDeficit::amplitude`]);
//! - deficit `U_i·C·exp(−r̃ⁿ/(2σ̃²))`, r̃ the distance from the deflected centre over D, `U_i`
//!   the source's cubic-mean rotor speed; zero behind the rotor plane turned by the yaw
//!   (`x − x_i − (y − y_i)·tan γ < 0.1 m`).
//!
//! `alpha_mod` is read and validated as FLORIS reads it, and, as in FLORIS 4.7, not used.

use crate::error::Result;
use crate::wake::check_param;

/// Parameters of the `cc` velocity model; the defaults are FLORIS's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct CumulativeGaussCurlVelocityDeficit {
    /// Wake expansion: slope against TI.
    pub a_s: f64,
    /// Wake expansion: offset.
    pub b_s: f64,
    /// Initial width: slope against Ct.
    pub c_s1: f64,
    /// Initial width: offset.
    pub c_s2: f64,
    /// Super-Gaussian order: amplitude of its decay.
    pub a_f: f64,
    /// Super-Gaussian order: decay rate per rotor diameter.
    pub b_f: f64,
    /// Super-Gaussian order far downstream.
    pub c_f: f64,
    /// FLORIS's `alpha_mod` (unused by FLORIS 4.7's model, kept for its input files).
    pub alpha_mod: f64,
}

impl Default for CumulativeGaussCurlVelocityDeficit {
    fn default() -> Self {
        Self {
            a_s: 0.179367259,
            b_s: 0.0118889215,
            c_s1: 0.0563691592,
            c_s2: 0.13290157,
            a_f: 3.11,
            b_f: -0.68,
            c_f: 2.41,
            alpha_mod: 1.0,
        }
    }
}

/// Per-source constants of the `cc` wake (one per source rotor point, for its TI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CcSource {
    /// Expansion rate per diameter, `a_s·TI + b_s`.
    pub k: f64,
    /// Initial width over D, `(c_s1·ct + c_s2)·sqrt(β)`.
    pub eps: f64,
    /// Rotor diameter (m).
    pub diameter_m: f64,
}

impl CumulativeGaussCurlVelocityDeficit {
    pub(crate) fn validate(&self) -> Result<()> {
        for (n, v) in [
            ("a_s", self.a_s),
            ("b_s", self.b_s),
            ("c_s1", self.c_s1),
            ("c_s2", self.c_s2),
            ("a_f", self.a_f),
            ("b_f", self.b_f),
            ("c_f", self.c_f),
            ("alpha_mod", self.alpha_mod),
        ] {
            check_param("wake_velocity_parameters.cc", n, v)?;
        }
        Ok(())
    }

    /// The width constants of a source with thrust coefficient `ct`, TI `ti`, diameter `d`.
    #[inline]
    pub fn source(&self, ct: f64, ti: f64, diameter_m: f64) -> CcSource {
        let sqrt_1_ct = (1.0 - ct).sqrt();
        let beta = 0.5 * (1.0 + sqrt_1_ct) / sqrt_1_ct;
        CcSource {
            k: self.a_s * ti + self.b_s,
            eps: (self.c_s1 * ct + self.c_s2) * beta.sqrt(),
            diameter_m,
        }
    }

    /// σ̃ (in rotor diameters) `dx_m` from the source (FLORIS takes |dx|, also upstream).
    #[inline]
    pub fn sigma_tilde(s: &CcSource, dx_m: f64) -> f64 {
        s.k * (dx_m.abs() / s.diameter_m) + s.eps
    }

    /// The super-Gaussian order n at `dx_m` from a source of diameter `diameter_m`.
    #[inline]
    pub fn order(&self, dx_m: f64, diameter_m: f64) -> f64 {
        self.a_f * (self.b_f * (dx_m.abs() / diameter_m)).exp() + self.c_f
    }

    /// The amplitude C at order `n`, width `sigma_tilde`, for `ct·cos γ` = `ct_cos_yaw` and
    /// the cumulative term `lambda` (Λ). The solver evaluates it in the parts of [`CcOrder`].
    #[inline]
    pub fn amplitude(n: f64, sigma_tilde: f64, ct_cos_yaw: f64, lambda: f64) -> f64 {
        let order = CcOrder::new(n);
        order.amplitude(order.width_term(sigma_tilde), ct_cos_yaw, lambda)
    }

    /// One upstream wake's term of Λ (without its `C_m/U₀` factor): `σ̃_m²/S·exp(−Δy²/(2S))·exp(−Δz²/(2S))`,
    /// `S = σ̃² + σ̃_m²`; `dy_m`, `dz_m` the hub offsets in metres as FLORIS has them.
    #[inline]
    pub fn overlap_term(sigma_tilde: f64, sigma_tilde_m: f64, dy_m: f64, dz_m: f64) -> f64 {
        let s = sigma_tilde * sigma_tilde + sigma_tilde_m * sigma_tilde_m;
        let lateral = sigma_tilde_m * sigma_tilde_m / s * (-(dy_m * dy_m) / (2.0 * s)).exp();
        // Hubs at one height (the common case): the vertical factor is exp(−0) = 1 exactly.
        if dz_m == 0.0 {
            lateral
        } else {
            lateral * (-(dz_m * dz_m) / (2.0 * s)).exp()
        }
    }

    /// The deficit fraction of the source's rotor speed at distance `r_m` from the deflected
    /// centre: `C·exp(−(r/D)ⁿ/(2σ̃²))`.
    #[inline]
    pub fn shape(amplitude: f64, n: f64, sigma_tilde: f64, r_m: f64, diameter_m: f64) -> f64 {
        amplitude * (-(r_m / diameter_m).powf(n) / (2.0 * sigma_tilde * sigma_tilde)).exp()
    }

    /// Whether [`Self::shape`] is below `exp(−ln_inv_tolerance)` at every distance ≥
    /// `nearest_m` from the centre for every amplitude of magnitude ≤ `exp(ln_max_amplitude)`:
    /// the exponent `(r/D)ⁿ/(2σ̃²)` grows with r for n > 0, so its value at `nearest_m` bounds
    /// it. Never true for NaN input, a negative distance or n ≤ 0.
    #[inline]
    pub fn shape_negligible(
        ln_max_amplitude: f64,
        n: f64,
        sigma_tilde: f64,
        nearest_m: f64,
        diameter_m: f64,
        ln_inv_tolerance: f64,
    ) -> bool {
        let bound = ln_inv_tolerance + ln_max_amplitude;
        let (x, two_sigma2) = (nearest_m / diameter_m, 2.0 * sigma_tilde * sigma_tilde);
        // x^n ≥ x² for x ≥ 1 and n ≥ 2: a far rotor is settled without the power.
        if n >= 2.0 && x >= 1.0 && x * x / two_sigma2 > bound {
            return true;
        }
        n > 0.0 && nearest_m >= 0.0 && x.powf(n) / two_sigma2 > bound
    }
}

/// The parts of the amplitude C fixed by the super-Gaussian order n (one per source and
/// target distance), so that the solver evaluates the transcendental functions once per
/// distance rather than once per point; the same operations in the same order as FLORIS's
/// one expression, so the same bits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CcOrder {
    /// The order n.
    pub n: f64,
    a1: f64,
    a2: f64,
    /// `16·Γ(2/n)`.
    gamma16: f64,
}

impl CcOrder {
    /// The factors at order `n`.
    #[inline]
    pub fn new(n: f64) -> Self {
        Self {
            n,
            a1: (2.0 / n - 1.0).exp2(),
            a2: (4.0 / n - 2.0).exp2(),
            gamma16: 16.0 * libm::tgamma(2.0 / n),
        }
    }

    /// The width's factor of C's denominator, `16·Γ(2/n)·sign(σ̃)·|σ̃|^(4/n)`.
    #[inline]
    pub fn width_term(&self, sigma_tilde: f64) -> f64 {
        self.gamma16 * sigma_tilde.signum() * sigma_tilde.abs().powf(4.0 / self.n)
    }

    /// C for the width's `width_term`, `ct·cos γ` = `ct_cos_yaw` and Λ = `lambda`:
    /// `(a1 − sqrt(max(0, a2 − n·ct·cos γ/(width_term·(1−Λ)²))))·(1−Λ)`.
    #[inline]
    pub fn amplitude(&self, width_term: f64, ct_cos_yaw: f64, lambda: f64) -> f64 {
        let one_minus = 1.0 - lambda;
        let tmp = self.a2 - self.n * ct_cos_yaw / (width_term * one_minus * one_minus);
        // FLORIS: `tmp * (tmp >= 0)` (slightly negative values at low speeds become 0; NaN
        // stays NaN).
        let tmp = if tmp < 0.0 { 0.0 } else { tmp };
        (self.a1 - tmp.sqrt()) * one_minus
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The amplitude in parts is FLORIS's one expression to the bit, written out here.
    #[test]
    fn amplitude_in_parts_is_the_one_expression() {
        for (n, sigma, ct, lam) in [
            (2.41, 0.31, 0.76, 0.0),
            (5.5, 0.2, 0.9, 0.12),
            (3.1, 1.7, 0.4, -0.03),
            (2.7, 0.05, 0.8, 0.3),
        ] {
            let om: f64 = 1.0 - lam;
            let tmp: f64 = (4.0 / n - 2.0f64).exp2()
                - n * ct
                    / (16.0
                        * libm::tgamma(2.0 / n)
                        * f64::signum(sigma)
                        * f64::abs(sigma).powf(4.0 / n)
                        * om
                        * om);
            let want = ((2.0 / n - 1.0f64).exp2() - tmp.max(0.0).sqrt()) * om;
            let got = CumulativeGaussCurlVelocityDeficit::amplitude(n, sigma, ct, lam);
            assert_eq!(got.to_bits(), want.to_bits(), "n {n} sigma {sigma}");
        }
    }

    /// The shape's skip test is a bound: where it says negligible, no point at that distance
    /// or beyond reaches the tolerance, for any amplitude up to the maximum given.
    #[test]
    fn shape_negligible_is_a_true_bound() {
        type Cc = CumulativeGaussCurlVelocityDeficit;
        let ln_inv = 27.631021115928547;
        let d = 178.3;
        let mut skipped = 0;
        for n in [2.3, 2.41, 3.5, 5.5] {
            for sigma in [0.15, 0.4, 1.2, 2.5] {
                for c_max in [0.0, 1e-3, 0.3, 1.0] {
                    for nearest in [0.0, 50.0, 200.0, 500.0, 1000.0, 3000.0] {
                        if !Cc::shape_negligible(f64::ln(c_max), n, sigma, nearest, d, ln_inv) {
                            continue;
                        }
                        skipped += 1;
                        for r in [nearest, nearest * 1.01 + 1.0, 2.0 * nearest + 10.0] {
                            for c in [c_max, -c_max, 0.5 * c_max] {
                                let f = Cc::shape(c, n, sigma, r, d).abs();
                                assert!(f < (-ln_inv).exp(), "n {n} σ {sigma} r {r}: {f:e}");
                            }
                        }
                    }
                }
            }
        }
        assert!(skipped > 20, "the test skipped almost nothing ({skipped})");
        assert!(!Cc::shape_negligible(f64::NAN, 2.4, 0.3, 1e4, d, ln_inv));
        assert!(!Cc::shape_negligible(0.0, 2.4, 0.3, -1.0, d, ln_inv));
        assert!(!Cc::shape_negligible(0.5, 2.4, f64::NAN, 1e4, d, ln_inv));
    }

    /// A lone wake (Λ = 0) far downstream, where n → c_f: the amplitude is Blondel's
    /// super-Gaussian mass balance, checked against the closed form at n = 2 (Gaussian):
    /// C = 1 − sqrt(1 − ct/(8σ̃²)).
    #[test]
    fn gaussian_limit_is_the_bastankhah_amplitude() {
        let (ct, sigma) = (0.7, 0.6);
        let c = CumulativeGaussCurlVelocityDeficit::amplitude(2.0, sigma, ct, 0.0);
        let want = 1.0 - (1.0 - ct / (8.0 * sigma * sigma)).sqrt();
        assert!((c - want).abs() < 1e-14, "{c} vs {want}");
        // Λ scales the deficit down: the amplitude at Λ is (1−Λ)·(the amplitude with ct/(1−Λ)²).
        let lam = 0.2;
        let c_l = CumulativeGaussCurlVelocityDeficit::amplitude(2.0, sigma, ct, lam);
        let want_l = (1.0 - lam)
            * CumulativeGaussCurlVelocityDeficit::amplitude(2.0, sigma, ct / (0.64), 0.0);
        assert!((c_l - want_l).abs() < 1e-14);
    }
}
