//! Parity with FLORIS 4.7 on the cases `scripts/gen_extra_cases.py` wrote to
//! `tests/data/extra_cases.json`: other wind directions (rotation about the layout centre),
//! FLORIS-library turbines (nrel_5MW, iea_15MW), several conditions per case, and flow sampling
//! at points and on the hub-height horizontal plane.

mod common;

use common::*;
use floris_core::{Farm, FarmEvaluator, FarmModel, FarmResult, FlowConditions, library};
use serde_json::Value;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/extra_cases.json");

struct Extra {
    name: String,
    farm: Farm,
    conditions: Vec<FlowConditions>,
    yaw_deg: Vec<f64>,
    case: Value,
}

fn load() -> Vec<Extra> {
    let doc = read_json(DATA);
    doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let i = &c["inputs"];
            let turbine = library::turbine(i["turbine_type"].as_str().unwrap()).unwrap();
            let farm =
                Farm::new(floats(&i["layout_x_m"]), floats(&i["layout_y_m"]), turbine).unwrap();
            let ws = floats(&i["wind_speeds_mps"]);
            let wd = floats(&i["wind_directions_deg"]);
            let ti = floats(&i["turbulence_intensities"]);
            let conditions = (0..ws.len())
                .map(|k| FlowConditions {
                    wind_speed_mps: ws[k],
                    wind_direction_deg: wd[k],
                    turbulence_intensity: ti[k],
                    air_density_kg_m3: i["air_density"].as_f64().unwrap(),
                    wind_shear: i["wind_shear"].as_f64().unwrap(),
                    wind_veer_deg: 0.0,
                    reference_wind_height_m: Some(i["reference_wind_height_m"].as_f64().unwrap()),
                })
                .collect();
            Extra {
                name: c["name"].as_str().unwrap().to_string(),
                farm,
                conditions,
                yaw_deg: floats(&i["yaw_deg"]),
                case: c.clone(),
            }
        })
        .collect()
}

#[test]
fn other_directions_turbines_and_conditions_match_floris() {
    let model = FarmModel::default();
    let mut n_checked = 0;
    for e in load() {
        let results =
            floris_core::evaluate_many(&e.farm, &model, &e.conditions, &e.yaw_deg).unwrap();
        let o = &e.case["outputs"];
        for (c, r) in results.iter().enumerate() {
            let col = |key: &str| floats(&o[key][c]);
            let ours = |f: fn(&floris_core::TurbineResult) -> f64| -> Vec<f64> {
                r.turbines.iter().map(f).collect()
            };
            let p = max_rel(&ours(|t| t.power_w), &col("turbine_power_W"), 1.0);
            let v = max_rel(
                &ours(|t| t.rotor_average_velocity_mps),
                &col("rotor_average_velocity_mps"),
                1e-9,
            );
            let ct = max_rel(
                &ours(|t| t.thrust_coefficient),
                &col("turbine_thrust_coefficient"),
                1e-9,
            )
            .max(max_rel(
                &ours(|t| t.axial_induction),
                &col("turbine_axial_induction"),
                1e-9,
            ));
            let ti = max_abs(
                &ours(|t| t.turbulence_intensity),
                &col("turbine_effective_ti"),
            );
            eprintln!(
                "{} cond {c}: power {p:.1e} v {v:.1e} ct/ai {ct:.1e} TI {ti:.1e}",
                e.name
            );
            assert!(
                p <= 1e-6 && v <= 1e-6 && ct <= 1e-6 && ti <= 1e-6,
                "{} condition {c}",
                e.name
            );
            n_checked += 1;
        }
    }
    assert!(n_checked >= 20);
}

#[test]
fn flow_at_points_matches_floris_sample_flow_at_points() {
    let model = FarmModel::default();
    let mut n_checked = 0;
    for e in load()
        .into_iter()
        .filter(|e| e.case.get("points").is_some())
    {
        let pts = &e.case["points"];
        let (x, y, z) = (
            floats(&pts["x_m"]),
            floats(&pts["y_m"]),
            floats(&pts["z_m"]),
        );
        let points: Vec<[f64; 3]> = (0..x.len()).map(|k| [x[k], y[k], z[k]]).collect();
        let mut ev = FarmEvaluator::new(&e.farm, &model).unwrap();
        ev.set_conditions(&e.conditions[0]).unwrap();
        let mut u = vec![0.0; points.len()];
        ev.sample_points(&e.yaw_deg, &points, &mut u).unwrap();
        let err = max_rel(&u, &floats(&pts["u_mps"]), 1e-9);
        eprintln!("{}: points rel {err:.1e}", e.name);
        assert!(err <= 1e-6, "{}: {err:e}", e.name);
        n_checked += 1;
    }
    assert!(n_checked >= 3);
}

#[test]
fn horizontal_plane_matches_floris_calculate_horizontal_plane() {
    let model = FarmModel::default();
    let mut n_checked = 0;
    for e in load()
        .into_iter()
        .filter(|e| e.case.get("horizontal_plane").is_some())
    {
        let hp = &e.case["horizontal_plane"];
        let mut ev = FarmEvaluator::new(&e.farm, &model).unwrap();
        ev.set_conditions(&e.conditions[0]).unwrap();
        let worst = plane_error(&mut ev, &e.yaw_deg, hp);
        eprintln!("{}: plane rel {worst:.1e}", e.name);
        assert!(worst <= 1e-6, "{}: {worst:e}", e.name);
        n_checked += 1;
    }
    assert!(n_checked >= 3);
}

#[test]
fn evaluator_reuse_across_conditions_equals_one_shot() {
    // Setting new conditions on one evaluator must give what a fresh one gives.
    let e = &load()[0];
    let model = FarmModel::default();
    let mut ev = FarmEvaluator::new(&e.farm, &model).unwrap();
    let mut r = FarmResult::default();
    for c in e.conditions.iter().rev() {
        ev.set_conditions(c).unwrap();
        ev.evaluate(&e.yaw_deg, &mut r).unwrap();
        let fresh = floris_core::evaluate(&e.farm, &model, c, &e.yaw_deg).unwrap();
        assert_eq!(r, fresh);
    }
}
