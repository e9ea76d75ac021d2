//! FLORIS 4.7's `empirical_gauss` velocity deficit (`core/wake_velocity/empirical_gauss.py`,
//! `EmpiricalGaussVelocityDeficit`), run by FLORIS's own `empirical_gauss_solver`
//! (`crate::solver`'s `empirical_gauss` module).
//!
//! With γ the yaw, τ the tilt, `ct` FLORIS's `ct_i`, `m` the wake-induced mixing of the source
//! (the solver's bookkeeping) and x = dx (m):
//!
//! - initial widths `σy0 = σ0_D·D·cos γ`, `σz0 = σ0_D·D·cos τ`;
//! - widths grow piecewise linearly with smoothed corners: `σ = (k0 + g_v·m)·x + σ0 +
//!   Σ_b (k_{b+1} − k_b)·S(x − b·D)`, S FLORIS's `sigmoid_integral` over `smoothing_length_D·D`;
//! - amplitude `C = (1 − sqrt(1 − ct·σy0σz0/(σyσz)·cos γ·cos τ)) / (8·σ0_D²)` (not clipped,
//!   as FLORIS);
//! - deficit fraction `C·exp(−r)`, r the quadratic form of FLORIS's `rCalt` turned by the wind
//!   veer, about the wake centre deflected laterally **and vertically**; the ground's image
//!   (the hub `z_hub` below the ground) is always added as `sqrt(real² + image²)`;
//! - zero unless `dx > 0.1 m` (FLORIS's downstream mask).
//!
//! The AWC keys (`awc_mode`, `awc_wake_exp`, `awc_wake_denominator`) belong to this block in
//! FLORIS: the solver adds `A^awc_wake_exp / awc_wake_denominator` (A the helix amplitude, deg)
//! to a helix turbine's own mixing when `wake.enable_active_wake_mixing` is on. `awc_mode`
//! here is read and kept but unused, as in FLORIS (the per-turbine modes are set-points).

use serde::Deserialize;

use crate::error::{FlorisError, Result};
use crate::turbine::AwcMode;
use crate::wake::{WakeSource, check_param};

use super::VelocityDeficit;

/// The largest number of wake expansion rates we take (`breakpoints_D` one fewer).
pub const MAX_EXPANSION_RATES: usize = 8;

/// `2σ²` of FLORIS's `gaussian_function(C, r, 1, sqrt(0.5))`, as numpy rounds it
/// (`sqrt(0.5)**2` is one ulp above 0.5).
#[inline]
fn two_sigma_squared() -> f64 {
    let s = 0.5f64.sqrt();
    2.0 * (s * s)
}

const BLOCK: &str = "wake_velocity_parameters.empirical_gauss";

/// The parameter block as written in a FLORIS file (`wake_velocity_parameters.empirical_gauss`);
/// the defaults are FLORIS's. [`EmpiricalGaussVelocityDeficit::from_params`] checks it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EmpiricalGaussVelocityParams {
    /// Wake expansion rates, one per stretch between breakpoints.
    pub wake_expansion_rates: Vec<f64>,
    /// Where each next rate takes over, in rotor diameters downstream.
    #[serde(rename = "breakpoints_D")]
    pub breakpoints_d: Vec<f64>,
    /// Initial wake width over the rotor diameter.
    #[serde(rename = "sigma_0_D")]
    pub sigma_0_d: f64,
    /// Length over which the corners between rates are smoothed, in rotor diameters.
    #[serde(rename = "smoothing_length_D")]
    pub smoothing_length_d: f64,
    /// Gain on the wake-induced mixing in the expansion rate.
    pub mixing_gain_velocity: f64,
    /// FLORIS's (unused) model-level AWC mode.
    pub awc_mode: AwcMode,
    /// Exponent on the helix amplitude in the AWC-added mixing.
    pub awc_wake_exp: f64,
    /// Denominator of the AWC-added mixing.
    pub awc_wake_denominator: f64,
}

impl Default for EmpiricalGaussVelocityParams {
    fn default() -> Self {
        Self {
            wake_expansion_rates: vec![0.023, 0.008],
            breakpoints_d: vec![10.0],
            sigma_0_d: 0.28,
            smoothing_length_d: 2.0,
            mixing_gain_velocity: 2.0,
            awc_mode: AwcMode::Baseline,
            awc_wake_exp: 1.2,
            awc_wake_denominator: 400.0,
        }
    }
}

