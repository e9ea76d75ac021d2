//! FLORIS 4.7's `TurbineGrid` rotor points (`core/grid.py`): an n×n grid over a square of
//! half-width `grid_resolution_radius_ratio · D/2` (0.5, so ±D/4) about the hub, in y' and z.
//!
//! The steady solver ([`crate::FarmEvaluator`]) and the dynamic simulator (`wake-dyn-sim`) both
//! place their rotor points with [`rotor_point_offset_m`], so both average over the same points.

use std::f64::consts::FRAC_1_SQRT_2;

/// FLORIS's `grid_resolution_radius_ratio`: the rotor points span ±0.5·R about the hub.
pub const ROTOR_POINT_RADIUS_RATIO: f64 = 0.5;

/// The half-width (m) of the square the rotor points span: `0.5 · D/2`.
#[inline]
pub fn rotor_point_half_width_m(rotor_diameter_m: f64) -> f64 {
    ROTOR_POINT_RADIUS_RATIO * rotor_diameter_m / 2.0
}

/// The offset (m) of rotor point `i` of `n` from the hub, laterally (y') or vertically (z):
/// `numpy.linspace(-r, r, n)[i]` with r = [`rotor_point_half_width_m`]; 0 for n = 1.
///
/// ```
/// use floris_core::grid::rotor_point_offset_m;
/// // A 126 m rotor, 3×3 points: −31.5, 0, +31.5 m.
/// assert_eq!(rotor_point_offset_m(126.0, 3, 0), -31.5);
/// assert_eq!(rotor_point_offset_m(126.0, 3, 1), 0.0);
/// assert_eq!(rotor_point_offset_m(126.0, 1, 0), 0.0);
/// ```
#[inline]
pub fn rotor_point_offset_m(rotor_diameter_m: f64, n: usize, i: usize) -> f64 {
    let r = rotor_point_half_width_m(rotor_diameter_m);
    linspace(-r, r, n, i)
}

/// The largest lateral offset (m) of a rotor point from its hub: the half-width, 0 for n = 1.
#[inline]
pub fn rotor_point_reach_m(rotor_diameter_m: f64, n: usize) -> f64 {
    if n == 1 {
        0.0
    } else {
        rotor_point_half_width_m(rotor_diameter_m)
    }
}

/// `numpy.linspace(start, stop, num)[i]`, bit for bit (the last point is `stop` exactly; one
/// point gives 0 offset as FLORIS's rotor grid does for n = 1).
#[inline]
#[allow(
    clippy::float_cmp,
    reason = "FLORIS centres a one-point grid only when its ends are exact negatives"
)]
pub(crate) fn linspace(start: f64, stop: f64, num: usize, i: usize) -> f64 {
    if num == 1 {
        return if start == -stop { 0.0 } else { start };
    }
    if i == num - 1 {
        return stop;
    }
    let step = (stop - start) / (num - 1) as f64;
    i as f64 * step + start
}

/// Largest n of the n×n rotor grid (`turbine_grid`) we accept; the wake models' grid
/// evaluations keep their per-row buffers on the stack up to this size.
pub const MAX_TURBINE_GRID_POINTS: usize = 16;

/// The rotor-point layout of the steady solver (FLORIS's `solver.type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum RotorGrid {
    /// `turbine_grid`: n×n points on a square (see [`rotor_point_offset_m`]); rotor averages
    /// are cubic means.
    #[default]
    Turbine,
    /// `turbine_cubature_grid`: FLORIS's cubature of the unit disc with n² points (n in
    /// 1..=10, see [`cubature_point`]); rotor averages are the weighted simple means FLORIS's
    /// `simple-cubature` takes.
    Cubature,
}

impl RotorGrid {
    /// FLORIS's `solver.type` string.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Turbine => "turbine_grid",
            Self::Cubature => "turbine_cubature_grid",
        }
    }
    /// The largest n this grid takes.
    pub fn max_points(&self) -> usize {
        match self {
            Self::Turbine => MAX_TURBINE_GRID_POINTS,
            Self::Cubature => CUBATURE_RADII.len(),
        }
    }
}

/// FLORIS's cubature radii `r` (of the unit disc) for n = 1..=10 (`TurbineCubatureGrid.
/// get_cubature_coefficients`; the nodes of a Gauss rule in r with weight r); the other half
/// is the mirror image (−r), and n odd has r = 0 in the middle.
const CUBATURE_RADII: [&[f64]; 10] = [
    &[0.0],
    &[FRAC_1_SQRT_2],
    &[0.816496580927726, 0.0],
    &[0.8880738339771153, 0.45970084338098305],
    &[0.9192110607898046, 0.5958615826865181, 0.0],
    &[0.9419651451198933, FRAC_1_SQRT_2, 0.3357106870197288],
    &[
        0.9546790248493449,
        0.7684615381131741,
        0.4608042298407784,
        0.0,
    ],
    &[
        0.9646596061808675,
        0.8185294874300059,
        0.5744645143153508,
        0.2634992299855423,
    ],
    &[
        0.971028219922306,
        0.8503863747508401,
        0.6452980455813292,
        0.3738447061866472,
        0.0,
    ],
    &[
        0.9762632447087886,
        0.8770602345636481,
        FRAC_1_SQRT_2,
        0.4803804169063914,
        0.21658734272959722,
    ],
];

