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

/// `|cos(beam, wind)|` of a focus point (lidar frame) for the wind at `angle_deg` in the lidar
/// frame, computed here from the geometry, independently of the fitter.
fn projection(p: &Point3<f64>, angle_deg: f64) -> f64 {
    let wind = Vector3::new(
        angle_deg.to_radians().cos(),
        angle_deg.to_radians().sin(),
        0.0,
    );
    (p.coords.normalize().dot(&wind)).abs()
}

#[test]
fn beams_perpendicular_to_the_wind_are_a_geometry_outcome() {
    // One beam along the lidar axis, 41 range gates, the wind straight across it: every LOS
    // speed is zero whatever u is. The samples are fine; the geometry is not.
    let points: Vec<Point3<f64>> = (0..41)
        .map(|k| Point3::new(100.0 + 10.0 * k as f64, 0.0, 0.0))
        .collect();
    let v = vec![0.0; points.len()];
    let e = fitter(2).fit_los(&points, &v, 90.0).unwrap_err();
    let FitError::BeamsAcrossWind {
        usable,
        required,
        max_projection,
        threshold,
        wind_angle_deg,
    } = e
    else {
        panic!("{e:?}");
    };
    assert_eq!(
        (usable, required, threshold, wind_angle_deg),
        (0, 10, 0.2, 90.0)
    );
    assert!(max_projection < 1e-15, "{max_projection}");
    assert!(e.is_geometry());
    let text = e.to_string();
    assert!(
        text.contains("0 valid points") && text.contains("90 deg"),
        "{text}"
    );

    // A realistic case: a narrow line (±0.1 D at 3 D) and the wind 85° off the lidar axis.
    let pattern = ScanPattern::horizontal_line(3.0 * D_M, 0.1 * D_M, 41).unwrap();
    let points = pattern.focus_points().unwrap();
    let v = vec![0.5; points.len()];
    let largest = points
        .iter()
        .map(|p| projection(p, -85.0))
        .fold(0.0, f64::max);
    assert!(largest < 0.2);
    match fitter(1).fit_los(&points, &v, -85.0) {
        Err(FitError::BeamsAcrossWind {
            usable: 0,
            required: 7,
            max_projection,
            wind_angle_deg,
            ..
        }) => {
            assert!(
                (max_projection - largest).abs() < 1e-12,
                "{max_projection} vs {largest}"
            );
            assert_eq!(wind_angle_deg, -85.0);
        }
        other => panic!("{other:?}"),
    }
}

/// Over every wind angle a scan is fitted, or, when fewer points than the model needs see the
/// wind, a `BeamsAcrossWind` outcome with their count; with the default ±1.5 D line at ±90° the
/// points that do see it (the line's ends) all sit at one lateral position. Never the
/// misleading `TooFewValidPoints` of finite samples.
#[test]
fn the_geometry_outcome_follows_the_beam_projections_at_every_wind_angle() {
    for (half_width_d, sigma_m) in [(1.5, 50.0), (0.3, 15.0)] {
        let pattern = ScanPattern::horizontal_line(3.0 * D_M, half_width_d * D_M, 41).unwrap();
        let points = pattern.focus_points().unwrap();
        // [fitted, beams across the wind, one lateral position]
        let mut counts = [0usize; 3];
        for step in 0..=72 {
            let angle_deg = -180.0 + 5.0 * step as f64;
            // The wake in the middle of the scan's lateral extent, measured through Eq. 8.
            let (s, c) = angle_deg.to_radians().sin_cos();
            let mu = -3.0 * D_M * s;
            let wake = gauss_wake(8.0, 3.0, mu, sigma_m);
            let v: Vec<f64> = points
                .iter()
                .map(|p| wake(-p.x * s + p.y * c) * (p.x * c + p.y * s) / p.coords.norm())
                .collect();
            let seeing = points
                .iter()
                .filter(|p| projection(p, angle_deg) >= 0.2)
                .count();
            match fitter(1).fit_los(&points, &v, angle_deg) {
                Ok(fit) => {
                    assert!(seeing >= 7, "{angle_deg}: fitted with {seeing} seeing");
                    assert!(
                        (fit.wake_centre_m - mu).abs() < 1e-3,
                        "{angle_deg}: {fit:?}"
                    );
                    counts[0] += 1;
                }
                Err(FitError::BeamsAcrossWind {
                    usable,
                    max_projection,
                    ..
                }) => {
                    assert_eq!(usable, seeing, "{angle_deg}");
                    assert!(usable < 7, "{angle_deg}");
                    let largest = points
                        .iter()
                        .map(|p| projection(p, angle_deg))
                        .fold(0.0, f64::max);
                    assert!((max_projection - largest).abs() < 1e-12);
                    counts[1] += 1;
                }
                Err(FitError::TooFewLateralPositions { distinct, .. }) => {
                    assert_eq!(angle_deg.abs(), 90.0);
                    assert_eq!(distinct, 1);
                    counts[2] += 1;
                }
                Err(e) => panic!("{half_width_d} D, {angle_deg}: {e:?}"),
            }
        }
        eprintln!(
            "±{half_width_d} D line, 73 wind angles: fitted {}, beams across the wind {}, \
             one lateral position {}",
            counts[0], counts[1], counts[2]
        );
        if half_width_d == 1.5 {
            assert_eq!(counts, [71, 0, 2]);
        } else {
            assert!(
                counts[0] > 30 && counts[1] > 0 && counts[2] == 0,
                "{counts:?}"
            );
        }
    }
}

