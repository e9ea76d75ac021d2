//! Property tests: whatever the error sequence (dropouts and NaN included), the yaw never leaves
//! its bounds, never moves faster than the rate, and is never NaN.

use farm_controller::{
    ActuatorLimits, AntiWindup, ControllerConfig, DiscretePi, Discretisation, FarmController,
    FeedbackConfig, FeedforwardConfig, Measurements, Mode, PiGains, TurbineMeasurement,
};
use proptest::prelude::*;

const EPS: f64 = 1e-9;

fn limits_strategy() -> impl Strategy<Value = ActuatorLimits> {
    (-45.0f64..0.0, 0.0f64..45.0, 0.01f64..2.0).prop_map(|(lo, hi, rate)| ActuatorLimits {
        yaw_min_deg: lo,
        yaw_max_deg: hi,
        rate_deg_s: rate,
    })
}

fn discretisation() -> impl Strategy<Value = Discretisation> {
    prop_oneof![
        Just(Discretisation::Tustin),
        Just(Discretisation::BackwardEuler)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn pi_output_stays_in_bounds_and_rate(
        kp in -5.0f64..5.0,
        ki in -1.0f64..1.0,
        ts in 0.05f64..5.0,
        limits in limits_strategy(),
        method in discretisation(),
        errors in prop::collection::vec(-1e3f64..1e3, 1..300),
    ) {
        let gains = PiGains { kp_deg_per_m: kp, ki_deg_per_m_s: ki };
        let mut pi = DiscretePi::new(gains, ts, method, AntiWindup::default()).unwrap();
        let mut u = 0.0;
        for e in errors {
            let next = pi.step(e, |d| limits.apply(u, d, ts));
            prop_assert!(next >= limits.yaw_min_deg - EPS && next <= limits.yaw_max_deg + EPS);
            prop_assert!((next - u).abs() <= limits.rate_deg_s * ts + EPS);
            u = next;
        }
    }
}

/// An estimate: valid, missing, NaN or infinite.
fn estimate() -> impl Strategy<Value = Option<f64>> {
    prop_oneof![
        6 => (-300.0f64..300.0).prop_map(Some),
        1 => Just(None),
        1 => Just(Some(f64::NAN)),
        1 => Just(Some(f64::INFINITY)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// The farm controller with a fixed reference direction (nacelle held in the ground frame
    /// apart from the controller's own moves): yaw within bounds, nacelle within one rate step
    /// per sample, never NaN, through dropouts and switches of mode.
    #[test]
    fn farm_commands_stay_in_bounds_and_rate(
        limits in limits_strategy(),
        kp in -2.0f64..2.0,
        ki in -0.5f64..0.5,
        ff in prop::collection::vec(-60.0f64..60.0, 3),
        desired in prop::collection::vec(-80.0f64..80.0, 3),
        direction in 0.0f64..360.0,
        steps in prop::collection::vec((estimate(), estimate(), estimate(), 0u8..20), 1..200),
    ) {
        let ts = 2.0;
        let config = ControllerConfig {
            ts_s: ts,
            mode: Mode::FeedforwardFeedback,
            turbine_names: vec!["A".into(), "B".into(), "C".into()],
            baseline: Default::default(),
            disabled_turbines: vec![],
            feedforward: Some(FeedforwardConfig::Fixed {
                yaw_deg: ff,
                wake_centre_m: desired,
                wind_direction_deg: Some(direction),
            }),
            feedback: Some(FeedbackConfig {
                kp_deg_per_m: kp,
                ki_deg_per_m_s: ki,
                discretisation: Discretisation::Tustin,
                anti_windup: AntiWindup::default(),
                dropout_timeout_s: 10.0,
                decay_time_s: 20.0,
            }),
            actuator: limits,
            conditions: Default::default(),
            base_dir: None,
        };
        let mut c = FarmController::new(&config).unwrap();
        let mut previous: Option<Vec<f64>> = None;
        for (i, (a, b, e, switch)) in steps.into_iter().enumerate() {
            match switch {
                0 => c.set_mode(Mode::Feedforward).unwrap(),
                1 => c.set_mode(Mode::FeedforwardFeedback).unwrap(),
                _ => {}
            }
            let m = Measurements {
                turbines: [a, b, e]
                    .into_iter()
                    .map(|wake_centre_m| TurbineMeasurement {
                        // Jittering vane; the reference is the fixed direction.
                        wind_direction_deg: direction + (i as f64).sin() * 5.0,
                        wind_speed_mps: 8.0,
                        turbulence_intensity: 0.06,
                        // Start aligned with the reference: yaw 0 is inside every bound here.
                        nacelle_direction_deg: direction,
                        wake_centre_m,
                    })
                    .collect(),
            };
            let out = c.step(i as f64 * ts, &m).unwrap();
            for (k, cmd) in out.turbines.iter().enumerate() {
                prop_assert!(cmd.nacelle_direction_deg.is_finite() && cmd.yaw_deg.is_finite());
                prop_assert!(cmd.yaw_deg >= limits.yaw_min_deg - EPS, "{} < {}", cmd.yaw_deg, limits.yaw_min_deg);
                prop_assert!(cmd.yaw_deg <= limits.yaw_max_deg + EPS, "{} > {}", cmd.yaw_deg, limits.yaw_max_deg);
                let from = previous.as_ref().map_or(direction, |p| p[k]);
                let moved = farm_controller::angle::wrap_180(cmd.nacelle_direction_deg - from);
                prop_assert!(moved.abs() <= limits.rate_deg_s * ts + EPS, "moved {}", moved);
            }
            previous = Some(out.turbines.iter().map(|c| c.nacelle_direction_deg).collect());
        }
    }
}
