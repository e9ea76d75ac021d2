//! The paper's 3×3 case (Raach et al.): brute force over −40…40° with tied rows must find
//! FLORIS 4.7's optimum, checked against numbers FLORIS itself computed
//! (`scripts/floris_optimize_refs.py` → `tests/data/optimize_refs.json`).

use floris_core::optimize::{BruteForce, YawBounds, brute_force, detect_rows};
use floris_core::{Farm, FarmEvaluator, FarmModel, FlowConditions, library};

const REFS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/optimize_refs.json");

/// 3 rows × 3 columns, 7 D downwind × 5 D lateral, DTU 10 MW; turbine k = row·3 + column.
fn paper_evaluator() -> FarmEvaluator {
    paper_evaluator_with(&FarmModel::default())
}

fn paper_evaluator_with(model: &FarmModel) -> FarmEvaluator {
    let turbine = library::turbine("dtu_10MW").unwrap();
    let d = turbine.rotor_diameter_m;
    let (mut xs, mut ys) = (vec![], vec![]);
    for row in 0..3 {
        for col in 0..3 {
            xs.push(row as f64 * 7.0 * d);
            ys.push(col as f64 * 5.0 * d);
        }
    }
    let farm = Farm::new(xs, ys, turbine).unwrap();
    let mut ev = FarmEvaluator::new(&farm, model).unwrap();
    ev.set_conditions(&FlowConditions::default()).unwrap();
    ev
}

fn refs() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(REFS).unwrap()).unwrap()
}

#[test]
fn rows_of_the_paper_farm_are_found() {
    let ev = paper_evaluator();
    assert_eq!(
        detect_rows(&ev, 1.0),
        vec![vec![0, 1, 2], vec![3, 4, 5], vec![6, 7, 8]]
    );
}

fn check(opt: &floris_core::optimize::Optimum, want: &serde_json::Value, baseline_w: f64) {
    let rows: Vec<f64> = want["row_yaw_deg"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (k, y) in opt.yaw_deg.iter().enumerate() {
        // Grid values are lo + i·step in both codes; 1e-9 absorbs the decimal printing.
        assert!(
            (y - rows[k / 3]).abs() < 1e-9,
            "turbine {k}: {y} vs FLORIS {}",
            rows[k / 3]
        );
    }
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(rel(opt.baseline_farm_power_w, baseline_w) < 1e-9);
    let p = want["farm_power_w"].as_f64().unwrap();
    assert!(
        rel(opt.farm_power_w, p) < 1e-9,
        "{} vs FLORIS {p}",
        opt.farm_power_w
    );
    assert!((opt.gain_pct - want["gain_pct"].as_f64().unwrap()).abs() < 1e-6);
    for (k, (c, w)) in opt
        .wake_centre_m
        .iter()
        .zip(want["wake_centre_3d_m"].as_array().unwrap())
        .enumerate()
    {
        let w = w.as_f64().unwrap();
        assert!(
            (c - w).abs() < 1e-9,
            "turbine {k}: wake centre {c} vs FLORIS {w}"
        );
    }
}

/// 81³ tied-row combinations on the 1° grid, then 21³ on the 0.1° grid: FLORIS's optimum,
/// (27°, 24°, 0°, +8.98 %) and (26.6°, 24.0°, 0°, +8.99 %), and its wake centres (≈ −34 m).
#[test]
fn paper_case_tied_rows_matches_floris() {
    let doc = refs();
    let paper = &doc["paper"];
    let baseline_w = paper["baseline_farm_power_w"].as_f64().unwrap();
    let mut ev = paper_evaluator();
    let full = BruteForce {
        tie_rows: true,
        bounds_deg: YawBounds::Uniform([-40.0, 40.0]),
        step_deg: 1.0,
        separate_terminal_groups: false,
        ..BruteForce::default()
    };
    // Every combination solved (each restarted from the saved state before its first changed
    // row, see `FarmEvaluator::farm_power_w_reusing_prefix`).
    let all = brute_force(&mut ev, &full).unwrap();
    assert_eq!(all.evaluations, 81 * 81 * 81);
    check(&all, &paper["step_1deg"], baseline_w);
    // The paper's headline numbers, to the digits it and the issue print.
    assert_eq!(format!("{:.2}", all.gain_pct), "8.98");

    // The back row wakes nobody: optimised from its operating points, 81² solves suffice.
    let coarse = BruteForce {
        separate_terminal_groups: true,
        ..full
    };
    let opt = brute_force(&mut ev, &coarse).unwrap();
    assert_eq!(opt.evaluations, 81 * 81);
    check(&opt, &paper["step_1deg"], baseline_w);
    // Exactly the optimum of the full enumeration, the same bits.
    assert_eq!(opt.yaw_deg, all.yaw_deg);
    assert_eq!(opt.farm_power_w.to_bits(), all.farm_power_w.to_bits());

    let fine = BruteForce {
        refine_step_deg: Some(0.1),
        ..coarse
    };
    let opt = brute_force(&mut ev, &fine).unwrap();
    check(&opt, &paper["refine_0p1deg"], baseline_w);
    assert_eq!(format!("{:.2}", opt.gain_pct), "8.99");
    // FLORIS 4.7's deflection (Ct·cos γ) puts the front rows' wakes near −34 m, not the
    // paper's −43.2 / −44.4 m (see docs/validation.md).
    assert!(
        opt.wake_centre_m[..6]
            .iter()
            .all(|c| (-36.0..-33.0).contains(c))
    );
}

/// The same search under FLORIS's default GCH terms: FLORIS's optimum (27°, 21°, 0°) and its
/// gain (+17.03 %, against +8.98 % for the classic model), every combination solved and with
/// the back row separated (exact under GCH too: the back row's vortices reach only rotors
/// abreast of it, which wake nobody either).
#[test]
fn paper_case_tied_rows_gch_matches_floris() {
    let doc = refs();
    let paper = &doc["paper_gch"];
    let want = &paper["step_1deg"];
    let baseline_w = paper["baseline_farm_power_w"].as_f64().unwrap();
    let mut ev = paper_evaluator_with(&FarmModel::gch());
    let full = BruteForce {
        tie_rows: true,
        bounds_deg: YawBounds::Uniform([-40.0, 40.0]),
        step_deg: 1.0,
        separate_terminal_groups: false,
        ..BruteForce::default()
    };
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    let rows: Vec<f64> = want["row_yaw_deg"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let all = brute_force(&mut ev, &full).unwrap();
    let separated = brute_force(
        &mut ev,
        &BruteForce {
            separate_terminal_groups: true,
            ..full
        },
    )
    .unwrap();
    assert_eq!(separated.evaluations, 81 * 81);
    assert_eq!(separated.yaw_deg, all.yaw_deg);
    assert_eq!(separated.farm_power_w.to_bits(), all.farm_power_w.to_bits());
    for opt in [&all, &separated] {
        for (k, y) in opt.yaw_deg.iter().enumerate() {
            assert!(
                (y - rows[k / 3]).abs() < 1e-9,
                "turbine {k}: {y} vs FLORIS {}",
                rows[k / 3]
            );
        }
        assert!(rel(opt.baseline_farm_power_w, baseline_w) < 1e-9);
        let p = want["farm_power_w"].as_f64().unwrap();
        assert!(
            rel(opt.farm_power_w, p) < 1e-9,
            "{} vs FLORIS {p}",
            opt.farm_power_w
        );
        assert!((opt.gain_pct - want["gain_pct"].as_f64().unwrap()).abs() < 1e-6);
    }
    assert_eq!(format!("{:.2}", all.gain_pct), "17.03");
}
