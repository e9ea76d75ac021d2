//! Bad input gives a typed error naming the field and the value, never a panic.

mod common;

use floris_core::input::{from_floris_yaml, from_toml};
use floris_core::wake::gch::GchTerms;
use floris_core::{
    Farm, FarmEvaluator, FarmModel, FarmResult, FlorisError, FlowConditions, Turbine, library,
};
use std::path::Path;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

fn dtu() -> Turbine {
    library::turbine("dtu_10MW").unwrap()
}

fn toml_err(text: &str) -> FlorisError {
    from_toml(text, Path::new(".")).unwrap_err()
}

#[test]
fn nan_and_negative_conditions_name_the_field() {
    let farm = Farm::new(vec![0.0], vec![0.0], dtu()).unwrap();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    for (c, field) in [
        (
            FlowConditions {
                wind_speed_mps: f64::NAN,
                ..Default::default()
            },
            "wind_speed",
        ),
        (
            FlowConditions {
                wind_speed_mps: -1.0,
                ..Default::default()
            },
            "wind_speed",
        ),
        (
            FlowConditions {
                turbulence_intensity: -0.1,
                ..Default::default()
            },
            "turbulence_intensity",
        ),
        (
            FlowConditions {
                air_density_kg_m3: 0.0,
                ..Default::default()
            },
            "air_density",
        ),
        (
            FlowConditions {
                wind_direction_deg: f64::INFINITY,
                ..Default::default()
            },
            "wind_direction",
        ),
    ] {
        match ev.set_conditions(&c).unwrap_err() {
            FlorisError::InvalidValue { field: f, .. } => assert_eq!(f, field),
            e => panic!("{e}"),
        }
    }
    let veer = FlowConditions {
        wind_veer_deg: f64::NAN,
        ..Default::default()
    };
    match ev.set_conditions(&veer).unwrap_err() {
        FlorisError::InvalidValue { field, .. } => assert_eq!(field, "wind_veer"),
        e => panic!("{e}"),
    }
}

#[test]
fn yaw_of_wrong_length_or_nan_is_an_error() {
    let farm = Farm::new(vec![0.0, 1000.0], vec![0.0, 0.0], dtu()).unwrap();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    ev.set_conditions(&FlowConditions::default()).unwrap();
    let mut r = FarmResult::default();
    let e = ev.evaluate(&[0.0], &mut r).unwrap_err();
    assert!(
        matches!(
            e,
            FlorisError::WrongLength {
                expected: 2,
                got: 1,
                ..
            }
        ),
        "{e}"
    );
    let e = ev.evaluate(&[0.0, f64::NAN], &mut r).unwrap_err();
    assert!(e.to_string().contains("yaw_deg[1]"), "{e}");
    let e = ev.evaluate(&[95.0, 0.0], &mut r).unwrap_err();
    assert!(
        e.to_string().contains("yaw_deg[0]") && e.to_string().contains("95"),
        "{e}"
    );
}

