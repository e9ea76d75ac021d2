//! FLORIS's own example input files (`../shared/refs/floris/examples/inputs*/*.yaml`, read
//! unchanged): each one floris-core reads must match FLORIS 4.7's per-turbine power within
//! [`POWER_RTOL`] at three wind conditions × two yaw settings (`scripts/gen_example_refs.py` →
//! `tests/data/example_refs.json`); each one it does not read must be refused with
//! [`FlorisError::Unsupported`] naming the option (or [`FlorisError::UnknownTurbine`] naming a
//! FLORIS library turbine we do not ship). The list of files that run is written here,
//! so a file that stops running (or starts) fails the test until the list is updated.

mod common;

use common::*;
use floris_core::input::load;
use floris_core::{FarmEvaluator, FarmResult, FlorisError, FlowConditions};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/example_refs.json");

/// Relative power error allowed against FLORIS 4.7 (the worst measured is 1.4e-15: rounding).
const POWER_RTOL: f64 = 1e-12;

/// The example files that run and match (relative to `examples/`).
const SUPPORTED: [&str; 19] = [
    "inputs/cc.yaml",
    "inputs/emgauss.yaml",
    "inputs/emgauss_helix.yaml",
    "inputs/gch.yaml",
    "inputs/gch_heterogeneous_inflow.yaml",
    "inputs/gch_multi_dim_cp_ct.yaml",
    "inputs/gch_multiple_turbine_types.yaml",
    "inputs/jensen.yaml",
    "inputs/turbopark.yaml",
    "inputs/turbopark_cubature.yaml",
    "inputs/turboparkgauss.yaml",
    "inputs/turboparkgauss_cubature.yaml",
    "inputs_floating/emgauss_fixed.yaml",
    "inputs_floating/emgauss_floating.yaml",
    "inputs_floating/emgauss_floating_fixedtilt15.yaml",
    "inputs_floating/emgauss_floating_fixedtilt5.yaml",
    "inputs_floating/gch_fixed.yaml",
    "inputs_floating/gch_floating.yaml",
    "inputs_floating/gch_floating_defined_floating.yaml",
];

#[test]
fn floris_example_inputs_run_and_match_or_are_refused_by_name() {
    let doc = read_json(DATA);
    let mut running = Vec::new();
    let mut refused = Vec::new();
    for entry in doc["files"].as_array().unwrap() {
        let file = entry["file"].as_str().unwrap();
        let path = format!("{SHARED}/refs/floris/examples/{file}");
        match load(&path) {
            Ok(case) => {
                let powers = &entry["turbine_power_W"];
                assert!(
                    !powers.is_null(),
                    "{file}: we read it, FLORIS did not ({})",
                    entry["floris_error"]
                );
                let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
                let mut r = FarmResult::default();
                let mut worst = 0.0f64;
                for (k, c) in entry["conditions"].as_array().unwrap().iter().enumerate() {
                    let cond = FlowConditions {
                        wind_direction_deg: c["wind_direction_deg"].as_f64().unwrap(),
                        wind_speed_mps: c["wind_speed_mps"].as_f64().unwrap(),
                        turbulence_intensity: c["turbulence_intensity"].as_f64().unwrap(),
                        ..case.conditions[0]
                    };
                    // The file's one row of heterogeneous multipliers applies to every condition.
                    ev.set_heterogeneous_inflow(case.inflow_row(0)).unwrap();
                    ev.set_conditions(&cond).unwrap();
                    ev.evaluate(&floats(&entry["yaw_deg"][k]), &mut r).unwrap();
                    let ours: Vec<f64> = r.turbines.iter().map(|t| t.power_w).collect();
                    let e = max_rel(&ours, &floats(&powers[k]), 1.0);
                    assert!(e < POWER_RTOL, "{file} condition {k}: power error {e:.3e}");
                    worst = worst.max(e);
                }
                eprintln!("{file}: runs, worst power error {worst:.2e}");
                running.push(file.to_string());
            }
            Err(FlorisError::Unsupported { option, value, .. }) => {
                assert!(!option.is_empty() && !value.is_empty(), "{file}");
                eprintln!("{file}: refused, `{option}` = {value}");
                refused.push(file.to_string());
            }
            // A FLORIS library turbine we do not ship (the multi-dimensional IEA 15 MW files),
            // named in the error.
            Err(FlorisError::UnknownTurbine { name, .. }) => {
                eprintln!("{file}: refused, unknown turbine type `{name}`");
                refused.push(file.to_string());
            }
            Err(e) => panic!("{file}: not an Unsupported error: {e}"),
        }
    }
    running.sort();
    eprintln!(
        "{} of {} example inputs run and match FLORIS 4.7",
        running.len(),
        running.len() + refused.len()
    );
    assert_eq!(running.len() + refused.len(), 19);
    for file in &running {
        assert!(
            SUPPORTED.contains(&file.as_str()),
            "{file} runs: add it to SUPPORTED"
        );
    }
    for file in SUPPORTED {
        assert!(
            !refused.contains(&file.to_string()),
            "{file} is listed as supported but is refused"
        );
    }
}
