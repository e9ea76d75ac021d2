//! Acceptance: constant laminar inflow, after the transient every turbine's power matches
//! the steady model (floris-core, and FLORIS 4.7's reference numbers) within 0.5 %,
//! including yawed cases.

mod common;

use common::*;
use floris_core::{FarmEvaluator, FarmModel, FarmResult, FlowConditions};
use wake_dyn_sim::{SimConfig, Simulation};

/// Largest relative power error of the settled simulation against floris-core.
fn worst_error_vs_floris_core(farm: floris_core::Farm, flow: &FlowConditions, yaw: &[f64]) -> f64 {
    let steady = steady_powers(&farm, &FarmModel::default(), flow, yaw);
    let mut sim = laminar(farm, flow, yaw);
    // Wakes need (farm length)/U to cross the farm; each row settles one travel time later.
    run(&mut sim, 600.0, 1.0, yaw);
    worst_relative(&powers(&sim), &steady)
}

/// Turbine powers of floris-core's steady solve (W).
fn steady_powers(
    farm: &floris_core::Farm,
    model: &FarmModel,
    flow: &FlowConditions,
    yaw: &[f64],
) -> Vec<f64> {
    let mut ev = FarmEvaluator::new(farm, model).unwrap();
    ev.set_conditions(flow).unwrap();
    let mut r = FarmResult::default();
    ev.evaluate(yaw, &mut r).unwrap();
    r.turbines.iter().map(|t| t.power_w).collect()
}

/// The simulation's turbine powers now (W).
fn powers(sim: &Simulation) -> Vec<f64> {
    sim.measurements()
        .turbines
        .iter()
        .map(|t| t.power_w)
        .collect()
}

/// Largest |a/b − 1| over the pairs.
fn worst_relative(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x / y - 1.0).abs())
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

/// floris-core's FLORIS 4.7 reference runs (`scripts/` in floris-core wrote them).
const MODEL_REFS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../floris-core/tests/data/model_refs.json"
);

/// Issue 12 item 6: with FLORIS's Gauss-Curl Hybrid terms on (all three, and secondary
/// steering alone), the settled laminar simulation is floris-core's GCH solve — the same
/// arithmetic, so only rounding is left (< 1e-12) — and FLORIS 4.7's GCH powers within the
/// brief's 0.5 %: on the paper's 3×3 (yaw 0 and three yawed set-points, turbines abreast in
/// each column) and a yawed 3-turbine row in four conditions (272° and 265° among them). The
/// GCH terms move powers against the classic model by far more than each bound: with all
/// three on by up to 21 % (the test could fail on the 0.5 %), with secondary steering alone by
/// about 1e-6 (on the 1e-12).
#[test]
fn gch_cases_match_floris_core_and_floris() {
    const ROUNDING: f64 = 1e-12;
    const CONTRACT: f64 = 0.005;
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(MODEL_REFS).unwrap()).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    for (name, bound) in [
        ("gch/paper_3x3_270", CONTRACT),
        ("gch/row_3_nrel", CONTRACT),
        ("gch_ss/paper_3x3_270", ROUNDING),
        ("gch_ss/row_3_nrel", ROUNDING),
    ] {
        let c = cases.iter().find(|c| c["name"] == name).unwrap();
        let text = serde_json::to_string(&c["floris_input"]).unwrap();
        let case = floris_core::input::from_floris_yaml(&text, std::path::Path::new(".")).unwrap();
        assert!(case.model.gch.any(), "{name}");
        let classic_model = FarmModel {
            gch: floris_core::wake::gch::GchTerms::CLASSIC,
            ..case.model
        };
        let mut largest_gch_effect = 0.0f64;
        for (k, flow) in case.conditions.iter().enumerate() {
            let yaw = f64s(&c["yaw_deg"][k]);
            let steady = steady_powers(&case.farm, &case.model, flow, &yaw);
            let classic = steady_powers(&case.farm, &classic_model, flow, &yaw);
            let floris = f64s(&c["outputs"]["turbine_power_W"][k]);
            let mut config = SimConfig::new(case.farm.clone(), flow).unwrap();
            config.wake = case.model.wake;
            config.gch = case.model.gch;
            config.rotor_grid_points = case.model.turbine_grid_points;
            config.initial_yaw_deg = Some(yaw.clone());
            let mut sim = Simulation::new(config, 1).unwrap();
            run(&mut sim, 700.0, 1.0, &yaw);
            let simulated = powers(&sim);
            let (vs_core, vs_floris) = (
                worst_relative(&simulated, &steady),
                worst_relative(&simulated, &floris),
            );
            let gch_effect = worst_relative(&steady, &classic);
            eprintln!(
                "{name} condition {k}: worst power error vs floris-core {vs_core:.2e}, vs FLORIS \
                 {vs_floris:.2e}; GCH against classic {gch_effect:.2e}"
            );
            assert!(
                vs_core < ROUNDING,
                "{name} condition {k}: {vs_core} vs floris-core"
            );
            assert!(
                vs_floris < CONTRACT,
                "{name} condition {k}: {vs_floris} vs FLORIS"
            );
            largest_gch_effect = largest_gch_effect.max(gch_effect);
        }
        assert!(
            largest_gch_effect > 10.0 * bound,
            "{name}: GCH moves no power by more than {largest_gch_effect}, against {bound}"
        );
    }
}

/// `deflection_scale` (the model-mismatch studies' plant, `[plant] deflection_scale`) scales a
/// yawed wake's centre displacement by k, and the field with it: laminar, a yawed turbine
/// with one 7 D behind, settled. The truth at 3 D and 7 D is k × the unscaled run's (1e-9 m:
/// the straight laminar centreline puts the whole displacement in the deflection), the waked
/// turbine's power rises as the wake is moved further off its rotor, and k = 1 is the default
/// plant to the bit.
#[test]
fn deflection_scale_scales_the_yawed_wake_displacement() {
    let yaw = [25.0, 0.0];
    let settled = |k: Option<f64>, distance_d: f64| {
        let t = dtu10mw();
        let d = t.rotor_diameter_m;
        let farm = floris_core::Farm::new(vec![0.0, 7.0 * d], vec![0.0, 0.0], t).unwrap();
        let mut config = SimConfig::new(farm, &paper_flow()).unwrap();
        config.initial_yaw_deg = Some(yaw.to_vec());
        config.wake_centre_distance_d = distance_d;
        if let Some(k) = k {
            config.deflection_scale = k;
        }
        let mut sim = Simulation::new(config, 1).unwrap();
        run(&mut sim, 400.0, 1.0, &yaw);
        let m = &sim.measurements().turbines;
        (m[0].wake_centre_m, m[1].power_w)
    };
    for distance_d in [3.0, 7.0] {
        let (unscaled_m, unscaled_power_w) = settled(None, distance_d);
        assert!(unscaled_m.abs() > 10.0, "{unscaled_m} m");
        assert_eq!(
            settled(Some(1.0), distance_d),
            (unscaled_m, unscaled_power_w)
        );
        let mut previous_power_w = 0.0;
        for k in [0.0, 0.5, 1.0, 2.0] {
            let (centre_m, power_w) = settled(Some(k), distance_d);
            assert!(
                (centre_m - k * unscaled_m).abs() < 1e-9,
                "k = {k} at {distance_d} D: {centre_m} m vs {k} × {unscaled_m} m"
            );
            assert!(power_w > previous_power_w, "k = {k}: {power_w} W");
            previous_power_w = power_w;
        }
    }
}
