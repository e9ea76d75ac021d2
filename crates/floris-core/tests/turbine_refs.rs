//! Parity with FLORIS 4.7 for the turbine and flow-field options, on the reference set that
//! `scripts/gen_turbine_refs.py` wrote to `tests/data/model_refs_turbine.json`: operation models
//! with their set-points (power set-points, AWC modes and amplitudes), multi-dimensional Cp/Ct,
//! floating tilt tables and heterogeneous inflow. Each case's FLORIS input is read by our
//! FLORIS-YAML reader as it is; turbine power, rotor-average velocity and TI are held to 1e-6
//! relative, Ct and axial induction to 1e-6 absolute (they match to ~1e-13). The set's
//! wind-veer cases are checked to be refused by name (veer is not implemented).

mod common;

use common::*;
use floris_core::input::from_floris_yaml;
use floris_core::solver::Setpoints;
use floris_core::turbine::AwcMode;
use floris_core::{FarmEvaluator, FarmResult};
use serde_json::Value;

const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/model_refs_turbine.json"
);
const TOL: f64 = 1e-6;

fn cases() -> Vec<Value> {
    read_json(DATA)["cases"].as_array().unwrap().clone()
}

fn row(v: &Value, cond: usize) -> Vec<f64> {
    floats(&v[cond])
}

fn modes(v: &Value, cond: usize) -> Vec<AwcMode> {
    v[cond]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| match m.as_str().unwrap() {
            "helix" => AwcMode::Helix,
            "baseline" => AwcMode::Baseline,
            other => panic!("{other}"),
        })
        .collect()
}

/// Worst errors of the cases whose name starts with `prefix`:
/// (power rel, velocity rel, TI rel, Ct abs, ai abs).
fn check(prefix: &str) -> [f64; 5] {
    let mut worst = [0.0f64; 5];
    let mut n = 0;
    for c in cases()
        .iter()
        .filter(|c| c["name"].as_str().unwrap().starts_with(prefix))
    {
        let text = serde_json::to_string(&c["floris_input"]).unwrap();
        let case = from_floris_yaml(&text, std::path::Path::new("."))
            .unwrap_or_else(|e| panic!("{}: {e}", c["name"]));
        let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
        let mut r = FarmResult::default();
        for k in 0..case.conditions.len() {
            case.set_condition(&mut ev, k).unwrap();
            let yaw = row(&c["yaw_deg"], k);
            let power = c.get("power_setpoint_w").map(|v| row(v, k));
            let awc = c.get("awc_modes").map(|v| modes(v, k));
            let amps = c.get("awc_amplitude_deg").map(|v| row(v, k));
            ev.evaluate_setpoints(
                &Setpoints {
                    yaw_deg: &yaw,
                    power_setpoint_w: power.as_deref(),
                    awc_mode: awc.as_deref(),
                    awc_amplitude_deg: amps.as_deref(),
                },
                &mut r,
            )
            .unwrap_or_else(|e| panic!("{} condition {k}: {e}", c["name"]));
            let o = &c["outputs"];
            let t = &r.turbines;
            let get =
                |f: fn(&floris_core::TurbineResult) -> f64| t.iter().map(f).collect::<Vec<_>>();
            let errs = [
                max_rel(&get(|t| t.power_w), &row(&o["turbine_power_W"], k), 1.0),
                max_rel(
                    &get(|t| t.rotor_average_velocity_mps),
                    &row(&o["rotor_average_velocity_mps"], k),
                    1e-3,
                ),
                max_rel(
                    &get(|t| t.turbulence_intensity),
                    &row(&o["turbine_effective_ti"], k),
                    1e-3,
                ),
                max_abs(
                    &get(|t| t.thrust_coefficient),
                    &row(&o["turbine_thrust_coefficient"], k),
                ),
                max_abs(
                    &get(|t| t.axial_induction),
                    &row(&o["turbine_axial_induction"], k),
                ),
            ];
            for (w, e) in worst.iter_mut().zip(errs) {
                *w = w.max(e);
                assert!(
                    e < TOL,
                    "{} condition {k}: errors (power, velocity, TI, Ct, ai) {errs:?}",
                    c["name"]
                );
            }
            n += 1;
        }
    }
    assert!(n >= 3, "{prefix}: only {n} conditions in the reference set");
    eprintln!("{prefix}: {n} conditions, worst (power, velocity, TI, Ct, ai) {worst:?}");
    worst
}