/// The `empirical_gauss` velocity model (checked parameters; `Copy`, so the rates live in a
/// fixed array).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmpiricalGaussVelocityDeficit {
    rates: [f64; MAX_EXPANSION_RATES],
    breakpoints_d: [f64; MAX_EXPANSION_RATES - 1],
    n_rates: usize,
    /// Initial wake width over D.
    pub sigma_0_d: f64,
    /// Smoothing length over D.
    pub smoothing_length_d: f64,
    /// Gain on the wake-induced mixing in the expansion.
    pub mixing_gain_velocity: f64,
    /// FLORIS's model-level `awc_mode` (unused, as in FLORIS).
    pub awc_mode: AwcMode,
    /// Exponent on the helix amplitude.
    pub awc_wake_exp: f64,
    /// Denominator of the AWC-added mixing.
    pub awc_wake_denominator: f64,
    /// The flow field's wind veer (rad), set by the evaluator from the conditions.
    pub wind_veer_rad: f64,
}

impl Default for EmpiricalGaussVelocityDeficit {
    fn default() -> Self {
        Self::from_params(&EmpiricalGaussVelocityParams::default())
            .expect("FLORIS's defaults are valid")
    }
}

impl EmpiricalGaussVelocityDeficit {
    /// Checks a parameter block: every number finite, one more rate than breakpoints (at most
    /// [`MAX_EXPANSION_RATES`]), breakpoints increasing, `sigma_0_D`, `smoothing_length_D` and
    /// `awc_wake_denominator` > 0. Errors name the key.
    pub fn from_params(p: &EmpiricalGaussVelocityParams) -> Result<Self> {
        let n = p.wake_expansion_rates.len();
        if n == 0 || n > MAX_EXPANSION_RATES {
            return Err(FlorisError::InvalidValue {
                field: format!("{BLOCK}.wake_expansion_rates"),
                value: n as f64,
                reason: "must hold 1 to 8 rates",
            });
        }
        if p.breakpoints_d.len() + 1 != n {
            return Err(FlorisError::WrongLength {
                field: format!("{BLOCK}.breakpoints_D"),
                expected: n - 1,
                got: p.breakpoints_d.len(),
            });
        }
        let mut rates = [0.0; MAX_EXPANSION_RATES];
        for (i, (r, &v)) in rates.iter_mut().zip(&p.wake_expansion_rates).enumerate() {
            check_param(BLOCK, &format!("wake_expansion_rates[{i}]"), v)?;
            *r = v;
        }
        let mut breakpoints_d = [0.0; MAX_EXPANSION_RATES - 1];
        for (i, (b, &v)) in breakpoints_d.iter_mut().zip(&p.breakpoints_d).enumerate() {
            check_param(BLOCK, &format!("breakpoints_D[{i}]"), v)?;
            if i > 0 && v <= p.breakpoints_d[i - 1] {
                return Err(FlorisError::InvalidValue {
                    field: format!("{BLOCK}.breakpoints_D[{i}]"),
                    value: v,
                    reason: "breakpoints must be strictly increasing",
                });
            }
            *b = v;
        }
        for (name, v) in [
            ("sigma_0_D", p.sigma_0_d),
            ("smoothing_length_D", p.smoothing_length_d),
            ("awc_wake_denominator", p.awc_wake_denominator),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(FlorisError::InvalidValue {
                    field: format!("{BLOCK}.{name}"),
                    value: v,
                    reason: "must be finite and > 0",
                });
            }
        }
        check_param(BLOCK, "mixing_gain_velocity", p.mixing_gain_velocity)?;
        check_param(BLOCK, "awc_wake_exp", p.awc_wake_exp)?;
        Ok(Self {
            rates,
            breakpoints_d,
            n_rates: n,
            sigma_0_d: p.sigma_0_d,
            smoothing_length_d: p.smoothing_length_d,
            mixing_gain_velocity: p.mixing_gain_velocity,
            awc_mode: p.awc_mode,
            awc_wake_exp: p.awc_wake_exp,
            awc_wake_denominator: p.awc_wake_denominator,
            wind_veer_rad: 0.0,
        })
    }

    /// The wake expansion rates.
    pub fn wake_expansion_rates(&self) -> &[f64] {
        &self.rates[..self.n_rates]
    }

    /// The breakpoints (rotor diameters).
    pub fn breakpoints_d(&self) -> &[f64] {
        &self.breakpoints_d[..self.n_rates - 1]
    }

    pub(crate) fn validate(&self) -> Result<()> {
        check_param(BLOCK, "wind_veer", self.wind_veer_rad)
    }

    /// The mixing a helix turbine adds to its own wake (FLORIS's `awc_added_wake_mixing`):
    /// `A^awc_wake_exp / awc_wake_denominator`, A the amplitude (deg); 0 for `baseline`.
    #[inline]
    pub fn awc_added_mixing(&self, mode: AwcMode, amplitude_deg: f64) -> f64 {
        match mode {
            AwcMode::Helix => amplitude_deg.powf(self.awc_wake_exp) / self.awc_wake_denominator,
            AwcMode::Baseline => 0.0,
        }
    }

    /// σy and σz (m) at `dx_m` (FLORIS's `empirical_gauss_model_wake_width` from each initial
    /// width). The smoothed steps between the rates are the same for both: evaluated once.
    #[inline]
    fn widths_m(&self, p: &EmpiricalGaussPrepared, dx_m: f64) -> (f64, f64) {
        let linear = (self.rates[0] + p.mixing_rate) * dx_m;
        let (mut sy, mut sz) = (linear + p.sigma_y0_m, linear + p.sigma_z0_m);
        for b in 0..self.n_rates - 1 {
            let step = (self.rates[b + 1] - self.rates[b])
                * sigmoid_integral(dx_m, self.breakpoints_d[b] * p.diameter_m, p.smoothing_m);
            sy += step;
            sz += step;
        }
        (sy, sz)
    }
}

