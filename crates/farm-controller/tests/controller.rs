//! The farm controller: modes, feedback sign, dropouts, bumpless switching, enable flags,
//! condition filtering, configuration and bad input.

use farm_controller::{
    AntiWindup, Baseline, ConfigError, ControllerConfig, Discretisation, FarmController,
    FeedbackConfig, FeedbackStatus, FeedforwardConfig, MeasurementError, Measurements, Mode,
    TableError, YawTable,
};
use farm_controller::{ConditionFilterConfig, TurbineMeasurement};

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/two_turbines.json");
const TS: f64 = 1.0;

fn feedback(kp: f64, ki: f64) -> FeedbackConfig {
    FeedbackConfig {
        kp_deg_per_m: kp,
        ki_deg_per_m_s: ki,
        discretisation: Discretisation::Tustin,
        anti_windup: AntiWindup::default(),
        dropout_timeout_s: 10.0,
        decay_time_s: 20.0,
    }
}

fn fixed_config(mode: Mode, yaw: f64, desired: f64, reference: Option<f64>) -> ControllerConfig {
    ControllerConfig {
        ts_s: TS,
        mode,
        turbine_names: vec!["T1".into()],
        baseline: Baseline::Greedy,
        disabled_turbines: vec![],
        feedforward: Some(FeedforwardConfig::Fixed {
            yaw_deg: vec![yaw],
            wake_centre_m: vec![desired],
            wind_direction_deg: reference,
        }),
        feedback: Some(feedback(0.5, 0.05)),
        actuator: Default::default(),
        conditions: Default::default(),
        base_dir: None,
    }
}

fn meas(direction: f64, nacelle: f64, wake: Option<f64>) -> TurbineMeasurement {
    TurbineMeasurement {
        wind_direction_deg: direction,
        wind_speed_mps: 8.0,
        turbulence_intensity: 0.06,
        nacelle_direction_deg: nacelle,
        wake_centre_m: wake,
    }
}

fn one(direction: f64, nacelle: f64, wake: Option<f64>) -> Measurements {
    Measurements {
        turbines: vec![meas(direction, nacelle, wake)],
    }
}

/// Runs `n` steps from `t0` with the same measurements; returns the last command's yaw.
fn run(c: &mut FarmController, t0: usize, n: usize, m: &Measurements) -> f64 {
    let mut yaw = f64::NAN;
    for i in t0..t0 + n {
        yaw = c.step(i as f64 * TS, m).unwrap().turbines[0].yaw_deg;
    }
    yaw
}

#[test]
fn feedforward_reaches_its_yaw_at_the_rate() {
    let mut c = FarmController::new(&fixed_config(Mode::Feedforward, 25.0, -40.0, None)).unwrap();
    let m = one(270.0, 270.0, None);
    // 0.3 °/s: 25° takes 84 steps (83.3 rounded up).
    assert!((run(&mut c, 0, 83, &m) - 24.9).abs() < 1e-9);
    assert_eq!(run(&mut c, 83, 1, &m), 25.0);
    let cmd = c.commands().turbines[0];
    assert!((cmd.nacelle_direction_deg - 245.0).abs() < 1e-9);
    assert_eq!(cmd.wake_centre_setpoint_m, Some(-40.0));
    assert_eq!(cmd.feedback_status, FeedbackStatus::Off);
}

#[test]
fn feedback_sign_matches_the_negative_plant_gain() {
    // Estimated wake further toward −y' than desired (too much deflection): e = desired −
    // estimated > 0, and with a negative plant gain the yaw must decrease: yaw_fb = −K·e < 0.
    let mut c = FarmController::new(&fixed_config(
        Mode::FeedforwardFeedback,
        10.0,
        -20.0,
        Some(270.0),
    ))
    .unwrap();
    let too_far = one(270.0, 260.0, Some(-30.0));
    let first = c.step(0.0, &too_far).unwrap().turbines[0];
    assert!(first.feedback_yaw_deg < 0.0, "{first:?}");
    assert_eq!(first.feedback_status, FeedbackStatus::Tracking);
    let mut c = FarmController::new(&fixed_config(
        Mode::FeedforwardFeedback,
        10.0,
        -20.0,
        Some(270.0),
    ))
    .unwrap();
    let too_little = one(270.0, 260.0, Some(-10.0));
    assert!(c.step(0.0, &too_little).unwrap().turbines[0].feedback_yaw_deg > 0.0);
}

