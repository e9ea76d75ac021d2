//! Angle helpers in degrees: the controller's angles are meteorological directions (deg) and
//! yaw misalignments (deg), as in configs and tables, so it works in degrees throughout.

/// Wraps a direction to [0, 360).
#[inline]
pub fn wrap_360(deg: f64) -> f64 {
    let w = deg.rem_euclid(360.0);
    // rem_euclid can return 360.0 for tiny negative inputs through rounding.
    if w >= 360.0 { 0.0 } else { w }
}

/// Wraps an angle difference to [-180, 180).
#[inline]
pub fn wrap_180(deg: f64) -> f64 {
    wrap_360(deg + 180.0) - 180.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_range() {
        for &(x, w360, w180) in &[
            (0.0, 0.0, 0.0),
            (360.0, 0.0, 0.0),
            (-10.0, 350.0, -10.0),
            (370.0, 10.0, 10.0),
            (190.0, 190.0, -170.0),
            (-1e-18, 0.0, 0.0),
        ] {
            assert!((wrap_360(x) - w360).abs() < 1e-12, "wrap_360({x})");
            assert!((wrap_180(x) - w180).abs() < 1e-12, "wrap_180({x})");
        }
        assert!(wrap_360(-1e-18) < 360.0);
    }
}