/// FLORIS's `sigmoid_integral`: 0 before the smoothing zone, `x − centre` after it, and the
/// polynomial `w·(z⁶ − 3z⁵ + 5/2·z⁴)`, `z = (x − centre)/w + 1/2`, across it (the integral of
/// a smooth step, so the width's slope turns from one rate to the next over `w`).
#[inline]
pub fn sigmoid_integral(x: f64, centre: f64, width: f64) -> f64 {
    let s = x - centre;
    if s > width / 2.0 {
        s
    } else if s >= -width / 2.0 {
        let z = s / width + 0.5;
        width * (z.powf(6.0) - 3.0 * z.powf(5.0) + 5.0 / 2.0 * z.powf(4.0))
    } else {
        0.0
    }
}

/// Per-source quantities of the `empirical_gauss` velocity model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmpiricalGaussPrepared {
    /// Rotor diameter (m).
    pub diameter_m: f64,
    /// σy0 (m).
    pub sigma_y0_m: f64,
    /// σz0 (m).
    pub sigma_z0_m: f64,
    /// The mixing's addition to the first expansion rate, `mixing_gain_velocity · m`.
    pub mixing_rate: f64,
    /// Smoothing length (m).
    pub smoothing_m: f64,
    /// `ct_i`.
    pub ct: f64,
    /// `cos γ · cos τ`.
    pub cos_yaw_cos_tilt: f64,
    /// Twice the hub height (m): a point `dz` above the deflected centre is `dz + 2·z_hub`
    /// above the image's.
    pub two_hub_m: f64,
    /// sin and cos of the wind veer, and sin of twice it (per source, not per cross-section).
    pub sin_veer: f64,
    /// See `sin_veer`.
    pub cos_veer: f64,
    /// See `sin_veer`.
    pub sin_2veer: f64,
}

/// A cross-section of the `empirical_gauss` wake.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmpiricalGaussSlice {
    /// Amplitude `C/(8σ0_D²)`.
    pub amplitude: f64,
    /// The quadratic form's coefficients (FLORIS's `a`, `b`, `c` of `rCalt`).
    pub a: f64,
    /// See `a`.
    pub b: f64,
    /// See `a`.
    pub c: f64,
    /// See [`EmpiricalGaussPrepared::two_hub_m`].
    pub two_hub_m: f64,
}

impl EmpiricalGaussSlice {
    #[inline]
    fn gaussian(&self, dy_m: f64, dz_m: f64) -> f64 {
        let r = self.a * (dy_m * dy_m) - 2.0 * self.b * dy_m * dz_m + self.c * (dz_m * dz_m);
        self.amplitude * (-r / two_sigma_squared()).exp()
    }
}

impl VelocityDeficit for EmpiricalGaussVelocityDeficit {
    type Prepared = EmpiricalGaussPrepared;
    type Slice = EmpiricalGaussSlice;

