//! Missing measurements (NaN): the step goes on for every turbine, the affected one falls back
//! (its last valid direction, then the farm's), scheduling leaves it out, and the step reports
//! it. Wrong values (±∞, negative) stay hard errors: tests/controller.rs.

use farm_controller::{
    ActuatorLimits, Baseline, ConditionFilterConfig, ControllerConfig, DirectionSource,
    FarmController, FeedbackConfig, FeedbackStatus, FeedforwardConfig, MeasurementError,
    Measurements, MissingFields, Mode, TurbineMeasurement,
};
use proptest::prelude::*;

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/two_turbines.json");

fn feedback() -> FeedbackConfig {
    FeedbackConfig {
        kp_deg_per_m: 0.05,
        ki_deg_per_m_s: 0.01,
        discretisation: Default::default(),
        anti_windup: Default::default(),
        dropout_timeout_s: 10.0,
        decay_time_s: 20.0,
    }
}

/// Three turbines on fixed feedforward against their own measured directions, with feedback.
fn fixed_three(missing_timeout_s: f64) -> ControllerConfig {
    ControllerConfig {
        ts_s: 1.0,
        mode: Mode::FeedforwardFeedback,
        turbine_names: vec!["T1".into(), "T2".into(), "T3".into()],
        baseline: Baseline::Greedy,
        disabled_turbines: vec![],
        feedforward: Some(FeedforwardConfig::Fixed {
            yaw_deg: vec![20.0, 10.0, 0.0],
            wake_centre_m: vec![-30.0, -15.0, 0.0],
            wind_direction_deg: None,
        }),
        feedback: Some(feedback()),
        actuator: Default::default(),
        conditions: ConditionFilterConfig {
            missing_timeout_s,
            ..Default::default()
        },
        base_dir: None,
    }
}

/// Two turbines on the table fixture, both reference turbines for the schedule.
fn table_two() -> ControllerConfig {
    ControllerConfig {
        ts_s: 1.0,
        mode: Mode::Feedforward,
        turbine_names: vec!["T1".into(), "T2".into()],
        baseline: Baseline::Greedy,
        disabled_turbines: vec![],
        feedforward: Some(FeedforwardConfig::Table {
            table: farm_controller::TableSource::File(FIXTURE.into()),
            ti_interpolation: Default::default(),
        }),
        feedback: None,
        actuator: Default::default(),
        conditions: Default::default(),
        base_dir: None,
    }
}

fn meas(direction: f64, speed: f64) -> TurbineMeasurement {
    TurbineMeasurement {
        wind_direction_deg: direction,
        wind_speed_mps: speed,
        turbulence_intensity: 0.06,
        nacelle_direction_deg: 270.0,
        wake_centre_m: Some(-20.0),
    }
}

fn all(n: usize, direction: f64) -> Measurements {
    Measurements {
        turbines: vec![meas(direction, 8.0); n],
    }
}

#[test]
fn a_lost_wind_vane_holds_then_takes_the_farm_direction_and_the_others_go_on() {
    let mut c = FarmController::new(&fixed_three(20.0)).unwrap();
    let mut twin = c.clone();
    for i in 0..10 {
        c.step(i as f64, &all(3, 270.0)).unwrap();
        twin.step(i as f64, &all(3, 270.0)).unwrap();
        assert_eq!(c.commands().degraded().count(), 0);
    }
    // From t = 10 s T2's vane is lost while the wind turns to 280°.
    let mut m = all(3, 280.0);
    m.turbines[1].wind_direction_deg = f64::NAN;
    for i in 10..=30 {
        let t = i as f64;
        let cmd = c.step(t, &m).unwrap().clone();
        let healthy = twin.step(t, &all(3, 280.0)).unwrap();
        // T1 and T3 do not depend on T2's measurements: bit for bit what they get with it.
        assert_eq!(cmd.turbines[0], healthy.turbines[0]);
        assert_eq!(cmd.turbines[2], healthy.turbines[2]);
        assert_eq!(cmd.degraded().collect::<Vec<_>>(), vec![1]);
        let t2 = cmd.turbines[1];
        assert_eq!(
            t2.measurement.missing,
            MissingFields {
                wind_direction: true,
                ..Default::default()
            }
        );
        // Its last valid direction (t = 9 s) for 20 s, then the farm's (T1 and T3: 280°).
        if t - 9.0 <= 20.0 {
            assert_eq!(t2.measurement.direction, DirectionSource::Held, "{t}");
            assert_eq!(t2.reference_direction_deg, 270.0);
        } else {
            assert_eq!(t2.measurement.direction, DirectionSource::Farm, "{t}");
            assert_eq!(t2.reference_direction_deg, 280.0);
        }
        // Its feedback goes on: the wake estimate is valid.
        assert_eq!(t2.feedback_status, FeedbackStatus::Tracking);
        assert!(t2.nacelle_direction_deg.is_finite() && t2.yaw_deg.is_finite());
    }
    // The vane returns: measured again at once.
    let cmd = c.step(31.0, &all(3, 280.0)).unwrap();
    assert_eq!(
        cmd.turbines[1].measurement.direction,
        DirectionSource::Measured
    );
    assert_eq!(cmd.degraded().count(), 0);
}

