//! Branch-consistent yaw tables (`floris_core::table::build_table_with`): every node within the
//! tolerance of its best, no branch flip between neighbouring nodes where a set-point on the
//! same branch was within the tolerance, the table's powers those of its set-points, and the
//! rows tied where a brute force runs at an abreast node.

use floris_core::optimize::branch::{is_sign_flip, sign_flips};
use floris_core::optimize::{BruteForce, Method, SerialRefine, YawBounds, serial_refine};
use floris_core::table::{
    AbreastBruteForce, NodeMethod, TableAxes, TableBuild, TableOptions, build_table,
    build_table_with,
};
use floris_core::{Farm, FarmEvaluator, FarmModel, FlowConditions, library};
use proptest::prelude::*;

const D: f64 = 178.3;

fn paper_farm() -> Farm {
    Farm::grid(3, 3, 7.0, 5.0, library::turbine("dtu_10MW").unwrap()).unwrap()
}

fn serial_refine_method(bound_deg: f64) -> Method {
    Method::SerialRefine(SerialRefine {
        bounds_deg: YawBounds::Uniform([-bound_deg, bound_deg]),
        ..SerialRefine::default()
    })
}

fn axes(directions: Vec<f64>, speed: f64, ti: f64) -> TableAxes {
    TableAxes {
        wind_directions_deg: directions,
        wind_speeds_mps: vec![speed],
        turbulence_intensities: vec![ti],
    }
}

/// Checks the table's contract against its build report; returns the number of branch flips
/// between neighbouring nodes (`pairs`: which node follows which).
fn check_build(
    farm: &Farm,
    base: &FlowConditions,
    method: &Method,
    built: &TableBuild,
    tolerance_pct: f64,
    pairs: &[(usize, usize)],
) -> usize {
    let t = &built.table;
    let floor = |best: f64| best - best.abs() * tolerance_pct / 100.0;
    let mut ev = FarmEvaluator::new(farm, &FarmModel::default()).unwrap();
    for (d, &wd) in t.wind_directions_deg.iter().enumerate() {
        let report = built.node(d, 0, 0);
        let yaw = &t.yaw_deg[d][0][0];
        assert_eq!(yaw, &report.chosen().yaw_deg);
        assert_eq!(
            t.node_method.as_ref().unwrap()[d][0][0],
            report.chosen().method
        );
        ev.set_conditions(&FlowConditions {
            wind_direction_deg: wd,
            wind_speed_mps: t.wind_speeds_mps[0],
            turbulence_intensity: t.turbulence_intensities[0],
            ..*base
        })
        .unwrap();
        // The table holds the power of its set-points, and every candidate's power is its own.
        assert_eq!(t.farm_power_w[d][0][0], ev.farm_power_w(yaw).unwrap());
        for c in &report.candidates {
            assert_eq!(c.objective_w, ev.farm_power_w(&c.yaw_deg).unwrap());
        }
        // Within the tolerance of the node's best, and so of FLORIS's Serial-Refine there.
        assert!(t.farm_power_w[d][0][0] >= floor(report.best_w()));
        if let Method::SerialRefine(s) = method {
            let plain = serial_refine(&mut ev, s).unwrap();
            assert!(
                t.farm_power_w[d][0][0] >= floor(plain.farm_power_w),
                "{wd}: {} below {}",
                t.farm_power_w[d][0][0],
                plain.farm_power_w
            );
        }
    }
    let mut flips = 0;
    for &(before, after) in pairs {
        let previous = &t.yaw_deg[before][0][0];
        let report = built.node(after, 0, 0);
        let chosen = &report.chosen().yaw_deg;
        if sign_flips(previous, chosen) > 0 {
            flips += 1;
            // A flip only where no candidate within the tolerance stays on the branch.
            let best = report.best_w();
            for c in &report.candidates {
                assert!(
                    c.objective_w < floor(best) || sign_flips(previous, &c.yaw_deg) > 0,
                    "node {after}: flips {previous:?} -> {chosen:?} although {:?} ({:?}) \
                     is within the tolerance",
                    c.yaw_deg,
                    c.method
                );
            }
        }
        for (k, (&a, &b)) in previous.iter().zip(chosen).enumerate() {
            // The property as the issue states it, per turbine.
            if a * b < 0.0 && !(a.abs() <= 5.0 && b.abs() <= 5.0) {
                assert!(is_sign_flip(a, b), "turbine {k}: {a} -> {b}");
            }
        }
    }
    flips
}

