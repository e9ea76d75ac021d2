//! Shared fixtures: the DTU 10 MW turbine, the paper's 3×3 farm and FLORIS's reference cases.
#![allow(dead_code)]

use floris_core::{Farm, FlowConditions, Turbine};
use wake_dyn_sim::{SimConfig, Simulation};

pub const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

pub fn dtu10mw() -> Turbine {
    Turbine::from_floris_yaml_file(format!("{SHARED}/refs/floris/dtu10mw_floris.yaml")).unwrap()
}

/// The paper's 3×3 layout: 7 D downwind (x) × 5 D lateral (y), DTU 10 MW.
pub fn paper_farm() -> Farm {
    let t = dtu10mw();
    let d = t.rotor_diameter_m;
    let (mut xs, mut ys) = (vec![], vec![]);
    for col in 0..3 {
        for row in 0..3 {
            xs.push(col as f64 * 7.0 * d);
            ys.push(row as f64 * 5.0 * d);
        }
    }
    Farm::new(xs, ys, t).unwrap()
}

/// The paper's inflow: 8 m/s from 270°, TI 6 %, shear 0.12.
pub fn paper_flow() -> FlowConditions {
    FlowConditions {
        wind_speed_mps: 8.0,
        wind_direction_deg: 270.0,
        turbulence_intensity: 0.06,
        wind_shear: 0.12,
        ..FlowConditions::default()
    }
}

/// Runs `sim` for `duration_s` at `dt_s` with fixed yaw commands.
pub fn run(sim: &mut Simulation, duration_s: f64, dt_s: f64, yaw_deg: &[f64]) {
    let steps = (duration_s / dt_s).round() as usize;
    for _ in 0..steps {
        sim.step(dt_s, yaw_deg).unwrap();
    }
}

/// A laminar simulation starting at the given yaw (no actuator transient).
pub fn laminar(farm: Farm, flow: &FlowConditions, yaw_deg: &[f64]) -> Simulation {
    let mut config = SimConfig::new(farm, flow).unwrap();
    config.initial_yaw_deg = Some(yaw_deg.to_vec());
    Simulation::new(config, 1).unwrap()
}

/// The FLORIS 4.7 reference cases (shared/refs/floris/cases.json).
pub fn floris_cases() -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(format!("{SHARED}/refs/floris/cases.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["cases"].as_array().unwrap().clone()
}

pub fn f64s(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}