#[test]
fn wake_centre_from_model_names_the_bad_turbine_or_distance() {
    let farm = Farm::new(vec![0.0, 1000.0], vec![0.0, 0.0], dtu()).unwrap();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    let field_and_value = |r: floris_core::Result<f64>| match r {
        Err(FlorisError::InvalidValue { field, value, .. }) => (field, value),
        other => panic!("expected a field error, got {other:?}"),
    };
    // No conditions yet, then conditions but no evaluation: nothing to read a centre from.
    assert_eq!(
        field_and_value(ev.wake_centre_from_model_m(0, 500.0)).0,
        "conditions"
    );
    ev.set_conditions(&FlowConditions::default()).unwrap();
    assert_eq!(
        field_and_value(ev.wake_centre_from_model_m(0, 500.0)).0,
        "yaw_deg"
    );
    let mut r = FarmResult::default();
    ev.evaluate(&[20.0, 0.0], &mut r).unwrap();
    assert!(ev.wake_centre_from_model_m(0, 500.0).unwrap() < 0.0);
    assert_eq!(
        field_and_value(ev.wake_centre_from_model_m(2, 500.0)),
        ("turbine".to_string(), 2.0)
    );
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let (field, value) = field_and_value(ev.wake_centre_from_model_m(0, bad));
        assert_eq!(field, "distance_m");
        assert!(value.to_bits() == bad.to_bits(), "{value} vs {bad}");
    }
    // New conditions discard the evaluation (the turbine order may have changed).
    ev.set_conditions(&FlowConditions {
        wind_direction_deg: 90.0,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(
        field_and_value(ev.wake_centre_from_model_m(0, 500.0)).0,
        "yaw_deg"
    );
}

#[test]
fn turbines_closer_than_a_diameter_are_rejected() {
    let e = Farm::new(vec![0.0, 100.0], vec![0.0, 0.0], dtu()).unwrap_err();
    assert!(
        matches!(
            e,
            FlorisError::TurbinesTooClose {
                first: 0,
                second: 1,
                ..
            }
        ),
        "{e}"
    );
    let e = Farm::new(vec![0.0, f64::NAN], vec![0.0, 0.0], dtu()).unwrap_err();
    assert!(e.to_string().contains("layout_x[1]"), "{e}");
}

#[test]
fn unknown_turbine_name_is_reported() {
    let e = library::turbine("vestas_v999").unwrap_err();
    assert!(
        e.to_string().contains("vestas_v999") && e.to_string().contains("nrel_5MW"),
        "{e}"
    );
    let e = toml_err("[farm]\nturbine_type = \"nope\"\nlayout_x_m = [0.0]\nlayout_y_m = [0.0]\n");
    assert!(matches!(e, FlorisError::UnknownTurbine { .. }), "{e}");
}

#[test]
fn toml_unknown_keys_are_reported_with_their_path() {
    let base = common::paper_case_text();
    let e = toml_err(&base.replace("wind_shear = 0.12", "wind_sheer = 0.12"));
    match e {
        FlorisError::UnknownKey { path } => assert_eq!(path, "flow.wind_sheer"),
        e => panic!("{e}"),
    }
    let e = toml_err(&base.replace("spacing_y_d = 5.0", "spacing_y_d = 5.0, spin = 1"));
    assert!(e.to_string().contains("spin"), "{e}");
    let e = toml_err(&base.replace(
        "turbulence_intensity = 0.06",
        "turbulence_intensity = -0.06",
    ));
    assert!(
        e.to_string().contains("turbulence_intensity") && e.to_string().contains("-0.06"),
        "{e}"
    );
    // `curl`: FLORIS v2's model, gone from v4.
    let e = toml_err(&base.replace("velocity_model = \"gauss\"", "velocity_model = \"curl\""));
    assert!(
        e.to_string().contains("curl") && e.to_string().contains("velocity_model"),
        "{e}"
    );
    let e = toml_err(&base.replace("[farm]", "[farm]\nyaw_deg = [1.0, 2.0]"));
    assert!(
        matches!(
            e,
            FlorisError::WrongLength {
                expected: 9,
                got: 2,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn toml_case_reads_only_its_own_keys() {
    // A study section (the orchestrator's) or a typo at the top level is not floris-core's.
    for (key, value) in [
        ("lidar", "scan_period_s = 1.0"),
        ("flwo", "wind_speed_mps = 8.0"),
        ("seed", ""),
    ] {
        let mut table = common::paper_case_table();
        let value = if value.is_empty() {
            toml::Value::Integer(1)
        } else {
            toml::Value::Table(value.parse().unwrap())
        };
        table.insert(key.into(), value);
        let e = floris_core::input::from_toml_table(&table, Path::new(".")).unwrap_err();
        match e {
            FlorisError::UnknownKey { path } => assert_eq!(path, key),
            e => panic!("{key}: {e}"),
        }
    }
    let e = toml_err(&format!(
        "{}\n[lidar]\nscan_period_s = 1.0\n",
        common::paper_case_text()
    ));
    assert!(
        matches!(&e, FlorisError::UnknownKey { path } if path == "lidar"),
        "{e}"
    );
    // The same case handed over as a table of its keys reads as the document does.
    let from_table =
        floris_core::input::from_toml_table(&common::paper_case_table(), Path::new(".")).unwrap();
    let from_text = from_toml(&common::paper_case_text(), Path::new(".")).unwrap();
    assert_eq!(from_table, from_text);
    assert_eq!(from_table.farm.len(), 9);
}

fn floris_yaml(edit: impl Fn(String) -> String) -> String {
    // FLORIS's default input file, switched to the classic model with one condition.
    let text =
        std::fs::read_to_string(format!("{SHARED}/refs/floris/default_inputs.yaml")).unwrap();
    let text = text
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
        .replace(
            "turbulence_intensities: []",
            "turbulence_intensities: [0.06]",
        )
        .replace("wind_directions: []", "wind_directions: [270.0]")
        .replace("wind_speeds: []", "wind_speeds: [8.0]");
    edit(text)
}

#[test]
fn floris_default_input_file_reads_with_and_without_the_gch_terms() {
    let case = from_floris_yaml(&floris_yaml(|t| t), Path::new(".")).unwrap();
    assert_eq!(case.farm.len(), 1);
    assert_eq!(case.conditions.len(), 1);
    assert_eq!(case.farm.turbine(0).name, "nrel_5MW");
    assert_eq!(case.model.gch, GchTerms::CLASSIC);
    // The default file as it is: the GCH model.
    let text =
        std::fs::read_to_string(format!("{SHARED}/refs/floris/default_inputs.yaml")).unwrap();
    let case = from_floris_yaml(
        &text
            .replace(
                "turbulence_intensities: []",
                "turbulence_intensities: [0.06]",
            )
            .replace("wind_directions: []", "wind_directions: [270.0]")
            .replace("wind_speeds: []", "wind_speeds: [8.0]"),
        Path::new("."),
    )
    .unwrap();
    assert_eq!(case.model.gch, GchTerms::ALL);
}

#[test]
fn floris_yaml_errors_name_the_option_or_key() {
    let e = from_floris_yaml(
        &floris_yaml(|t| t.replace("wind_shear: 0.12", "wind_shear: 0.12\n  wind_sheer: 0.1")),
        Path::new("."),
    )
    .unwrap_err();
    match e {
        FlorisError::UnknownKey { path } => assert_eq!(path, "flow_field.wind_sheer"),
        e => panic!("{e}"),
    }
    let e = from_floris_yaml(
        &floris_yaml(|t| t.replace("velocity_model: gauss", "velocity_model: curl")),
        Path::new("."),
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("velocity_model") && e.to_string().contains("curl"),
        "{e}"
    );
    let e = from_floris_yaml(
        &floris_yaml(|t| t.replace("type: turbine_grid", "type: flow_field_grid")),
        Path::new("."),
    )
    .unwrap_err();
    assert!(e.to_string().contains("solver.type"), "{e}");
    let e = from_floris_yaml(
        &floris_yaml(|t| t.replace("wind_speeds: [8.0]", "wind_speeds: [8.0, 9.0]")),
        Path::new("."),
    )
    .unwrap_err();
    assert!(matches!(e, FlorisError::WrongLength { .. }), "{e}");
    let e = from_floris_yaml(
        &floris_yaml(|t| t.replace("      kb: 0.004\n    jensen", "      kc: 0.004\n    jensen")),
        Path::new("."),
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("wake_velocity_parameters.gauss.kc"),
        "{e}"
    );
    let e = from_floris_yaml(
        &floris_yaml(|t| t.replace("wind_veer: 0.0", "wind_veer: .nan")),
        Path::new("."),
    )
    .unwrap_err();
    assert!(e.to_string().contains("wind_veer"), "{e}");
}

#[test]
fn bad_turbine_tables_are_rejected() {
    let t = dtu();
    let mut bad = t.clone();
    bad.wind_speed_mps[3] = bad.wind_speed_mps[2];
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .contains("wind_speed[3]")
    );
    let mut bad = t.clone();
    bad.thrust_coefficient[1] = f64::NAN;
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .contains("thrust_coefficient[1]")
    );
    let mut bad = t;
    bad.rotor_diameter_m = -5.0;
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .contains("rotor_diameter")
    );
}

fn nrel_text() -> String {
    library::BUILT_IN
        .iter()
        .find(|(n, _)| *n == "nrel_5MW")
        .unwrap()
        .1
        .to_string()
}

/// Turbine options: operation models, tilt tables and multi-dimensional files give typed
/// errors naming the option or key.
#[test]
fn turbine_option_errors_name_the_option() {
    let with_model = |m: &str| {
        Turbine::from_floris_yaml(&nrel_text().replace(
            "operation_model: 'cosine-loss'",
            &format!("operation_model: {m}"),
        ))
    };
    for m in ["simple", "simple-derating", "mixed", "awc", "peak-shaving"] {
        let t = with_model(m).unwrap_or_else(|e| panic!("{m}: {e}"));
        assert_eq!(t.operation_model.name(), m);
    }
    for m in ["controller-dependent", "unified-momentum", "cosine_loss"] {
        match with_model(m).unwrap_err() {
            FlorisError::Unsupported { option, value, .. } => {
                assert_eq!((option.as_str(), value.as_str()), ("operation_model", m));
            }
            e => panic!("{m}: {e}"),
        }
    }
    // A model's parameter missing: named.
    let e = Turbine::from_floris_yaml(
        &nrel_text()
            .replace("operation_model: 'cosine-loss'", "operation_model: awc")
            .replace("helix_power_b:", "helix_power_x:"),
    )
    .unwrap_err();
    assert!(e.to_string().contains("helix_power_b"), "{e}");
    // A tilt table whose speeds go backwards, or missing while the correction is asked for.
    let floating = std::fs::read_to_string(format!(
        "{SHARED}/refs/floris/examples/inputs_floating/turbine_files/nrel_5MW_floating.yaml"
    ))
    .unwrap();
    assert!(
        Turbine::from_floris_yaml(&floating)
            .unwrap()
            .tilt_correction
            .is_some()
    );
    let (head, tilt) = floating.split_once("floating_tilt_table:").unwrap();
    let backwards = format!(
        "{head}floating_tilt_table:{}",
        tilt.replacen("    - 4.0\n", "    - 40.0\n", 1)
    );
    let e = Turbine::from_floris_yaml(&backwards).unwrap_err();
    assert!(
        e.to_string().contains("floating_tilt_table.wind_speed"),
        "{e}"
    );
    let e = Turbine::from_floris_yaml(&floating.replace("floating_tilt_table:", "other_table:"))
        .unwrap_err();
    assert!(e.to_string().contains("other_table"), "{e}");
    // Multi-dimensional: conditions required, keys must match, the data file must exist.
    let e = library::turbine("iea_15MW_multi_dim_cp_ct").unwrap_err();
    assert!(e.to_string().contains("multidim_conditions"), "{e}");
    let multi = library::BUILT_IN
        .iter()
        .find(|(n, _)| *n == "iea_15MW_multi_dim_cp_ct")
        .unwrap()
        .1;
    let e = Turbine::from_floris_yaml(&multi.replace("multi_dim_Tp_Hs.csv", "missing.csv"))
        .unwrap_err();
    assert!(matches!(e, FlorisError::Io { .. }), "{e}");
}

/// Set-points beside yaw: wrong length, NaN, negative, yawed and derated under `mixed`.
#[test]
fn setpoint_errors_name_the_setpoint() {
    use floris_core::solver::Setpoints;
    let mixed = Turbine::from_floris_yaml(
        &nrel_text().replace("operation_model: 'cosine-loss'", "operation_model: mixed"),
    )
    .unwrap();
    let farm = Farm::new(vec![0.0, 630.0], vec![0.0, 0.0], mixed).unwrap();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    ev.set_conditions(&FlowConditions::default()).unwrap();
    let mut r = FarmResult::default();
    let yaw = [10.0, 0.0];
    let mut check = |sp: &[f64], want: &str| {
        let e = ev
            .evaluate_setpoints(
                &Setpoints {
                    yaw_deg: &yaw,
                    power_setpoint_w: Some(sp),
                    ..Default::default()
                },
                &mut r,
            )
            .unwrap_err();
        assert!(e.to_string().contains(want), "{want}: {e}");
    };
    check(&[1e6], "power_setpoint_w");
    check(&[1e12, f64::NAN], "power_setpoint_w[1]");
    check(&[1e12, -1.0], "power_setpoint_w[1]");
    check(&[2e6, 1e12], "power_setpoint_w[0]");
    // Yawed with no set-point, derated unyawed: fine, and derating lowers the power.
    ev.evaluate_setpoints(
        &Setpoints {
            yaw_deg: &yaw,
            power_setpoint_w: Some(&[1e12, 2e5]),
            ..Default::default()
        },
        &mut r,
    )
    .unwrap();
    assert!(
        (r.turbines[1].power_w - 2e5).abs() < 1e-6,
        "{:?}",
        r.turbines[1]
    );
}

/// Heterogeneous inflow: rows must match the conditions, multipliers be finite.
#[test]
fn heterogeneous_inflow_errors_name_the_key() {
    let het = "flow_field:\n  heterogeneous_inflow_config:\n    speed_multipliers: [[1.0, 1.1, 1.2], [1.0, 1.1, 1.2]]\n    x: [0.0, 1000.0, 0.0]\n    y: [0.0, 0.0, 1000.0]\n";
    let e = from_floris_yaml(
        &floris_yaml(|t| t.replacen("flow_field:\n", het, 1)),
        Path::new("."),
    )
    .unwrap_err();
    assert!(e.to_string().contains("speed_multipliers"), "{e}");
    let het = het.replace("[[1.0, 1.1, 1.2], [1.0, 1.1, 1.2]]", "[[1.0, .nan, 1.2]]");
    let e = from_floris_yaml(
        &floris_yaml(|t| t.replacen("flow_field:\n", &het, 1)),
        Path::new("."),
    )
    .unwrap_err();
    assert!(e.to_string().contains("speed_multipliers[0][1]"), "{e}");
    let het = het
        .replace("[[1.0, .nan, 1.2]]", "[[1.0, 1.1, 1.2]]")
        .replace("    x:", "    xx:");
    let e = from_floris_yaml(
        &floris_yaml(|t| t.replacen("flow_field:\n", &het, 1)),
        Path::new("."),
    )
    .unwrap_err();
    assert!(e.to_string().contains("heterogeneous_inflow_config"), "{e}");
}

/// FLORIS's `emgauss.yaml` with one edit, read as a FLORIS input.
fn emgauss_err(edit: impl Fn(String) -> String) -> FlorisError {
    let text =
        std::fs::read_to_string(format!("{SHARED}/refs/floris/examples/inputs/emgauss.yaml"))
            .unwrap();
    let edited = edit(text.clone());
    assert_ne!(edited, text, "the edit did not apply");
    from_floris_yaml(&edited, Path::new(".")).unwrap_err()
}

#[test]
fn empirical_gauss_errors_name_the_key() {
    // One rate more than breakpoints, or the error names `breakpoints_D`.
    let e = emgauss_err(|t| {
        t.replace(
            "      breakpoints_D:\n      - 10",
            "      breakpoints_D:\n      - 10\n      - 12",
        )
    });
    assert!(
        matches!(&e, FlorisError::WrongLength { field, .. } if field.ends_with("empirical_gauss.breakpoints_D")),
        "{e}"
    );
    let e = emgauss_err(|t| t.replace("sigma_0_D: 0.28", "sigma_0_D: -0.28"));
    assert!(
        e.to_string().contains("sigma_0_D") && e.to_string().contains("-0.28"),
        "{e}"
    );
    let e = emgauss_err(|t| t.replace("smoothing_length_D: 2.0", "smoothing_length_D: .nan"));
    assert!(e.to_string().contains("smoothing_length_D"), "{e}");
    let e = emgauss_err(|t| t.replace("deflection_rate: 22", "deflection_rate: 0"));
    assert!(
        e.to_string().contains("empirical_gauss.deflection_rate"),
        "{e}"
    );
    let e = emgauss_err(|t| t.replace("mixing_gain_velocity: 2.0", "mixing_gain_velocty: 2.0"));
    assert!(
        matches!(&e, FlorisError::UnknownKey { path } if path == "wake.wake_velocity_parameters.empirical_gauss.mixing_gain_velocty"),
        "{e}"
    );
    let e = emgauss_err(|t| t.replace("atmospheric_ti_gain: 0.0", "atmospheric_ti_gain: .inf"));
    assert!(e.to_string().contains("atmospheric_ti_gain"), "{e}");
    let e = emgauss_err(|t| {
        t.replace(
            "      mixing_gain_velocity: 2.0\n",
            "      mixing_gain_velocity: 2.0\n      awc_mode: spiral\n",
        )
    });
    assert!(e.to_string().contains("awc_mode"), "{e}");
    // The family goes together (FLORIS fails with a TypeError otherwise), named by option.
    let e = emgauss_err(|t| {
        t.replace(
            "deflection_model: empirical_gauss",
            "deflection_model: gauss",
        )
    });
    assert!(
        matches!(&e, FlorisError::Unsupported { option, value, .. } if option.ends_with("deflection_model") && value == "gauss"),
        "{e}"
    );
    let e = emgauss_err(|t| {
        t.replace(
            "turbulence_model: wake_induced_mixing",
            "turbulence_model: crespo_hernandez",
        )
    });
    assert!(
        matches!(&e, FlorisError::Unsupported { option, .. } if option.ends_with("turbulence_model")),
        "{e}"
    );
    let e = emgauss_err(|t| t.replace("velocity_model: empirical_gauss", "velocity_model: gauss"));
    assert!(
        matches!(&e, FlorisError::Unsupported { option, .. } if option.ends_with("velocity_model")),
        "{e}"
    );
    // FLORIS's empirical_gauss_solver raises for secondary steering and transverse velocities.
    let e = emgauss_err(|t| {
        t.replace(
            "enable_secondary_steering: false",
            "enable_secondary_steering: true",
        )
    });
    assert!(
        matches!(&e, FlorisError::Unsupported { option, .. } if option == "wake.enable_secondary_steering"),
        "{e}"
    );
    let e = emgauss_err(|t| {
        t.replace(
            "enable_transverse_velocities: false",
            "enable_transverse_velocities: true",
        )
    });
    assert!(
        matches!(&e, FlorisError::Unsupported { option, .. } if option == "wake.enable_transverse_velocities"),
        "{e}"
    );
}

/// Active wake mixing acts on the empirical Gauss model only; wind veer is taken by it only.
#[test]
fn active_wake_mixing_and_veer_outside_empirical_gauss_are_refused_by_name() {
    let e = from_floris_yaml(
        &floris_yaml(|t| {
            t.replace(
                "enable_active_wake_mixing: false",
                "enable_active_wake_mixing: true",
            )
        }),
        Path::new("."),
    )
    .unwrap_err();
    assert!(
        matches!(&e, FlorisError::Unsupported { option, .. } if option == "wake.enable_active_wake_mixing"),
        "{e}"
    );
    let e = from_floris_yaml(
        &floris_yaml(|t| t.replace("wind_veer: 0.0", "wind_veer: 3.0")),
        Path::new("."),
    )
    .unwrap_err();
    assert!(
        matches!(&e, FlorisError::Unsupported { option, .. } if option == "flow_field.wind_veer"),
        "{e}"
    );
    // The same veer under empirical_gauss reads.
    let text =
        std::fs::read_to_string(format!("{SHARED}/refs/floris/examples/inputs/emgauss.yaml"))
            .unwrap();
    let case = from_floris_yaml(
        &text.replace("wind_veer: 0.0", "wind_veer: 3.0"),
        Path::new("."),
    );
    assert_eq!(case.unwrap().conditions[0].wind_veer_deg, 3.0);
}

/// The empirical Gauss family in a TOML case: its blocks under FLORIS's names and defaults,
/// bad keys and values named by path; the same farm as FLORIS's `emgauss.yaml` gives its powers.
#[test]
fn toml_empirical_gauss_case_reads_and_names_bad_keys() {
    let case = |model: &str| {
        format!(
            "[farm]\nturbine_type = \"nrel_5MW\"\nlayout_x_m = [0.0, 630.0, 1260.0]\n\
             layout_y_m = [0.0, 0.0, 0.0]\nyaw_deg = [20.0, 10.0, 0.0]\n\
             [model]\nvelocity_model = \"empirical_gauss\"\ndeflection_model = \"empirical_gauss\"\n\
             turbulence_model = \"wake_induced_mixing\"\nenable_yaw_added_recovery = true\n{model}"
        )
    };
    let toml = from_toml(&case(""), Path::new(".")).unwrap();
    let yaml_text =
        std::fs::read_to_string(format!("{SHARED}/refs/floris/examples/inputs/emgauss.yaml"))
            .unwrap();
    let yaml = from_floris_yaml(&yaml_text, Path::new(".")).unwrap();
    assert_eq!(toml.model, yaml.model);
    let power = |c: &floris_core::input::Case| {
        let mut ev = FarmEvaluator::new(&c.farm, &c.model).unwrap();
        ev.set_conditions(&c.conditions[0]).unwrap();
        let mut r = FarmResult::default();
        ev.evaluate(&[20.0, 10.0, 0.0], &mut r).unwrap();
        r.farm_power_w
    };
    assert_eq!(power(&toml), power(&yaml));
    let e = toml_err(&case("empirical_gauss_velocity = { sigma_0 = 0.3 }"));
    assert!(
        matches!(&e, FlorisError::UnknownKey { path } if path.contains("empirical_gauss_velocity") && path.contains("sigma_0")),
        "{e}"
    );
    let e = toml_err(&case(
        "empirical_gauss_velocity = { wake_expansion_rates = [0.02] }",
    ));
    assert!(e.to_string().contains("breakpoints_D"), "{e}");
    let e = toml_err(&case(
        "empirical_gauss_deflection = { deflection_rate = -3.0 }",
    ));
    assert!(e.to_string().contains("deflection_rate"), "{e}");
    let e = toml_err(&case("enable_secondary_steering = true"));
    assert!(e.to_string().contains("enable_secondary_steering"), "{e}");
    let e = toml_err(&case("").replace(
        "deflection_model = \"empirical_gauss\"",
        "deflection_model = \"jimenez\"",
    ));
    assert!(
        matches!(&e, FlorisError::Unsupported { option, value, .. } if option == "model.deflection_model" && value == "jimenez"),
        "{e}"
    );
}

/// FLORIS's `cc.yaml` or `turbopark.yaml` with one edit.
fn example_yaml(file: &str, from: &str, to: &str) -> Result<floris_core::input::Case, FlorisError> {
    let path = format!("{SHARED}/refs/floris/examples/inputs/{file}");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(from), "{file} has no `{from}`");
    from_floris_yaml(
        &text.replacen(from, to, 1),
        Path::new(&path).parent().unwrap(),
    )
}

#[test]
fn cc_and_turbopark_errors_name_the_key() {
    match example_yaml("cc.yaml", "a_s: 0.179367259", "a_s: .nan") {
        Err(FlorisError::InvalidValue { field, .. }) => {
            assert_eq!(field, "wake_velocity_parameters.cc.a_s")
        }
        other => panic!("{other:?}"),
    }
    match example_yaml(
        "cc.yaml",
        "alpha_mod: 1.0",
        "alpha_mod: 1.0\n      b_q: 1.0",
    ) {
        Err(FlorisError::UnknownKey { path }) => {
            assert_eq!(path, "wake.wake_velocity_parameters.cc.b_q")
        }
        other => panic!("{other:?}"),
    }
    match example_yaml(
        "turbopark.yaml",
        "sigma_max_rel: 4.0",
        "sigma_max_rel: .inf",
    ) {
        Err(FlorisError::InvalidValue { field, value, .. }) => {
            assert_eq!(field, "wake_velocity_parameters.turbopark.sigma_max_rel");
            assert_eq!(value, f64::INFINITY);
        }
        other => panic!("{other:?}"),
    }
    // FLORIS's turbopark_solver raises for every GCH term.
    for key in [
        "enable_secondary_steering",
        "enable_yaw_added_recovery",
        "enable_transverse_velocities",
    ] {
        match example_yaml(
            "turbopark.yaml",
            &format!("{key}: false"),
            &format!("{key}: true"),
        ) {
            Err(FlorisError::Unsupported { option, value, .. }) => {
                assert_eq!(
                    (option.as_str(), value.as_str()),
                    (&*format!("wake.{key}"), "true")
                )
            }
            other => panic!("{key}: {other:?}"),
        }
    }
    // TurbOPark's deficit is an integral over each rotor: no form to sample the flow with
    // (`cc` samples through its own flow solver, tests/cc_flow.rs).
    {
        let file = "turbopark.yaml";
        let case = example_yaml(file, "wind_veer: 0.0", "wind_veer: 0.0").unwrap();
        let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
        ev.set_conditions(&case.conditions[0]).unwrap();
        let mut out = [0.0];
        let speed = ev.sample_points(&[0.0; 3], &[[1000.0, 0.0, 90.0]], &mut out);
        let ti = ev.sample_ti_points(&[0.0; 3], &[[1000.0, 0.0, 90.0]], &mut out);
        for e in [speed.unwrap_err(), ti.unwrap_err()] {
            match e {
                FlorisError::Unsupported { option, value, .. } => {
                    assert_eq!(option, "wake.model_strings.velocity_model");
                    assert_eq!(value, file.trim_end_matches(".yaml"));
                }
                other => panic!("{file}: {other:?}"),
            }
        }
    }
}

/// TI sampling checks its points as speed sampling does: a NaN coordinate or a point below
/// ground is an error naming the point, a wrong output length one naming `out`.
#[test]
fn ti_sampling_refuses_bad_points() {
    let farm = Farm::new(vec![0.0, 1000.0], vec![0.0, 0.0], dtu()).unwrap();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::gch()).unwrap();
    ev.set_conditions(&FlowConditions::default()).unwrap();
    let mut out = [0.0; 2];
    let field_of = |r: floris_core::Result<()>| match r.unwrap_err() {
        FlorisError::InvalidValue { field, .. } | FlorisError::WrongLength { field, .. } => field,
        other => panic!("{other:?}"),
    };
    let good = [600.0, 0.0, 119.0];
    let nan = [600.0, f64::NAN, 119.0];
    let below = [600.0, 0.0, -1.0];
    assert_eq!(
        field_of(ev.sample_ti_points(&[0.0; 2], &[good, nan], &mut out)),
        "points[1].y"
    );
    assert_eq!(
        field_of(ev.sample_ti_points(&[0.0; 2], &[below, good], &mut out)),
        "points[0].z"
    );
    assert_eq!(
        field_of(ev.sample_ti_points(&[0.0; 2], &[good], &mut out)),
        "out"
    );
    ev.sample_ti_points(&[0.0; 2], &[good, good], &mut out)
        .unwrap();
    // Behind the first rotor, within its wake: above the ambient TI.
    assert!(out[0] > FlowConditions::default().turbulence_intensity);
}

