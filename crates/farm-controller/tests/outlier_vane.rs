//! A wrong vane (a biased direction, not a missing one) must not drag the farm's direction:
//! with `conditions.direction_outlier_deg`, a turbine whose low-passed direction disagrees with
//! the median of the others' beyond it is rejected (docs/farm-controller.md).

use farm_controller::{
    Baseline, ConditionFilterConfig, ControllerConfig, DirectionSource, FarmController,
    FeedforwardConfig, Measurements, Mode, TurbineMeasurement,
};

const HEALTHY_DEG: [f64; 5] = [269.6, 270.4, 270.1, 269.8, 270.2];

fn config(outlier_deg: Option<f64>) -> ControllerConfig {
    ControllerConfig {
        ts_s: 1.0,
        mode: Mode::Feedforward,
        turbine_names: (1..=5).map(|k| format!("T{k}")).collect(),
        baseline: Baseline::Greedy,
        disabled_turbines: vec![],
        feedforward: Some(FeedforwardConfig::Fixed {
            yaw_deg: vec![0.0; 5],
            wake_centre_m: vec![0.0; 5],
            wind_direction_deg: None,
        }),
        feedback: None,
        actuator: Default::default(),
        conditions: ConditionFilterConfig {
            time_constant_s: 30.0,
            direction_outlier_deg: outlier_deg,
            ..Default::default()
        },
        base_dir: None,
    }
}

/// The vanes: the healthy readings, turbine 2's biased by `bias_deg`.
fn measurements(bias_deg: f64) -> Measurements {
    Measurements {
        turbines: HEALTHY_DEG
            .iter()
            .enumerate()
            .map(|(k, &d)| TurbineMeasurement {
                wind_direction_deg: if k == 2 { d + bias_deg } else { d },
                wind_speed_mps: 8.0,
                turbulence_intensity: 0.06,
                nacelle_direction_deg: 270.0,
                wake_centre_m: None,
            })
            .collect(),
    }
}

#[test]
fn a_biased_vane_is_rejected_and_does_not_drag_the_farm_direction() {
    let healthy_mean = HEALTHY_DEG.iter().sum::<f64>() / 5.0;
    let without_t3 = (HEALTHY_DEG.iter().sum::<f64>() - HEALTHY_DEG[2]) / 4.0;
    for (outlier, dragged) in [(None, true), (Some(3.0), false)] {
        let mut c = FarmController::new(&config(outlier)).unwrap();
        c.step(0.0, &measurements(0.0)).unwrap();
        // The vane's bias appears at t = 1 s and lasts 10 min.
        let mut rejected_at = None;
        for t in 1..=600 {
            let cmd = c.step(t as f64, &measurements(5.0)).unwrap();
            if cmd.turbines[2].measurement.direction == DirectionSource::Rejected {
                rejected_at.get_or_insert(t);
            }
        }
        let farm = c.scheduled_conditions().wind_direction_deg;
        let cmd = c.commands().turbines[2];
        if dragged {
            // Without the test the mean carries a fifth of the bias.
            assert!((farm - (healthy_mean + 1.0)).abs() < 1e-3, "{farm}");
            assert_eq!(cmd.measurement.direction, DirectionSource::Measured);
        } else {
            // The low-pass (x += (m - x)/31 per second) carries the reading 3 deg past the
            // median (270.2 once it passes it), 3.1 deg of the bias, at 30 s.
            let at = rejected_at.expect("the biased vane is rejected");
            assert!((29..=31).contains(&at), "rejected at {at} s");
            assert!((farm - without_t3).abs() < 1e-9, "{farm} vs {without_t3}");
            assert_eq!(cmd.measurement.direction, DirectionSource::Rejected);
            assert!(cmd.measurement.is_degraded());
            // The rejected turbine follows the farm's direction.
            assert!((cmd.reference_direction_deg - without_t3).abs() < 1e-6);
        }
        // The bias ends: back within half the threshold (5 (30/31)^t - 0.1 < 1.5) after 35 s.
        let mut readmitted_at = None;
        for t in 601..=800 {
            let cmd = c.step(t as f64, &measurements(0.0)).unwrap();
            if cmd.turbines[2].measurement.direction == DirectionSource::Measured {
                readmitted_at.get_or_insert(t - 600);
            }
        }
        let at = readmitted_at.expect("readmitted");
        if dragged {
            assert_eq!(at, 1);
        } else {
            assert!((34..=36).contains(&at), "readmitted after {at} s");
        }
        // Back to the healthy mean (without the test, T3's low-pass still carries
        // 5 (30/31)^200 = 0.007 deg of the bias, a fifth of it in the mean).
        let farm = c.scheduled_conditions().wind_direction_deg;
        assert!((farm - healthy_mean).abs() < 2e-3, "{farm}");
    }
}

#[test]
fn no_median_with_fewer_than_three_vanes() {
    let mut c = FarmController::new(&config(Some(3.0))).unwrap();
    let mut m = measurements(0.0);
    c.step(0.0, &m).unwrap();
    // Only two vanes left, 20 deg apart: neither is rejected (no majority to trust).
    for t in [0, 1, 4] {
        m.turbines[t].wind_direction_deg = f64::NAN;
    }
    m.turbines[2].wind_direction_deg = 290.0;
    for t in 1..200 {
        let cmd = c.step(t as f64, &m).unwrap();
        assert!(
            cmd.turbines
                .iter()
                .all(|c| c.measurement.direction != DirectionSource::Rejected)
        );
    }
}

#[test]
fn the_threshold_must_be_positive() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = FarmController::new(&config(Some(bad))).unwrap_err();
        assert!(err.to_string().contains("direction_outlier_deg"), "{err}");
    }
}
