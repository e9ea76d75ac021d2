//! The scatter of the direction FFS schedules on (issue 24 item 3): how far the controller's
//! filtered front-row direction (`[controller] direction_time_constant_s`, the hysteresis set
//! to 0 here so the scheduled direction is the filtered one) strays from the mean inflow
//! direction (wake-dyn-sim's truth, `inflow_direction_deg`), in the study's turbulent inflow
//! without a disturbance: the slow lateral turbulence the filter passes (which turns the
//! wakes too, and which the table's node at the nominal direction does not know) and the
//! vanes' error. Its RMS is the σ of the robust table (`[feedforward] direction_std_deg`).
//!
//! BL runs (the filter runs in every mode; BL fits no scans), seeds `seed … seed + n − 1`,
//! every step after spin-up; σ² is the mean over seeds of each seed's mean square of
//! filtered − true (bias included), and the spread of the seeds' values is printed beside it.
//!
//! ```text
//! cargo run -p wakesteer --release --example direction_scatter [-- seeds [study.toml]]
//! ```

use farm_controller::angle::wrap_180;
use rayon::prelude::*;
use wakesteer::closed_loop::{RunSpec, Setup, run};
use wakesteer::config::StudyConfig;
use wakesteer::controller::Case;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seeds: u64 = args.next().map_or(Ok(4), |a| a.parse())?;
    let path = args.next().unwrap_or_else(|| STUDY.into());
    let study = StudyConfig::from_path(&path)?;
    let per_seed: Vec<(f64, f64)> = (0..seeds)
        .into_par_iter()
        .map(|i| {
            let mut s = study.clone();
            s.seed = study.seed + i;
            s.controller.hysteresis_deg = 0.0;
            let setup = Setup::without_feedforward(s);
            let spec = RunSpec {
                case: Case::Bl,
                cross_wind_mps: 0.0,
                snapshots: false,
                estimate_all: false,
                estimates_from_s: 0.0,
            };
            let rec = run(&setup, spec, &|_| {}).expect("run");
            let (mut sum, mut sum_sq, mut count) = (0.0, 0.0, 0usize);
            for ((t, s), truth) in rec
                .time_s
                .iter()
                .zip(&rec.scheduled_direction_deg)
                .zip(&rec.inflow_direction_deg)
            {
                let d = wrap_180(s - truth);
                if *t > study.simulation.spin_up_s && d.is_finite() {
                    sum += d;
                    sum_sq += d * d;
                    count += 1;
                }
            }
            (sum / count as f64, (sum_sq / count as f64).sqrt())
        })
        .collect();
    for (i, (mean, rms)) in per_seed.iter().enumerate() {
        println!(
            "seed {}: mean {mean:+.3} deg, rms {rms:.3} deg",
            study.seed + i as u64
        );
    }
    let k = per_seed.len() as f64;
    let sigma = (per_seed.iter().map(|(_, r)| r * r).sum::<f64>() / k).sqrt();
    let mean_rms = per_seed.iter().map(|(_, r)| r).sum::<f64>() / k;
    let sd = (per_seed
        .iter()
        .map(|(_, r)| (r - mean_rms).powi(2))
        .sum::<f64>()
        / (k - 1.0).max(1.0))
    .sqrt();
    println!(
        "sigma (rms of filtered - true over {seeds} seeds, {:.0}..{:.0} s): {sigma:.3} deg \
         (per-seed rms {mean_rms:.3} +- {sd:.3} deg)",
        study.simulation.spin_up_s, study.simulation.end_time_s
    );
    Ok(())
}
