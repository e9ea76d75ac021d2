//! Property tests of the wake fit on synthetic scans measured through the LOS model.
//!
//! Accuracy bound. For unbiased estimation with white noise σ_n the centre's standard deviation
//! is at least the Cramér–Rao bound `sd = σ_n √(gᵀ (JᵀJ)⁻¹ g)`, where `J` is the Jacobian of the
//! LOS model at the true parameters over the valid points and `g` the gradient of the centre
//! with respect to the parameters. Least squares attains it for small noise. The tests allow
//! `6 sd + 0.5 m` (6 standard deviations: a false alarm about once in 10⁹ cases; 0.5 m for the
//! solver's tolerances). For the paper's geometry (41 points over ±1.5 D at 3 D, D = 178.3 m,
//! A = 0.3 U∞, σ = 0.3 D) and 2 % noise, μ decouples from the other parameters by symmetry and
//! sd ≈ σ_n √(2 Δy σ / √π) / A ≈ 1.9 m (point spacing Δy = 13 m).

use lidar_fit::{
    FitConfig, FitError, Fitter, Lidar, NoiseModel, ScanPattern, wind_angle_in_lidar_frame_deg,
};
use nalgebra::{DMatrix, DVector, Point3, Vector3};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const D_M: f64 = 178.3;
const DISTANCE_M: f64 = 3.0 * D_M;
const HALF_WIDTH_M: f64 = 1.5 * D_M;

#[derive(Debug, Clone)]
struct Case {
    yaw_deg: f64,
    points: usize,
    u_inf: f64,
    /// (A, μ, σ) in the wind frame relative to the lidar.
    wakes: Vec<(f64, f64, f64)>,
    noise_fraction: f64,
    dropout: f64,
    seed: u64,
}

fn speed(u_inf: f64, wakes: &[(f64, f64, f64)], y: f64) -> f64 {
    u_inf
        - wakes
            .iter()
            .map(|&(a, m, s)| a * (-0.5 * ((y - m) / s).powi(2)).exp())
            .sum::<f64>()
}

/// Lateral extent of the scan in the wind frame: the line (x, ±W) turned by δ = −yaw.
fn scanned(yaw_deg: f64) -> (f64, f64) {
    let (s, c) = (-yaw_deg).to_radians().sin_cos();
    (-DISTANCE_M * s, HALF_WIDTH_M * c)
}

fn one_wake() -> impl Strategy<Value = Case> {
    (
        -30.0..30.0f64,
        20usize..=80,
        5.0..12.0f64,
        0.2..0.6f64,
        -1.0..1.0f64,
        0.2..0.5f64,
        0.0..0.02f64,
        0.0..0.1f64,
        any::<u64>(),
    )
        .prop_map(
            |(yaw_deg, points, u_inf, a, t, s, noise_fraction, dropout, seed)| {
                let (mid, half) = scanned(yaw_deg);
                let sigma = s * D_M;
                Case {
                    yaw_deg,
                    points,
                    u_inf,
                    wakes: vec![(a * u_inf, mid + t * (half - 2.0 * sigma), sigma)],
                    noise_fraction,
                    dropout,
                    seed,
                }
            },
        )
}