/// A lidar looking into the wind (|yaw| > 90°): every projection is negative, and the LOS
/// speeds determine the profile exactly as well (v_los = c u for any sign of c).
#[test]
fn a_lidar_looking_upwind_is_fitted() {
    for yaw_deg in [180.0, 150.0, -160.0] {
        // Wake at ground y = 40 m, i.e. y' = 40 m in the wind frame relative to the lidar.
        let (p, v, a) = scan(yaw_deg, gauss_wake(8.0, 3.0, 40.0, 50.0));
        assert!(p.iter().all(|p| {
            let (s, c) = a.to_radians().sin_cos();
            p.x * c + p.y * s < 0.0
        }));
        let fit = fitter(1).fit_los(&p, &v, a).unwrap();
        assert!(
            (fit.wake_centre_m - 40.0).abs() < 1e-6,
            "{yaw_deg}: {fit:?}"
        );
    }
}

#[test]
fn scans_that_do_not_cross_the_wind_are_a_geometry_outcome() {
    // Range gates along one beam parallel to the wind: every point at y' = 0.
    let along: Vec<Point3<f64>> = (0..41)
        .map(|k| Point3::new(100.0 + 10.0 * k as f64, 0.0, 0.0))
        .collect();
    // A vertical line at 3 D: the points differ only in height.
    let vertical: Vec<Point3<f64>> = (0..41)
        .map(|k| Point3::new(3.0 * D_M, 0.0, -0.75 * D_M + 0.0375 * D_M * k as f64))
        .collect();
    for points in [&along, &vertical] {
        let v: Vec<f64> = points.iter().map(|p| 6.0 * p.x / p.coords.norm()).collect();
        let e = fitter(2).fit_los(points, &v, 0.0).unwrap_err();
        assert_eq!(
            e,
            FitError::TooFewLateralPositions {
                distinct: 1,
                required: 8,
                span_m: 0.0
            }
        );
        assert!(e.is_geometry());
    }
    // A profile at three lateral positions only (three samples each): one Gaussian and U∞
    // need five.
    let y = [0.0, 0.0, 0.0, 10.0, 10.0, 10.0, 20.0, 20.0, 20.0];
    let u = [8.0, 8.1, 7.9, 5.0, 5.1, 4.9, 8.0, 8.1, 7.9];
    assert_eq!(
        fitter(1).fit_profile(&y, &u).unwrap_err(),
        FitError::TooFewLateralPositions {
            distinct: 3,
            required: 5,
            span_m: 20.0
        }
    );
    // Non-geometric outcomes are not flagged as geometry.
    assert!(
        !FitError::TooFewValidPoints {
            valid: 0,
            required: 10
        }
        .is_geometry()
    );
}

/// A waked turbine's scan: its own wake (3 m/s deep at −35 m, σ 40 m) and, 40 m beside it, the
/// upstream wake as one scan sees it — displaced 5 m from its time mean and narrowed from 70 m
/// to `sigma_i` with its integral kept (meander) — combined in quadrature (FLORIS's `sosfs`).
fn waked_scan_narrowed(sigma_i: f64) -> (Vec<Point3<f64>>, Vec<f64>, Vec<f64>) {
    let (u_inf, frac, mean_mu, mean_sigma) = (8.0, 0.3, -75.0, 70.0);
    let mu_i = mean_mu - 5.0;
    let u = move |y: f64| {
        let own = 3.0 * (-0.5 * ((y + 35.0) / 40.0f64).powi(2)).exp();
        let up =
            u_inf * frac * mean_sigma / sigma_i * (-0.5 * ((y - mu_i) / sigma_i).powi(2)).exp();
        u_inf - own.hypot(up)
    };
    let (points, vlos, _) = scan(0.0, u);
    // The model's time-mean prediction of the upstream deficit at each point.
    let background = points
        .iter()
        .map(|p| frac * (-0.5 * ((p.y - mean_mu) / mean_sigma).powi(2)).exp())
        .collect();
    (points, vlos, background)
}

fn waked_scan() -> (Vec<Point3<f64>>, Vec<f64>, Vec<f64>) {
    waked_scan_narrowed(60.0)
}

