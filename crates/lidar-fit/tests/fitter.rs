//! Fitter behaviour: bad input and typed outcomes, outlier robustness, warm starts.

use lidar_fit::{FitConfig, FitError, Fitter, FreeStream, Lidar, Loss, NoiseModel, ScanPattern};
use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const D_M: f64 = 178.3;

fn fitter(gaussians: usize) -> Fitter {
    Fitter::new(FitConfig {
        gaussians,
        ..FitConfig::for_rotor(D_M)
    })
    .unwrap()
}

fn gauss_wake(u_inf: f64, a: f64, mu: f64, sigma: f64) -> impl Fn(f64) -> f64 {
    move |y| u_inf - a * (-0.5 * ((y - mu) / sigma).powi(2)).exp()
}

/// The default 41-point scan of a lidar yawed `yaw_deg` in wind from 270°, lidar at the origin.
fn scan(yaw_deg: f64, u: impl Fn(f64) -> f64) -> (Vec<Point3<f64>>, Vec<f64>, f64) {
    let pattern = ScanPattern::default_for_rotor(D_M).unwrap();
    let lidar = Lidar::new(Point3::origin(), 270.0 - yaw_deg, &pattern).unwrap();
    let mut v = vec![0.0; lidar.len()];
    lidar
        .measure(|p| Vector3::new(u(p.y), 0.0, 0.0), &mut v)
        .unwrap();
    (lidar.focus_points_lidar_m().to_vec(), v, -yaw_deg)
}

#[test]
fn empty_scans_are_errors() {
    assert_eq!(
        fitter(1).fit_los(&[], &[], 0.0).unwrap_err(),
        FitError::EmptyScan
    );
    assert_eq!(
        fitter(1).fit_profile(&[], &[]).unwrap_err(),
        FitError::EmptyScan
    );
}

#[test]
fn all_nan_is_too_few_valid_points() {
    let (p, v, a) = scan(0.0, gauss_wake(8.0, 3.0, 0.0, 50.0));
    let nan = vec![f64::NAN; v.len()];
    assert_eq!(
        fitter(2).fit_los(&p, &nan, a).unwrap_err(),
        FitError::TooFewValidPoints {
            valid: 0,
            required: 10
        }
    );
    // One Gaussian and U∞: 4 parameters, 7 points needed.
    let y = [0.0, 10.0, 20.0, 30.0, 40.0];
    assert_eq!(
        fitter(1)
            .fit_profile(&y, &[8.0, 7.0, 5.0, 7.0, 8.0])
            .unwrap_err(),
        FitError::TooFewValidPoints {
            valid: 5,
            required: 7
        }
    );
}

#[test]
fn mismatched_lengths_name_the_slice() {
    let (p, v, a) = scan(0.0, gauss_wake(8.0, 3.0, 0.0, 50.0));
    assert_eq!(
        fitter(1).fit_los(&p, &v[..40], a).unwrap_err(),
        FitError::LengthMismatch {
            field: "vlos_mps",
            expected: 41,
            found: 40
        }
    );
    assert_eq!(
        fitter(1).fit_profile(&[1.0, 2.0], &[1.0]).unwrap_err(),
        FitError::LengthMismatch {
            field: "u_mps",
            expected: 2,
            found: 1
        }
    );
}

#[test]
fn zero_focal_distance_and_non_finite_geometry_are_errors() {
    let (mut p, v, a) = scan(0.0, gauss_wake(8.0, 3.0, 0.0, 50.0));
    p[7] = Point3::origin();
    assert_eq!(
        fitter(1).fit_los(&p, &v, a).unwrap_err(),
        FitError::ZeroFocalDistance { index: 7 }
    );
    p[7] = Point3::new(1.0, f64::INFINITY, 0.0);
    assert!(matches!(
        fitter(1).fit_los(&p, &v, a).unwrap_err(),
        FitError::NonFinite {
            field: "focus_points_lidar_m",
            index: 7,
            ..
        }
    ));
    let (p, v, _) = scan(0.0, gauss_wake(8.0, 3.0, 0.0, 50.0));
    assert!(matches!(
        fitter(1).fit_los(&p, &v, f64::NAN).unwrap_err(),
        FitError::NonFinite {
            field: "wind_angle_deg",
            ..
        }
    ));
    assert!(matches!(
        fitter(1)
            .fit_profile(&[0.0, f64::NAN], &[1.0, 1.0])
            .unwrap_err(),
        FitError::NonFinite {
            field: "y_m",
            index: 1,
            ..
        }
    ));
}