/// FLORIS's cubature weights `A` matching [`CUBATURE_RADII`] (outermost first, mirrored).
const CUBATURE_WEIGHTS: [&[f64]; 10] = [
    &[1.0],
    &[0.5],
    &[0.375, 0.25],
    &[0.25, 0.25],
    &[0.1882015313502336, 0.2562429130942108, 0.1111111111111111],
    &[0.1388888888888889, 0.2222222222222222, 0.1388888888888889],
    &[
        0.1102311055883842,
        0.1940967344215859,
        0.16442215999002987,
        0.0625,
    ],
    &[
        0.08696371128436346,
        0.16303628871563654,
        0.16303628871563654,
        0.08696371128436346,
    ],
    &[
        0.07185678039561297,
        0.14067800757473103,
        0.15591326148787063,
        0.11155195054178537,
        0.04,
    ],
    &[
        0.05923172126404727,
        0.11965716762484162,
        0.14222222222222222,
        0.11965716762484162,
        0.05923172126404727,
    ],
];

/// Mirrors a half table (outermost first) onto index `i` of `n`: entries `n−1−i` and `i` are
/// the same magnitude; `odd_sign` flips the first half's sign.
fn mirrored(half: &[f64], n: usize, i: usize, odd_sign: bool) -> f64 {
    if i < n.div_ceil(2) {
        if odd_sign { -half[i] } else { half[i] }
    } else {
        half[n - 1 - i]
    }
}

/// Point `p` (of n², `p = i·n + j`) of FLORIS's cubature grid: the offsets (m) from the hub,
/// laterally `r_i·q_j·D/2` and vertically `r_i·t_j·D/2`, with `t_j = −cos((2j+1)π/(2n))`,
/// `q_j = sin((2j+1)π/(2n))` (FLORIS's tables of them), and the weight FLORIS's
/// `simple-cubature` average gives it, normalised to sum to n² (so the average is
/// `Σ w_p·u_p / n²`). `None` for n outside 1..=10.
pub fn cubature_point(rotor_diameter_m: f64, n: usize, p: usize) -> Option<(f64, f64, f64)> {
    let (radii, weights) = (
        CUBATURE_RADII.get(n.checked_sub(1)?)?,
        CUBATURE_WEIGHTS[n - 1],
    );
    let (i, j) = (p / n, p % n);
    let r = mirrored(radii, n, i, true);
    let angle = (2 * j + 1) as f64 * std::f64::consts::PI / (2 * n) as f64;
    let (q, t) = (angle.sin(), -angle.cos());
    // FLORIS: w = A_i·(π/n)/π, then w·n²/Σw with Σw = Σ_i A_i (A sums to 1).
    let a_sum: f64 = (0..n).map(|k| mirrored(weights, n, k, false)).sum();
    let w = mirrored(weights, n, i, false) / n as f64 * (n * n) as f64 / a_sum;
    let half_d = rotor_diameter_m / 2.0;
    Some((r * q * half_d, r * t * half_d, w))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_are_symmetric_and_span_a_quarter_diameter() {
        for n in 2..=7 {
            assert_eq!(rotor_point_offset_m(100.0, n, 0), -25.0);
            assert_eq!(rotor_point_offset_m(100.0, n, n - 1), 25.0);
            for i in 0..n {
                let (a, b) = (
                    rotor_point_offset_m(100.0, n, i),
                    rotor_point_offset_m(100.0, n, n - 1 - i),
                );
                assert!((a + b).abs() < 1e-12, "n {n} i {i}: {a} vs {b}");
            }
        }
        assert_eq!(rotor_point_reach_m(100.0, 1), 0.0);
        assert_eq!(rotor_point_reach_m(100.0, 3), 25.0);
    }

    /// The cubature integrates polynomials over the disc: the weights sum to n² (area), the
    /// mean of y² + z² is the disc's ⟨r²⟩ = R²/2, and the points match FLORIS's table at n = 4.
    #[test]
    fn cubature_integrates_the_disc() {
        for n in 1..=10 {
            let pts: Vec<_> = (0..n * n)
                .map(|p| cubature_point(2.0, n, p).unwrap())
                .collect();
            let w: f64 = pts.iter().map(|p| p.2).sum();
            assert!((w - (n * n) as f64).abs() < 1e-12, "n {n}: {w}");
            if n >= 2 {
                let r2: f64 = pts
                    .iter()
                    .map(|p| p.2 * (p.0 * p.0 + p.1 * p.1))
                    .sum::<f64>();
                assert!((r2 / (n * n) as f64 - 0.5).abs() < 1e-12, "n {n}");
            }
        }
        let (y, z, w) = cubature_point(2.0, 4, 1).unwrap();
        assert!((y - (-0.8880738339771153 * 0.9238795325112867)).abs() < 1e-15);
        assert!((z - (-0.8880738339771153 * -0.3826834323650898)).abs() < 1e-15);
        assert!((w - 1.0).abs() < 1e-15);
        assert!(cubature_point(2.0, 11, 0).is_none() && cubature_point(2.0, 0, 0).is_none());
    }
}
