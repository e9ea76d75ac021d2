//! The built-in turbine library equals the shared FLORIS copies, and the input formats give
//! FLORIS's numbers for the paper case.

mod common;

use common::*;
use floris_core::{FarmModel, Turbine, input, library};

#[test]
fn built_in_turbines_equal_their_shared_copies() {
    for (name, text) in library::BUILT_IN {
        let shared = if *name == "dtu_10MW" {
            format!("{SHARED}/refs/floris/dtu10mw_floris.yaml")
        } else {
            format!("{SHARED}/refs/floris/turbine_library/{name}.yaml")
        };
        let copy = std::fs::read_to_string(&shared).unwrap();
        assert_eq!(*text, copy, "{name} differs from {shared}");
        let t = library::turbine(name).unwrap();
        assert_eq!(t.name, *name);
        assert_eq!(t, Turbine::from_floris_yaml(&copy).unwrap());
    }
    let licence = std::fs::read_to_string(format!(
        "{SHARED}/refs/floris/turbine_library/LICENSE-FLORIS.txt"
    ))
    .unwrap();
    let ours = include_str!("../turbine_library/LICENSE-FLORIS.txt");
    assert_eq!(ours, licence);
}

#[test]
fn built_in_power_curve_is_the_file_in_watts() {
    let t = library::turbine("nrel_5MW").unwrap();
    // 5 MW rated, table read in kW and held in W.
    assert_eq!(t.power_at_w(15.0), 5.0e6);
    assert_eq!(t.power_at_w(30.0), 0.0);
}

#[test]
fn configs_3x3_is_the_paper_case_and_matches_floris() {
    let case = input::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/3x3.toml"
    ))
    .unwrap();
    assert_eq!(case.farm.len(), 9);
    assert_eq!(case.rows.as_deref(), Some(&[0, 0, 0, 1, 1, 1, 2, 2, 2][..]));
    assert_eq!(case.model, FarmModel::default());
    let refs = load_cases(&format!("{SHARED}/refs/floris/cases.json"), |_| {
        library::turbine("dtu_10MW").unwrap()
    });
    for name in ["paper_3x3_yaw0", "paper_3x3_yaw_classic_opt"] {
        let r = refs.iter().find(|c| c.name == name).unwrap();
        // Same layout to float rounding (FLORIS's script multiplies the same way).
        for k in 0..9 {
            assert!((case.farm.layout_x_m()[k] - r.farm.layout_x_m()[k]).abs() < 1e-9);
            assert!((case.farm.layout_y_m()[k] - r.farm.layout_y_m()[k]).abs() < 1e-9);
        }
        let ours = Case {
            name: name.into(),
            farm: case.farm.clone(),
            conditions: case.conditions[0],
            yaw_deg: r.yaw_deg.clone(),
            outputs: r.outputs.clone(),
        };
        let (p, v, ti) = check_case(&ours, &case.model);
        assert!(
            p <= 1e-6 && v <= 1e-6 && ti <= 1e-6,
            "{name}: {p:e} {v:e} {ti:e}"
        );
    }
}