/// The width floor holds the meander the waked rows' scans see: in the 3×3 study's plant the
/// upstream wake 10 D behind its turbine meanders by σₘ = 56 m about a mean σ of 82 m, so a scan
/// sees it at √(82² − 56²) = 60 m, 0.73 σ (docs/lidar-fit.md). With the floor at 0.75 σ the fit
/// cannot narrow it that far, and the deficit its too-wide, too-shallow upstream wake leaves at
/// the peak pulls the own component toward it; the default floor (0.5 σ) admits it.
#[test]
fn the_upstream_wake_narrows_as_far_as_meander_takes_it() {
    let sigma_i = 70.0 * (1.0 - (56.0f64 / 82.0).powi(2)).sqrt();
    let (points, vlos, background) = waked_scan_narrowed(sigma_i);
    let own_error = |min_width: f64| {
        let mut f = Fitter::new(FitConfig {
            gaussians: 2,
            upstream_min_width_fraction: min_width,
            ..FitConfig::for_rotor(D_M)
        })
        .unwrap();
        let fit = f
            .fit_los_with_background(&points, &vlos, 0.0, Some(&background))
            .unwrap();
        let up = fit.upstream.unwrap();
        (fit.profile.components()[0].centre_m + 35.0, up.sigma_m)
    };
    let default = FitConfig::for_rotor(D_M).upstream_min_width_fraction;
    let (error_m, sigma_m) = own_error(default);
    let (error_floor_m, sigma_floor_m) = own_error(0.75);
    println!(
        "σᵢ {sigma_i:.1} m: floor {default}: own error {error_m:+.2} m (upstream σ {sigma_m:.1}); \
         floor 0.75: {error_floor_m:+.2} m (σ {sigma_floor_m:.1})"
    );
    assert!(error_m.abs() < 1.0, "own centre off by {error_m:+.2} m");
    assert!((sigma_m - sigma_i).abs() < 3.0, "upstream σ {sigma_m:.1} m");
    // The old floor binds, and costs the own centre more than the default.
    assert!(
        (sigma_floor_m - 0.75 * 70.0).abs() < 1e-6,
        "{sigma_floor_m}"
    );
    assert!(
        error_floor_m.abs() > 2.0 * error_m.abs() + 0.2,
        "{error_floor_m:+.2}"
    );
}

#[test]
fn the_predicted_upstream_wake_keeps_the_own_centre() {
    let (points, vlos, background) = waked_scan();
    let mut f = fitter(2);
    let fit = f
        .fit_los_with_background(&points, &vlos, 0.0, Some(&background))
        .unwrap();
    let own = fit.profile.components()[0];
    let up = fit.upstream.expect("the background gives an upstream wake");
    println!("own {own:?}, upstream {up:?}");
    assert_eq!(fit.profile.gaussians, 1, "the own wake is one component");
    assert!(
        (own.centre_m + 35.0).abs() < 1.0,
        "own centre {}",
        own.centre_m
    );
    // The upstream wake moved toward where this scan saw it and narrowed, within its bounds.
    assert!(
        up.centre_m < -75.0 && up.centre_m >= -75.0 - 0.25 * 70.0 - 1e-9,
        "{up:?}"
    );
    assert!(
        up.sigma_m < 70.0 && up.sigma_m >= 0.5 * 70.0 - 1e-9,
        "{up:?}"
    );
    // Without the prediction the two free components share the deficit: the one nearest the
    // own wake sits off it.
    let plain = fitter(2).fit_los(&points, &vlos, 0.0).unwrap();
    let nearest = plain
        .profile
        .components()
        .iter()
        .map(|g| g.centre_m)
        .min_by(|a, b| (a + 35.0).abs().total_cmp(&(b + 35.0).abs()))
        .unwrap();
    println!("plain nearest {nearest:.2}");
    assert!((nearest + 35.0).abs() > 2.0 * (own.centre_m + 35.0).abs());
}

#[test]
fn a_bad_background_is_a_typed_error() {
    let (points, vlos, mut background) = waked_scan();
    let mut f = fitter(2);
    assert!(matches!(
        f.fit_los_with_background(&points, &vlos, 0.0, Some(&background[1..])),
        Err(FitError::LengthMismatch {
            field: "background_deficit",
            ..
        })
    ));
    background[3] = 1.0;
    assert!(matches!(
        f.fit_los_with_background(&points, &vlos, 0.0, Some(&background)),
        Err(FitError::BackgroundOutOfRange { index: 3, .. })
    ));
    background[3] = f64::NAN;
    assert!(matches!(
        f.fit_los_with_background(&points, &vlos, 0.0, Some(&background)),
        Err(FitError::NonFinite {
            field: "background_deficit",
            index: 3,
            ..
        })
    ));
    // A background that is nowhere a deficit is the plain fit.
    let zeros = vec![0.0; points.len()];
    let with = fitter(2)
        .fit_los_with_background(&points, &vlos, 0.0, Some(&zeros))
        .unwrap();
    let without = fitter(2).fit_los(&points, &vlos, 0.0).unwrap();
    assert_eq!(with, without);
}
