//! FLORIS 4.7's `TurbineGrid` rotor points (`core/grid.py`): an n×n grid over a square of
//! half-width `grid_resolution_radius_ratio · D/2` (0.5, so ±D/4) about the hub, in y' and z.
//!
//! The steady solver ([`crate::FarmEvaluator`]) and the dynamic simulator (`wake-dyn-sim`) both
//! place their rotor points with [`rotor_point_offset_m`], so both average over the same points.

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
}
