//! Runs one of issue 2's speed workloads a fixed number of times, for instruction counts on a
//! busy machine (criterion's wall-clock figures need an idle one):
//!
//! `valgrind --tool=callgrind target/release/examples/issue2_workload brute-full 1`
//!
//! Workloads (the same inputs as `benches/floris.rs` and `benches/optimize.rs`): `eval9`,
//! `rose100`, `rose400`, `brute-full`, `brute-separated`, `sr100`, and `rose100-yawed` (`rose100`
//! with every turbine yawed, −25…25°, to time the yawed GCH vortices); a third argument picks the
//! wake model (`classic`, the default; `gch`: every GCH term on; or a name of
//! `common::wake_model_configurations`, e.g. `jensen`, `turboparkgauss`). Prints the wall time per run.

use floris_core::optimize::{BruteForce, SerialRefine, YawBounds, brute_force, serial_refine};
use floris_core::{FarmModel, FarmResult, evaluate_many};
use std::hint::black_box;
use std::time::Instant;

#[path = "../benches/common/mod.rs"]
mod common;
use common::{grid, wind_rose};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("brute-full");
    let runs: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let model = match args.get(3).map(String::as_str).unwrap_or("classic") {
        "classic" => FarmModel::default(),
        "gch" => FarmModel::gch(),
        other => match common::wake_model_configurations()
            .into_iter()
            .find(|(name, _)| *name == other)
        {
            Some((_, model)) => model,
            None => {
                let names: Vec<_> = common::wake_model_configurations()
                    .iter()
                    .map(|(n, _)| *n)
                    .collect();
                eprintln!(
                    "unknown model `{other}`: classic, gch, {}",
                    names.join(", ")
                );
                std::process::exit(2);
            }
        },
    };
    let evaluator = |farm: &floris_core::Farm| common::evaluator_with(farm, &model);
    let rose = wind_rose();
    let brute = common::paper_brute_force();
    let mut work: Box<dyn FnMut() -> f64> = match name {
        "eval9" => {
            let mut ev = evaluator(&grid(3, 3));
            let yaw: Vec<f64> = (0..9).map(|k| [26.6, 24.0, 0.0][k / 3]).collect();
            let mut out = FarmResult::default();
            Box::new(move || {
                ev.evaluate(black_box(&yaw), &mut out).unwrap();
                out.farm_power_w
            })
        }
        "rose100" | "rose400" | "rose100-yawed" => {
            let farm = if name == "rose400" {
                grid(20, 20)
            } else {
                grid(10, 10)
            };
            let yaw: Vec<f64> = if name == "rose100-yawed" {
                // A spread of set-points over the search range, turbine by turbine.
                (0..farm.len())
                    .map(|k| (k * 37 % 51) as f64 - 25.0)
                    .collect()
            } else {
                vec![0.0; farm.len()]
            };
            Box::new(move || {
                evaluate_many(&farm, &model, black_box(&rose), &yaw).unwrap()[0].farm_power_w
            })
        }
        "brute-full" | "brute-separated" => {
            let mut ev = evaluator(&grid(3, 3));
            let settings = BruteForce {
                separate_terminal_groups: name == "brute-separated",
                ..brute
            };
            Box::new(move || {
                brute_force(&mut ev, black_box(&settings))
                    .unwrap()
                    .farm_power_w
            })
        }
        "sr100" => {
            let mut ev = evaluator(&grid(10, 10));
            let sr = SerialRefine {
                bounds_deg: YawBounds::Uniform([-25.0, 25.0]),
                ny_passes: vec![5, 4],
                ..SerialRefine::default()
            };
            Box::new(move || serial_refine(&mut ev, black_box(&sr)).unwrap().farm_power_w)
        }
        other => {
            eprintln!(
                "unknown workload `{other}`: eval9, rose100, rose100-yawed, rose400, brute-full, brute-separated, sr100"
            );
            std::process::exit(2);
        }
    };
    let start = Instant::now();
    let mut last = 0.0;
    for _ in 0..runs {
        last = work();
    }
    let per_run = start.elapsed().as_secs_f64() / runs as f64;
    println!("{name}: {per_run:.6} s per run ({runs} runs), farm power {last:.1} W");
}
