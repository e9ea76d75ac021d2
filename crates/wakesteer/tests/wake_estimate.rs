//! The lidar wake-centre estimate against the simulator's truth under the paper's cross-wind
//! (issue 5): open loop at the study's feedforward yaw (27/24/0°), +1 m/s cross-wind from
//! 600 s, T1's estimate and truth averaged over 1100–1500 s (the disturbed wake has settled).
//! The turbulent comparison of the centre rules is the `wake_estimate_rules` example (a
//! diagnosis, not a check: 400 s windows of meandering wakes).

use lidar_fit::Frame;
use wake_dyn_sim::{InflowEvent, Simulation};
use wakesteer::closed_loop::sim_config;
use wakesteer::config::{ScanChoice, StudyConfig};
use wakesteer::estimator::WakeEstimator;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");

/// Mean T1 estimate minus mean T1 truth over 1100–1500 s (m).
fn disturbed_t1_error_m(turbulent: bool, steered_scan: bool) -> f64 {
    let mut study = StudyConfig::from_path(STUDY).unwrap();
    study.turbulence.enabled = turbulent;
    // The truth is y' in the frame of the 270° mean wind.
    study.lidar.frame = Frame::Reference;
    study.lidar.scan = if steered_scan {
        // wake-dyn-sim's steered line across the mean wind at 3 D.
        ScanChoice::Steered
    } else {
        ScanChoice::Nacelle
    };
    let mut config = sim_config(&study).unwrap();
    config.events = vec![InflowEvent::cross_wind(600.0, 1.0)];
    let mut sim = Simulation::new(config, study.seed).unwrap();
    let mut estimator = WakeEstimator::new(&sim, &study).unwrap();
    let yaw_deg = [27.0, 27.0, 27.0, 24.0, 24.0, 24.0, 0.0, 0.0, 0.0];
    let reference_deg = study.flow().wind_direction_deg;
    let (mut estimate, mut truth, mut n) = (0.0, 0.0, 0.0);
    for _ in 0..1500 {
        sim.step(1.0, &yaw_deg).unwrap();
        // Set-point near the steered wake (FLORIS: −34.5 m at 3 D), for the nearest rule.
        estimator.update(&sim, 0, reference_deg, -35.0).unwrap();
        if sim.time_s() > 1100.0 {
            let (Some(e), t) = (
                estimator.estimate_m(0),
                sim.measurements().turbines[0].wake_centre_m,
            ) else {
                continue;
            };
            estimate += e;
            truth += t;
            n += 1.0;
        }
    }
    assert!(n > 300.0, "only {n} estimates");
    (estimate - truth) / n
}

#[test]
fn laminar_cross_wind_estimate_matches_truth() {
    // Reconstructing the LOS speeds against the 270° reference instead of the turned flow
    // put this 3.0 m off; only the cross-wind's v·tan(beam angle) is left to cause an error.
    let error = disturbed_t1_error_m(false, true);
    println!("laminar, steered scan: estimate − truth {error:+.2} m");
    assert!(error.abs() < 1.0, "estimate − truth {error} m");
}

#[test]
fn no_estimate_before_the_wake_reaches_the_scan() {
    // Turbulent inflow, FF yaw from t = 0: T1's wake needs ~65 s to reach the scan 3 D (535 m)
    // downstream. Before, the fits return turbulence shaped into broad "deficits" near
    // the scan's ends (−210…−264 m, 0.21–0.33 U∞ deep, in this run); the estimator must report no wake rather than one of those.
    let study = StudyConfig::from_path(STUDY).unwrap();
    let mut sim = Simulation::new(sim_config(&study).unwrap(), study.seed).unwrap();
    let mut estimator = WakeEstimator::new(&sim, &study).unwrap();
    let yaw_deg = [27.0, 27.0, 27.0, 24.0, 24.0, 24.0, 0.0, 0.0, 0.0];
    let reference_deg = study.flow().wind_direction_deg;
    let (mut early, mut late, mut late_scans) = (0, 0, 0);
    for _ in 0..300 {
        sim.step(1.0, &yaw_deg).unwrap();
        let t = sim.time_s();
        let raw = estimator.update(&sim, 0, reference_deg, -38.0).unwrap();
        if t <= 40.0 && raw.is_some() {
            early += 1;
        }
        if t > 150.0 {
            late_scans += 1;
            // The real wake, deflected toward −y' by the positive yaw.
            if raw.is_some_and(|c| (-90.0..10.0).contains(&c)) {
                late += 1;
            }
        }
    }
    println!("estimates in 0–40 s: {early}; wakes at 150–300 s: {late} of {late_scans}");
    assert_eq!(early, 0, "{early} estimates before the wake arrived");
    assert!(late * 10 >= late_scans * 9, "{late} of {late_scans}");
}

#[test]
fn a_malformed_scan_is_an_error_not_a_dropout() {
    // A scan with fewer speeds than the lidar has focus points is a wiring bug (lidar-fit's
    // LengthMismatch), not a measurement outcome: the estimator must return it, not count a
    // dropout. A NaN speed, by contrast, is a measurement: a dropout or a fit on the rest.
    let study = StudyConfig::from_path(STUDY).unwrap();
    let mut sim = Simulation::new(sim_config(&study).unwrap(), study.seed).unwrap();
    let mut estimator = WakeEstimator::new(&sim, &study).unwrap();
    let reference_deg = study.flow().wind_direction_deg;
    sim.step(1.0, &[0.0; 9]).unwrap();
    let mut m = sim.measurements().clone();
    assert!(m.lidars[0].fresh, "the first step scans");
    m.lidars[0].vlos_mps.pop();
    let e = estimator
        .update_from(&m, sim.lidar(0), 0, reference_deg, 0.0)
        .expect_err("a short scan must be an error");
    let text = format!("{e:#}");
    assert!(text.contains("length") || text.contains("points"), "{text}");
    assert_eq!(estimator.dropouts(0), 0, "counted as a dropout: {text}");

    let mut m = sim.measurements().clone();
    m.lidars[0].vlos_mps.iter_mut().for_each(|v| *v = f64::NAN);
    let out = estimator
        .update_from(&m, sim.lidar(0), 0, reference_deg, 0.0)
        .expect("an all-NaN scan is a measurement outcome");
    assert!(out.is_none());
    assert_eq!(estimator.dropouts(0), 1);
}