/// Under `none` deflection FLORIS's turbopark solver refuses yaw on every rotor but the last in
/// the downstream order (it asks the deflection model about upstream sources only); the other
/// solvers refuse it on any rotor.
#[test]
fn turbopark_with_no_deflection_refuses_yaw_except_on_the_last_rotor() {
    let case = example_yaml(
        "turbopark.yaml",
        "deflection_model: gauss",
        "deflection_model: none",
    )
    .unwrap();
    let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
    ev.set_conditions(&case.conditions[0]).unwrap(); // 270°: turbine 2 is the last
    let mut out = FarmResult::default();
    ev.evaluate(&[0.0, 0.0, 15.0], &mut out).unwrap();
    let e = ev.evaluate(&[0.0, 15.0, 0.0], &mut out).unwrap_err();
    assert!(e.to_string().contains("yaw_deg[1]"), "{e}");
    let mut gauss = case.model;
    gauss.wake.velocity = floris_core::wake::velocity::VelocityModel::default();
    let mut ev = FarmEvaluator::new(&case.farm, &gauss).unwrap();
    ev.set_conditions(&case.conditions[0]).unwrap();
    let e = ev.evaluate(&[0.0, 0.0, 15.0], &mut out).unwrap_err();
    assert!(e.to_string().contains("yaw_deg[2]"), "{e}");
}

