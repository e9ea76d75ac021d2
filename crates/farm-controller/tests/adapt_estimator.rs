//! The offset/gain estimator (`farm_controller::adapt`) on synthetic lidar estimates: the
//! geometry against the ground frame, recovery of known (offset, gain) pairs on a 3×3-like farm
//! with meander and dropouts (fixed pairs and a proptest), identifiability (a single yaw level
//! is flagged, unyawed wakes give the offset), the covariance under dropouts, the reported
//! standard deviation against the actual scatter, the lag after a step, and bad input.

mod common;

use common::synthetic::{self, SCAN_M, Scenario, SyntheticFarm, model, run};
use farm_controller::ConfigError;
use farm_controller::adapt::{
    Deflection, Estimate, EstimatorConfig, EstimatorError, Identifiability, OffsetGainEstimator,
    WakeObservation, observed_wake_centre_m,
};
use proptest::prelude::*;

/// Runs `duration_s` on the scenario for a constant plant; returns the final estimate.
fn estimate_after(
    config: EstimatorConfig,
    scenario: Scenario,
    seed: u64,
    offset_deg: f64,
    gain: f64,
    duration_s: f64,
) -> Estimate {
    let n = scenario.turbines();
    let mut estimator = OffsetGainEstimator::new(config, n).unwrap();
    let mut farm = SyntheticFarm::new(scenario, seed);
    run(
        &mut estimator,
        &mut farm,
        0.0,
        duration_s,
        |_| (offset_deg, gain),
        |_, _| {},
    )
    .unwrap();
    *estimator.estimate()
}

/// The estimate is within `sigmas` of its own reported standard deviations of the truth.
fn assert_recovered(e: &Estimate, offset_deg: f64, gain: f64, sigmas: f64) {
    assert!(
        (e.offset_deg - offset_deg).abs() <= sigmas * e.offset_std_deg,
        "offset {:.3}° ± {:.3}° vs true {offset_deg}°",
        e.offset_deg,
        e.offset_std_deg
    );
    assert!(
        (e.deflection_gain - gain).abs() <= sigmas * e.gain_std,
        "gain {:.4} ± {:.4} vs true {gain}",
        e.deflection_gain,
        e.gain_std
    );
}

#[test]
fn observation_formula_is_the_ground_frame_geometry() {
    // An undeflected wake (gain 0) is straight: the formula x·tan b is exact at any direction.
    for direction in [270.0, 0.0, 93.0, 181.5, 359.0] {
        for offset in [-8.0, -3.0, 0.0, 2.5, 8.0] {
            for yaw in [-25.0, 0.0, 30.0] {
                let geometry =
                    synthetic::wake_in_measured_frame_m(offset, 0.0, direction, yaw, SCAN_M);
                let formula = observed_wake_centre_m(SCAN_M, offset, 0.0, 0.0);
                assert!(
                    (geometry - formula).abs() < 1e-9,
                    "{direction} {offset} {yaw}"
                );
            }
        }
    }
    // The conventions' signs (docs/conventions.md): at 270°, a vane reading 5° clockwise of the
    // true direction (bias > 0: the wind really from 265°, flowing toward the north of east)
    // sees an unyawed wake to its left, +y (north); a positive yaw deflects toward −y'.
    assert!(synthetic::wake_in_measured_frame_m(5.0, 0.0, 270.0, 0.0, SCAN_M) > 40.0);
    assert!(synthetic::wake_in_measured_frame_m(0.0, 1.0, 270.0, 25.0, SCAN_M) < -30.0);
    // A deflected wake grows with x, and the measured frame's scan point lies a few metres
    // further down the true centreline: the formula (δ at the scan distance) is off by the
    // growth over those metres, |dδ/dx|·Δx with Δx ≤ x(1/cos b − 1) + |y|·|tan b| ≈ 12 m at 8°
    // (|dδ/dx| ≤ |δ|/x here), at most 1.5 m (k = 1.5, |b| = 8°) — an eighth of the meander's
    // standard deviation.
    for offset in [-8.0, -4.0, 0.0, 4.0, 8.0] {
        for gain in [0.5, 1.0, 1.5] {
            for yaw in [-25.0, 0.0, 25.0] {
                let geometry =
                    synthetic::wake_in_measured_frame_m(offset, gain, 270.0, yaw, SCAN_M);
                let delta = model(0, yaw - offset).deflection_m;
                let formula = observed_wake_centre_m(SCAN_M, offset, gain, delta);
                let b = f64::to_radians(offset);
                let dx = SCAN_M * (1.0 / b.cos() - 1.0) + (gain * delta).abs() * b.tan().abs();
                let bound = gain * delta.abs() / SCAN_M * dx + 1e-9;
                assert!(
                    (geometry - formula).abs() <= bound && bound < 1.5,
                    "b {offset} k {gain} yaw {yaw}: {geometry} vs {formula} (bound {bound})"
                );
            }
        }
    }
}