fn consecutive(n: usize) -> Vec<(usize, usize)> {
    (1..n).map(|i| (i - 1, i)).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn nodes_stay_within_tolerance_and_flip_branch_only_when_they_must(
        points in prop::collection::vec((0.0f64..14.0, -1.5f64..1.5), 2..5),
        centre_deg in 255.0f64..285.0,
        step_deg in prop::sample::select(vec![0.5, 1.0, 2.0, 3.0]),
        nodes in 3usize..8,
        speed in 6.0f64..11.0,
        ti in 0.05f64..0.11,
        tolerance_pct in prop::sample::select(vec![0.0, 0.05, 0.1, 0.5]),
        bound_deg in prop::sample::select(vec![25.0, 40.0]),
    ) {
        let (xs, ys): (Vec<f64>, Vec<f64>) = points.iter().map(|&(x, y)| (x * D, y * D)).unzip();
        let farm = Farm::new(xs, ys, library::turbine("dtu_10MW").unwrap());
        prop_assume!(farm.is_ok());
        let farm = farm.unwrap();
        let directions: Vec<f64> = (0..nodes)
            .map(|i| centre_deg + (i as f64 - nodes as f64 / 2.0) * step_deg)
            .collect();
        let base = FlowConditions::default();
        let method = serial_refine_method(bound_deg);
        let options = TableOptions {
            continuity_tolerance_pct: Some(tolerance_pct),
            ..TableOptions::default()
        };
        let built = build_table_with(
            &farm, &FarmModel::default(), &base, &axes(directions, speed, ti), &method, &options,
            &|_, _| {},
        ).unwrap();
        check_build(&farm, &base, &method, &built, tolerance_pct, &consecutive(nodes));
    }
}

