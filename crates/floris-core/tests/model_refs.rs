//! Parity with FLORIS 4.7 per wake-model configuration, on the reference set that
//! `scripts/gen_model_refs.py` wrote to `tests/data/model_refs.json`: each case's FLORIS input
//! (read by our FLORIS-YAML reader as it is) evaluated at a yaw matrix per condition, held to
//! 1e-6 relative in turbine power and rotor-average velocity and 1e-6 absolute in TI, Ct and
//! axial induction.

mod common;

use common::*;
use floris_core::{FarmEvaluator, FarmResult};
use serde_json::Value;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/model_refs.json");
const TOL: f64 = 1e-6;

fn cases() -> Vec<Value> {
    read_json(DATA)["cases"].as_array().unwrap().clone()
}

fn row(v: &Value, cond: usize) -> Vec<f64> {
    floats(&v[cond])
}

/// Worst errors of one configuration: (power rel, velocity rel, TI abs, Ct abs, ai abs).
fn check_model(model: &str) -> [f64; 5] {
    let mut worst = [0.0f64; 5];
    let mut n = 0;
    for c in cases().iter().filter(|c| c["model"] == model) {
        let case = floris_input_case(c);
        let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
        let mut r = FarmResult::default();
        for (k, cond) in case.conditions.iter().enumerate() {
            ev.set_conditions(cond).unwrap();
            ev.evaluate(&row(&c["yaw_deg"], k), &mut r).unwrap();
            let o = &c["outputs"];
            let t = &r.turbines;
            let errs = [
                max_rel(
                    &t.iter().map(|t| t.power_w).collect::<Vec<_>>(),
                    &row(&o["turbine_power_W"], k),
                    1.0,
                ),
                max_rel(
                    &t.iter()
                        .map(|t| t.rotor_average_velocity_mps)
                        .collect::<Vec<_>>(),
                    &row(&o["rotor_average_velocity_mps"], k),
                    1e-3,
                ),
                max_abs(
                    &t.iter().map(|t| t.turbulence_intensity).collect::<Vec<_>>(),
                    &row(&o["turbine_effective_ti"], k),
                ),
                max_abs(
                    &t.iter().map(|t| t.thrust_coefficient).collect::<Vec<_>>(),
                    &row(&o["turbine_thrust_coefficient"], k),
                ),
                max_abs(
                    &t.iter().map(|t| t.axial_induction).collect::<Vec<_>>(),
                    &row(&o["turbine_axial_induction"], k),
                ),
            ];
            for (w, e) in worst.iter_mut().zip(errs) {
                *w = w.max(e);
            }
            assert!(
                errs.iter().all(|&e| e < TOL),
                "{} condition {k}: errors (power, velocity, TI, Ct, ai) {errs:?}",
                c["name"]
            );
            n += 1;
        }
    }
    assert!(n >= 20, "{model}: only {n} conditions in the reference set");
    eprintln!("{model}: {n} conditions, worst (power, velocity, TI, Ct, ai) {worst:?}");
    worst
}

#[test]
fn classic_gauss_matches_floris() {
    let worst = check_model("gauss");
    // The classic path is exact to rounding.
    assert!(worst[0] < 1e-12, "{worst:?}");
}

#[test]
fn gch_matches_floris() {
    check_model("gch");
}

#[test]
fn gch_secondary_steering_alone_matches_floris() {
    check_model("gch_ss");
}

#[test]
fn gch_yaw_added_recovery_alone_matches_floris() {
    check_model("gch_yar");
}

#[test]
fn gch_transverse_velocities_alone_match_floris() {
    check_model("gch_tv");
}

/// The GCH terms change the answer where they should: a yawed front row changes the power
/// downstream (against classic), so the tests above compare something that differs.
#[test]
fn gch_differs_from_classic_when_yawed() {
    let all = cases();
    let pick = |m: &str| {
        all.iter()
            .find(|c| c["model"] == m && c["name"].as_str().unwrap().ends_with("paper_3x3_270"))
            .unwrap()
            .clone()
    };
    let (classic, gch) = (pick("gauss"), pick("gch"));
    let p = |c: &Value| row(&c["outputs"]["turbine_power_W"], 1);
    assert!(max_rel(&p(&classic), &p(&gch), 1.0) > 1e-3);
}
