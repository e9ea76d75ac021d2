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
        if name.contains("multi_dim") {
            // FLORIS 4.7's multi-dimensional files (not in ../shared): they read with the
            // conditions of FLORIS's example, and need them.
            assert!(library::turbine(name).is_err());
            let conditions: std::collections::BTreeMap<String, f64> =
                [("Tp".to_string(), 2.5), ("Hs".to_string(), 3.01)].into();
            let context = floris_core::turbine::TurbineContext {
                data_dir: None,
                multidim_conditions: Some(&conditions),
            };
            let t = library::turbine_in(name, &context).unwrap();
            assert!((t.rotor_diameter_m - 242.24).abs() < 1e-12);
            continue;
        }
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
    let case = input::from_toml_table(&paper_case_table(), std::path::Path::new(".")).unwrap();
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

#[test]
fn floris_yaml_with_several_conditions_matches_floris() {
    // FLORIS's default input file, made classic, with the paper layout and the wind rose of
    // `extra_cases.json`'s first case: each (wd, ws, TI) entry is one condition.
    let extra = read_json(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/extra_cases.json"
    ));
    let c = &extra["cases"][0];
    let i = &c["inputs"];
    let list = |key: &str| {
        floats(&i[key])
            .iter()
            .map(|v| format!("{v:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let text = std::fs::read_to_string(format!("{SHARED}/refs/floris/default_inputs.yaml"))
        .unwrap()
        .replace(
            "enable_secondary_steering: true",
            "enable_secondary_steering: false",
        )
        .replace(
            "enable_yaw_added_recovery: true",
            "enable_yaw_added_recovery: false",
        )
        .replace(
            "enable_transverse_velocities: true",
            "enable_transverse_velocities: false",
        )
        .replace("  - nrel_5MW", "  - dtu_10MW")
        .replace(
            "layout_x:\n  - 0.0",
            &format!("layout_x: [{}]", list("layout_x_m")),
        )
        .replace(
            "layout_y:\n  - 0.0",
            &format!("layout_y: [{}]", list("layout_y_m")),
        )
        .replace(
            "turbulence_intensities: []",
            &format!(
                "turbulence_intensities: [{}]",
                list("turbulence_intensities")
            ),
        )
        .replace(
            "wind_directions: []",
            &format!("wind_directions: [{}]", list("wind_directions_deg")),
        )
        .replace(
            "wind_speeds: []",
            &format!("wind_speeds: [{}]", list("wind_speeds_mps")),
        );
    let case = input::from_floris_yaml(&text, std::path::Path::new(".")).unwrap();
    assert_eq!(case.conditions.len(), 6);
    let yaw = floats(&i["yaw_deg"]);
    let results =
        floris_core::evaluate_many(&case.farm, &case.model, &case.conditions, &yaw).unwrap();
    for (k, r) in results.iter().enumerate() {
        let ours: Vec<f64> = r.turbines.iter().map(|t| t.power_w).collect();
        let err = max_rel(&ours, &floats(&c["outputs"]["turbine_power_W"][k]), 1.0);
        assert!(err <= 1e-6, "condition {k}: {err:e}");
    }
}

/// FLORIS's own gch.yaml sets `flow_field.multidim_conditions` for a turbine without
/// multi-dimensional tables; FLORIS ignores it, and so do we (with the GCH terms off, the
/// file is the classic model).
#[test]
fn floris_example_with_multidim_conditions_reads_as_floris_does() {
    let path = format!("{SHARED}/refs/floris/examples/inputs/gch.yaml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("multidim_conditions:"),
        "{path} no longer sets it"
    );
    let classic = [
        "enable_secondary_steering",
        "enable_yaw_added_recovery",
        "enable_transverse_velocities",
    ]
    .iter()
    .fold(text, |t, key| {
        t.replace(&format!("{key}: true"), &format!("{key}: false"))
    });
    let case = input::from_floris_yaml(&classic, std::path::Path::new(".")).unwrap();
    assert_eq!(case.farm.len(), 3);
}