#[test]
fn the_paper_table_keeps_its_branch_through_270() {
    let farm = paper_farm();
    let base = FlowConditions::default();
    let directions: Vec<f64> = (0..21).map(|i| 260.0 + i as f64).collect();
    let method = serial_refine_method(40.0);
    let per_node = build_table(
        &farm,
        &FarmModel::default(),
        &base,
        &axes(directions.clone(), 8.0, 0.06),
        &method,
        &|_, _| {},
    )
    .unwrap();
    let built = build_table_with(
        &farm,
        &FarmModel::default(),
        &base,
        &axes(directions.clone(), 8.0, 0.06),
        &method,
        &TableOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    let flips = check_build(&farm, &base, &method, &built, 0.1, &consecutive(21));
    let flips_per_node = (1..21)
        .filter(|&i| sign_flips(&per_node.yaw_deg[i - 1][0][0], &per_node.yaw_deg[i][0][0]) > 0)
        .count();
    for (d, wd) in directions.iter().enumerate() {
        eprintln!(
            "{wd}: per node {:?} {:.6e}, consistent {:?} {:.6e} {:?}",
            &per_node.yaw_deg[d][0][0][..6],
            per_node.farm_power_w[d][0][0],
            &built.table.yaw_deg[d][0][0][..6],
            built.table.farm_power_w[d][0][0],
            built.table.node_method.as_ref().unwrap()[d][0][0]
        );
    }
    eprintln!("branch flips over 260..280 deg: per node {flips_per_node}, consistent {flips}");
    // The mirror branches are exactly tied at 270° and more than 0.1 % apart 1° off it, so
    // the one flip both tables must make is between 270° and 271° (the sweep holds 270°'s
    // branch as long as it can); no other.
    assert_eq!(flips, 1);
    assert!(
        sign_flips(
            &built.table.yaw_deg[10][0][0],
            &built.table.yaw_deg[11][0][0]
        ) > 0
    );
    // The extra starts find steering gains Serial-Refine from zero misses (it keeps 0° at
    // 260–262° and 278–280°): never below it by more than the tolerance (check_build), and
    // above it in total.
    let total =
        |t: &floris_core::table::YawTable| -> f64 { t.farm_power_w.iter().map(|d| d[0][0]).sum() };
    assert!(total(&built.table) > total(&per_node));
}

#[test]
fn an_abreast_node_is_brute_forced_with_tied_rows() {
    let farm = paper_farm();
    let base = FlowConditions::default();
    let method = serial_refine_method(40.0);
    let options = TableOptions {
        abreast: Some(AbreastBruteForce::default()),
        ..TableOptions::default()
    };
    let directions = vec![268.0, 269.0, 270.0, 271.0];
    let built = build_table_with(
        &farm,
        &FarmModel::default(),
        &base,
        &axes(directions, 8.0, 0.06),
        &method,
        &options,
        &|_, _| {},
    )
    .unwrap();
    check_build(&farm, &base, &method, &built, 0.1, &consecutive(4));
    let methods = built.table.node_method.as_ref().unwrap();
    // Only 270° has its rows abreast (within 1 m); the others are Serial-Refine's.
    for (d, m) in methods.iter().enumerate() {
        let brute = matches!(
            m[0][0],
            NodeMethod::BruteForce | NodeMethod::BruteForceNearest
        );
        assert_eq!(brute, d == 2, "node {d}: {:?}", m[0][0]);
    }
    let yaw = &built.table.yaw_deg[2][0][0];
    for row in yaw.chunks(3) {
        assert!(row.iter().all(|&y| y == row[0]), "rows tied: {yaw:?}");
    }
    // The brute force on its own finds the tied-row optimum the node is within 0.1 % of.
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    ev.set_conditions(&base).unwrap();
    let tied = floris_core::optimize::brute_force(
        &mut ev,
        &BruteForce {
            tie_rows: true,
            ..BruteForce::default()
        },
    )
    .unwrap();
    assert!(built.table.farm_power_w[2][0][0] >= tied.farm_power_w * (1.0 - 1e-3));
    eprintln!(
        "270 deg: tied-row optimum {:?}, table {yaw:?}",
        tied.yaw_deg
    );
}

#[test]
fn a_full_circle_is_consistent_across_north() {
    // Two turbines 6 D apart along x and two along y: each direction sector has its own
    // aligned pair and its own mirror branches.
    let farm = Farm::new(
        vec![0.0, 6.0 * D, 0.0, 6.0 * D],
        vec![0.0, 0.0, 6.0 * D, 6.0 * D],
        library::turbine("dtu_10MW").unwrap(),
    )
    .unwrap();
    let base = FlowConditions::default();
    let method = serial_refine_method(25.0);
    let directions: Vec<f64> = (0..36).map(|i| i as f64 * 10.0).collect();
    let built = build_table_with(
        &farm,
        &FarmModel::default(),
        &base,
        &axes(directions, 8.0, 0.06),
        &method,
        &TableOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    let mut pairs = consecutive(36);
    pairs.push((35, 0));
    check_build(&farm, &base, &method, &built, 0.1, &pairs);
}

#[test]
fn bad_options_are_typed_errors() {
    let farm = paper_farm();
    let base = FlowConditions::default();
    for (bad, field) in [
        (
            TableOptions {
                continuity_tolerance_pct: Some(-0.1),
                ..TableOptions::default()
            },
            "continuity_tolerance_pct",
        ),
        (
            TableOptions {
                direction_std_deg: f64::NAN,
                ..TableOptions::default()
            },
            "direction_std_deg",
        ),
    ] {
        let r = build_table_with(
            &farm,
            &FarmModel::default(),
            &base,
            &axes(vec![270.0], 8.0, 0.06),
            &serial_refine_method(40.0),
            &bad,
            &|_, _| panic!("no work before validation"),
        );
        assert!(
            matches!(&r, Err(floris_core::FlorisError::InvalidValue { field: f, .. }) if f == field),
            "{r:?}"
        );
    }
}
