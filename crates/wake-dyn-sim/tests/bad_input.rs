//! Acceptance: bad input gives typed errors that name the field and the value.

mod common;

use common::*;
use floris_core::Farm;
use wake_dyn_sim::{Domain, InflowEvent, LidarConfig, SimConfig, SimError, Simulation};

fn config() -> SimConfig {
    SimConfig::new(paper_farm(), &paper_flow()).unwrap()
}

fn field_of(e: &SimError) -> String {
    match e {
        SimError::NonFinite { field, .. }
        | SimError::OutOfRange { field, .. }
        | SimError::LengthMismatch { field, .. } => field.clone(),
        other => panic!("unexpected error {other}"),
    }
}

#[test]
fn bad_time_steps_are_rejected() {
    let mut sim = Simulation::new(config(), 0).unwrap();
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = sim.step(dt, &[0.0; 9]).unwrap_err();
        assert_eq!(field_of(&e), "dt_s", "dt = {dt}");
    }
    assert_eq!(sim.time_s(), 0.0, "a rejected step changes nothing");
}

#[test]
fn bad_yaw_commands_are_rejected() {
    let mut sim = Simulation::new(config(), 0).unwrap();
    let mut yaw = [0.0; 9];
    yaw[4] = f64::NAN;
    let e = sim.step(1.0, &yaw).unwrap_err();
    assert!(matches!(e, SimError::NonFinite { .. }));
    assert_eq!(field_of(&e), "yaw_commands_deg[4]");
    let e = sim.step(1.0, &[0.0; 3]).unwrap_err();
    assert!(matches!(
        e,
        SimError::LengthMismatch {
            got: 3,
            expected: 9,
            ..
        }
    ));
}

#[test]
fn bad_nacelle_headings_are_rejected() {
    let mut sim = Simulation::new(config(), 0).unwrap();
    let mut heading = [270.0; 9];
    heading[2] = f64::INFINITY;
    let e = sim.step_to_headings(1.0, &heading).unwrap_err();
    assert!(matches!(e, SimError::NonFinite { .. }));
    assert_eq!(field_of(&e), "nacelle_direction_deg[2]");
    let e = sim.step_to_headings(1.0, &[270.0; 10]).unwrap_err();
    assert!(matches!(
        e,
        SimError::LengthMismatch {
            got: 10,
            expected: 9,
            ..
        }
    ));
    let e = sim.step_to_headings(0.0, &[270.0; 9]).unwrap_err();
    assert_eq!(field_of(&e), "dt_s");
    assert_eq!(sim.time_s(), 0.0, "a rejected step changes nothing");
}

