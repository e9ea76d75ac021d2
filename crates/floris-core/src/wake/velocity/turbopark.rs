//! FLORIS 4.7's `turbopark` velocity deficit (`core/wake_velocity/turbopark.py`): TurbOPark
//! (Nygaard et al. 2020, J. Phys. Conf. Ser. 1618 062072; Ørsted's reference code) with the
//! rotor-averaged Gaussian deficit.
//!
//! Unlike the point models, a `turbopark` deficit is already a rotor average: the deficit of an
//! upstream wake on a downstream rotor of radius R is `C·F(r/σ, R/σ)`, with r the distance of
//! the wake centre from the rotor's hub, σ the wake width and
//!
//! `F(d, ρ) = 1/(πρ²) ∬_{|p| ≤ ρ} exp(−|p − d·e|²/2) dA`
//!
//! the mean of a unit Gaussian over a disc of radius ρ whose centre lies d from the Gaussian's
//! (`F(d, 0) = exp(−d²/2)`). FLORIS reads F from a table on d ∈ [0, 10], ρ ∈ [0, 20] in
//! steps of 0.01 (`turbopark_lookup_table.mat`) and interpolates it bilinearly (scipy's
//! `RegularGridInterpolator`, `linear`, NaN outside, which the model turns into 0). We compute
//! the same table ourselves ([`overlap`], [`OverlapTable`]): each node once, on first use.
//! Its farm solver is `solver::turbopark` (FLORIS's `turbopark_solver`). With ct the
//! source's thrust coefficient, TI its turbulence intensity and x the distance over its
//! diameter D:
//!
//! - `α = 1.5·TI`, `β = 0.8·TI/sqrt(ct)` (Frandsen);
//! - `σ/D = ε + A·TI/β·(s(x) − s(0) − ln((s(x)+1)·α/((s(0)+1)·(α+βx))))`,
//!   `s(x) = sqrt((α+βx)² + 1)`, `ε = 0.25·sqrt(½(1+sqrt(1−ct))/sqrt(1−ct))` (FLORIS 4.7's
//!   `np.min(…, 3, keepdims=True)` is a minimum over an axis of length one, not a cap at 3,
//!   so ε is not saturated here, unlike `turboparkgauss`);
//! - `C = 1 − sqrt(1 − ct/(8(σ/D)²))` (NaN, hence no deficit, where the root is imaginary);
//! - a wake acts on a rotor only if `sigma_max_rel·σ/2 + R > r`, downstream only.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::Result;
use crate::wake::check_param;

/// Parameters of the `turbopark` velocity model; the defaults are FLORIS's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct TurbOParkVelocityDeficit {
    /// Wake-expansion calibration constant.
    #[serde(rename = "A")]
    pub a: f64,
    /// The effective wake width, in σ, beyond which a wake is taken not to reach a rotor.
    pub sigma_max_rel: f64,
}

impl Default for TurbOParkVelocityDeficit {
    fn default() -> Self {
        Self {
            a: 0.04,
            sigma_max_rel: 4.0,
        }
    }
}

impl TurbOParkVelocityDeficit {
    pub(crate) fn validate(&self) -> Result<()> {
        check_param("wake_velocity_parameters.turbopark", "A", self.a)?;
        check_param(
            "wake_velocity_parameters.turbopark",
            "sigma_max_rel",
            self.sigma_max_rel,
        )
    }

    /// The wake width σ (m) of a source with thrust coefficient `ct`, TI `ti` and diameter
    /// `diameter_m`, `x_d` diameters downstream.
    #[inline]
    pub fn sigma_m(&self, ct: f64, ti: f64, diameter_m: f64, x_d: f64) -> f64 {
        self.width(ct, ti, diameter_m).sigma_m(x_d)
    }

