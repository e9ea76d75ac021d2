//! Acceptance: wake dynamics in laminar inflow — travel time of a yaw change, straight-line
//! advection by a cross-wind, events travelling from the inflow boundary, a turning wind
//! bending the OP chain, the yaw rate limit.

mod common;

use common::*;
use floris_core::{Farm, FlowConditions, WakeModel, WakeSource};
use wake_dyn_sim::{
    InflowEvent, MeanWind, MeanWindSeries, SimConfig, Simulation, YawActuatorConfig,
};

fn row_farm(columns: usize) -> Farm {
    let t = dtu10mw();
    let d = t.rotor_diameter_m;
    Farm::new(
        (0..columns).map(|c| c as f64 * 7.0 * d).collect(),
        vec![0.0; columns],
        t,
    )
    .unwrap()
}

#[test]
fn yaw_step_reaches_the_downstream_turbine_after_the_advection_time() {
    let farm = row_farm(2);
    let x_m = farm.layout_x_m()[1];
    let mut config = SimConfig::new(farm, &paper_flow()).unwrap();
    // A fast drive, so the command is a step and the delay is the wake's alone.
    config.actuator = YawActuatorConfig {
        rate_limit_deg_s: 1e4,
        ..YawActuatorConfig::default()
    };
    let mut sim = Simulation::new(config, 0).unwrap();
    run(&mut sim, 400.0, 1.0, &[0.0, 0.0]);
    let (t0, p_before) = (sim.time_s(), sim.measurements().turbines[1].power_w);
    let mut series = vec![];
    for _ in 0..400 {
        let m = sim.step(1.0, &[25.0, 0.0]).unwrap();
        series.push((m.time_s - t0, m.turbines[1].power_w));
    }
    let change = series.last().unwrap().1 - p_before;
    assert!(
        change > 0.05 * p_before,
        "steering must help the waked turbine: {change} W"
    );
    let first_time = |fraction: f64| {
        series
            .iter()
            .find(|(_, p)| (p - p_before).abs() >= fraction * change.abs())
            .map(|(t, _)| *t)
            .unwrap()
    };
    // Hub-height ambient speed is U (the reference height is the hub height).
    let travel_s = x_m / 8.0;
    let (onset, half) = (first_time(0.01), first_time(0.5));
    eprintln!("travel time x/U = {travel_s:.1} s: onset {onset} s, half change {half} s");
    assert!(
        (onset / travel_s - 1.0).abs() < 0.1,
        "onset {onset} s vs {travel_s} s"
    );
    assert!(
        (half / travel_s - 1.0).abs() < 0.1,
        "half change {half} s vs {travel_s} s"
    );
}

/// Lateral centre (m) of the speed deficit on the line x = `x_m` at hub height.
fn deficit_centroid_m(sim: &Simulation, x_m: f64, free_stream_mps: f64, half_width_m: f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    let mut y = -half_width_m;
    while y <= half_width_m {
        let [u, v, _] = sim.wind_at_mps(x_m, y, 119.0);
        let deficit = free_stream_mps - u.hypot(v);
        num += y * deficit;
        den += deficit;
        y += 1.0;
    }
    num / den
}

fn cross_wind_sim(aligned: bool) -> (Simulation, f64) {
    let farm = row_farm(1);
    let v = 1.0;
    let mut config = SimConfig::new(farm, &paper_flow()).unwrap();
    // Present everywhere from the start.
    config.events = vec![InflowEvent::cross_wind(-1e9, v)];
    // Facing the local flow (about 270° − atan(v/U): the rotor-averaged flow, sheared along
    // and uniform across) gives no misalignment; facing 270° gives a negative yaw.
    let local_deg = Simulation::new(config.clone(), 0)
        .unwrap()
        .measurements()
        .turbines[0]
        .local_wind_direction_deg;
    let yaw = if aligned { 270.0 - local_deg } else { 0.0 };
    config.initial_yaw_deg = Some(vec![yaw]);
    let mut sim = Simulation::new(config, 0).unwrap();
    run(&mut sim, 400.0, 1.0, &[yaw]);
    (sim, v)
}

