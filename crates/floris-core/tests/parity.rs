//! Parity with FLORIS 4.7 on every case of `shared/refs/floris/cases.json`: per-turbine power,
//! Ct and axial induction and velocities within 1e-6 relative, TI within 1e-6 absolute.

mod common;

use common::*;
use floris_core::{FarmModel, Turbine};

fn dtu() -> Turbine {
    Turbine::from_floris_yaml_file(format!("{SHARED}/refs/floris/dtu10mw_floris.yaml")).unwrap()
}

#[test]
fn every_shared_floris_case_matches_to_1e6() {
    let cases = load_cases(&format!("{SHARED}/refs/floris/cases.json"), |_| dtu());
    assert!(cases.len() >= 24, "expected the 24 shared cases");
    let model = FarmModel::default();
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for case in &cases {
        let (p, v, ti) = check_case(case, &model);
        eprintln!(
            "{:36} power/ct rel {p:.2e}  velocity rel {v:.2e}  TI abs {ti:.2e}",
            case.name
        );
        assert!(p <= 1e-6, "{}: power/Ct rel error {p:e}", case.name);
        assert!(v <= 1e-6, "{}: velocity rel error {v:e}", case.name);
        assert!(ti <= 1e-6, "{}: TI abs error {ti:e}", case.name);
        worst = (worst.0.max(p), worst.1.max(v), worst.2.max(ti));
    }
    eprintln!(
        "worst: power/ct {:.2e} velocity {:.2e} TI {:.2e}",
        worst.0, worst.1, worst.2
    );
}

#[test]
fn rotor_point_speeds_match_floris() {
    let cases = load_cases(&format!("{SHARED}/refs/floris/cases.json"), |_| dtu());
    let model = FarmModel::default();
    let mut worst = 0.0f64;
    for case in &cases {
        let n = case.farm.len();
        // The cubic mean of FLORIS's own rotor-point speeds must be ours.
        let grid = case.outputs["rotor_grid_u_mps"].as_array().unwrap();
        let refs: Vec<f64> = grid
            .iter()
            .map(|t| {
                let pts: Vec<f64> = t.as_array().unwrap().iter().flat_map(floats).collect();
                (pts.iter().map(|u| u * u * u).sum::<f64>() / pts.len() as f64).cbrt()
            })
            .collect();
        let r = floris_core::evaluate(&case.farm, &model, &case.conditions, &case.yaw_deg).unwrap();
        let ours: Vec<f64> = r
            .turbines
            .iter()
            .map(|t| t.rotor_average_velocity_mps)
            .collect();
        assert_eq!(ours.len(), n);
        worst = worst.max(max_rel(&ours, &refs, 1e-9));
    }
    assert!(worst <= 1e-6, "rotor-average from grid speeds: {worst:e}");
}
