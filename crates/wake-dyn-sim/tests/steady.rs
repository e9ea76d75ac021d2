//! Acceptance: constant laminar inflow, after the transient every turbine's power matches
//! the steady model (floris-core, and FLORIS 4.7's reference numbers) within 0.5 %,
//! including yawed cases.

mod common;

use common::*;
use floris_core::{FarmEvaluator, FarmModel, FarmResult, FlowConditions};

/// Largest relative power error of the settled simulation against floris-core.
fn worst_error_vs_floris_core(farm: floris_core::Farm, flow: &FlowConditions, yaw: &[f64]) -> f64 {
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    ev.set_conditions(flow).unwrap();
    let mut steady = FarmResult::default();
    ev.evaluate(yaw, &mut steady).unwrap();
    let mut sim = laminar(farm, flow, yaw);
    // Wakes need (farm length)/U to cross the farm; each row settles one travel time later.
    run(&mut sim, 600.0, 1.0, yaw);
    let m = sim.measurements();
    m.turbines
        .iter()
        .zip(&steady.turbines)
        .map(|(s, f)| (s.power_w / f.power_w - 1.0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn paper_farm_matches_floris_core_unyawed_and_yawed() {
    for yaw in [
        [0.0; 9],
        [30.0, 30.0, 30.0, 25.0, 25.0, 25.0, 0.0, 0.0, 0.0],
        [-20.0, 10.0, 25.0, -15.0, 5.0, 20.0, 0.0, -10.0, 10.0],
    ] {
        let e = worst_error_vs_floris_core(paper_farm(), &paper_flow(), &yaw);
        eprintln!("paper farm, yaw {yaw:?}: worst power error vs floris-core {e:.3e}");
        assert!(e < 0.005, "yaw {yaw:?}: worst power error {e}");
    }
}

#[test]
fn other_wind_directions_match_floris_core() {
    for wd in [250.0, 283.0, 45.0] {
        let flow = FlowConditions {
            wind_direction_deg: wd,
            ..paper_flow()
        };
        let yaw = [15.0, -10.0, 20.0, 0.0, 25.0, -5.0, 10.0, 0.0, 0.0];
        let e = worst_error_vs_floris_core(paper_farm(), &flow, &yaw);
        assert!(e < 0.005, "wd {wd}: worst power error {e}");
    }
}

#[test]
fn floris_reference_cases_match() {
    for case in floris_cases() {
        let name = case["name"].as_str().unwrap().to_string();
        let i = &case["inputs"];
        let farm =
            floris_core::Farm::new(f64s(&i["layout_x_m"]), f64s(&i["layout_y_m"]), dtu10mw())
                .unwrap();
        let flow = FlowConditions {
            wind_speed_mps: i["wind_speed_mps"].as_f64().unwrap(),
            wind_direction_deg: i["wind_direction_deg"].as_f64().unwrap(),
            turbulence_intensity: i["turbulence_intensity"].as_f64().unwrap(),
            wind_shear: i["wind_shear"].as_f64().unwrap(),
            air_density_kg_m3: i["air_density"].as_f64().unwrap(),
            reference_wind_height_m: i["reference_wind_height_m"].as_f64(),
            ..FlowConditions::default()
        };
        let yaw = f64s(&i["yaw_deg"]);
        let mut sim = laminar(farm, &flow, &yaw);
        run(&mut sim, 700.0, 1.0, &yaw);
        let reference = f64s(&case["outputs"]["turbine_power_W"]);
        let worst = sim
            .measurements()
            .turbines
            .iter()
            .zip(&reference)
            .map(|(t, p)| (t.power_w / p - 1.0).abs())
            .fold(0.0, f64::max);
        eprintln!("{name}: worst power error vs FLORIS 4.7 {worst:.3e}");
        for (k, (t, p)) in sim
            .measurements()
            .turbines
            .iter()
            .zip(&reference)
            .enumerate()
        {
            let e = (t.power_w / p - 1.0).abs();
            assert!(
                e < 0.005,
                "{name} turbine {k}: {} W vs FLORIS {p} W",
                t.power_w
            );
        }
    }
}

#[test]
fn wake_centre_truth_matches_floris_core_deflection() {
    let yaw = [30.0, 30.0, 30.0, 25.0, 25.0, 25.0, 0.0, 0.0, 0.0];
    let farm = paper_farm();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    ev.set_conditions(&paper_flow()).unwrap();
    let mut steady = FarmResult::default();
    ev.evaluate(&yaw, &mut steady).unwrap();
    let d = farm.turbine(0).rotor_diameter_m;
    let mut sim = laminar(farm, &paper_flow(), &yaw);
    run(&mut sim, 600.0, 1.0, &yaw);
    for (k, t) in sim.measurements().turbines.iter().enumerate() {
        let expected = ev.wake_centre_from_model_m(k, 3.0 * d).unwrap();
        assert!(
            (t.wake_centre_m - expected).abs() < 0.01,
            "turbine {k}: {} m vs {expected} m",
            t.wake_centre_m
        );
    }
}
