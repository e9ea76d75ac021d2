//! FLORIS 4.7's `sosfs` (`core/wake_combination/sosfs.py`): `total = hypot(total, deficit)`,
//! deficits being free-stream-scaled (fraction × `u_initial`).
//!
//! FLORIS calls `np.hypot`; we compute `sqrt(total² + deficit²)`, which is about ten times
//! cheaper than libm's `hypot` and differs from it by at most about one ulp. `hypot` only
//! earns its cost by avoiding overflow/underflow of the squares, and deficits are
//! metres per second (|d| < 1e3), so the squares are always far inside `f64`'s range.

use super::Combination;

/// Sum of squares, free-stream superposition.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sosfs;

impl Combination for Sosfs {
    #[inline]
    fn combine(&self, total_mps: f64, deficit_mps: f64) -> f64 {
        (total_mps * total_mps + deficit_mps * deficit_mps).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cheap form stays within two ulps of FLORIS's `np.hypot` over the deficits a wake
    /// model can produce (0 to 100 m/s, covering many decades), including zeros.
    #[test]
    fn matches_hypot_to_two_ulps() {
        let values: Vec<f64> = (0..400)
            .map(|k| {
                if k == 0 {
                    0.0
                } else {
                    100.0 * 10f64.powf(-(k as f64) / 40.0)
                }
            })
            .collect();
        for &a in &values {
            for &b in values.iter().step_by(7) {
                let ours = Sosfs.combine(a, b);
                let reference = a.hypot(b);
                assert!(
                    (ours - reference).abs() <= 2.0 * f64::EPSILON * reference,
                    "sosfs({a}, {b}) = {ours}, hypot = {reference}"
                );
            }
        }
        assert_eq!(Sosfs.combine(0.0, 0.0), 0.0);
        assert_eq!(Sosfs.combine(3.0, 4.0), 5.0);
    }
}