#[test]
fn uniform_cross_wind_shifts_the_wake_by_v_x_over_u() {
    let (sim, v) = cross_wind_sim(true);
    assert!(sim.measurements().turbines[0].yaw_deg.abs() < 1e-9);
    let d = sim.farm().turbine(0).rotor_diameter_m;
    let free = 8.0f64.hypot(v);
    for x_d in [3.0, 5.0, 7.0] {
        let x = x_d * d;
        let expected = v * x / 8.0;
        let centre = deficit_centroid_m(&sim, x, free, 3.0 * d + expected);
        eprintln!("x = {x_d} D: wake centre {centre:.2} m, v x / U = {expected:.2} m");
        assert!(
            (centre / expected - 1.0).abs() < 0.05,
            "{centre} vs {expected}"
        );
    }
}

#[test]
fn fixed_nacelle_in_a_cross_wind_adds_the_misalignment_deflection() {
    let (sim, v) = cross_wind_sim(false);
    let t = sim.measurements().turbines[0];
    // The chain advects at the hub's ambient wind (U along, v across).
    let eps = (v / 8.0f64).atan();
    assert!((t.yaw_deg - (t.local_wind_direction_deg - 270.0)).abs() < 1e-9);
    assert!(
        (t.yaw_deg + eps.to_degrees()).abs() < 0.1,
        "yaw {}",
        t.yaw_deg
    );
    let d = sim.farm().turbine(0).rotor_diameter_m;
    let source = WakeSource {
        rotor_diameter_m: d,
        thrust_coefficient: t.thrust_coefficient,
        axial_induction: t.axial_induction,
        yaw_rad: t.yaw_deg.to_radians(),
        turbulence_intensity: t.turbulence_intensity,
        ambient_turbulence_intensity: 0.06,
        hub_height_m: sim.farm().turbine(0).hub_height_m,
        tilt_rad: 0.0,
        wake_induced_mixing: 0.0,
    };
    let x = 5.0 * d;
    let delta = WakeModel::default().deflection_m(&source, x / eps.cos());
    let expected = x * eps.tan() + delta / eps.cos();
    let centre = deficit_centroid_m(&sim, x, 8.0f64.hypot(v), 4.0 * d);
    eprintln!(
        "fixed nacelle, x = 5 D: centre {centre:.2} m, advection + deflection {expected:.2} m"
    );
    assert!(delta > 0.0, "negative yaw deflects to +y'");
    assert!(
        (centre / expected - 1.0).abs() < 0.05,
        "{centre} vs {expected}"
    );
}

#[test]
fn cross_wind_event_arrives_after_travelling_from_the_west_boundary() {
    let farm = row_farm(3);
    let xs = farm.layout_x_m().to_vec();
    let mut config = SimConfig::new(farm, &paper_flow()).unwrap();
    config.events = vec![InflowEvent::cross_wind(1000.0, 1.0)];
    let mut sim = Simulation::new(config, 0).unwrap();
    let x_boundary = sim.domain().x_min_m;
    let mut arrival = [f64::NAN; 3];
    for _ in 0..1600 {
        let m = sim.step(1.0, &[0.0; 3]).unwrap();
        for (k, t) in m.turbines.iter().enumerate() {
            if arrival[k].is_nan() && (t.local_wind_direction_deg - 270.0).abs() > 1e-9 {
                arrival[k] = m.time_s;
            }
        }
    }
    for k in 0..3 {
        let expected = 1000.0 + (xs[k] - x_boundary) / 8.0;
        assert!(
            arrival[k] >= expected && arrival[k] < expected + 1.0,
            "turbine {k}: arrived {} s, expected {expected} s",
            arrival[k]
        );
    }
}