    /// The distance-independent part of [`Self::sigma_m`] for one source, to evaluate σ at
    /// many distances for the cost of one root and one logarithm each.
    #[inline]
    pub fn width(&self, ct: f64, ti: f64, diameter_m: f64) -> TurbOParkWidth {
        let alpha = 1.5 * ti;
        let beta = 0.8 * ti / ct.sqrt();
        let s0 = (1.0 + alpha * alpha).sqrt();
        let sqrt_1_ct = (1.0 - ct).sqrt();
        TurbOParkWidth {
            diameter_m,
            alpha,
            beta,
            s0_plus_1: s0 + 1.0,
            s0,
            a_ti_over_beta: self.a * ti / beta,
            eps: 0.25 * (0.5 * (1.0 + sqrt_1_ct) / sqrt_1_ct).sqrt(),
        }
    }

    /// The peak deficit fraction C of a wake of width `sigma_m` from a source of thrust
    /// coefficient `ct` and diameter `diameter_m` (NaN where FLORIS's root is imaginary).
    #[inline]
    pub fn amplitude(ct: f64, sigma_m: f64, diameter_m: f64) -> f64 {
        let s_d = sigma_m / diameter_m;
        1.0 - (1.0 - ct / (8.0 * s_d * s_d)).sqrt()
    }

    /// Whether a wake of width `sigma_m` whose centre is `r_m` from a rotor of radius
    /// `radius_m` reaches it (FLORIS's `is_overlapping`).
    #[inline]
    pub fn reaches(&self, sigma_m: f64, radius_m: f64, r_m: f64) -> bool {
        self.sigma_max_rel * sigma_m / 2.0 + radius_m > r_m
    }

    /// A bound on `sigma_max_rel·σ/2` over `0 ≤ x_d ≤ far_x_d` diameters downstream, so that
    /// [`Self::reaches`] is false for every rotor whose centre lies farther than it plus the
    /// rotor's radius, without evaluating σ at each rotor. σ is monotone in x (its growth term
    /// carries the sign of A: the derivative of `s − ln((s+1)/(α+βx))` is positive), so it is
    /// largest at one end; widened by 1e-9 relative and 1 µm for rounding. NaN where σ is
    /// (ct ∉ (0, 1)): no bound.
    pub fn reach_bound_m(&self, ct: f64, ti: f64, diameter_m: f64, far_x_d: f64) -> f64 {
        self.reach_bound_of_m(&self.width(ct, ti, diameter_m), far_x_d)
    }

    /// [`Self::reach_bound_m`] of the source whose σ constants are `width`.
    pub fn reach_bound_of_m(&self, width: &TurbOParkWidth, far_x_d: f64) -> f64 {
        let at = |x_d: f64| self.sigma_max_rel * width.sigma_m(x_d) / 2.0;
        let (near, far) = (at(0.0), at(far_x_d.max(0.0)));
        if near.is_nan() || far.is_nan() {
            return f64::NAN;
        }
        near.max(far) * (1.0 + 1e-9) + 1e-6
    }
}

/// One source's constants of σ ([`TurbOParkVelocityDeficit::width`]); [`Self::sigma_m`] is
/// FLORIS's `characteristic_wake_width` term for term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurbOParkWidth {
    diameter_m: f64,
    /// α = 1.5·TI.
    alpha: f64,
    /// β = 0.8·TI/sqrt(ct).
    beta: f64,
    /// s(0) = sqrt(1 + α²).
    s0: f64,
    /// s(0) + 1.
    s0_plus_1: f64,
    /// A·TI/β.
    a_ti_over_beta: f64,
    /// ε, the initial width over D.
    eps: f64,
}

impl TurbOParkWidth {
    /// σ (m) `x_d` diameters downstream.
    #[inline]
    pub fn sigma_m(&self, x_d: f64) -> f64 {
        let ab = self.alpha + self.beta * x_d;
        let s = (ab * ab + 1.0).sqrt();
        let dw = self.a_ti_over_beta
            * (s - self.s0 - (((s + 1.0) * self.alpha) / (self.s0_plus_1 * ab)).ln());
        self.diameter_m * (self.eps + dw)
    }
}

/// Nodes per panel and panels of the composite Gauss–Legendre rule of [`overlap`].
const GL_NODES: usize = 24;
const GL_PANELS: usize = 4;

/// The composite rule on t ∈ [0, π]: (sin t, cos t, weight) per node.
type Rule = [(f64, f64, f64); GL_NODES * GL_PANELS];