#[test]
fn turbines_outside_the_domain_are_rejected() {
    let mut c = config();
    c.domain = Some(Domain {
        x_min_m: -100.0,
        x_max_m: 2000.0,
        y_min_m: -100.0,
        y_max_m: 3000.0,
    });
    let e = Simulation::new(c, 0).unwrap_err();
    assert!(
        matches!(e, SimError::TurbineOutsideDomain { index: 6, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("turbine 6"));
}

#[test]
fn negative_turbulence_intensity_and_other_bad_settings_are_rejected() {
    let mut c = config();
    c.turbulence_intensity = -0.01;
    let e = Simulation::new(c, 0).unwrap_err();
    assert_eq!(field_of(&e), "turbulence_intensity");
    assert!(e.to_string().contains("-0.01"));

    let mut c = config();
    c.events = vec![InflowEvent::cross_wind(f64::NAN, 1.0)];
    assert_eq!(
        field_of(&Simulation::new(c, 0).unwrap_err()),
        "events[0].start_time_s"
    );

    let mut c = config();
    c.lidar = Some(LidarConfig {
        scan_period_s: 0.0,
        ..LidarConfig::default()
    });
    assert_eq!(
        field_of(&Simulation::new(c, 0).unwrap_err()),
        "lidar.scan_period_s"
    );

    let mut c = config();
    c.lidar = Some(LidarConfig {
        steered_points: 1,
        ..LidarConfig::default()
    });
    assert_eq!(
        field_of(&Simulation::new(c, 0).unwrap_err()),
        "lidar.steered_points"
    );

    let mut c = config();
    c.lidar = Some(LidarConfig {
        steered_half_width_d: -1.0,
        ..LidarConfig::default()
    });
    assert_eq!(
        field_of(&Simulation::new(c, 0).unwrap_err()),
        "lidar.steered_half_width_d"
    );

    let mut c = config();
    c.initial_yaw_deg = Some(vec![0.0; 2]);
    assert_eq!(
        field_of(&Simulation::new(c, 0).unwrap_err()),
        "initial_yaw_deg"
    );

    let mut c = config();
    c.rotor_grid_points = 0;
    assert_eq!(
        field_of(&Simulation::new(c, 0).unwrap_err()),
        "rotor_grid_points"
    );
}

#[test]
fn wind_turning_past_the_rotor_is_an_error_not_nan() {
    use wake_dyn_sim::{MeanWind, MeanWindSeries};
    let mut c = config();
    let from = MeanWind {
        speed_mps: 8.0,
        direction_deg: 270.0,
    };
    // 120° in one step: a 0.3 °/s drive cannot follow.
    c.mean_wind = MeanWindSeries::step(
        10.0,
        from,
        MeanWind {
            direction_deg: 150.0,
            ..from
        },
    )
    .unwrap();
    let mut sim = Simulation::new(c, 0).unwrap();
    let e = (0..20)
        .find_map(|_| sim.step(1.0, &[0.0; 9]).err())
        .expect("an error once the wind has turned");
    assert!(
        matches!(e, SimError::OutOfRange { value, .. } if value.abs() >= 90.0),
        "{e}"
    );
}

#[test]
fn bad_snapshot_requests_are_rejected() {
    let sim = Simulation::new(config(), 0).unwrap();
    let e = sim
        .snapshot((0.0, 100.0), (0.0, 100.0), 1, 10, 119.0)
        .unwrap_err();
    assert_eq!(field_of(&e), "snapshot.nx");
    let e = sim
        .snapshot((0.0, f64::NAN), (0.0, 100.0), 5, 5, 119.0)
        .unwrap_err();
    assert_eq!(field_of(&e), "snapshot.x_max_m");
    let farm = Farm::new(vec![0.0], vec![0.0], dtu10mw()).unwrap();
    let sim = laminar(farm, &paper_flow(), &[0.0]);
    let snap = sim
        .snapshot((-100.0, 900.0), (-300.0, 300.0), 11, 7, 119.0)
        .unwrap();
    assert_eq!(snap.speed_mps().len(), 77);
}

/// A velocity model without the simulator's pointwise form is refused by name when the
/// simulation is built, and so is a GCH term FLORIS refuses for the model; the Gaussian
/// deficit runs classic and with every GCH term.
#[test]
fn wake_models_the_simulator_cannot_run_are_refused_by_name() {
    use floris_core::wake::gch::GchTerms;
    use floris_core::wake::velocity::{VelocityModel, jensen::JensenVelocityDeficit};
    let mut c = config();
    c.wake.velocity = VelocityModel::Jensen(JensenVelocityDeficit::default());
    let e = Simulation::new(c, 0).unwrap_err().to_string();
    assert!(
        e.contains("velocity_model") && e.contains("jensen") && e.contains("wake-dyn-sim"),
        "{e}"
    );
    let mut c = config();
    c.gch = GchTerms::ALL;
    Simulation::new(c, 0).unwrap();
}

/// The scenario settings of issue 24 (expansion scale, vane bias, direction drift, lost
/// scans): a bad or NaN value is a typed error naming the key, its message the value.
#[test]
fn bad_scenario_settings_name_the_key_and_the_value() {
    use wake_dyn_sim::DirectionDrift;
    let check = |c: SimConfig, key: &str, value: &str| {
        let e = Simulation::new(c, 0).unwrap_err();
        assert_eq!(field_of(&e), key);
        assert!(e.to_string().contains(value), "{e}");
    };
    for (v, text) in [(f64::NAN, "NaN"), (0.0, "0"), (-1.2, "-1.2")] {
        let mut c = config();
        c.expansion_scale = v;
        check(c, "expansion_scale", text);
    }
    for (v, text) in [
        (f64::NAN, "NaN"),
        (200.0, "200"),
        (f64::NEG_INFINITY, "-inf"),
    ] {
        let mut c = config();
        c.vane_bias_deg = v;
        check(c, "vane_bias_deg", text);
    }
    let ou = |std_deg, time_scale_s| DirectionDrift::OrnsteinUhlenbeck {
        std_deg,
        time_scale_s,
    };
    let ramp = |ramp_deg, ramp_s| DirectionDrift::Ramp {
        start_time_s: 1000.0,
        ramp_deg,
        ramp_s,
    };
    for (drift, key, text) in [
        (ou(f64::NAN, 600.0), "direction_drift.std_deg", "NaN"),
        (ou(-4.0, 600.0), "direction_drift.std_deg", "-4"),
        (ou(4.0, 0.0), "direction_drift.time_scale_s", "0"),
        (ramp(f64::NAN, 1800.0), "direction_drift.ramp_deg", "NaN"),
        (ramp(10.0, -5.0), "direction_drift.ramp_s", "-5"),
    ] {
        let mut c = config();
        c.direction_drift = Some(drift);
        check(c, key, text);
    }
    for (v, text) in [(f64::NAN, "NaN"), (1.5, "1.5"), (-0.1, "-0.1")] {
        let mut c = config();
        c.lidar = Some(LidarConfig {
            scan_dropout_probability: v,
            ..LidarConfig::default()
        });
        check(c, "lidar.scan_dropout_probability", text);
    }
}