    #[inline]
    fn prepare(&self, s: &WakeSource) -> EmpiricalGaussPrepared {
        let d = s.rotor_diameter_m;
        // FLORIS flips the yaw sign here; only cos γ enters.
        let cos_yaw = (-s.yaw_rad).cos();
        let cos_tilt = s.tilt_rad.cos();
        let (sin_veer, cos_veer) = self.wind_veer_rad.sin_cos();
        EmpiricalGaussPrepared {
            diameter_m: d,
            sigma_y0_m: self.sigma_0_d * d * cos_yaw,
            sigma_z0_m: self.sigma_0_d * d * cos_tilt,
            mixing_rate: self.mixing_gain_velocity * s.wake_induced_mixing,
            smoothing_m: self.smoothing_length_d * d,
            ct: s.thrust_coefficient,
            cos_yaw_cos_tilt: cos_yaw * cos_tilt,
            two_hub_m: 2.0 * s.hub_height_m,
            sin_veer,
            cos_veer,
            sin_2veer: (2.0 * self.wind_veer_rad).sin(),
        }
    }

    #[inline]
    fn slice(&self, p: &EmpiricalGaussPrepared, dx_m: f64) -> Option<EmpiricalGaussSlice> {
        // FLORIS's `x > x_i + 0.1` (NaN fails it too).
        if dx_m.is_nan() || dx_m <= 0.1 {
            return None;
        }
        let (sy, sz) = self.widths_m(p, dx_m);
        let d = 1.0 - p.ct * (p.sigma_y0_m * p.sigma_z0_m) / (sy * sz) * p.cos_yaw_cos_tilt;
        let c = (1.0 - d.sqrt()) / (8.0 * self.sigma_0_d * self.sigma_0_d);
        let (sin_v, cos_v, sin_2v) = (p.sin_veer, p.cos_veer, p.sin_2veer);
        let (sy2, sz2) = (sy * sy, sz * sz);
        Some(EmpiricalGaussSlice {
            amplitude: c,
            a: cos_v * cos_v / (2.0 * sy2) + sin_v * sin_v / (2.0 * sz2),
            b: -sin_2v / (4.0 * sy2) + sin_2v / (4.0 * sz2),
            c: sin_v * sin_v / (2.0 * sy2) + cos_v * cos_v / (2.0 * sz2),
            two_hub_m: p.two_hub_m,
        })
    }

    #[inline]
    fn slice_fraction(&self, s: &EmpiricalGaussSlice, dy_m: f64, dz_m: f64) -> f64 {
        // FLORIS always includes the ground's image wake (`include_mirror_wake = True`).
        let real = s.gaussian(dy_m, dz_m);
        let image = s.gaussian(dy_m, dz_m + s.two_hub_m);
        (real * real + image * image).sqrt()
    }

    /// Without veer (b = 0) the form separates, `exp(−(a·dy² + c·dz²)/2σ²) =
    /// exp(−a·dy²/2σ²)·exp(−c·dz²/2σ²)`, so an n×n grid costs 3n exponentials (the image's
    /// vertical factor included) instead of 2n² (results equal to rounding).
    #[inline]
    fn slice_fraction_grid(
        &self,
        s: &EmpiricalGaussSlice,
        dys: &[f64],
        dzs: &[f64],
        out: &mut [f64],
    ) {
        const MAX: usize = crate::grid::MAX_TURBINE_GRID_POINTS;
        if s.b != 0.0 || dzs.len() > MAX {
            for (iy, &dy) in dys.iter().enumerate() {
                for (iz, &dz) in dzs.iter().enumerate() {
                    out[iy * dzs.len() + iz] = self.slice_fraction(s, dy, dz);
                }
            }
            return;
        }
        let k = two_sigma_squared();
        let (mut real, mut image) = ([0.0; MAX], [0.0; MAX]);
        for ((r, i), &dz) in real.iter_mut().zip(&mut image).zip(dzs) {
            let dzi = dz + s.two_hub_m;
            *r = (-(s.c * (dz * dz)) / k).exp();
            *i = (-(s.c * (dzi * dzi)) / k).exp();
        }
        let n = dzs.len();
        for (iy, &dy) in dys.iter().enumerate() {
            let ey = s.amplitude * (-(s.a * (dy * dy)) / k).exp();
            for (iz, (r, i)) in real[..n].iter().zip(&image[..n]).enumerate() {
                let (fr, fi) = (ey * r, ey * i);
                out[iy * n + iz] = (fr * fr + fi * fi).sqrt();
            }
        }
    }