fn ring_rule() -> &'static Rule {
    static RULE: OnceLock<Rule> = OnceLock::new();
    RULE.get_or_init(|| {
        let (x, w) = gauss_legendre();
        let panel = std::f64::consts::PI / GL_PANELS as f64;
        let mut rule = [(0.0, 0.0, 0.0); GL_NODES * GL_PANELS];
        for k in 0..GL_PANELS {
            let mid = (k as f64 + 0.5) * panel;
            for (n, (&xi, &wi)) in x.iter().zip(&w).enumerate() {
                let (sin_t, cos_t) = (mid + 0.5 * panel * xi).sin_cos();
                rule[k * GL_NODES + n] = (sin_t, cos_t, 0.5 * panel * wi);
            }
        }
        rule
    })
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on the Legendre polynomial).
fn gauss_legendre() -> ([f64; GL_NODES], [f64; GL_NODES]) {
    {
        let n = GL_NODES;
        let (mut x, mut w) = ([0.0; GL_NODES], [0.0; GL_NODES]);
        for i in 0..n {
            // Tricomi's first guess, then Newton on P_n.
            let mut t = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, t);
                for k in 2..=n {
                    let k = k as f64;
                    let p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (t * p1 - p0) / (t * t - 1.0);
                let step = p1 / dp;
                t -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            x[i] = t;
            w[i] = 2.0 / ((1.0 - t * t) * dp * dp);
        }
        (x, w)
    }
}

/// `F(d, ρ)`, the mean of `exp(−|p − c|²/2)` over the disc `|p| ≤ ρ`, `|c| = d` (see the module
/// documentation), to about 1e-16.
///
/// Integrated over circles about the Gaussian's centre: a circle of radius s meets the disc
/// in an arc of angle φ(s) (2π inside, `2·acos((s² + d² − ρ²)/(2sd))` across its edge), so
/// `F = 1/(πρ²)·∫ s·exp(−s²/2)·φ(s) ds`. The part of the disc inside the smallest circle
/// through its edge is closed-form; the band `|ρ − d| < s < ρ + d` is integrated with
/// s = c − h·cos t, which makes φ's square-root ends smooth, by composite Gauss–Legendre.
pub fn overlap(d: f64, rho: f64) -> f64 {
    use std::f64::consts::PI;
    if rho == 0.0 {
        return (-d * d / 2.0).exp();
    }
    let inner = if rho > d {
        let a = rho - d;
        // 2π(1 − exp(−a²/2)), without cancellation for small a.
        -2.0 * PI * (-a * a / 2.0).exp_m1()
    } else {
        0.0
    };
    if d == 0.0 {
        return inner / (PI * rho * rho);
    }
    let (lo, hi) = ((rho - d).abs(), rho + d);
    let (c, h) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
    let mut band = 0.0;
    for &(sin_t, cos_t, w) in ring_rule() {
        let s = c - h * cos_t;
        // φ/2 = acos(a), a = (s² + d² − ρ²)/(2sd), as 2·atan2(sqrt(1−a), sqrt(1+a)) with 1 ∓ a
        // in factored form: a itself is within rounding of ±1 for a small disc.
        let two_sd = 2.0 * s * d;
        let one_minus = ((rho - s + d) * (rho + s - d) / two_sd).max(0.0);
        let one_plus = ((s + d - rho) * (s + d + rho) / two_sd).max(0.0);
        let half_angle = 2.0 * one_minus.sqrt().atan2(one_plus.sqrt());
        band += w * h * sin_t * s * (-s * s / 2.0).exp() * 2.0 * half_angle;
    }
    (inner + band) / (PI * rho * rho)
}

/// FLORIS's table grid: d = 0, 0.01, …, 10 and ρ = 0, 0.01, …, 20.
pub const TABLE_D_MAX: f64 = 10.0;
/// See [`TABLE_D_MAX`].
pub const TABLE_RHO_MAX: f64 = 20.0;
const TABLE_STEP: f64 = 0.01;
const N_D: usize = 1001;
const N_RHO: usize = 2001;