#[test]
fn feedback_engages_without_a_proportional_kick() {
    // Kp·e = 0.5·10 = 5° would be the kick; bumpless engagement starts from the current
    // correction (0) and moves by the integral only: Ki·Ts·e = 0.5° (a fast actuator, so the
    // rate limit does not hide a kick).
    let mut config = fixed_config(Mode::Feedforward, 10.0, -20.0, Some(270.0));
    config.actuator.rate_deg_s = 10.0;
    let mut c = FarmController::new(&config).unwrap();
    let m = one(270.0, 260.0, Some(-30.0));
    assert_eq!(run(&mut c, 0, 5, &m), 10.0);
    c.set_mode(Mode::FeedforwardFeedback).unwrap();
    let fb = c.step(5.0, &m).unwrap().turbines[0].feedback_yaw_deg;
    assert!((fb - -0.05 * 10.0).abs() < 1e-12, "{fb}");
}

#[test]
fn feedback_fades_out_when_switched_off() {
    let mut c = FarmController::new(&fixed_config(
        Mode::FeedforwardFeedback,
        10.0,
        -20.0,
        Some(270.0),
    ))
    .unwrap();
    let m = one(270.0, 260.0, Some(-25.0));
    run(&mut c, 0, 40, &m);
    let before = c.commands().turbines[0].feedback_yaw_deg;
    assert!(before < -2.0, "{before}");
    c.set_mode(Mode::Feedforward).unwrap();
    let factor = (-TS / 20.0f64).exp();
    let mut expected = before;
    for i in 40..60 {
        expected *= factor;
        let cmd = c.step(i as f64, &m).unwrap().turbines[0];
        assert!((cmd.feedback_yaw_deg - expected).abs() < 1e-12);
        assert_eq!(cmd.feedback_status, FeedbackStatus::Off);
    }
}

#[test]
fn dropout_holds_then_decays_and_resumes_bumplessly() {
    let mut c = FarmController::new(&fixed_config(
        Mode::FeedforwardFeedback,
        10.0,
        -20.0,
        Some(270.0),
    ))
    .unwrap();
    let valid = one(270.0, 260.0, Some(-25.0));
    run(&mut c, 0, 30, &valid);
    let held = c.commands().turbines[0].feedback_yaw_deg;
    // t = 30…40 within the 10 s timeout since the last valid estimate at t = 29: hold.
    for (i, estimate) in [None, Some(f64::NAN), Some(f64::INFINITY), None]
        .into_iter()
        .cycle()
        .take(11)
        .enumerate()
    {
        let t = 30.0 + i as f64;
        let cmd = c.step(t, &one(270.0, 260.0, estimate)).unwrap().turbines[0];
        assert!(cmd.yaw_deg.is_finite() && cmd.nacelle_direction_deg.is_finite());
        if t - 29.0 <= 10.0 {
            assert_eq!(cmd.feedback_status, FeedbackStatus::Holding, "t {t}");
            assert_eq!(cmd.feedback_yaw_deg, held);
        } else {
            assert_eq!(cmd.feedback_status, FeedbackStatus::Decaying, "t {t}");
            assert!((cmd.feedback_yaw_deg - held * (-TS / 20.0f64).exp()).abs() < 1e-12);
        }
    }
    // Long dropout: the correction decays toward zero.
    let long = run(&mut c, 41, 400, &one(270.0, 260.0, None));
    let fb = c.commands().turbines[0].feedback_yaw_deg;
    assert!(fb.abs() < 1e-6 * held.abs(), "{fb}");
    assert!((long - 10.0).abs() < 1e-5);
    // Back: resumes from the decayed correction with no kick (only Ki·Ts·e).
    let cmd = c.step(441.0, &valid).unwrap().turbines[0];
    assert_eq!(cmd.feedback_status, FeedbackStatus::Tracking);
    assert!(
        (cmd.feedback_yaw_deg - (fb - 0.05 * 5.0)).abs() < 1e-9,
        "{}",
        cmd.feedback_yaw_deg
    );
}

