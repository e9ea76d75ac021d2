//! Branches of the yaw optimum. A farm whose rows are abreast of the wind has mirror-image
//! optima (every wake steered to one side or to the other) of almost equal power, and which one
//! an optimiser returns can flip between neighbouring conditions. Two set-points are on
//! different branches where some turbine's yaw changes sign with more than
//! [`SIGN_FLIP_MIN_DEG`] on either side (docs/yaw-table-format.md, "Branches"); a smaller sign
//! change is a yaw passing through zero.

/// A sign change of one turbine's yaw counts as a branch flip only when at least one of the two
/// yaws is larger than this in magnitude (deg).
pub const SIGN_FLIP_MIN_DEG: f64 = 5.0;

/// Whether yaws `a` and `b` (deg) of one turbine are on different branches.
pub fn is_sign_flip(a: f64, b: f64) -> bool {
    a * b < 0.0 && a.abs().max(b.abs()) > SIGN_FLIP_MIN_DEG
}

/// How many turbines flip branch between set-points `a` and `b`.
pub fn sign_flips(a: &[f64], b: &[f64]) -> usize {
    a.iter()
        .zip(b)
        .filter(|&(&x, &y)| is_sign_flip(x, y))
        .count()
}

/// The preference for `yaw` as the successor of `reference`: fewer branch flips first, then the
/// smaller squared distance (deg²). Smaller is preferred.
pub fn continuity_key(reference: &[f64], yaw: &[f64]) -> (usize, f64) {
    let distance_sq = reference
        .iter()
        .zip(yaw)
        .map(|(r, y)| (r - y) * (r - y))
        .sum();
    (sign_flips(reference, yaw), distance_sq)
}

/// Whether key `a` is preferred to key `b` ([`continuity_key`]).
pub(crate) fn prefers(a: (usize, f64), b: (usize, f64)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flips_need_a_sign_change_beyond_the_threshold() {
        assert!(is_sign_flip(25.0, -25.0));
        assert!(is_sign_flip(6.0, -1.0));
        assert!(!is_sign_flip(4.0, -5.0), "both within 5 deg");
        assert!(!is_sign_flip(25.0, 0.0), "zero has no sign");
        assert!(!is_sign_flip(25.0, 20.0));
        assert_eq!(sign_flips(&[25.0, -3.0, 10.0], &[-25.0, 2.0, -10.0]), 2);
        assert_eq!(continuity_key(&[1.0, 2.0], &[2.0, 0.0]), (0, 5.0));
        assert!(prefers((0, 9.0), (1, 0.0)) && prefers((1, 1.0), (1, 2.0)));
        assert!(!prefers((1, 1.0), (1, 1.0)));
    }
}