/// [`overlap`] on FLORIS's table grid, each node computed on first use and kept (shared by
/// every evaluator in the process), interpolated as FLORIS interpolates its table.
pub struct OverlapTable {
    /// `f64` bits per node, `d` major; 0 = not computed yet (every F on the grid is > 0).
    nodes: Vec<AtomicU64>,
}

impl OverlapTable {
    /// The process-wide table.
    pub fn get() -> &'static OverlapTable {
        static TABLE: OnceLock<OverlapTable> = OnceLock::new();
        TABLE.get_or_init(|| OverlapTable {
            nodes: (0..N_D * N_RHO).map(|_| AtomicU64::new(0)).collect(),
        })
    }

    /// The table's value at node (`i`, `j`): d = i/100, ρ = j/100.
    #[inline]
    pub fn node(&self, i: usize, j: usize) -> f64 {
        let slot = &self.nodes[i * N_RHO + j];
        let bits = slot.load(Ordering::Relaxed);
        if bits != 0 {
            return f64::from_bits(bits);
        }
        // A pure function of the node: threads racing here store the same bits.
        let v = overlap(i as f64 / 100.0, j as f64 / 100.0);
        slot.store(v.to_bits(), Ordering::Relaxed);
        v
    }

    /// Bilinear interpolation at (`d`, `rho`) as scipy's `RegularGridInterpolator(method =
    /// "linear", bounds_error = False)`: NaN outside the grid (or for NaN input).
    #[inline]
    pub fn interpolate(&self, d: f64, rho: f64) -> f64 {
        match RhoCell::new(rho) {
            Some(cell) => self.interpolate_in(d, &cell),
            None => f64::NAN,
        }
    }

    /// [`Self::interpolate`] at (`d`, ρ) for the ρ of `cell` (one rotor's wake and its ground
    /// image share ρ = R/σ).
    #[inline]
    pub fn interpolate_in(&self, d: f64, cell: &RhoCell) -> f64 {
        if !(0.0..=TABLE_D_MAX).contains(&d) {
            return f64::NAN;
        }
        let (i, td) = cell_of(d, N_D);
        let (j, tr) = (cell.j, cell.t);
        let f00 = self.node(i, j);
        let f01 = self.node(i, j + 1);
        let f10 = self.node(i + 1, j);
        let f11 = self.node(i + 1, j + 1);
        (f00 * (1.0 - tr) + f01 * tr) * (1.0 - td) + (f10 * (1.0 - tr) + f11 * tr) * td
    }
}

/// The table cell of one ρ: its index and the position in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RhoCell {
    j: usize,
    t: f64,
}

impl RhoCell {
    /// The cell of `rho`; `None` outside the table (or NaN), where the interpolation is NaN.
    #[inline]
    pub fn new(rho: f64) -> Option<Self> {
        if !(0.0..=TABLE_RHO_MAX).contains(&rho) {
            return None;
        }
        let (j, t) = cell_of(rho, N_RHO);
        Some(Self { j, t })
    }
}

/// The grid values `k/100` (k ≤ 2000), computed once at compile time: the cell search reads
/// them instead of dividing.
const GRID: [f64; N_RHO] = {
    let mut g = [0.0; N_RHO];
    let mut k = 0;
    while k < N_RHO {
        g[k] = k as f64 / 100.0;
        k += 1;
    }
    g
};