#[test]
fn baseline_held_keeps_the_nacelle_fixed_in_the_ground_frame() {
    let mut config = fixed_config(Mode::Baseline, 25.0, -40.0, None);
    config.baseline = Baseline::Held;
    let mut c = FarmController::new(&config).unwrap();
    for (i, direction) in [270.0, 275.0, 280.0, 265.0].into_iter().enumerate() {
        let cmd = c
            .step(i as f64, &one(direction, 271.0, Some(3.0)))
            .unwrap()
            .turbines[0];
        assert_eq!(cmd.nacelle_direction_deg, 271.0);
        assert!((cmd.yaw_deg - (direction - 271.0)).abs() < 1e-12);
    }
}

#[test]
fn baseline_greedy_follows_the_measured_direction() {
    let mut c = FarmController::new(&fixed_config(Mode::Baseline, 25.0, -40.0, None)).unwrap();
    // Wind veers to 5° across north; the nacelle follows at 0.3°/s the short way.
    let m = one(5.0, 355.0, None);
    assert!((run(&mut c, 0, 10, &m) - 7.0).abs() < 1e-9);
    let yaw = run(&mut c, 10, 40, &m);
    assert!(yaw.abs() < 1e-9, "{yaw}");
    assert!((c.commands().turbines[0].nacelle_direction_deg - 5.0).abs() < 1e-9);
}

#[test]
fn fixed_feedforward_with_reference_direction_holds_the_nacelle() {
    // The paper's FF case: yaw 25° relative to 270° — the nacelle stays at 245° when the wind turns.
    let mut c =
        FarmController::new(&fixed_config(Mode::Feedforward, 25.0, -40.0, Some(270.0))).unwrap();
    run(&mut c, 0, 100, &one(270.0, 270.0, None));
    run(&mut c, 100, 50, &one(277.4, 270.0, None));
    let cmd = c.commands().turbines[0];
    assert!((cmd.nacelle_direction_deg - 245.0).abs() < 1e-9);
    // ...whereas relative to the measured wind it follows it.
    let mut c = FarmController::new(&fixed_config(Mode::Feedforward, 25.0, -40.0, None)).unwrap();
    run(&mut c, 0, 100, &one(270.0, 270.0, None));
    run(&mut c, 100, 50, &one(277.4, 270.0, None));
    assert!((c.commands().turbines[0].nacelle_direction_deg - 252.4).abs() < 1e-9);
}

#[test]
fn a_fixed_feedforward_set_by_the_caller_is_reached_at_the_rate_and_bad_values_are_refused() {
    let mut c = FarmController::new(&fixed_config(Mode::Feedforward, 25.0, -40.0, None)).unwrap();
    let m = one(270.0, 270.0, None);
    assert_eq!(run(&mut c, 0, 100, &m), 25.0);
    c.set_fixed_feedforward(&[10.0], &[-12.0]).unwrap();
    // 15° back at 0.3 °/s: 50 steps.
    assert!((run(&mut c, 100, 49, &m) - 10.3).abs() < 1e-9);
    assert_eq!(run(&mut c, 149, 1, &m), 10.0);
    let cmd = c.commands().turbines[0];
    assert_eq!(
        (cmd.feedforward_yaw_deg, cmd.wake_centre_setpoint_m),
        (10.0, Some(-12.0))
    );
    // Refused, nothing changed: a wrong length, a NaN, no fixed feedforward.
    let e = c.set_fixed_feedforward(&[1.0, 2.0], &[0.0]).unwrap_err();
    assert!(
        matches!(e, ConfigError::WrongLength { found: 2, .. }),
        "{e}"
    );
    let e = c.set_fixed_feedforward(&[f64::NAN], &[0.0]).unwrap_err();
    assert!(e.to_string().contains("feedforward.yaw_deg"), "{e}");
    let e = c
        .set_fixed_feedforward(&[0.0], &[f64::INFINITY])
        .unwrap_err();
    assert!(e.to_string().contains("feedforward.wake_centre_m"), "{e}");
    assert_eq!(run(&mut c, 150, 1, &m), 10.0);
    let mut table = FarmController::new(&table_config(Mode::Feedforward)).unwrap();
    let e = table.set_fixed_feedforward(&[0.0, 0.0], &[0.0, 0.0]);
    assert!(
        matches!(e, Err(ConfigError::MissingSection { .. })),
        "{e:?}"
    );
}

