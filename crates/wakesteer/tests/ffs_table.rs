//! The study's scheduled feedforward (FFS, issue 24 item 3): its table is floris-core's
//! continuous and robust one (`[feedforward] direction_std_deg`, `continuity_tolerance_pct`),
//! Serial-Refine refined to FF's 1° step, and the controller holds the table's branch
//! (`[controller] branch_hysteresis_deg`); bad keys are refused by name.

use wakesteer::config::StudyConfig;
use wakesteer::controller::{Case, Host, Inputs, controller_config};
use wakesteer::feedforward;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");

/// Over 268…272° the table records the study's σ (the measured default, > 0) and tolerance;
/// at 270° its yaws are within 1° of the 1° brute force's on either branch (FLORIS's two
/// Serial-Refine passes end on a 5° grid: 25/25/0° where the brute force finds 27/24/0°); and
/// the FFS controller holds the branch with the study's `branch_hysteresis_deg`.
#[test]
fn the_ffs_table_is_robust_branch_consistent_and_refined_to_ffs_step() {
    let mut study = StudyConfig::from_path(STUDY).unwrap();
    study.feedforward.table_directions_deg = [268.0, 272.0, 1.0];
    let sigma = study.feedforward.direction_std_deg;
    assert!(sigma > 0.0, "the study's default is the measured scatter");
    let table = feedforward::table(&study, &|_, _| {}).unwrap();
    assert_eq!(table.direction_std_deg, sigma);
    assert_eq!(
        table.continuity_tolerance_pct,
        Some(study.feedforward.continuity_tolerance_pct)
    );
    let node = &table.yaw_deg[2][0][0];
    let optimum = feedforward::optimum(&study).unwrap();
    println!("270°: table {node:?}, brute force {:?}", optimum.yaw_deg);
    // |yaw| of the steered rows within 1° of the brute force's (either branch).
    for (k, (a, b)) in node.iter().zip(&optimum.yaw_deg).enumerate() {
        assert!(
            (a.abs() - b.abs()).abs() <= 1.0 + 1e-9,
            "T{}: {a} vs {b}",
            k + 1
        );
    }
    let c = controller_config(
        &study,
        Case::Ffs,
        Host::Simulator,
        Inputs {
            table: Some(&feedforward::controller_table(&table).unwrap()),
            ..Inputs::default()
        },
    )
    .unwrap();
    assert_eq!(
        c.conditions.branch_hysteresis_deg,
        study.controller.branch_hysteresis_deg
    );
    assert_eq!(c.conditions.branch_hysteresis_deg, Some(1.0));
}

/// σ < 0 or NaN, a negative tolerance or branch hysteresis, a bad oracle range: one error
/// naming the key and the value.
#[test]
fn bad_table_keys_are_refused_by_name() {
    let grid = "[farm]\ngrid = { rows = 1, columns = 2, spacing_x_d = 5.0, spacing_y_d = 5.0 }\n";
    for (section, key, value) in [
        ("feedforward", "direction_std_deg", "-0.5"),
        ("feedforward", "direction_std_deg", "nan"),
        ("feedforward", "continuity_tolerance_pct", "-1.0"),
        ("controller", "branch_hysteresis_deg", "-1.0"),
        ("controller", "branch_hysteresis_deg", "nan"),
        (
            "feedforward",
            "oracle_directions_deg",
            "[290.0, 250.0, 0.25]",
        ),
        (
            "feedforward",
            "oracle_directions_deg",
            "[250.0, 290.0, 0.0]",
        ),
    ] {
        let text = format!("{grid}[{section}]\n{key} = {value}\n");
        let e = StudyConfig::from_toml_str(&text, std::path::Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("{section}.{key}")),
            "{key} = {value}: {e}"
        );
        let shown = match value {
            "[290.0, 250.0, 0.25]" => "250",
            "[250.0, 290.0, 0.0]" => "0",
            v => v.trim_end_matches(".0"),
        };
        assert!(e.to_lowercase().contains(shown), "{key} = {value}: {e}");
    }
}