/// Two wakes anywhere in the scan, any dropout pattern. Issue 13: a draw whose dropouts left
/// the weaker wake on two points beside a gap failed here. We fixed the fitter rather than
/// narrowing the draws: the case is identifiable (noise-free, the truth fits exactly and
/// nothing else did as well), the fit had stopped in a local minimum, so a more global start
/// (a grid over both wakes' placements) is the honest fix, and the draws stay as wide as the
/// scan resolves (the σ floor below is the only identifiability limit stated). That case is
/// kept below as `two_wakes_beside_a_dropout_gap_are_recovered`.
fn two_wakes() -> impl Strategy<Value = Case> {
    (
        (-30.0..30.0f64, 20usize..=80, 5.0..12.0f64),
        (
            0.2..0.5f64,
            0.2..0.5f64,
            0.12..0.25f64,
            0.12..0.25f64,
            1.5..2.5f64,
            0.0..1.0f64,
        ),
        (0.0..0.02f64, 0.0..0.1f64, any::<u64>()),
    )
        .prop_map(
            |(
                (yaw_deg, points, u_inf),
                (a1, a2, s1, s2, sep, t),
                (noise_fraction, dropout, seed),
            )| {
                let (mid, half) = scanned(yaw_deg);
                // Each wake resolved by the scan: σ at least 1.5 point spacings (≥ 3.5 points per
                // half-depth width). Narrower wakes between sparse points, with dropouts, have fits
                // as good as the truth at other centres, which no estimator can tell apart.
                let spacing = 2.0 * HALF_WIDTH_M / (points - 1) as f64;
                let (s1, s2) = ((s1 * D_M).max(1.5 * spacing), (s2 * D_M).max(1.5 * spacing));
                let separation = sep * (s1 + s2);
                // Both wakes at least 2σ inside the scan; t places the pair in the slack.
                let left_lo = mid - half + 2.0 * s1;
                let left_hi = mid + half - 2.0 * s2 - separation;
                let mu1 = left_lo + t * (left_hi - left_lo).max(0.0);
                Case {
                    yaw_deg,
                    points,
                    u_inf,
                    wakes: vec![(a1 * u_inf, mu1, s1), (a2 * u_inf, mu1 + separation, s2)],
                    noise_fraction,
                    dropout,
                    seed,
                }
            },
        )
}

struct Scan {
    points: Vec<Point3<f64>>,
    vlos: Vec<f64>,
    angle_deg: f64,
}

fn measure(case: &Case) -> Scan {
    let pattern = ScanPattern::horizontal_line(DISTANCE_M, HALF_WIDTH_M, case.points).unwrap();
    // Wind from 270°: the wind frame is the ground frame; the lidar sits at the origin.
    let nacelle = 270.0 - case.yaw_deg;
    let lidar = Lidar::new(Point3::new(0.0, 0.0, 119.0), nacelle, &pattern).unwrap();
    let mut vlos = vec![0.0; lidar.len()];
    lidar
        .measure(
            |p| Vector3::new(speed(case.u_inf, &case.wakes, p.y), 0.0, 0.0),
            &mut vlos,
        )
        .unwrap();
    let noise = NoiseModel {
        sigma_mps: case.noise_fraction * case.u_inf,
        dropout_probability: case.dropout,
        cnr: None,
    };
    noise
        .apply(
            lidar.focal_distances_m(),
            &mut ChaCha8Rng::seed_from_u64(case.seed),
            &mut vlos,
        )
        .unwrap();
    Scan {
        points: lidar.focus_points_lidar_m().to_vec(),
        vlos,
        angle_deg: wind_angle_in_lidar_frame_deg(270.0, nacelle),
    }
}

/// Cramér–Rao standard deviations of each component centre and of the weighted centre.
fn crb(case: &Case, scan: &Scan) -> (Vec<f64>, f64) {
    let (s, c) = scan.angle_deg.to_radians().sin_cos();
    let np = 1 + 3 * case.wakes.len();
    let rows: Vec<Vec<f64>> = scan
        .points
        .iter()
        .zip(&scan.vlos)
        .filter(|(_, v)| v.is_finite())
        .map(|(p, _)| {
            let y = -p.x * s + p.y * c;
            let proj = (p.x * c + p.y * s) / p.coords.norm();
            let mut row = vec![proj];
            for &(a, m, sg) in &case.wakes {
                let e = (-0.5 * ((y - m) / sg).powi(2)).exp();
                row.extend([
                    -e * proj,
                    -a * e * (y - m) / (sg * sg) * proj,
                    -a * e * (y - m).powi(2) / sg.powi(3) * proj,
                ]);
            }
            row
        })
        .collect();
    let j = DMatrix::from_fn(rows.len(), np, |i, k| rows[i][k]);
    let cov = (j.transpose() * &j)
        .try_inverse()
        .expect("identifiable truth")
        * (case.noise_fraction * case.u_inf).powi(2);
    let total: f64 = case.wakes.iter().map(|w| w.0).sum();
    let centre = case.wakes.iter().map(|w| w.0 * w.1).sum::<f64>() / total;
    let mut g = DVector::zeros(np);
    for (k, &(a, m, _)) in case.wakes.iter().enumerate() {
        g[1 + 3 * k] = (m - centre) / total;
        g[2 + 3 * k] = a / total;
    }
    let per: Vec<f64> = (0..case.wakes.len())
        .map(|k| cov[(2 + 3 * k, 2 + 3 * k)].sqrt())
        .collect();
    (per, (g.transpose() * cov * g)[(0, 0)].sqrt())
}