fn table_config(mode: Mode) -> ControllerConfig {
    ControllerConfig {
        ts_s: TS,
        mode,
        turbine_names: vec!["T2".into(), "T1".into()],
        baseline: Baseline::Greedy,
        disabled_turbines: vec![],
        feedforward: Some(FeedforwardConfig::Table {
            table: farm_controller::TableSource::File(FIXTURE.into()),
            ti_interpolation: Default::default(),
        }),
        feedback: Some(feedback(0.0, 0.01)),
        actuator: Default::default(),
        conditions: Default::default(),
        base_dir: None,
    }
}

fn two(direction: f64, speed: f64) -> Measurements {
    Measurements {
        turbines: vec![
            TurbineMeasurement {
                wind_speed_mps: speed,
                ..meas(direction, direction, None)
            };
            2
        ],
    }
}

#[test]
fn table_feedforward_is_scheduled_on_the_measured_conditions() {
    let mut c = FarmController::new(&table_config(Mode::Feedforward)).unwrap();
    for i in 0..200 {
        c.step(i as f64, &two(275.0, 8.0)).unwrap();
    }
    // T1 (second here): at 275°, 8 m/s: ½(30+20)·½ + ½(−10−6)·½ = 8.5°.
    let cmd = c.commands().turbines[1];
    assert!((cmd.feedforward_yaw_deg - 8.5).abs() < 1e-12);
    assert!((cmd.yaw_deg - 8.5).abs() < 1e-9);
    assert!(
        (cmd.wake_centre_setpoint_m.unwrap() - 0.25 * (-43.2 - 30.0 + 20.0 + 12.0)).abs() < 1e-12
    );
    assert_eq!(c.commands().turbines[0].feedforward_yaw_deg, 0.0);
    assert_eq!(c.scheduled_conditions().wind_direction_deg, 275.0);
}

#[test]
fn hysteresis_stops_chatter_and_low_pass_smooths() {
    let mut config = table_config(Mode::Feedforward);
    config.conditions = ConditionFilterConfig {
        time_constant_s: 9.0,
        hysteresis_deg: 2.0,
        ..Default::default()
    };
    let mut c = FarmController::new(&config).unwrap();
    c.step(0.0, &two(270.0, 8.0)).unwrap();
    // ±1.5° jitter never leaves the 2° band: the scheduled direction and feedforward stay put.
    for i in 1..100 {
        let jitter = if i % 2 == 0 { 1.5 } else { -1.5 };
        let cmd = c
            .step(i as f64, &two(270.0 + jitter, 8.0))
            .unwrap()
            .turbines[1];
        assert_eq!(cmd.feedforward_yaw_deg, 30.0 - 5.0);
        assert_eq!(c.scheduled_conditions().wind_direction_deg, 270.0);
    }
    // A step to 276°: the filter (α = Ts/(τ+Ts) = 0.1) moves 0.6° per step at first; the band
    // is crossed once the filtered direction is more than 2° away.
    let mut moved_at = None;
    for i in 100..200 {
        c.step(i as f64, &two(276.0, 8.0)).unwrap();
        if moved_at.is_none() && c.scheduled_conditions().wind_direction_deg != 270.0 {
            moved_at = Some(i - 100);
        }
    }
    // Filtered offset after n steps: 6·(1 − 0.9ⁿ) (from ≈ 270 after the jitter) > 2 at n = 4.
    let n = moved_at.unwrap();
    assert!((3..=5).contains(&n), "moved after {n} steps");
    let scheduled = c.scheduled_conditions().wind_direction_deg;
    assert!((scheduled - 276.0).abs() <= 2.0 + 1e-9, "{scheduled}");
}