#[test]
fn operation_model_simple_matches_floris() {
    check("operation/simple_");
}

#[test]
fn operation_model_cosine_loss_matches_floris() {
    check("operation/cosine-loss");
}

/// The 9-turbine derating case and the 4-turbine row. The row's last rotor stands at x =
/// 1888.1999999999998 m (3·5·125.88 in floating point), where numpy's mean of its rotor points'
/// x′ at 268° lies an ulp downstream of the points themselves: FLORIS's transverse velocities'
/// `delta_x >= 0` then drops the rotor's own vortices at its own points, and its yaw-added
/// mixing with them. Read as 1888.2 (serde_json without `float_roundtrip`) the vortices stay
/// and its TI is 0.6 % higher (0.100350 against 0.099705; FLORIS gives the same 0.100350 at
/// 1888.2): the test read its input an ulp off, the solver was right.
#[test]
fn operation_model_simple_derating_matches_floris() {
    check("operation/simple-derating");
}

/// JSON numbers are read to the bit (serde_json's `float_roundtrip`): the reference inputs are
/// FLORIS's floats, and an ulp moves turbines across FLORIS's masks (the row above).
#[test]
fn reference_inputs_are_read_to_the_bit() {
    let row = cases()
        .into_iter()
        .find(|c| c["name"] == "operation/simple-derating_row")
        .unwrap();
    let x_m = row["floris_input"]["farm"]["layout_x"][3].as_f64().unwrap();
    assert_eq!(x_m.to_bits(), (3.0f64 * 5.0 * 125.88).to_bits());
    assert_ne!(x_m, 1888.2);
}

#[test]
fn operation_model_mixed_matches_floris() {
    check("operation/mixed");
}

#[test]
fn operation_model_awc_matches_floris() {
    check("operation/awc");
}

#[test]
fn operation_model_peak_shaving_matches_floris() {
    check("operation/peak-shaving");
}

#[test]
fn multi_dimensional_cp_ct_matches_floris() {
    check("multidim/");
}

#[test]
fn floating_tilt_tables_match_floris() {
    check("tilt/");
}

/// Wind veer is not implemented (FLORIS's gauss velocity deficit turns its Gaussian by it): the
/// reference cases with veer are refused by name. They stay in the set for when it is.
#[test]
fn wind_veer_is_refused_by_name() {
    let mut n = 0;
    for c in cases()
        .iter()
        .filter(|c| c["name"].as_str().unwrap().starts_with("veer/"))
    {
        let text = serde_json::to_string(&c["floris_input"]).unwrap();
        match from_floris_yaml(&text, std::path::Path::new(".")).unwrap_err() {
            floris_core::FlorisError::Unsupported { option, .. } => {
                assert_eq!(option, "flow_field.wind_veer")
            }
            e => panic!("{e}"),
        }
        n += 1;
    }
    assert!(n > 0);
}

#[test]
fn heterogeneous_inflow_matches_floris() {
    check("hetero/");
}

/// The options change the answer: the references above compare something that differs from
/// the plain model (derating, tilt correction, veer, multipliers and Tp/Hs each move power).
#[test]
fn each_option_changes_floris_power() {
    let all = cases();
    let power = |name: &str| {
        let c = all
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("{name}"));
        c["outputs"]["turbine_power_W"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(floats)
            .collect::<Vec<_>>()
    };
    for (a, b) in [
        ("operation/simple_gch", "operation/cosine-loss_gch"),
        ("tilt/nrel_5MW_fixed_gch", "tilt/nrel_5MW_floating_gch"),
        ("hetero/2d_gch", "hetero/2d_nearest"),
        (
            "multidim/iea_15MW_multi_dim_cp_ct_Tp2.5_Hs3.01",
            "multidim/iea_15MW_multi_dim_cp_ct_Tp7.6_Hs5.3",
        ),
    ] {
        assert!(max_rel(&power(a), &power(b), 1.0) > 1e-4, "{a} vs {b}");
    }
}