/// The cell index (clipped to the last cell) and the position in it, as scipy finds them
/// (`searchsorted − 1`) on the grid 0, 0.01, ….
#[inline]
fn cell_of(x: f64, n: usize) -> (usize, f64) {
    let mut i = ((x / TABLE_STEP) as usize).min(n - 2);
    // Nudge for rounding of x/step against the grid values themselves.
    while i > 0 && GRID[i] > x {
        i -= 1;
    }
    while i + 1 < n - 1 && GRID[i + 1] <= x {
        i += 1;
    }
    (i, (x - GRID[i]) / (GRID[i + 1] - GRID[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed forms: a disc centred on the Gaussian, `2(1 − exp(−ρ²/2))/ρ²`; a vanishing disc,
    /// the Gaussian at its centre.
    #[test]
    fn overlap_meets_its_closed_forms() {
        for rho in [0.01, 0.5, 1.0, 3.0, 20.0] {
            let want = -2.0 * (-rho * rho / 2.0f64).exp_m1() / (rho * rho);
            assert!((overlap(0.0, rho) - want).abs() < 1e-15 * want);
            // d → 0 joins the centred disc continuously through the band integral.
            assert!((overlap(1e-9, rho) - want).abs() < 1e-12 * want);
        }
        for d in [0.0, 0.3, 2.0, 9.0] {
            let g = (-d * d / 2.0f64).exp();
            assert_eq!(overlap(d, 0.0), g);
            // The mean over a disc of radius ρ is the centre value to O(ρ²).
            assert!((overlap(d, 1e-4) - g).abs() < 1e-6 * g);
        }
    }

    /// Against a brute-force polar midpoint rule about the disc's centre (an independent
    /// quadrature of the same integral).
    #[test]
    fn overlap_matches_brute_force_quadrature() {
        for (d, rho) in [(1.0, 1.0), (0.5, 2.0), (3.0, 0.5), (7.0, 9.0), (1.23, 4.56)] {
            let (nr, nt) = (2000, 2000);
            let mut sum = 0.0;
            for a in 0..nr {
                let r = (a as f64 + 0.5) / nr as f64 * rho;
                for b in 0..nt {
                    let t = (b as f64 + 0.5) / nt as f64 * std::f64::consts::TAU;
                    let q = r * r + d * d - 2.0 * d * r * t.cos();
                    sum += r * (-q / 2.0).exp();
                }
            }
            let brute = sum * (rho / nr as f64) * (std::f64::consts::TAU / nt as f64)
                / (std::f64::consts::PI * rho * rho);
            let f = overlap(d, rho);
            assert!(
                (f - brute).abs() < 1e-6 * f,
                "F({d}, {rho}) = {f} vs {brute}"
            );
        }
    }

    /// Beyond the reach bound no wake reaches a rotor, at any distance up to the far one.
    #[test]
    fn reach_bound_is_a_true_bound() {
        for model in [
            TurbOParkVelocityDeficit::default(),
            TurbOParkVelocityDeficit {
                a: 0.06,
                sigma_max_rel: 3.0,
            },
            TurbOParkVelocityDeficit {
                a: -0.02,
                sigma_max_rel: 4.0,
            },
        ] {
            let (d, radius) = (178.3, 90.0);
            for ct in [0.05, 0.4, 0.8, 0.97] {
                for ti in [0.01, 0.06, 0.2] {
                    let far = 60.0;
                    let bound = model.reach_bound_m(ct, ti, d, far);
                    assert!(bound.is_finite() && bound > 0.0, "{ct} {ti}: {bound}");
                    let r = bound + radius;
                    let mut tightest = f64::INFINITY;
                    for k in 0..=600 {
                        let x_d = far * k as f64 / 600.0;
                        let sigma = model.sigma_m(ct, ti, d, x_d);
                        assert!(!model.reaches(sigma, radius, r), "{ct} {ti} at {x_d} D");
                        tightest = tightest.min(r - (model.sigma_max_rel * sigma / 2.0 + radius));
                    }
                    // And it is tight: some distance comes within a micrometre or so of it.
                    assert!(tightest < 1e-5 + 1e-8 * bound, "slack {tightest} m");
                }
            }
        }
        assert!(
            TurbOParkVelocityDeficit::default()
                .reach_bound_m(1.2, 0.06, 178.3, 10.0)
                .is_nan()
        );
    }

    #[test]
    fn interpolation_is_exact_on_nodes_linear_between_and_nan_outside() {
        let t = OverlapTable::get();
        assert_eq!(t.interpolate(1.0, 2.0), t.node(100, 200));
        assert_eq!(t.interpolate(10.0, 20.0), t.node(1000, 2000));
        let mid = t.interpolate(1.005, 2.0);
        assert!((mid - 0.5 * (t.node(100, 200) + t.node(101, 200))).abs() < 1e-16);
        assert!(t.interpolate(10.01, 1.0).is_nan() && t.interpolate(1.0, 20.5).is_nan());
        assert!(t.interpolate(f64::NAN, 1.0).is_nan());
    }
}