#[test]
fn disabled_turbines_follow_the_baseline() {
    let mut config = table_config(Mode::Feedforward);
    config.disabled_turbines = vec!["T1".into()];
    let mut c = FarmController::new(&config).unwrap();
    assert_eq!(c.is_enabled(1), Some(false));
    run(&mut c, 0, 10, &two(270.0, 6.0));
    assert_eq!(c.commands().turbines[1].yaw_deg, 0.0);
    assert!(c.set_enabled(1, true));
    assert!(!c.set_enabled(7, true));
    c.step(10.0, &two(270.0, 6.0)).unwrap();
    assert!((c.commands().turbines[1].yaw_deg - 0.3).abs() < 1e-9);
}

#[test]
fn missing_turbine_in_table_is_a_typed_error() {
    let mut config = table_config(Mode::Feedforward);
    config.turbine_names.push("T3".into());
    match FarmController::new(&config) {
        Err(ConfigError::Table(TableError::MissingTurbine { name, .. })) => assert_eq!(name, "T3"),
        other => panic!("{other:?}"),
    }
    let table = YawTable::from_path(FIXTURE).unwrap();
    assert!(FarmController::with_table(&config, table).is_err());
}

#[test]
fn bad_measurements_are_typed_errors_and_leave_the_state() {
    let mut c = FarmController::new(&fixed_config(
        Mode::FeedforwardFeedback,
        10.0,
        -20.0,
        Some(270.0),
    ))
    .unwrap();
    let mut twin = c.clone();
    let good = one(270.0, 260.0, Some(-25.0));
    c.step(0.0, &good).unwrap();
    twin.step(0.0, &good).unwrap();
    // Wrong rather than missing: ±∞, negative speed or TI (NaN is missing: tests/degraded.rs).
    let cases = [
        (meas(f64::INFINITY, 260.0, None), "wind_direction_deg"),
        (
            TurbineMeasurement {
                wind_speed_mps: -1.0,
                ..meas(270.0, 260.0, None)
            },
            "wind_speed_mps",
        ),
        (
            TurbineMeasurement {
                wind_speed_mps: f64::INFINITY,
                ..meas(270.0, 260.0, None)
            },
            "wind_speed_mps",
        ),
        (
            TurbineMeasurement {
                turbulence_intensity: f64::NEG_INFINITY,
                ..meas(270.0, 260.0, None)
            },
            "turbulence_intensity",
        ),
        (
            TurbineMeasurement {
                turbulence_intensity: -0.01,
                ..meas(270.0, 260.0, None)
            },
            "turbulence_intensity",
        ),
        (meas(270.0, f64::INFINITY, None), "nacelle_direction_deg"),
    ];
    for (bad, field) in cases {
        match c.step(
            1.0,
            &Measurements {
                turbines: vec![bad],
            },
        ) {
            Err(MeasurementError::InvalidValue {
                field: f,
                turbine: 0,
                name,
                ..
            }) => {
                assert_eq!(f, field);
                assert_eq!(name, "T1");
            }
            other => panic!("{field}: {other:?}"),
        }
    }
    assert!(matches!(
        c.step(1.0, &Measurements::default()),
        Err(MeasurementError::TurbineCount {
            expected: 1,
            found: 0
        })
    ));
    assert!(matches!(
        c.step(0.0, &good),
        Err(MeasurementError::Time { .. })
    ));
    assert!(matches!(
        c.step(f64::NAN, &good),
        Err(MeasurementError::Time { .. })
    ));
    // The rejected steps changed nothing.
    for i in 1..20 {
        assert_eq!(
            c.step(i as f64, &good).unwrap(),
            twin.step(i as f64, &good).unwrap()
        );
    }
}

