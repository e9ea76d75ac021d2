//! The default simulated lidar covers the wake at the paper's yaws: at 0°, 25° and 30° yaw, with
//! and without a ±1 m/s cross-wind (laminar), the lidar-fitted 3 D wake centre matches the
//! simulator's truth within 4 m.

mod common;

use common::*;
use floris_core::Farm;
use lidar_fit::{FitConfig, Fitter, ScanPattern, wind_angle_in_lidar_frame_deg};
use wake_dyn_sim::{InflowEvent, LidarConfig, SimConfig, Simulation};

/// One turbine held at `yaw_deg` (against the 270° mean wind) in a cross-wind `cross_mps`,
/// laminar; returns the simulator's true 3 D wake centre and the lidar-fitted one (`None` when
/// the fit fails), both y' in the mean-wind frame.
///
/// The fit takes the wind direction the turbine measures (`local_wind_direction_deg`): under a
/// cross-wind the LOS speeds carry its component, and fitting them against the mean direction
/// reads that linear trend across the scan as a wake shift. The fitted centre is then y' in the
/// local-wind frame; it is mapped back onto the scan line (at x' = 3 D in the mean frame) as the
/// mean-frame offset there: y'_local = −x' sin α + y' cos α, α the local direction's angle in
/// the mean frame.
fn true_and_fitted_centre_m(
    yaw_deg: f64,
    cross_mps: f64,
    pattern: Option<ScanPattern>,
) -> (f64, Option<f64>) {
    let farm = Farm::new(vec![0.0], vec![0.0], dtu10mw()).unwrap();
    let d = farm.turbine(0).rotor_diameter_m;
    let mut config = SimConfig::new(farm, &paper_flow()).unwrap();
    config.events = vec![InflowEvent::cross_wind(-1e9, cross_mps)];
    config.initial_yaw_deg = Some(vec![yaw_deg]);
    config.lidar = Some(LidarConfig {
        pattern,
        ..LidarConfig::default()
    });
    let mut sim = Simulation::new(config, 0).unwrap();
    run(&mut sim, 300.0, 1.0, &[yaw_deg]);
    let m = sim.measurements();
    assert!(m.lidars[0].fresh);
    let t = m.turbines[0];
    let lidar = sim.lidar(0).unwrap();
    let angle_mean = wind_angle_in_lidar_frame_deg(270.0, t.nacelle_direction_deg);
    let angle_local =
        wind_angle_in_lidar_frame_deg(t.local_wind_direction_deg, t.nacelle_direction_deg);
    let alpha = (angle_local - angle_mean).to_radians();
    let fit = Fitter::new(FitConfig::for_rotor(d))
        .unwrap()
        .fit_los(
            lidar.focus_points_lidar_m(),
            &m.lidars[0].vlos_mps,
            angle_local,
        )
        .ok()
        .filter(|f| f.wake_centre_m.is_finite());
    let x_m = 3.0 * d;
    let centre = fit.map(|f| (f.wake_centre_m + x_m * alpha.sin()) / alpha.cos());
    (t.wake_centre_m, centre)
}

#[test]
fn steered_default_scan_fits_the_true_centre_at_the_paper_yaws() {
    let d = dtu10mw().rotor_diameter_m;
    for (yaw_deg, cross_mps) in [0.0, 25.0, 30.0]
        .into_iter()
        .flat_map(|y| [-1.0, 0.0, 1.0].map(|c| (y, c)))
    {
        let (truth, fitted) = true_and_fitted_centre_m(yaw_deg, cross_mps, None);
        // For comparison only: lidar-fit's nacelle-fixed line, fitted the same way.
        let fixed = ScanPattern::default_for_rotor(d).unwrap();
        let (_, fitted_fixed) = true_and_fitted_centre_m(yaw_deg, cross_mps, Some(fixed));
        eprintln!(
            "yaw {yaw_deg}, cross {cross_mps:+} m/s: truth {truth:.1} m, steered fit {fitted:.1?} m, \
             nacelle-fixed ±1.5 D fit {fitted_fixed:.1?} m"
        );
        let fitted = fitted.expect("the steered scan must give a fit");
        assert!(
            (fitted - truth).abs() < 4.0,
            "yaw {yaw_deg}, cross {cross_mps}: fit {fitted} vs truth {truth}"
        );
    }
}

/// The steered focus points in the ground frame after two scans at 25° yaw.
fn steered_points_ground_m(lidar: LidarConfig) -> Vec<nalgebra::Point3<f64>> {
    let farm = Farm::new(vec![0.0], vec![0.0], dtu10mw()).unwrap();
    let mut config = SimConfig::new(farm, &paper_flow()).unwrap();
    config.initial_yaw_deg = Some(vec![25.0]);
    config.lidar = Some(lidar);
    let mut sim = Simulation::new(config, 0).unwrap();
    run(&mut sim, 2.0, 1.0, &[25.0]);
    sim.lidar(0).unwrap().focus_points_ground_m().to_vec()
}

#[test]
fn steered_focus_points_lie_across_the_wind_at_the_truth_distance() {
    let d = dtu10mw().rotor_diameter_m;
    let default = LidarConfig::default();
    let custom = LidarConfig {
        steered_half_width_d: 3.0,
        steered_points: 61,
        ..LidarConfig::default()
    };
    for lidar in [default, custom] {
        let (half_d, n) = (lidar.steered_half_width_d, lidar.steered_points);
        let points = steered_points_ground_m(lidar);
        assert_eq!(points.len(), n);
        // Wind from 270°: the wind frame is the ground frame, the hub at the origin.
        for p in &points {
            assert!((p.x - 3.0 * d).abs() < 1e-9, "x {}", p.x);
        }
        let half = half_d * d;
        assert!(
            (points[0].y + half).abs() < 1e-9 && (points[n - 1].y - half).abs() < 1e-9,
            "±{half_d} D, {n} points: {:?} … {:?}",
            points[0],
            points[n - 1]
        );
    }
    // The defaults are today's constants.
    assert_eq!(
        LidarConfig::default().steered_points,
        wake_dyn_sim::STEERED_SCAN_POINTS
    );
    assert_eq!(
        LidarConfig::default().steered_half_width_d,
        wake_dyn_sim::STEERED_SCAN_HALF_WIDTH_D
    );
}