    /// Both widths are at most `σ0_D·D + (max rate + g·m)·dx`: each starts at `σ0_D·D·cos ≤
    /// σ0_D·D` and grows with a slope that is a convex combination of the rates (the smoothed
    /// steps between them are nested, each from 0 to 1) plus `g·m`. While the widths never
    /// shrink (every rate plus `g·m` ≥ 0, every smoothing zone downstream of the rotor) and
    /// `0 ≤ ct ≤ 1`, the amplitude is at most `(1 − sqrt(1 − ct))/(8σ0_D²)`; and the slice
    /// test's curvature is at least `1/(2·max(σy, σz)²)` whatever the veer. Unbounded otherwise.
    fn lateral_reach(&self, p: &EmpiricalGaussPrepared, ln_inv: f64) -> super::LateralReach {
        let rates = self.wake_expansion_rates();
        let lowest = rates.iter().copied().fold(f64::INFINITY, f64::min) + p.mixing_rate;
        let highest = rates.iter().copied().fold(f64::NEG_INFINITY, f64::max) + p.mixing_rate;
        let zones_downstream = self
            .breakpoints_d()
            .iter()
            .all(|&b| b * p.diameter_m >= p.smoothing_m / 2.0);
        if !(lowest >= 0.0 && zones_downstream && (0.0..=1.0).contains(&p.ct)) {
            return super::LateralReach::UNBOUNDED;
        }
        let amplitude = (1.0 - (1.0 - p.ct).sqrt()) / (8.0 * self.sigma_0_d * self.sigma_0_d);
        // The Gaussian's 2σ² is FLORIS's `two_sigma_squared` times the width squared.
        let scale = two_sigma_squared().sqrt();
        super::LateralReach::gaussian(
            self.sigma_0_d * p.diameter_m * scale,
            highest * scale,
            ln_inv,
            std::f64::consts::LN_2 + amplitude.ln().max(0.0),
        )
    }

    #[inline]
    fn negligible_at(&self, _: &EmpiricalGaussPrepared, _: f64, _: f64, _: f64) -> bool {
        // No cheap bound from the source alone: the slice test decides.
        false
    }

