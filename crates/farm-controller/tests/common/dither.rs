//! Deterministic direction noise for the branch-hold tests.

/// `n` directions uniform in `centre_deg ± amplitude_deg`, a fixed pseudo-random sequence (an
/// LCG from `seed`).
pub fn uniform_dither(seed: u64, centre_deg: f64, amplitude_deg: f64, n: usize) -> Vec<f64> {
    let mut x = seed;
    (0..n)
        .map(|_| {
            x = x
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let u = (x >> 11) as f64 / (1u64 << 53) as f64;
            centre_deg + amplitude_deg * (2.0 * u - 1.0)
        })
        .collect()
}