#[test]
fn a_wind_direction_step_bends_the_chain() {
    let before = MeanWind {
        speed_mps: 8.0,
        direction_deg: 270.0,
    };
    let after = MeanWind {
        direction_deg: 280.0,
        ..before
    };
    let mut config = SimConfig::new(row_farm(1), &paper_flow()).unwrap();
    config.mean_wind = MeanWindSeries::step(300.0, before, after).unwrap();
    let mut sim = Simulation::new(config, 0).unwrap();
    run(&mut sim, 400.0, 1.0, &[0.0]);
    let ops = sim.chain(0).unwrap().ops();
    let heading = |a: usize, b: usize| {
        let (p, q) = (ops[a].position_m, ops[b].position_m);
        (q[1] - p[1]).atan2(q[0] - p[0]).to_degrees()
    };
    // Flow from 280° moves toward 100° (math angle −10°); the older part still lies along x.
    let (young, old) = (heading(0, 80), heading(110, 170));
    assert!((young + 10.0).abs() < 1e-6, "young part heading {young}°");
    assert!(old.abs() < 1e-6, "old part heading {old}°");
}

#[test]
fn yaw_follows_the_command_at_the_rate_limit() {
    let mut sim = laminar(row_farm(1), &paper_flow(), &[0.0]);
    run(&mut sim, 50.0, 1.0, &[25.0]);
    let yaw = sim.measurements().turbines[0].yaw_deg;
    assert!((yaw - 15.0).abs() < 1e-9, "0.3 °/s for 50 s: {yaw}°");
    run(&mut sim, 50.0, 1.0, &[25.0]);
    assert!((sim.measurements().turbines[0].yaw_deg - 25.0).abs() < 1e-9);
    // Beyond the bounds the command saturates.
    run(&mut sim, 100.0, 1.0, &[70.0]);
    assert!((sim.measurements().turbines[0].yaw_deg - 40.0).abs() < 1e-9);
}

/// A controller's heading and an open-loop yaw held against the mean direction are one command
/// in two frames (heading = mean − yaw): the same plant, to rounding, while the yaw is inside
/// the actuator's bounds. Outside them only the yaw saturates: a heading is the controller's,
/// bounded by the controller.
#[test]
fn a_heading_is_the_yaw_against_the_mean_and_is_not_bounded() {
    let yaw_deg = [25.0, -10.0];
    let heading_deg = yaw_deg.map(|y| 270.0 - y);
    let mut by_yaw = laminar(row_farm(2), &paper_flow(), &[0.0, 0.0]);
    let mut by_heading = by_yaw.clone();
    for _ in 0..300 {
        let a = by_yaw.step(1.0, &yaw_deg).unwrap().clone();
        let b = by_heading.step_to_headings(1.0, &heading_deg).unwrap();
        for (x, y) in a.turbines.iter().zip(&b.turbines) {
            assert!((x.nacelle_direction_deg - y.nacelle_direction_deg).abs() < 1e-9);
            assert!((x.power_w - y.power_w).abs() <= 1e-9 * x.power_w);
        }
    }
    assert!((by_heading.measurements().turbines[0].yaw_deg - 25.0).abs() < 1e-9);
    // 60° beyond the ±40° bounds: the yaw saturates, the heading is followed.
    run(&mut by_yaw, 200.0, 1.0, &[60.0, 0.0]);
    for _ in 0..200 {
        by_heading.step_to_headings(1.0, &[210.0, 270.0]).unwrap();
    }
    assert!((by_yaw.measurements().turbines[0].yaw_deg - 40.0).abs() < 1e-9);
    assert!((by_heading.measurements().turbines[0].yaw_deg - 60.0).abs() < 1e-9);
}

#[test]
fn other_flow_conditions_type_check() {
    // A different reference height shears the hub speed: the ambient rotor speed follows.
    let flow = FlowConditions {
        reference_wind_height_m: Some(90.0),
        ..paper_flow()
    };
    let mut sim = laminar(row_farm(1), &flow, &[0.0]);
    run(&mut sim, 5.0, 1.0, &[0.0]);
    let hub = 8.0 * (119.0f64 / 90.0).powf(0.12);
    let v = sim.measurements().turbines[0].rotor_average_velocity_mps;
    assert!((v / hub - 1.0).abs() < 0.01, "{v} vs {hub}");
}
