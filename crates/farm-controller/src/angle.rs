//! Angle helpers in degrees: the controller's angles are meteorological directions (deg) and
//! yaw misalignments (deg), as in configs and tables, so it works in degrees throughout.

/// Wraps a direction to [0, 360).
#[inline]
pub fn wrap_360(deg: f64) -> f64 {
    // The controller's angles are within a turn of the range; a branch is ~10× cheaper than
    // the floating-point remainder, which is kept for the rest.
    if (0.0..360.0).contains(&deg) {
        return deg;
    }
    if (-360.0..0.0).contains(&deg) {
        let w = deg + 360.0;
        return if w >= 360.0 { 0.0 } else { w };
    }
    if (360.0..720.0).contains(&deg) {
        return deg - 360.0;
    }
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
            (725.0, 5.0, 5.0),
            (-725.0, 355.0, -5.0),
            (1e6, 280.0, -80.0),
        ] {
            assert!((wrap_360(x) - w360).abs() < 1e-12, "wrap_360({x})");
            assert!((wrap_180(x) - w180).abs() < 1e-12, "wrap_180({x})");
        }
        assert!(wrap_360(-1e-18) < 360.0);
    }

    proptest::proptest! {
        #[test]
        fn wrap_is_congruent_and_in_range(x in -1e5f64..1e5) {
            let w = wrap_360(x);
            proptest::prop_assert!((0.0..360.0).contains(&w));
            let turns = (x - w) / 360.0;
            proptest::prop_assert!((turns - turns.round()).abs() < 1e-9);
            let h = wrap_180(x);
            proptest::prop_assert!((-180.0..180.0).contains(&h));
            proptest::prop_assert!((wrap_360(h) - w).abs() < 1e-9 || (wrap_360(h) - w).abs() > 360.0 - 1e-9);
        }
    }
}