fn cold(gaussians: usize) -> Fitter {
    Fitter::new(FitConfig {
        gaussians,
        warm_start: false,
        ..FitConfig::for_rotor(D_M)
    })
    .unwrap()
}

/// A fit that must succeed: its error, if any, fails the case with the error named.
macro_rules! ok {
    ($e:expr) => {
        match $e {
            Ok(fit) => fit,
            Err(e) => return Err(TestCaseError::fail(format!("fit failed: {e:?}"))),
        }
    };
}

fn bound(sd: f64) -> f64 {
    6.0 * sd + 0.5
}

/// Both components and the weighted centre of a two-wake case within their bounds.
fn two_wakes_check(case: &Case) -> Result<(), TestCaseError> {
    let scan = measure(case);
    let fit = ok!(cold(2).fit_los(&scan.points, &scan.vlos, scan.angle_deg));
    let (per, sd) = crb(case, &scan);
    let truth: f64 = case.wakes.iter().map(|w| w.0 * w.1).sum::<f64>()
        / case.wakes.iter().map(|w| w.0).sum::<f64>();
    prop_assert!(
        (fit.weighted_centre_m - truth).abs() < bound(sd),
        "weighted {} vs {truth}, bound {}, fit {:?}",
        fit.weighted_centre_m,
        bound(sd),
        fit
    );
    let mut got: Vec<f64> = fit
        .profile
        .components()
        .iter()
        .map(|g| g.centre_m)
        .collect();
    got.sort_by(f64::total_cmp);
    for (k, (g, w)) in got.iter().zip(&case.wakes).enumerate() {
        prop_assert!(
            (g - w.1).abs() < bound(per[k]),
            "component {k}: {g} vs {}, bound {}",
            w.1,
            bound(per[k])
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn one_wake_is_recovered_through_the_los_model(case in one_wake()) {
        let scan = measure(&case);
        let fit = ok!(cold(1).fit_los(&scan.points, &scan.vlos, scan.angle_deg));
        let (_, sd) = crb(&case, &scan);
        let err = fit.wake_centre_m - case.wakes[0].1;
        prop_assert!(err.abs() < bound(sd), "error {err} m, bound {} m, fit {:?}", bound(sd), fit.profile);
    }

    #[test]
    fn two_wakes_are_separated_and_recovered(case in two_wakes()) {
        two_wakes_check(&case)?;
    }

    #[test]
    fn shifting_every_y_shifts_the_centre(case in prop_oneof![one_wake(), two_wakes()], shift in -500.0..500.0f64) {
        // Profile form: reconstructed u on a line, so a lateral shift is exact.
        let y: Vec<f64> = (0..case.points).map(|k| -HALF_WIDTH_M + 2.0 * HALF_WIDTH_M * k as f64 / (case.points - 1) as f64).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(case.seed);
        let mut u: Vec<f64> = y.iter().map(|&y| speed(case.u_inf, &case.wakes, y + scanned(case.yaw_deg).0)).collect();
        NoiseModel { sigma_mps: case.noise_fraction * case.u_inf, dropout_probability: case.dropout, cnr: None }
            .apply(&vec![1.0; y.len()], &mut rng, &mut u).unwrap();
        let n = case.wakes.len();
        let a = ok!(cold(n).fit_profile(&y, &u));
        let shifted: Vec<f64> = y.iter().map(|y| y + shift).collect();
        let b = ok!(cold(n).fit_profile(&shifted, &u));
        prop_assert!((b.wake_centre_m - a.wake_centre_m - shift).abs() < 1e-3, "{} vs {} + {shift}", b.wake_centre_m, a.wake_centre_m);
        prop_assert!((b.profile.u_inf_mps - a.profile.u_inf_mps).abs() < 1e-6);
    }

    #[test]
    fn point_order_does_not_matter(case in prop_oneof![one_wake(), two_wakes()], perm_seed in any::<u64>()) {
        let scan = measure(&case);
        let n = case.wakes.len();
        let a = ok!(cold(n).fit_los(&scan.points, &scan.vlos, scan.angle_deg));
        // Fisher–Yates with a seeded stream.
        let mut idx: Vec<usize> = (0..scan.points.len()).collect();
        let mut s = perm_seed | 1;
        for i in (1..idx.len()).rev() {
            s ^= s << 13; s ^= s >> 7; s ^= s << 17;
            idx.swap(i, (s % (i as u64 + 1)) as usize);
        }
        let points: Vec<_> = idx.iter().map(|&i| scan.points[i]).collect();
        let vlos: Vec<_> = idx.iter().map(|&i| scan.vlos[i]).collect();
        let b = ok!(cold(n).fit_los(&points, &vlos, scan.angle_deg));
        // Points are sorted internally, so the result is bit-identical.
        prop_assert_eq!(a.wake_centre_m.to_bits(), b.wake_centre_m.to_bits());
        prop_assert_eq!(a.profile, b.profile);
    }

    #[test]
    fn arbitrary_input_never_panics_nor_gives_a_nan_centre(
        raw in prop::collection::vec((-2000.0..2000.0f64, -2000.0..2000.0f64, -200.0..200.0f64, prop_oneof![Just(f64::NAN), -30.0..30.0f64]), 0..60),
        angle in -180.0..180.0f64,
        gaussians in 1usize..=2,
    ) {
        let points: Vec<_> = raw.iter().map(|r| Point3::new(r.0, r.1, r.2)).collect();
        let vlos: Vec<_> = raw.iter().map(|r| r.3).collect();
        match cold(gaussians).fit_los(&points, &vlos, angle) {
            Ok(fit) => {
                prop_assert!(fit.wake_centre_m.is_finite() && fit.weighted_centre_m.is_finite());
                prop_assert!(fit.rmse_mps.is_finite() && fit.profile.u_inf_mps.is_finite());
            }
            Err(e) => prop_assert!(matches!(e, FitError::EmptyScan | FitError::TooFewValidPoints { .. } | FitError::BeamsAcrossWind { .. } | FitError::TooFewLateralPositions { .. } | FitError::NoWakeDetected { .. } | FitError::DidNotConverge { .. } | FitError::ZeroFocalDistance { .. }), "{e:?}"),
        }
    }
}

/// Issue 13's failing draw, kept as an explicit case (a persisted proptest seed replays a
/// different case once the generator changes). Nine of 24 points dropped, five of them in a
/// row between the two wakes, leave the weaker wake (1.0 m/s at 148 m) on two points beside the
/// gap. It is identifiable (noise-free: the truth fits exactly, so nothing else fits as well),
/// but every dip-based start read the gap as one wide wake, and LM from them stopped at a
/// 70 m / −18 m pair (weighted centre 36.5 m vs 40.5 m, rmse 0.034 m/s). The fitter's grid
/// start (`start::grid_start`, every placement of both wakes) now finds the truth.
#[test]
fn two_wakes_beside_a_dropout_gap_are_recovered() {
    let case = Case {
        yaw_deg: 0.0,
        points: 24,
        u_inf: 5.0,
        wakes: vec![
            (2.317755206981847, -5.955086975049312, 34.88478260869566),
            (1.0, 148.2556948816686, 34.88478260869566),
        ],
        noise_fraction: 0.0,
        dropout: 0.08641490802454725,
        seed: 17676769037188180881,
    };
    let scan = measure(&case);
    let gap = scan.vlos.iter().filter(|v| v.is_nan()).count();
    assert_eq!(gap, 9, "the draw this test is about: nine dropouts");
    if let Err(e) = two_wakes_check(&case) {
        panic!("{e}");
    }
}