#[test]
fn scheduling_leaves_missing_turbines_out() {
    let mut c = FarmController::new(&table_two()).unwrap();
    let mut m = Measurements {
        turbines: vec![meas(270.0, 6.0), meas(274.0, 10.0)],
    };
    c.step(0.0, &m).unwrap();
    assert_eq!(c.scheduled_conditions().wind_speed_mps, 8.0);
    assert_eq!(c.scheduled_conditions().wind_direction_deg, 272.0);
    assert_eq!(c.scheduling_support().wind_speed, 2);
    // T2's anemometer lost: the schedule is T1's speed alone, not a mean with a held value.
    m.turbines[1].wind_speed_mps = f64::NAN;
    let cmd = c.step(1.0, &m).unwrap().clone();
    assert_eq!(c.scheduled_conditions().wind_speed_mps, 6.0);
    assert_eq!(c.scheduled_conditions().wind_direction_deg, 272.0);
    let support = c.scheduling_support();
    assert_eq!((support.wind_direction, support.wind_speed), (2, 1));
    assert_eq!(support.turbulence_intensity, 2);
    assert!(cmd.turbines[1].measurement.missing.wind_speed);
    // A missing speed leaves the turbine's own direction measured.
    assert_eq!(
        cmd.turbines[1].measurement.direction,
        DirectionSource::Measured
    );
    // T1 at (272°, 6 m/s), between the table's 270° (30°) and 280° (−10°): 30 − 0.2·40 = 22°.
    assert!((cmd.turbines[0].feedforward_yaw_deg - 22.0).abs() < 1e-12);
    // Both lost: the scheduled speed is held, and nothing turns NaN.
    m.turbines[0].wind_speed_mps = f64::NAN;
    let cmd = c.step(2.0, &m).unwrap().clone();
    assert_eq!(c.scheduled_conditions().wind_speed_mps, 6.0);
    assert_eq!(c.scheduling_support().wind_speed, 0);
    assert!(
        cmd.turbines
            .iter()
            .all(|t| t.nacelle_direction_deg.is_finite() && t.feedforward_yaw_deg.is_finite())
    );
    assert_eq!(cmd.degraded().collect::<Vec<_>>(), vec![0, 1]);
    // Every direction lost: both turbines take the farm's, which is the held schedule.
    for t in &mut m.turbines {
        t.wind_direction_deg = f64::NAN;
    }
    let mut later = 0.0;
    for i in 3..100 {
        later = i as f64;
        c.step(later, &m).unwrap();
    }
    let cmd = c.commands();
    assert_eq!(
        c.scheduled_conditions().wind_direction_deg,
        272.0,
        "{later}"
    );
    for t in &cmd.turbines {
        assert_eq!(t.measurement.direction, DirectionSource::Farm);
        assert_eq!(t.reference_direction_deg, 272.0);
    }
}

#[test]
fn a_speed_missing_at_the_first_step_starts_from_the_farms() {
    let mut config = table_two();
    config.conditions.time_constant_s = 9.0; // α = Ts/(τ + Ts) = 0.1
    let mut c = FarmController::new(&config).unwrap();
    let mut m = Measurements {
        turbines: vec![meas(270.0, 6.0), meas(270.0, f64::NAN)],
    };
    c.step(0.0, &m).unwrap();
    assert_eq!(c.scheduled_conditions().wind_speed_mps, 6.0);
    // T2's filter started at the farm's 6 m/s: one step toward 10 m/s gives 6.4 m/s.
    m.turbines[1].wind_speed_mps = 10.0;
    c.step(1.0, &m).unwrap();
    let speed = c.scheduled_conditions().wind_speed_mps;
    assert!((speed - 0.5 * (6.0 + 6.4)).abs() < 1e-12, "{speed}");
    assert_eq!(c.scheduling_support().wind_speed, 2);
}

#[test]
fn the_first_step_needs_every_nacelle_and_each_quantity_from_a_reference_turbine() {
    let mut c = FarmController::new(&fixed_three(60.0)).unwrap();
    let mut m = all(3, 270.0);
    m.turbines[2].nacelle_direction_deg = f64::NAN;
    match c.step(0.0, &m) {
        Err(MeasurementError::InvalidValue {
            turbine: 2, field, ..
        }) => assert_eq!(field, "nacelle_direction_deg"),
        other => panic!("{other:?}"),
    }
    m.turbines[2].nacelle_direction_deg = 270.0;
    for t in &mut m.turbines {
        t.turbulence_intensity = f64::NAN;
    }
    assert_eq!(
        c.step(0.0, &m).unwrap_err(),
        MeasurementError::NoReferenceMeasurement {
            field: "turbulence_intensity"
        }
    );
    // One turbine without a direction from the start takes the farm's at once.
    let mut m = all(3, 270.0);
    m.turbines[0].wind_direction_deg = f64::NAN;
    m.turbines[1].wind_direction_deg = 266.0;
    let cmd = c.step(0.0, &m).unwrap();
    assert_eq!(cmd.turbines[0].measurement.direction, DirectionSource::Farm);
    assert_eq!(cmd.turbines[0].reference_direction_deg, 268.0);
    // After the first step a missing nacelle direction is only reported: the controller
    // continues from its own previous command.
    let mut m = all(3, 270.0);
    m.turbines[2].nacelle_direction_deg = f64::NAN;
    let cmd = c.step(1.0, &m).unwrap();
    assert!(cmd.turbines[2].measurement.missing.nacelle_direction);
    assert!(cmd.turbines[2].nacelle_direction_deg.is_finite());
    assert_eq!(cmd.degraded().collect::<Vec<_>>(), vec![2]);
}