#[test]
fn bad_configs_are_typed_errors() {
    let base = || fixed_config(Mode::FeedforwardFeedback, 10.0, -20.0, None);
    let field_of = |c: ControllerConfig| match FarmController::new(&c) {
        Err(ConfigError::InvalidValue { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    for ts in [0.0, -1.0, f64::NAN] {
        let mut c = base();
        c.ts_s = ts;
        assert_eq!(field_of(c), "ts_s");
    }
    let mut c = base();
    c.actuator.rate_deg_s = 0.0;
    assert_eq!(field_of(c), "actuator.rate_deg_s");
    let mut c = base();
    c.actuator.yaw_max_deg = -50.0;
    assert_eq!(field_of(c), "actuator.yaw_max_deg");
    let mut c = base();
    c.feedback.as_mut().unwrap().kp_deg_per_m = f64::NAN;
    assert_eq!(field_of(c), "feedback.kp_deg_per_m");
    let mut c = base();
    c.feedback.as_mut().unwrap().dropout_timeout_s = -1.0;
    assert_eq!(field_of(c), "feedback.dropout_timeout_s");
    let mut c = base();
    c.conditions.time_constant_s = -1.0;
    assert_eq!(field_of(c), "conditions.time_constant_s");
    let mut c = base();
    c.feedback = None;
    assert!(matches!(
        FarmController::new(&c),
        Err(ConfigError::MissingSection {
            section: "feedback",
            ..
        })
    ));
    let mut c = base();
    c.mode = Mode::Feedforward;
    c.feedback = None;
    let mut ok = FarmController::new(&c).unwrap();
    assert!(ok.set_mode(Mode::FeedforwardFeedback).is_err());
    assert_eq!(ok.mode(), Mode::Feedforward);
    let mut c = base();
    c.disabled_turbines = vec!["T9".into()];
    assert!(matches!(
        FarmController::new(&c),
        Err(ConfigError::BadTurbineName { .. })
    ));
    let mut c = base();
    c.feedforward = Some(FeedforwardConfig::Fixed {
        yaw_deg: vec![1.0, 2.0],
        wake_centre_m: vec![0.0],
        wind_direction_deg: None,
    });
    assert!(matches!(
        FarmController::new(&c),
        Err(ConfigError::WrongLength {
            expected: 1,
            found: 2,
            ..
        })
    ));
}

#[test]
fn toml_config_round_trip_and_relative_table_path() {
    let dir = std::env::temp_dir().join(format!("farm-controller-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(FIXTURE, dir.join("table.json")).unwrap();
    let text = r#"
        ts_s = 1.0
        mode = "feedforward_feedback"
        turbine_names = ["T1", "T2"]
        baseline = "held"
        disabled_turbines = ["T2"]

        [feedforward]
        source = "table"
        table_path = "table.json"
        ti_interpolation = "nearest"

        [feedback]
        kp_deg_per_m = 3.94e-4
        ki_deg_per_m_s = 0.0014
        discretisation = "backward_euler"
        anti_windup = { kind = "back_calculation", tracking_time_s = 5.0 }
        dropout_timeout_s = 30.0
        decay_time_s = 60.0

        [actuator]
        yaw_min_deg = -35.0
        yaw_max_deg = 35.0
        rate_deg_s = 0.3

        [conditions]
        time_constant_s = 30.0
        hysteresis_deg = 2.0
        reference_turbines = ["T1"]
    "#;
    std::fs::write(dir.join("controller.toml"), text).unwrap();
    let config = ControllerConfig::from_path(dir.join("controller.toml")).unwrap();
    assert_eq!(config.resolved_table_path(), Some(dir.join("table.json")));
    let c = FarmController::new(&config).unwrap();
    assert_eq!(c.turbine_names(), ["T1", "T2"]);
    assert_eq!(c.is_enabled(1), Some(false));
    let back = ControllerConfig::from_toml_str(&toml::to_string(&config).unwrap()).unwrap();
    assert_eq!(
        ControllerConfig {
            base_dir: config.base_dir.clone(),
            ..back
        },
        config
    );
    // Unknown keys and wrong types are errors naming the key.
    let typo = text.replace("rate_deg_s", "rate_deg_per_s");
    let err = ControllerConfig::from_toml_str(&typo)
        .unwrap_err()
        .to_string();
    assert!(err.contains("rate_deg_per_s"), "{err}");
    let typo = text.replace("source = \"table\"", "source = \"table\"\nti = 3");
    assert!(ControllerConfig::from_toml_str(&typo).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}