/// FLORIS's flow grids as an input file's solver type give no turbine results: refused by
/// name, pointing at the flow-sampling calls; an unknown type is refused too.
#[test]
fn flow_grids_as_solver_type_are_refused_by_name() {
    for grid in [
        "flow_field_grid",
        "flow_field_planar_grid",
        "points_grid",
        "no_such_grid",
    ] {
        let e =
            example_yaml("gch.yaml", "type: turbine_grid", &format!("type: {grid}")).unwrap_err();
        match e {
            FlorisError::Unsupported {
                option,
                value,
                hint,
            } => {
                assert_eq!(option, "solver.type");
                assert_eq!(value, grid);
                assert!(
                    hint.contains("turbine_grid")
                        && (grid == "no_such_grid") != hint.contains("flow"),
                    "{grid}: {hint}"
                );
            }
            other => panic!("{grid}: {other:?}"),
        }
    }
}

/// `flow_plane`'s bad input names the field and the value; the good plane runs.
#[test]
fn flow_plane_bad_input_names_the_field() {
    use floris_core::PlaneNormal;
    let case = example_yaml("gch.yaml", "wind_veer: 0.0", "wind_veer: 0.0").unwrap();
    let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
    ev.set_conditions(&case.conditions[0]).unwrap();
    let yaw = [20.0, 0.0, 0.0];
    // normal, coordinate, resolution, bounds, the field the error must name
    type Bad = (
        PlaneNormal,
        f64,
        (usize, usize),
        floris_core::PlaneBounds,
        &'static str,
    );
    let bad: [Bad; 6] = [
        (PlaneNormal::Y, f64::NAN, (5, 5), (None, None), "y"),
        (PlaneNormal::X, f64::INFINITY, (5, 5), (None, None), "x"),
        (PlaneNormal::Z, -1.0, (5, 5), (None, None), "height"),
        (PlaneNormal::X, 500.0, (1, 5), (None, None), "x1_resolution"),
        (
            PlaneNormal::Y,
            0.0,
            (5, 5),
            (None, Some((100.0, -5.0))),
            "x2_bounds",
        ),
        (
            PlaneNormal::Z,
            90.0,
            (5, 5),
            (Some((f64::NAN, 1.0)), None),
            "x1_bounds",
        ),
    ];
    for (normal, at, res, bounds, field) in bad {
        match ev.flow_plane(&yaw, normal, at, res, bounds) {
            Err(FlorisError::InvalidValue { field: f, .. }) => {
                assert_eq!(f, field, "{normal:?} {at}")
            }
            other => panic!("{normal:?} {at} {res:?} {bounds:?}: {other:?}"),
        }
    }
    let p = ev
        .flow_plane(&yaw, PlaneNormal::X, 800.0, (6, 4), (None, None))
        .unwrap();
    assert_eq!((p.x1_m.len(), p.x2_m.len(), p.u_mps.len()), (6, 4, 24));
    assert!(p.u_mps.iter().all(|u| u.is_finite()) && p.v_mps.iter().any(|&v| v != 0.0));
}