    #[inline]
    fn slice_negligible(&self, s: &EmpiricalGaussSlice, nearest_dy_m: f64, ln_inv: f64) -> bool {
        // Over every dz, r ≥ dy²·(a − b²/c) (the quadratic form's minimum in dz); each of the
        // two Gaussians is at most |C|·exp(−that), their root sum of squares √2 times that.
        let curvature = s.a - s.b * s.b / s.c;
        let amplitude = s.amplitude.abs();
        if amplitude.is_nan() {
            return false;
        }
        if amplitude == 0.0 {
            return true;
        }
        // max(0, ln C) without the logarithm where C ≤ 1 (the usual case).
        let ln_excess = if amplitude > 1.0 { amplitude.ln() } else { 0.0 };
        nearest_dy_m * nearest_dy_m * curvature / two_sigma_squared()
            > ln_inv + std::f64::consts::LN_2 + ln_excess
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn source(yaw_deg: f64, tilt_deg: f64, mixing: f64) -> WakeSource {
        WakeSource::test_126m(yaw_deg, tilt_deg, mixing)
    }

    #[test]
    fn sigmoid_integral_joins_its_pieces_smoothly() {
        let (c, w) = (1260.0, 252.0);
        // Value and slope continuous at both ends of the zone.
        for edge in [c - w / 2.0, c + w / 2.0] {
            let (lo, hi) = (
                sigmoid_integral(edge - 1e-7, c, w),
                sigmoid_integral(edge + 1e-7, c, w),
            );
            assert!((lo - hi).abs() < 1e-6, "value jump at {edge}");
            let slope = |x: f64| {
                (sigmoid_integral(x + 1e-4, c, w) - sigmoid_integral(x - 1e-4, c, w)) / 2e-4
            };
            assert!(
                (slope(edge - 1e-3) - slope(edge + 1e-3)).abs() < 1e-3,
                "slope jump at {edge}"
            );
        }
        assert_eq!(sigmoid_integral(c - w, c, w), 0.0);
        assert_eq!(sigmoid_integral(c + w, c, w), w);
    }

    /// Unyawed, untilted, no veer: the deficit is symmetric in y about the wake centre.
    #[test]
    fn symmetric_in_y_without_yaw() {
        let m = EmpiricalGaussVelocityDeficit::default();
        let p = m.prepare(&source(0.0, 0.0, 0.01));
        for dx in [200.0, 900.0, 2000.0] {
            let s = m.slice(&p, dx).unwrap();
            for (dy, dz) in [(10.0, 0.0), (60.0, -30.0), (150.0, 40.0)] {
                let (l, r) = (m.slice_fraction(&s, dy, dz), m.slice_fraction(&s, -dy, dz));
                assert!(
                    l > 0.0 && (l - r).abs() <= 1e-15 * l,
                    "dx {dx} dy {dy}: {l} vs {r}"
                );
            }
        }
    }

    /// On the wake axis the deficit decays downstream, and more mixing decays it faster.
    #[test]
    fn deficit_decays_downstream_and_with_mixing() {
        let m = EmpiricalGaussVelocityDeficit::default();
        let calm = m.prepare(&source(0.0, 5.0, 0.0));
        let mixed = m.prepare(&source(0.0, 5.0, 0.02));
        let mut last = f64::INFINITY;
        for k in 1..40 {
            let dx = k as f64 * 63.0;
            let f = m.deficit_fraction(&calm, dx, 0.0, 0.0);
            assert!(f > 0.0 && f < last, "dx {dx}: {f} !< {last}");
            assert!(m.deficit_fraction(&mixed, dx, 0.0, 0.0) < f);
            last = f;
        }
        assert_eq!(m.deficit_fraction(&calm, 0.1, 0.0, 0.0), 0.0);
        assert_eq!(m.deficit_fraction(&calm, -50.0, 0.0, 0.0), 0.0);
    }

    /// The skip test never says "negligible" where a point at that lateral offset is not.
    #[test]
    fn slice_negligible_is_a_true_bound() {
        let m = EmpiricalGaussVelocityDeficit {
            wind_veer_rad: 8f64.to_radians(),
            ..Default::default()
        };
        let p = m.prepare(&source(20.0, 5.0, 0.0));
        let ln_inv = 27.631021115928547;
        for dx in [150.0, 800.0, 3000.0] {
            let s = m.slice(&p, dx).unwrap();
            for dy in [300.0, 600.0, 1200.0, 2500.0] {
                if m.slice_negligible(&s, dy, ln_inv) {
                    for dz in [-300.0, -90.0, 0.0, 50.0, 400.0] {
                        assert!(m.slice_fraction(&s, dy, dz) < (-ln_inv).exp());
                    }
                }
            }
        }
    }

    /// The separable grid (no veer) equals the point-by-point form to rounding; with veer
    /// it is the point-by-point form.
    #[test]
    fn grid_matches_points() {
        for veer_deg in [0.0, 7.0] {
            let m = EmpiricalGaussVelocityDeficit {
                wind_veer_rad: f64::to_radians(veer_deg),
                ..Default::default()
            };
            let p = m.prepare(&source(15.0, 5.0, 0.01));
            let s = m.slice(&p, 700.0).unwrap();
            let (dys, dzs) = ([-80.0, -10.0, 35.0, 90.0], [-60.0, 0.0, 45.0]);
            let mut out = [0.0; 12];
            m.slice_fraction_grid(&s, &dys, &dzs, &mut out);
            for (iy, &dy) in dys.iter().enumerate() {
                for (iz, &dz) in dzs.iter().enumerate() {
                    let f = m.slice_fraction(&s, dy, dz);
                    assert!(
                        (out[iy * 3 + iz] - f).abs() <= 4.0 * f64::EPSILON * f,
                        "{veer_deg}"
                    );
                }
            }
        }
    }

    #[test]
    fn bad_parameters_name_the_key() {
        let p = EmpiricalGaussVelocityParams {
            breakpoints_d: vec![],
            ..Default::default()
        };
        let e = EmpiricalGaussVelocityDeficit::from_params(&p).unwrap_err();
        assert!(e.to_string().contains("breakpoints_D"), "{e}");
        let p = EmpiricalGaussVelocityParams {
            sigma_0_d: -0.1,
            ..Default::default()
        };
        let e = EmpiricalGaussVelocityDeficit::from_params(&p).unwrap_err();
        assert!(e.to_string().contains("sigma_0_D"), "{e}");
        let mut p = EmpiricalGaussVelocityParams::default();
        p.wake_expansion_rates[1] = f64::NAN;
        let e = EmpiricalGaussVelocityDeficit::from_params(&p).unwrap_err();
        assert!(e.to_string().contains("wake_expansion_rates[1]"), "{e}");
    }
}