#[test]
fn a_missing_timeout_is_validated() {
    let mut config = fixed_three(60.0);
    config.conditions.missing_timeout_s = -1.0;
    match FarmController::new(&config) {
        Err(farm_controller::ConfigError::InvalidValue { field, .. }) => {
            assert_eq!(field, "conditions.missing_timeout_s")
        }
        other => panic!("{other:?}"),
    }
    let toml = r#"
        ts_s = 1.0
        mode = "feedforward"
        turbine_names = ["T1"]
        [feedforward]
        source = "fixed"
        yaw_deg = [5.0]
        wake_centre_m = [0.0]
        [conditions]
        missing_timeout_s = 15.0
    "#;
    let config = ControllerConfig::from_toml_str(toml).unwrap();
    assert_eq!(config.conditions.missing_timeout_s, 15.0);
    assert_eq!(ConditionFilterConfig::default().missing_timeout_s, 60.0);
}

/// Which fields of a turbine are NaN at a step: a bit each for direction, speed, TI, nacelle.
fn masks() -> impl Strategy<Value = Vec<[u8; 3]>> {
    prop::collection::vec(
        [
            prop_oneof![4 => Just(0u8), 1 => 0u8..16],
            prop_oneof![4 => Just(0u8), 1 => 0u8..16],
            prop_oneof![4 => Just(0u8), 1 => 0u8..16],
        ],
        20..120,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Any pattern of missing fields after the first step: every step succeeds, every command
    /// is finite and within the rate limit, the report names exactly the turbines with a
    /// missing field or a borrowed direction, and turbines with all their measurements get the
    /// commands they get when the others have theirs (fixed feedforward: no coupling).
    #[test]
    fn missing_fields_never_stop_the_farm(steps in masks(), swing in -20.0..20.0f64) {
        let mut c = FarmController::new(&fixed_three(5.0)).unwrap();
        let mut twin = c.clone();
        c.step(0.0, &all(3, 270.0)).unwrap();
        twin.step(0.0, &all(3, 270.0)).unwrap();
        let step_deg = ActuatorLimits::default().rate_deg_s * 1.0;
        let mut previous: Vec<f64> = c.commands().turbines.iter().map(|t| t.nacelle_direction_deg).collect();
        for (i, mask) in steps.iter().enumerate() {
            let t = (i + 1) as f64;
            let direction = 270.0 + swing * (t / 30.0).sin();
            let mut m = all(3, direction);
            for (k, &bits) in mask.iter().enumerate() {
                let f = &mut m.turbines[k];
                if bits & 1 != 0 { f.wind_direction_deg = f64::NAN; }
                if bits & 2 != 0 { f.wind_speed_mps = f64::NAN; }
                if bits & 4 != 0 { f.turbulence_intensity = f64::NAN; }
                if bits & 8 != 0 { f.nacelle_direction_deg = f64::NAN; }
            }
            // The schedule is unused by fixed feedforward, but the first reference turbine
            // check only applies at the first step; later all three may be missing at once.
            let cmd = c.step(t, &m).unwrap().clone();
            let healthy = twin.step(t, &all(3, direction)).unwrap();
            for (k, (got, want)) in cmd.turbines.iter().zip(&healthy.turbines).enumerate() {
                prop_assert!(got.nacelle_direction_deg.is_finite() && got.yaw_deg.is_finite());
                let moved = farm_controller::angle::wrap_180(got.nacelle_direction_deg - previous[k]);
                prop_assert!(moved.abs() <= step_deg + 1e-9, "turbine {k} moved {moved}");
                previous[k] = got.nacelle_direction_deg;
                prop_assert_eq!(got.measurement.missing.any(), mask[k] != 0);
                prop_assert_eq!(
                    cmd.degraded().any(|j| j == k),
                    mask[k] != 0 || got.measurement.direction != DirectionSource::Measured
                );
                // A turbine whose direction was never missing commands what it would with every
                // measurement present (a missing speed, TI or nacelle changes only the report).
                if !steps[..=i].iter().any(|m| m[k] & 1 != 0) {
                    let mut same = *got;
                    same.measurement = want.measurement;
                    prop_assert_eq!(same, *want);
                }
            }
        }
    }
}