/// An explicit solve order must be a permutation of the turbines by ascending x′ (ties in any
/// order); each error names the entry and the turbine there, and leaves the evaluator as it was.
#[test]
fn bad_solve_orders_name_the_entry() {
    // A 2 x 2 grid (Farm::grid: x = row, y = column) at 270 deg: turbines 0, 1 abreast in
    // front, 2, 3 behind.
    let farm = Farm::grid(2, 2, 7.0, 5.0, dtu()).unwrap();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    let cond = FlowConditions::default();
    ev.set_conditions_in_order(&cond, Some(&[1, 0, 3, 2]))
        .unwrap();
    let mut before = FarmResult::default();
    ev.evaluate(&[10.0, 10.0, 0.0, 0.0], &mut before).unwrap();
    for (order, field, value) in [
        (&[0usize, 1, 2][..], "solve_order", f64::NAN),
        (&[0, 1, 2, 4][..], "solve_order[3]", 4.0),
        (&[0, 1, 2, 1][..], "solve_order[3]", 1.0),
        (&[0, 2, 1, 3][..], "solve_order[2]", 1.0),
    ] {
        match ev.set_conditions_in_order(&cond, Some(order)).unwrap_err() {
            FlorisError::WrongLength {
                field: f,
                expected: 4,
                got: 3,
            } => assert_eq!(f, field),
            FlorisError::InvalidValue {
                field: f, value: v, ..
            } => {
                assert_eq!(f, field);
                assert_eq!(v, value);
            }
            e => panic!("{order:?}: {e}"),
        }
        let mut after = FarmResult::default();
        ev.evaluate(&[10.0, 10.0, 0.0, 0.0], &mut after).unwrap();
        assert_eq!(after, before, "{order:?}");
    }
    // A case's orders: one per condition (or one for all), each checked as it is set.
    let case = |orders: &str| {
        from_toml(
            &format!(
                "[farm]\ngrid = {{ rows = 2, columns = 2, spacing_x_d = 7.0, spacing_y_d = 5.0 }}\n\
                 [flow]\nwind_direction_deg = [270.0, 90.0]\nsolve_order = {orders}\n"
            ),
            Path::new("."),
        )
    };
    match case("[[0, 1, 2, 3], [0, 1, 2, 3], [0, 1, 2, 3]]").unwrap_err() {
        FlorisError::WrongLength { field, .. } => assert_eq!(field, "flow.solve_order"),
        e => panic!("{e}"),
    }
    // At 90 deg turbines 2, 3 are in front: the order of 270 deg is wrong there.
    let c = case("[0, 1, 2, 3]").unwrap();
    let mut ev = FarmEvaluator::new(&c.farm, &c.model).unwrap();
    c.set_condition(&mut ev, 0).unwrap();
    match c.set_condition(&mut ev, 1).unwrap_err() {
        FlorisError::InvalidValue { field, value, .. } => {
            assert_eq!(field, "flow.solve_order[2] (condition 1)");
            assert_eq!(value, 2.0);
        }
        e => panic!("{e}"),
    }
}

/// Serial-Refine's explicit visiting order must be a permutation of the turbines.
#[test]
fn bad_visiting_orders_name_the_entry() {
    use floris_core::optimize::{SerialRefine, serial_refine_in_order};
    let farm = Farm::grid(1, 3, 7.0, 5.0, dtu()).unwrap();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    ev.set_conditions(&FlowConditions::default()).unwrap();
    let sr = SerialRefine::default();
    for (order, field) in [
        (&[0usize, 1][..], "visiting_order"),
        (&[0, 1, 3][..], "visiting_order[2]"),
        (&[0, 0, 1][..], "visiting_order[1]"),
    ] {
        let e = serial_refine_in_order(&mut ev, &sr, Some(order)).unwrap_err();
        match e {
            FlorisError::WrongLength { field: f, .. }
            | FlorisError::InvalidValue { field: f, .. } => {
                assert_eq!(f, field, "{order:?}")
            }
            e => panic!("{order:?}: {e}"),
        }
    }
    // Any permutation is a valid visiting order (upstream first is FLORIS's, not a requirement).
    serial_refine_in_order(&mut ev, &sr, Some(&[2, 1, 0])).unwrap();
}