#[test]
fn bad_settings_name_the_field() {
    let base = FitConfig::for_rotor(D_M);
    let cases = [
        (
            FitConfig {
                gaussians: 3,
                ..base
            },
            "gaussians",
        ),
        (
            FitConfig {
                gaussians: 0,
                ..base
            },
            "gaussians",
        ),
        (
            FitConfig {
                loss_scale_mps: 0.0,
                ..base
            },
            "loss_scale_mps",
        ),
        (
            FitConfig {
                sigma_max_m: 1.0,
                ..base
            },
            "sigma_max_m",
        ),
        (
            FitConfig {
                sigma_min_m: f64::NAN,
                ..base
            },
            "sigma_min_m",
        ),
        (
            FitConfig {
                free_stream: FreeStream::Given(-1.0),
                ..base
            },
            "free_stream",
        ),
        (
            FitConfig {
                max_iterations: 0,
                ..base
            },
            "max_iterations",
        ),
    ];
    for (cfg, name) in cases {
        match Fitter::new(cfg) {
            Err(FitError::InvalidConfig { field, .. }) => assert_eq!(field, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn a_flat_noisy_profile_has_no_wake() {
    let (p, v, a) = scan(10.0, |_| 8.0);
    let noise = NoiseModel {
        sigma_mps: 0.1,
        ..NoiseModel::NONE
    };
    for seed in 0..20 {
        let mut vs = v.clone();
        noise
            .apply(
                &vec![1.0; v.len()],
                &mut ChaCha8Rng::seed_from_u64(seed),
                &mut vs,
            )
            .unwrap();
        for n in [1, 2] {
            assert!(
                matches!(
                    fitter(n).fit_los(&p, &vs, a),
                    Err(FitError::NoWakeDetected { .. })
                ),
                "seed {seed}, N {n}: {:?}",
                fitter(n).fit_los(&p, &vs, a)
            );
        }
    }
    // Exactly flat: the deficit is zero, below the absolute floor.
    assert!(matches!(
        fitter(1).fit_profile(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0], &[8.0; 8]),
        Err(FitError::NoWakeDetected { .. })
    ));
}

#[test]
fn an_iteration_limit_too_small_is_did_not_converge() {
    let (p, v, a) = scan(0.0, gauss_wake(8.0, 3.0, 40.0, 50.0));
    let mut f = Fitter::new(FitConfig {
        max_iterations: 1,
        warm_start: false,
        ..FitConfig::for_rotor(D_M)
    })
    .unwrap();
    assert!(matches!(
        f.fit_los(&p, &v, a),
        Err(FitError::DidNotConverge { iterations: 1, .. })
    ));
}

#[test]
fn given_free_stream_is_held() {
    // Yawed −15°, the scan covers y' ≈ −400..120 m.
    let (p, v, a) = scan(-15.0, gauss_wake(8.0, 3.0, -150.0, 50.0));
    let mut f = Fitter::new(FitConfig {
        gaussians: 1,
        free_stream: FreeStream::Given(8.0),
        ..FitConfig::for_rotor(D_M)
    })
    .unwrap();
    let fit = f.fit_los(&p, &v, a).unwrap();
    assert_eq!(fit.profile.u_inf_mps, 8.0);
    assert_eq!(fit.std_errors.unwrap().u_inf_mps, 0.0);
    assert!((fit.wake_centre_m + 150.0).abs() < 1e-6);
}

/// 10 % of the points replaced by gross outliers (±1.5–4 m/s): the robust losses keep the
/// centre within a few metres; plain least squares does not.
#[test]
fn robust_losses_resist_ten_percent_outliers() {
    let mut worst = [0.0f64; 3];
    for seed in 0..40u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // A wake at least 2σ inside the scan, which spans y' = 3D sin(yaw) ± 1.5D cos(yaw).
        let yaw: f64 = rng.random_range(-20.0..20.0);
        let mid = 3.0 * D_M * yaw.to_radians().sin();
        let half = 1.5 * D_M * yaw.to_radians().cos() - 2.0 * 55.0;
        let mu = mid + rng.random_range(-half..half);
        let (p, mut v, a) = scan(yaw, gauss_wake(8.0, 3.0, mu, 55.0));
        NoiseModel {
            sigma_mps: 0.08,
            ..NoiseModel::NONE
        }
        .apply(&vec![1.0; v.len()], &mut rng, &mut v)
        .unwrap();
        // 4 of 41 points (10 %), distinct, moved by 1.5–4 m/s either way.
        let mut hit = [usize::MAX; 4];
        for slot in 0..4 {
            let mut k = rng.random_range(0..v.len());
            while hit.contains(&k) {
                k = rng.random_range(0..v.len());
            }
            hit[slot] = k;
            let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            v[k] += sign * rng.random_range(1.5..4.0);
        }
        for (slot, loss) in [Loss::Linear, Loss::Huber, Loss::SoftL1]
            .into_iter()
            .enumerate()
        {
            let mut f = Fitter::new(FitConfig {
                gaussians: 1,
                loss,
                warm_start: false,
                ..FitConfig::for_rotor(D_M)
            })
            .unwrap();
            let err = f
                .fit_los(&p, &v, a)
                .map(|fit| fit.wake_centre_m - mu)
                .unwrap_or(f64::INFINITY);
            worst[slot] = worst[slot].max(err.abs());
        }
    }
    eprintln!(
        "worst centre error over 40 scans with 10 % outliers: linear {:.2} m, huber {:.2} m, soft-l1 {:.2} m",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[1] < 3.0 && worst[2] < 3.0, "{worst:?}");
    assert!(worst[0] > worst[1], "{worst:?}");
}

#[test]
fn warm_start_tracks_a_moving_wake_like_a_cold_fit() {
    let mut warm = fitter(2);
    let mut cold = Fitter::new(FitConfig {
        warm_start: false,
        ..FitConfig::for_rotor(D_M)
    })
    .unwrap();
    let mut warm_used = 0;
    for k in 0..50 {
        let drift = 60.0 * (k as f64 / 50.0 * std::f64::consts::TAU).sin();
        let u = |y: f64| {
            gauss_wake(8.0, 3.0, drift, 50.0)(y)
                - 1.5 * (-0.5 * ((y + 170.0) / 40.0f64).powi(2)).exp()
        };
        let (p, v, a) = scan(10.0, u);
        let w = warm.fit_los(&p, &v, a).unwrap();
        let c = cold.fit_los(&p, &v, a).unwrap();
        warm_used += w.warm_started as usize;
        assert!(
            (w.weighted_centre_m - c.weighted_centre_m).abs() < 1e-4,
            "scan {k}: {} vs {}",
            w.weighted_centre_m,
            c.weighted_centre_m
        );
    }
    // Every scan after the first starts from its predecessor.
    assert_eq!(warm_used, 49);
}
