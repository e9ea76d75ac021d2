//! Parity with FLORIS 4.7 for the wake models beyond Gauss/GCH (`jensen`, `turboparkgauss`,
//! `cc`, `turbopark`, `none`; `jimenez`; `fls`, `max`; turbulence `none`; the cubature grid; the
//! empirical Gauss family on its own solver, with yaw-added and AWC-added mixing and wind veer),
//! on the reference set
//! `scripts/gen_wake_refs.py` wrote to `tests/data/model_refs_wake.json`: each case's FLORIS
//! input read by our FLORIS-YAML reader as it is, evaluated at a yaw matrix per condition, held
//! to 1e-6 relative in turbine power and rotor-average velocity and 1e-6 absolute in TI, Ct and
//! axial induction.

mod common;

use common::*;
use floris_core::solver::Setpoints;
use floris_core::turbine::AwcMode;
use floris_core::{FarmEvaluator, FarmResult};
use serde_json::Value;

const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/model_refs_wake.json"
);
const TOL: f64 = 1e-6;

fn cases() -> Vec<Value> {
    read_json(DATA)["cases"].as_array().unwrap().clone()
}

/// Worst errors of one configuration: (power rel, velocity rel, TI abs, Ct abs, ai abs).
fn check_model(model: &str) -> [f64; 5] {
    let mut worst = [0.0f64; 5];
    let mut sampled_worst = 0.0f64;
    let mut n = 0;
    for c in cases().iter().filter(|c| c["model"] == model) {
        let case = floris_input_case(c);
        let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
        let mut r = FarmResult::default();
        for (k, cond) in case.conditions.iter().enumerate() {
            ev.set_conditions(cond).unwrap();
            let yaw = floats(&c["yaw_deg"][k]);
            if c["awc_modes"].is_null() {
                ev.evaluate(&yaw, &mut r).unwrap();
            } else {
                // The AWC set-points FLORIS ran at, beside yaw.
                let modes: Vec<AwcMode> = c["awc_modes"][k]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|m| serde_json::from_value(m.clone()).unwrap())
                    .collect();
                let amplitudes = floats(&c["awc_amplitudes_deg"][k]);
                let setpoints = Setpoints {
                    yaw_deg: &yaw,
                    awc_mode: Some(&modes),
                    awc_amplitude_deg: Some(&amplitudes),
                    ..Setpoints::default()
                };
                ev.evaluate_setpoints(&setpoints, &mut r).unwrap();
            }
            let o = &c["outputs"];
            let t = &r.turbines;
            let get =
                |f: fn(&floris_core::TurbineResult) -> f64| t.iter().map(f).collect::<Vec<_>>();
            let errs = [
                max_rel(&get(|t| t.power_w), &floats(&o["turbine_power_W"][k]), 1.0),
                max_rel(
                    &get(|t| t.rotor_average_velocity_mps),
                    &floats(&o["rotor_average_velocity_mps"][k]),
                    1e-3,
                ),
                max_abs(
                    &get(|t| t.turbulence_intensity),
                    &floats(&o["turbine_effective_ti"][k]),
                ),
                max_abs(
                    &get(|t| t.thrust_coefficient),
                    &floats(&o["turbine_thrust_coefficient"][k]),
                ),
                max_abs(
                    &get(|t| t.axial_induction),
                    &floats(&o["turbine_axial_induction"][k]),
                ),
            ];
            if k == 0 && !o["sampled_u_mps"].is_null() {
                sampled_worst = sampled_worst.max(check_sampling(c, &mut ev, &yaw));
            }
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
    eprintln!(
        "{model}: {n} conditions, worst (power, velocity, TI, Ct, ai) {worst:?}, sampled flow {sampled_worst:.2e}"
    );
    worst
}

/// FLORIS's `sample_flow_at_points` (first condition) against ours: 1e-6 relative.
fn check_sampling(c: &Value, ev: &mut FarmEvaluator, yaw: &[f64]) -> f64 {
    let o = &c["outputs"];
    let points = sampled_points(o);
    let mut u = vec![0.0; points.len()];
    ev.sample_points(yaw, &points, &mut u).unwrap();
    let e = max_rel(&u, &floats(&o["sampled_u_mps"]), 1e-3);
    assert!(e < TOL, "{}: sampled flow error {e:.3e}", c["name"]);
    e
}

#[test]
fn jensen_jimenez_matches_floris() {
    check_model("jensen");
}

#[test]
fn jensen_fls_with_jimenez_offsets_matches_floris() {
    check_model("jensen_fls");
}

#[test]
fn jensen_max_matches_floris() {
    check_model("jensen_max");
}

#[test]
fn gauss_jimenez_matches_floris() {
    check_model("gauss_jimenez");
}

#[test]
fn gauss_fls_matches_floris() {
    check_model("gauss_fls");
}

#[test]
fn gauss_on_the_cubature_grid_matches_floris() {
    check_model("gauss_cubature");
}

#[test]
fn turboparkgauss_matches_floris() {
    check_model("turboparkgauss");
}

#[test]
fn turboparkgauss_with_crespo_hernandez_matches_floris() {
    check_model("turboparkgauss_ch");
}

#[test]
fn turboparkgauss_without_mirror_matches_floris() {
    check_model("turboparkgauss_nomirror");
}

/// `cc` with the GCH terms on, as FLORIS's `cc.yaml` has them (yawed).
#[test]
fn cc_with_gch_matches_floris() {
    check_model("cc");
}

/// `cc` without GCH, every `cc` parameter off its default (yawed).
#[test]
fn cc_classic_with_own_parameters_matches_floris() {
    check_model("cc_classic");
}

/// `cc` on the cubature grid with GCH and Jiménez deflection (yawed).
#[test]
fn cc_on_the_cubature_grid_matches_floris() {
    check_model("cc_cubature");
}

/// `turbopark` as FLORIS's `turbopark.yaml` sets it up: Gauss deflection, fls, Crespo–Hernández,
/// 3×3 rotor points (yawed, so the deflection enters).
#[test]
fn turbopark_matches_floris() {
    check_model("turbopark");
}

/// `turbopark` on the cubature grid, no deflection, no added turbulence (zero yaw).
#[test]
fn turbopark_on_the_cubature_grid_matches_floris() {
    check_model("turbopark_cubature");
}

/// `turbopark` with `A` and `sigma_max_rel` off their defaults, one rotor point (yawed).
#[test]
fn turbopark_with_own_parameters_matches_floris() {
    check_model("turbopark_params");
}

/// `none` everywhere: every turbine sees the free stream, so powers equal the front row's.
#[test]
fn no_wake_matches_floris() {
    check_model("none");
}

/// FLORIS's empirical Gauss model on its own solver (defaults: the turbines' `ref_tilt` deflects
/// every wake vertically).
#[test]
fn empirical_gauss_matches_floris() {
    check_model("emgauss");
}

/// Yaw-added mixing on, mixing-damped and vertical-gain deflection, three expansion rates with
/// two smoothed breakpoints, `fls`, on the cubature grid.
#[test]
fn empirical_gauss_with_yaw_added_mixing_matches_floris() {
    check_model("emgauss_mixing");
}

/// Wind veer turns the Gaussian; the ambient TI seeds each turbine's mixing; `max`.
#[test]
fn empirical_gauss_with_veer_matches_floris() {
    check_model("emgauss_veer");
}

/// Helix turbines (per-condition `awc_modes`, `awc_amplitudes`) add AWC mixing to their wakes.
#[test]
fn empirical_gauss_with_active_wake_mixing_matches_floris() {
    check_model("emgauss_awc");
}

/// The AWC set-points change the answer (the AWC test compares something that moves): the same
/// case at baseline differs from FLORIS's helix powers downstream.
#[test]
fn helix_mixing_changes_downstream_power() {
    let c = cases()
        .into_iter()
        .find(|c| {
            c["model"] == "emgauss_awc" && c["name"].as_str().unwrap().ends_with("row_4_nrel")
        })
        .unwrap();
    let case = floris_input_case(&c);
    let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
    let mut r = FarmResult::default();
    let mut changed = 0;
    for (k, cond) in case.conditions.iter().enumerate() {
        ev.set_conditions(cond).unwrap();
        ev.evaluate(&floats(&c["yaw_deg"][k]), &mut r).unwrap();
        let baseline: Vec<f64> = r.turbines.iter().map(|t| t.power_w).collect();
        if max_rel(&baseline, &floats(&c["outputs"]["turbine_power_W"][k]), 1.0) > 1e-4 {
            changed += 1;
        }
    }
    assert!(changed > 0, "helix set-points never changed a power");
}

/// The configurations differ from each other where they should (the tests above compare
/// something that changes with the model): Jensen's top hat against Gauss, fls against sosfs.
#[test]
fn the_models_give_different_answers() {
    let all = cases();
    let power = |m: &str| {
        let c = all
            .iter()
            .find(|c| c["model"] == m && c["name"].as_str().unwrap().ends_with("row_4_nrel"))
            .unwrap();
        floats(&c["outputs"]["turbine_power_W"][1])
    };
    let models = [
        "jensen",
        "jensen_fls",
        "jensen_max",
        "gauss_jimenez",
        "gauss_fls",
        "turboparkgauss_ch",
        "cc",
        "cc_classic",
        "turbopark",
        "turbopark_params",
        "none",
        "emgauss",
        "emgauss_mixing",
        "emgauss_veer",
    ];
    for (a, ma) in models.iter().enumerate() {
        for mb in &models[a + 1..] {
            assert!(max_rel(&power(ma), &power(mb), 1.0) > 1e-4, "{ma} vs {mb}");
        }
    }
}

/// Yaw under the `none` deflection is refused by name, as FLORIS raises.
#[test]
fn yaw_under_no_deflection_is_an_error_naming_it() {
    let c = cases().into_iter().find(|c| c["model"] == "none").unwrap();
    let case = floris_input_case(&c);
    let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
    ev.set_conditions(&case.conditions[0]).unwrap();
    let mut yaw = vec![0.0; case.farm.len()];
    yaw[1] = 5.0;
    let e = ev.evaluate(&yaw, &mut FarmResult::default()).unwrap_err();
    assert!(e.to_string().contains("yaw_deg[1]"), "{e}");
}
