//! The plant faults a fault soak injects (`Simulation::set_yaw_stuck`, `set_shut_down`,
//! `set_lidar_offset_deg`): each does what it says, and undoing it restores the plant.

mod common;

use common::*;
use wake_dyn_sim::{LidarConfig, SimConfig, SimError, Simulation};

/// Turbine 3 sits 7 D straight downstream of turbine 0; turbine 1 is unwaked (front row).
const DOWNSTREAM: usize = 3;
const UNWAKED: usize = 1;

#[test]
fn a_shut_down_turbine_makes_no_power_and_no_wake_until_restarted() {
    let yaw = [0.0; 9];
    let mut sim = laminar(paper_farm(), &paper_flow(), &yaw);
    run(&mut sim, 600.0, 1.0, &yaw);
    let waked_w = sim.measurements().turbines[DOWNSTREAM].power_w;
    let free_w = sim.measurements().turbines[UNWAKED].power_w;
    assert!(waked_w < 0.7 * free_w, "{waked_w} vs {free_w}");

    sim.set_shut_down(0, true).unwrap();
    assert!(sim.is_shut_down(0));
    // The last observation points with thrust leave the farm's 14 D + 8 D domain within 600 s.
    run(&mut sim, 600.0, 1.0, &yaw);
    let m = sim.measurements();
    assert_eq!(m.turbines[0].power_w, 0.0);
    assert_eq!(m.turbines[0].thrust_coefficient, 0.0);
    // No wake: the downstream turbine sees the free stream (within the unwaked one's power).
    let p = m.turbines[DOWNSTREAM].power_w;
    assert!((p / free_w - 1.0).abs() < 0.005, "{p} vs free {free_w}");
    let total: f64 = m.turbines.iter().map(|t| t.power_w).sum();
    assert!((m.farm_power_w - total).abs() < 1e-6 * total);
    assert!(m.turbines.iter().all(|t| t.power_w.is_finite()
        && t.rotor_average_velocity_mps.is_finite()
        && t.wake_centre_m.is_finite()
        || t.wake_centre_m.is_nan()));

    sim.set_shut_down(0, false).unwrap();
    run(&mut sim, 600.0, 1.0, &yaw);
    let m = sim.measurements();
    assert!((m.turbines[0].power_w / free_w - 1.0).abs() < 0.005);
    let p = m.turbines[DOWNSTREAM].power_w;
    assert!((p / waked_w - 1.0).abs() < 0.005, "{p} vs waked {waked_w}");
}

#[test]
fn a_stuck_drive_holds_the_nacelle_until_freed() {
    let yaw = [0.0; 9];
    let mut sim = laminar(paper_farm(), &paper_flow(), &yaw);
    sim.set_yaw_stuck(0, true).unwrap();
    assert!(sim.is_yaw_stuck(0));
    let mut cmd = [0.0; 9];
    cmd[0] = 20.0;
    cmd[1] = 20.0;
    run(&mut sim, 30.0, 1.0, &cmd);
    let m = sim.measurements();
    assert_eq!(m.turbines[0].nacelle_direction_deg, 270.0);
    // The healthy drive moved 30 s at 0.3 deg/s.
    assert!((m.turbines[1].nacelle_direction_deg - 261.0).abs() < 1e-9);
    sim.set_yaw_stuck(0, false).unwrap();
    run(&mut sim, 10.0, 1.0, &cmd);
    assert!((sim.measurements().turbines[0].nacelle_direction_deg - 267.0).abs() < 1e-9);
}

fn with_lidar(offset_deg: f64) -> Simulation {
    let mut c = SimConfig::new(paper_farm(), &paper_flow()).unwrap();
    c.initial_yaw_deg = Some(vec![0.0; 9]);
    c.lidar = Some(LidarConfig::default());
    let mut sim = Simulation::new(c, 1).unwrap();
    sim.set_lidar_offset_deg(0, offset_deg).unwrap();
    sim
}

#[test]
fn a_misaligned_lidar_points_its_beams_off_the_nacelle() {
    let yaw = [0.0; 9];
    let (mut aligned, mut off) = (with_lidar(0.0), with_lidar(2.0));
    run(&mut aligned, 300.0, 1.0, &yaw);
    run(&mut off, 300.0, 1.0, &yaw);
    let (a, o) = (aligned.lidar(0).unwrap(), off.lidar(0).unwrap());
    assert!((o.nacelle_direction_deg() - a.nacelle_direction_deg() - 2.0).abs() < 1e-9);
    // The same beams in the lidar's own frame, rotated 2 deg on the ground: the scan 3 D
    // downstream moves ~3 D tan 2 deg = 19 m sideways.
    assert_eq!(a.focus_points_lidar_m(), o.focus_points_lidar_m());
    let shift = (o.focus_points_ground_m()[0] - a.focus_points_ground_m()[0]).norm();
    let d = paper_farm().turbine(0).rotor_diameter_m;
    assert!(shift > 2.0 * d * 2f64.to_radians().tan(), "{shift} m");
    let (va, vo) = (
        &aligned.measurements().lidars[0].vlos_mps,
        &off.measurements().lidars[0].vlos_mps,
    );
    assert_ne!(va, vo);
    // Other turbines' lidars are untouched.
    assert_eq!(
        aligned.measurements().lidars[1].vlos_mps,
        off.measurements().lidars[1].vlos_mps
    );
}

#[test]
fn fault_setters_refuse_bad_turbines_and_offsets() {
    let mut sim = with_lidar(0.0);
    assert!(matches!(
        sim.set_shut_down(9, true),
        Err(SimError::OutOfRange { .. })
    ));
    assert!(matches!(
        sim.set_yaw_stuck(99, true),
        Err(SimError::OutOfRange { .. })
    ));
    for bad in [f64::NAN, f64::INFINITY, 45.0, -90.0] {
        let e = sim.set_lidar_offset_deg(0, bad).unwrap_err();
        assert!(e.to_string().contains("lidar offset"), "{e}");
    }
}
