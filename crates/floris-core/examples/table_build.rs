//! Builds yaw tables per node (FLORIS's way: `build_table`) and branch-consistent
//! (`build_table_with`), prints the set-points at one direction and the build times.
//!
//! `cargo run -p floris-core --release --example table_build -- 3x3 [step_deg]`: the study's
//! table (configs/3x3.toml's case: 3×3 DTU 10 MW, 7 D × 5 D, 8 m/s, TI 6 %; 255…285°, default
//! 1° steps; Serial-Refine ±40°, Ny [5, 4]) per node, branch-consistent (0.1 %), the same with
//! the tied-row brute force at 270° (1°, ±40°), and that with tolerance 0; rows at 270°.
//!
//! `cargo run -p floris-core --release --example table_build -- 100 [directions] [sigma]`: a
//! 10×10 farm (100 turbines, same spacing), `directions` nodes 1° apart from 265° (default 11),
//! Serial-Refine ±25°, Ny [5, 4] (the bench's), per node and branch-consistent, optionally
//! robust (σ deg).

use std::time::Instant;

use floris_core::optimize::{Method, SerialRefine, YawBounds};
use floris_core::table::{
    AbreastBruteForce, NodeMethod, TableAxes, TableBuild, TableOptions, YawTable, build_table,
    build_table_with,
};
use floris_core::{Farm, FarmModel, FlowConditions};

#[path = "../benches/common/mod.rs"]
mod common;
use common::grid as farm;

/// Builds the table at 8 m/s, TI 6 %, with the wall time it took.
fn timed(
    farm: &Farm,
    directions: &[f64],
    method: &Method,
    options: &TableOptions,
) -> (TableBuild, f64) {
    let start = Instant::now();
    let built = build_table_with(
        farm,
        &FarmModel::default(),
        &FlowConditions::default(),
        &axes(directions.to_vec()),
        method,
        options,
        &|_, _| {},
    )
    .unwrap();
    (built, start.elapsed().as_secs_f64())
}

fn axes(directions_deg: Vec<f64>) -> TableAxes {
    TableAxes {
        wind_directions_deg: directions_deg,
        wind_speeds_mps: vec![8.0],
        turbulence_intensities: vec![0.06],
    }
}

fn method(bound_deg: f64) -> Method {
    Method::SerialRefine(SerialRefine {
        bounds_deg: YawBounds::Uniform([-bound_deg, bound_deg]),
        ..SerialRefine::default()
    })
}

/// Directions between neighbouring nodes across which the set-points change branch.
fn switches(t: &YawTable) -> Vec<f64> {
    (1..t.wind_directions_deg.len())
        .filter(|&i| {
            floris_core::optimize::branch::sign_flips(&t.yaw_deg[i - 1][0][0], &t.yaw_deg[i][0][0])
                > 0
        })
        .map(|i| 0.5 * (t.wind_directions_deg[i - 1] + t.wind_directions_deg[i]))
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str).unwrap_or("3x3") {
        "3x3" => {
            let step: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1.0);
            let n = (30.0 / step).round() as usize + 1;
            let directions: Vec<f64> = (0..n).map(|i| 255.0 + i as f64 * step).collect();
            let at_270 = directions.iter().position(|&d| d == 270.0).unwrap();
            let farm = farm(3, 3);
            let base = FlowConditions::default();
            let m = method(40.0);
            let start = Instant::now();
            let per_node = build_table(
                &farm,
                &FarmModel::default(),
                &base,
                &axes(directions.clone()),
                &m,
                &|_, _| {},
            )
            .unwrap();
            let t_per_node = start.elapsed().as_secs_f64();
            let show = |label: &str, t: &YawTable, seconds: f64, method: Option<NodeMethod>| {
                let y = &t.yaw_deg[at_270][0][0];
                println!(
                    "{label:<46} 270°: rows {:>6.2}/{:>6.2}/{:>5.2}°  {:.6} MW  {:?}; \
                     switches at {:?}; {} nodes in {seconds:.2} s",
                    y[0],
                    y[3],
                    y[6],
                    t.farm_power_w[at_270][0][0] / 1e6,
                    method,
                    switches(t),
                    t.wind_directions_deg.len(),
                );
            };
            show("per node (FLORIS's)", &per_node, t_per_node, None);
            for (label, options) in [
                ("branch-consistent 0.1 %", TableOptions::default()),
                (
                    "branch-consistent 0.1 %, brute force abreast",
                    TableOptions {
                        abreast: Some(AbreastBruteForce::default()),
                        ..TableOptions::default()
                    },
                ),
                (
                    "branch-consistent 0 %, brute force abreast",
                    TableOptions {
                        continuity_tolerance_pct: Some(0.0),
                        abreast: Some(AbreastBruteForce::default()),
                        ..TableOptions::default()
                    },
                ),
            ] {
                let (built, seconds) = timed(&farm, &directions, &m, &options);
                let method = built.table.node_method.as_ref().map(|m| m[at_270][0][0]);
                show(label, &built.table, seconds, method);
            }
        }
        "100" => {
            let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(11);
            let sigma: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.0);
            let directions: Vec<f64> = (0..n).map(|i| 265.0 + i as f64).collect();
            let farm = farm(10, 10);
            let m = method(25.0);
            for (label, options) in [
                (
                    "per node",
                    TableOptions {
                        direction_std_deg: sigma,
                        ..TableOptions::per_node()
                    },
                ),
                (
                    "branch-consistent 0.1 %",
                    TableOptions {
                        direction_std_deg: sigma,
                        ..TableOptions::default()
                    },
                ),
            ] {
                let (built, seconds) = timed(&farm, &directions, &m, &options);
                let gain: Vec<String> = (0..n)
                    .map(|d| {
                        let t = &built.table;
                        format!(
                            "{:.2}",
                            100.0
                                * (t.farm_power_w[d][0][0] / t.baseline_farm_power_w[d][0][0]
                                    - 1.0)
                        )
                    })
                    .collect();
                println!(
                    "100 turbines, σ {sigma}°, {label}: {n} directions in {seconds:.1} s \
                     ({:.2} s per direction); gain % per node {gain:?}; switches at {:?}",
                    seconds / n as f64,
                    switches(&built.table)
                );
            }
        }
        other => {
            eprintln!("unknown workload `{other}`: 3x3 [step_deg] or 100 [directions] [sigma]");
            std::process::exit(2);
        }
    }
}