#[test]
fn a_scan_steered_on_the_true_wind_reads_within_2_m_of_the_model() {
    // wake-dyn-sim steers its scan line across its own (true) mean wind, X along the true flow:
    // the wake crosses it at (X, y_t) of the true frame, X·sin b + y_t·cos b in the measured
    // one, against the model's X·tan b + y_t / cos b (a line X along the measured flow).
    for offset in [-8.0f64, -4.0, 0.0, 4.0, 8.0] {
        for gain in [0.5, 1.0, 1.5] {
            for yaw in [-25.0, 0.0, 25.0] {
                let b = offset.to_radians();
                let y_t = gain * model(0, yaw - offset).deflection_m;
                let steered_on_truth = SCAN_M * b.sin() + y_t * b.cos();
                let formula = observed_wake_centre_m(SCAN_M, offset, gain, y_t / gain);
                assert!(
                    (steered_on_truth - formula).abs() < 2.0,
                    "b {offset} k {gain} yaw {yaw}: {steered_on_truth} vs {formula}"
                );
            }
        }
    }
}

#[test]
fn recovers_known_pairs_on_the_3x3() {
    // Rows 1–2 yawed 25°, row 3 unyawed, meander 12 m / 30 s, 30 % dropouts, the default
    // forgetting time T, six forgetting times: the pair is identified, and the estimate is
    // within 4 of its own standard deviations, which follow from the meander and the
    // forgetting time (σ_b ≈ σ·√(2τ/T) / (|∂y/∂b|·√n), n the turbines with lidars).
    let config = EstimatorConfig::default();
    // (−8°, 0.5) is the hardest: the gain is learned from the contrast of the two levels' true
    // deflections, k·(δ(25° − b) − δ(−b)), smallest for b < 0.
    for (seed, (offset, gain)) in [
        (0.0, 1.0),
        (5.0, 0.7),
        (-6.0, 1.3),
        (8.0, 0.5),
        (-8.0, 1.5),
        (-8.0, 0.5),
    ]
    .into_iter()
    .enumerate()
    {
        let e = estimate_after(
            config,
            Scenario::three_by_three(),
            seed as u64 + 1,
            offset,
            gain,
            6.0 * config.forgetting_time_s,
        );
        assert_eq!(e.identifiability, Identifiability::Identified, "{e:?}");
        // b and k are both read from the yawed rows: strongly correlated, not degenerate.
        assert!((0.5..0.95).contains(&e.correlation), "{e:?}");
        assert_recovered(&e, offset, gain, 4.0);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn recovers_random_pairs(
        offset in -8.0f64..8.0,
        gain in 0.5f64..1.5,
        dropout in 0.2f64..0.5,
        meander_std_m in 10.0f64..15.0,
        meander_time_s in 20.0f64..60.0,
        seed in 0u64..1_000_000,
    ) {
        let scenario = Scenario {
            dropout_probability: dropout,
            meander_std_m,
            meander_time_s,
            ..Scenario::three_by_three()
        };
        let config = EstimatorConfig { meander_std_m, meander_time_s, ..Default::default() };
        let duration_s = 3.0 * config.forgetting_time_s;
        let e = estimate_after(config, scenario, seed, offset, gain, duration_s);
        // The offset is always determined; the gain too except, at the worst meander (15 m over
        // 60 s) and b near −8°, where its std reaches the threshold (docs/farm-controller.md).
        prop_assert!(
            matches!(e.identifiability, Identifiability::Identified | Identifiability::OffsetOnly),
            "{:?}", e
        );
        prop_assert!((e.offset_deg - offset).abs() <= 4.0 * e.offset_std_deg,
            "offset {} ± {} vs {}", e.offset_deg, e.offset_std_deg, offset);
        prop_assert!((e.deflection_gain - gain).abs() <= 4.0 * e.gain_std,
            "gain {} ± {} vs {}", e.deflection_gain, e.gain_std, gain);
        prop_assert!(e.gain_std < 0.11, "{:?}", e);
    }
}

#[test]
fn one_yaw_level_is_flagged_as_a_trade_off() {
    // Only rows 1–2 (all at 25°) have lidars. Two plants on one line give the same wakes: the
    // model's (0°, 1) and (2°, k₂) with x·tan 2° + k₂·δ(23°)/cos 2° = δ(25°).
    let delta = |yaw: f64| model(0, yaw).deflection_m;
    let b2 = 2.0f64;
    let k2 = (delta(25.0) - SCAN_M * b2.to_radians().tan()) * b2.to_radians().cos() / delta(23.0);
    let same = observed_wake_centre_m(SCAN_M, b2, k2, delta(25.0 - b2));
    assert!((same - delta(25.0)).abs() < 1e-9);
    // 2° of offset trade against 0.61 of gain (docs/farm-controller.md).
    assert!((k2 - 1.61).abs() < 0.005, "k₂ = {k2}");
    let scenario = Scenario {
        lidar: vec![true, true, true, true, true, true, false, false, false],
        ..Scenario::three_by_three()
    };
    for (offset, gain) in [(0.0, 1.0), (b2, k2)] {
        let e = estimate_after(
            EstimatorConfig::default(),
            scenario.clone(),
            3,
            offset,
            gain,
            3.0 * EstimatorConfig::default().forgetting_time_s,
        );
        assert_eq!(e.identifiability, Identifiability::TradeOff, "{e:?}");
        assert!(!e.offset_determined() && !e.gain_determined());
        assert!(e.correlation.abs() > 0.9, "{e:?}");
    }
}

#[test]
fn unyawed_wakes_give_the_offset_alone() {
    // Every turbine unyawed: the wakes sit at x·tan b + k·δ(−b)/cos b ≈ (x + k·|δ'(0)|)·b, which
    // fixes b; the gain's only trace is δ(−b), a few metres, so it stays near the prior. The
    // reported offset std includes what the gain's prior uncertainty leaves in b.
    let scenario = Scenario {
        yaw_deg: vec![0.0; 9],
        ..Scenario::three_by_three()
    };
    for (seed, (offset, gain)) in [(4.0, 1.0), (-5.0, 0.7), (6.0, 1.3)]
        .into_iter()
        .enumerate()
    {
        let e = estimate_after(
            EstimatorConfig::default(),
            scenario.clone(),
            seed as u64 + 10,
            offset,
            gain,
            3.0 * EstimatorConfig::default().forgetting_time_s,
        );
        assert_eq!(e.identifiability, Identifiability::OffsetOnly, "{e:?}");
        assert!(
            (e.offset_deg - offset).abs() <= 4.0 * e.offset_std_deg && e.offset_std_deg < 1.0,
            "{e:?} vs {offset}"
        );
    }
}

/// The posterior covariance from the estimate's standard deviations and correlation
/// ([bb, bk, kk], offset in rad).
fn covariance(e: &Estimate) -> [f64; 3] {
    let sb = e.offset_std_deg.to_radians();
    [sb * sb, e.correlation * sb * e.gain_std, e.gain_std.powi(2)]
}

fn inverse(m: [f64; 3]) -> [f64; 3] {
    let det = m[0] * m[2] - m[1] * m[1];
    [m[2] / det, -m[1] / det, m[0] / det]
}

#[test]
fn dropouts_grow_the_covariance_as_the_forgetting_says() {
    let config = EstimatorConfig::default();
    let mut estimator = OffsetGainEstimator::new(config, 9).unwrap();
    let mut farm = SyntheticFarm::new(Scenario::three_by_three(), 5);
    run(
        &mut estimator,
        &mut farm,
        0.0,
        3000.0,
        |_| (3.0, 0.8),
        |_, _| {},
    )
    .unwrap();
    let before = *estimator.estimate();
    let prior = [
        config.prior_offset_std_deg.to_radians().powi(-2),
        config.prior_gain_std.powi(-2),
    ];
    // The data's information A = P⁻¹ − I_p.
    let info = inverse(covariance(&before));
    let data = [info[0] - prior[0], info[1], info[2] - prior[1]];
    let none = vec![
        WakeObservation {
            yaw_deg: 25.0,
            wake_centre_m: None,
            scan_distance_m: SCAN_M,
        };
        9
    ];
    let mut last_std = before.offset_std_deg;
    let mut seen = vec![before.identifiability];
    let big_t = config.forgetting_time_s;
    for gap_s in [1.0, 10.0, 100.0, 1000.0, 2.0 * big_t, 7.0 * big_t] {
        let t = 2999.0 + gap_s;
        let e = *estimator.update(t, &none, &mut model).unwrap();
        assert_eq!(e.observations, 0);
        let lambda = (-gap_s / config.forgetting_time_s).exp();
        let expected = inverse([
            lambda * data[0] + prior[0],
            lambda * data[1],
            lambda * data[2] + prior[1],
        ]);
        let got = covariance(&e);
        for (g, x) in got.iter().zip(expected) {
            assert!(
                (g - x).abs() <= 1e-9 * x.abs().max(expected[0]),
                "gap {gap_s}: {got:?} vs {expected:?}"
            );
        }
        assert!(e.offset_std_deg > last_std);
        assert!(e.offset_std_deg < config.prior_offset_std_deg);
        last_std = e.offset_std_deg;
        if seen.last() != Some(&e.identifiability) {
            seen.push(e.identifiability);
        }
    }
    // The gain's information is the weaker: it is lost first; after 7 T without data
    // nothing is determined (a decayed memory is not a trade-off); data bring it back.
    assert_eq!(
        seen,
        [
            Identifiability::Identified,
            Identifiability::OffsetOnly,
            Identifiability::Undetermined
        ]
    );
    run(
        &mut estimator,
        &mut farm,
        3000.0 + 8.0 * big_t,
        3000.0 + 11.0 * big_t,
        |_| (3.0, 0.8),
        |_, _| {},
    )
    .unwrap();
    let e = *estimator.estimate();
    assert_eq!(e.identifiability, Identifiability::Identified);
    assert_recovered(&e, 3.0, 0.8, 4.0);
}

#[test]
fn reported_std_matches_the_scatter_of_constant_parameters() {
    // For constant parameters, an exponentially forgotten mean of AR(1) noise scatters with the
    // variance (1 − λ)/(1 + λ)·R_eff per step, while its information-form covariance is
    // (1 − λ)·R_eff: the ratio of standard deviations is 1/√(1 + λ) ≈ 0.71 for T ≫ τ. 48 seeds
    // estimate a standard deviation to ±10 % (1σ).
    let config = EstimatorConfig::default();
    let (offset, gain) = (2.0, 1.1);
    let finals: Vec<Estimate> = (0..48)
        .map(|seed| {
            estimate_after(
                config,
                Scenario::three_by_three(),
                100 + seed,
                offset,
                gain,
                3.0 * config.forgetting_time_s,
            )
        })
        .collect();
    let scatter = |f: fn(&Estimate) -> f64, truth: f64| {
        (finals.iter().map(|e| (f(e) - truth).powi(2)).sum::<f64>() / finals.len() as f64).sqrt()
    };
    let mean = |f: fn(&Estimate) -> f64| finals.iter().map(f).sum::<f64>() / finals.len() as f64;
    let ratio_b = scatter(|e| e.offset_deg, offset) / mean(|e| e.offset_std_deg);
    let ratio_k = scatter(|e| e.deflection_gain, gain) / mean(|e| e.gain_std);
    for ratio in [ratio_b, ratio_k] {
        assert!(
            (0.5..=0.95).contains(&ratio),
            "scatter / reported std = {ratio_b}, {ratio_k}"
        );
    }
}

#[test]
fn a_step_in_the_offset_is_tracked_with_a_lag_of_the_forgetting_time() {
    // The estimate of a linear model under exponential forgetting covers 1 − exp(−t/T) of a
    // step in the data: 63 % at T. A small step (0.5°) is in that regime; a 4° step reaches
    // 63 % at ≈ 0.9 T (the data before and after the step were linearised at different
    // points, and the gain estimate makes a transient excursion, ≈ 0.06 here). Meander 0.5 m,
    // so that the lag, not the noise, is measured (with 12 m the mean over 16 seeds gives
    // 0.89–0.94 T: `cargo run -p farm-controller --release --example adapt_forgetting`).
    let config = EstimatorConfig::default();
    let big_t = config.forgetting_time_s;
    let t_step = 3.0 * big_t;
    for (step, range) in [(0.5, 0.95..=1.03), (4.0, 0.85..=0.97)] {
        let mut estimator = OffsetGainEstimator::new(config, 9).unwrap();
        let scenario = Scenario {
            meander_std_m: 0.5,
            ..Scenario::three_by_three()
        };
        let mut farm = SyntheticFarm::new(scenario, 17);
        let (before, mut crossed, mut max_gain_excursion) = (2.0, f64::NAN, 0.0f64);
        run(
            &mut estimator,
            &mut farm,
            0.0,
            t_step + 3.0 * big_t,
            |t| (if t < t_step { before } else { before + step }, 1.0),
            |t, e| {
                if t >= t_step {
                    if crossed.is_nan() && e.offset_deg - before >= 0.632 * step {
                        crossed = (t - t_step) / big_t;
                    }
                    max_gain_excursion = max_gain_excursion.max((e.deflection_gain - 1.0).abs());
                }
            },
        )
        .unwrap();
        assert!(range.contains(&crossed), "{step}°: t63 / T = {crossed}");
        assert!(
            max_gain_excursion < 0.02 * step,
            "{step}°: gain excursion {max_gain_excursion}"
        );
    }
}

#[test]
fn bad_input_is_a_typed_error_naming_the_field() {
    for (t, field) in [
        (0.0, "forgetting_time_s"),
        (-5.0, "forgetting_time_s"),
        (f64::NAN, "forgetting_time_s"),
    ] {
        let config = EstimatorConfig {
            forgetting_time_s: t,
            ..Default::default()
        };
        match OffsetGainEstimator::new(config, 9) {
            Err(ConfigError::InvalidValue { field: f, .. }) => {
                assert_eq!(f, format!("estimator.{field}"));
            }
            other => panic!("{t}: {other:?}"),
        }
    }
    for config in [
        EstimatorConfig {
            meander_std_m: f64::NAN,
            ..Default::default()
        },
        EstimatorConfig {
            meander_time_s: -1.0,
            ..Default::default()
        },
        EstimatorConfig {
            prior_gain_std: 0.0,
            ..Default::default()
        },
        EstimatorConfig {
            max_offset_std_deg: f64::INFINITY,
            ..Default::default()
        },
    ] {
        assert!(matches!(
            OffsetGainEstimator::new(config, 9),
            Err(ConfigError::InvalidValue { .. })
        ));
    }
    let message = OffsetGainEstimator::new(
        EstimatorConfig {
            forgetting_time_s: -5.0,
            ..Default::default()
        },
        9,
    )
    .unwrap_err()
    .to_string();
    assert!(
        message.contains("estimator.forgetting_time_s") && message.contains("-5"),
        "{message}"
    );

    let mut estimator = OffsetGainEstimator::new(EstimatorConfig::default(), 2).unwrap();
    let good = WakeObservation {
        yaw_deg: 25.0,
        wake_centre_m: Some(-30.0),
        scan_distance_m: SCAN_M,
    };
    estimator.update(0.0, &[good, good], &mut model).unwrap();
    let before = *estimator.estimate();
    let with = |f: fn(&mut WakeObservation)| {
        let mut o = [good, good];
        f(&mut o[1]);
        o
    };
    let cases: Vec<(f64, Vec<WakeObservation>, &str)> = vec![
        (1.0, vec![good], "count"),
        (0.0, vec![good, good], "time"),
        (f64::NAN, vec![good, good], "time"),
        (1.0, with(|o| o.yaw_deg = f64::INFINITY).to_vec(), "yaw_deg"),
        (
            1.0,
            with(|o| o.scan_distance_m = 0.0).to_vec(),
            "scan_distance_m",
        ),
        (
            1.0,
            with(|o| o.scan_distance_m = f64::NAN).to_vec(),
            "scan_distance_m",
        ),
    ];
    for (t, obs, what) in cases {
        let err = estimator.update(t, &obs, &mut model).unwrap_err();
        let ok = match (&err, what) {
            (
                EstimatorError::TurbineCount {
                    expected: 2,
                    found: 1,
                },
                "count",
            ) => true,
            (EstimatorError::Time { .. }, "time") => true,
            (
                EstimatorError::InvalidObservation {
                    turbine: 1, field, ..
                },
                f,
            ) => *field == f,
            _ => false,
        };
        assert!(ok, "{what}: {err:?}");
        assert_eq!(*estimator.estimate(), before, "{what} changed the state");
    }
    let mut broken = |_: usize, _: f64| Deflection {
        deflection_m: f64::NAN,
        slope_m_per_deg: -1.0,
    };
    let err = estimator
        .update(1.0, &[good, good], &mut broken)
        .unwrap_err();
    assert!(
        matches!(
            err,
            EstimatorError::InvalidModel {
                turbine: 0,
                field: "deflection_m",
                ..
            }
        ),
        "{err:?}"
    );
    assert_eq!(*estimator.estimate(), before);
    // Missing values are not errors: a NaN yaw, a NaN or infinite estimate, no estimate.
    let missing = [
        with(|o| o.yaw_deg = f64::NAN),
        with(|o| o.wake_centre_m = Some(f64::NAN)),
        with(|o| o.wake_centre_m = Some(f64::NEG_INFINITY)),
        with(|o| o.wake_centre_m = None),
    ];
    for (i, obs) in missing.iter().enumerate() {
        let e = estimator.update(2.0 + i as f64, obs, &mut model).unwrap();
        assert_eq!(e.observations, 1, "{obs:?}");
        assert!(e.offset_deg.is_finite() && e.deflection_gain.is_finite());
    }
}
