//! Which fitted component is the wake? The lidar estimate of every `[lidar] centre_rule` (and
//! of a one-Gaussian fit) against the simulator's true 3 D wake centre, in laminar and
//! turbulent inflow, before and after the +1 m/s cross-wind.
//!
//! Open loop at the study's feedforward (the FF case of `configs/3x3.toml`, its scan, its
//! seed), the expected wake position (set-point, and tracking's start) FLORIS's predicted
//! centre. RMS and mean of the estimate − truth per row and over all turbines, in the 270°
//! frame, the truth averaged over the estimator's window (`averaging_s`) as the estimate is, before the disturbance (spin-up end … disturbance) and after it (disturbance +
//! 500 s, the wakes having moved, … end).
//!
//! ```text
//! cargo run -p wakesteer --release --example wake_estimate_rules [-- path/to/study.toml]
//! ```

use farm_controller::PiGains;
use lidar_fit::{CentreRule, Frame};
use rayon::prelude::*;
use wakesteer::closed_loop::{Record, RunSpec, Setup, run};
use wakesteer::config::StudyConfig;
use wakesteer::controller::{Case, FixedFeedforward};

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");

/// The rules compared: (label, rule, Gaussian components).
const RULES: [(&str, CentreRule, usize); 5] = [
    ("tracking", CentreRule::Tracking, 2),
    ("nearest_setpoint", CentreRule::NearestSetpoint, 2),
    ("largest_amplitude", CentreRule::LargestAmplitude, 2),
    ("weighted_mean (Eq. 3)", CentreRule::WeightedMean, 2),
    ("N = 1", CentreRule::NearestSetpoint, 1),
];

/// The trailing boxcar mean of `x` over `window` samples (the estimator's averaging), so the
/// comparison measures the component choice, not the 30 s average's lag behind the meander.
fn trailing_mean(x: &[f64], window: usize) -> Vec<f64> {
    let w = window.max(1);
    (0..x.len())
        .map(|i| {
            let s = &x[(i + 1).saturating_sub(w)..=i];
            s.iter().sum::<f64>() / s.len() as f64
        })
        .collect()
}

/// RMS and mean of estimate − (averaged) truth over `turbines` and the times in `(lo, hi]`.
fn error_m(rec: &Record, turbines: &[usize], window: usize, (lo, hi): (f64, f64)) -> (f64, f64) {
    let (mut sum, mut sum_sq, mut n) = (0.0, 0.0, 0usize);
    for &k in turbines {
        let truth = trailing_mean(&rec.wake_truth_m[k], window);
        for ((t, e), x) in rec.time_s.iter().zip(&rec.wake_estimate_m[k]).zip(&truth) {
            let d = e - x;
            if *t > lo && *t <= hi && d.is_finite() {
                sum += d;
                sum_sq += d * d;
                n += 1;
            }
        }
    }
    let n = n.max(1) as f64;
    ((sum_sq / n).sqrt(), sum / n)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| STUDY.into());
    let mut study = StudyConfig::from_path(&path)?;
    // 1500 s after the disturbance: enough for the moved wakes, short enough for 10 runs.
    study.simulation.end_time_s = study
        .simulation
        .end_time_s
        .min(study.disturbance.start_time_s + 1500.0);
    let optimum = wakesteer::feedforward::optimum(&study)?;
    let cross_wind_mps = study.disturbance.default_sign.factor() * study.disturbance.cross_wind_mps;
    let before = (study.simulation.spin_up_s, study.disturbance.start_time_s);
    let after = (
        study.disturbance.start_time_s + 500.0,
        study.simulation.end_time_s,
    );
    // Rows by the layout's row index (front row first), then every turbine.
    let n = study.case.farm.len();
    let rows: Vec<usize> = match &study.case.rows {
        Some(r) => r.clone(),
        None => vec![0; n],
    };
    let row_count = rows.iter().max().map_or(1, |m| m + 1);
    let mut groups: Vec<(String, Vec<usize>)> = (0..row_count)
        .map(|r| {
            let ks = (0..n).filter(|&k| rows[k] == r).collect();
            (format!("row {}", r + 1), ks)
        })
        .collect();
    groups.push(("all turbines".into(), (0..n).collect()));
    let window = (study.lidar.averaging_s / study.simulation.dt_s).round() as usize;
    let jobs: Vec<(bool, usize)> = [false, true]
        .into_iter()
        .flat_map(|turbulent| (0..RULES.len()).map(move |r| (turbulent, r)))
        .collect();
    let results = jobs
        .par_iter()
        .map(|&(turbulent, r)| {
            let mut s = study.clone();
            s.turbulence.enabled = turbulent;
            // The truth is y' in the 270° frame: compare in it.
            s.lidar.frame = Frame::Reference;
            (s.lidar.centre_rule, s.lidar.gaussians) = (RULES[r].1, RULES[r].2);
            let setup = Setup {
                study: s,
                fixed: FixedFeedforward::of_optimum(&optimum),
                table: None,
                oracle_table: None,
                // FF only: the gains are not used.
                gains: PiGains {
                    kp_deg_per_m: 0.0,
                    ki_deg_per_m_s: 0.0,
                },
            };
            let spec = RunSpec {
                case: Case::Ff,
                cross_wind_mps,
                snapshots: false,
                estimate_all: true,
                estimates_from_s: 0.0,
            };
            let rec = run(&setup, spec, &|_| {})?;
            Ok(groups
                .iter()
                .map(|(_, turbines)| {
                    (
                        error_m(&rec, turbines, window, before),
                        error_m(&rec, turbines, window, after),
                    )
                })
                .collect::<Vec<_>>())
        })
        .collect::<Result<Vec<_>, wakesteer::StudyError>>()?;

    println!(
        "estimate − truth (m, truth averaged like the estimate over {} s), FF at yaw {:?} deg, \
         {:?} scan, cross-wind {:+} m/s at {} s, seed {}",
        study.lidar.averaging_s,
        optimum.yaw_deg,
        study.lidar.scan,
        cross_wind_mps,
        study.disturbance.start_time_s,
        study.seed
    );
    println!(
        "windows: before {:.0}–{:.0} s, after {:.0}–{:.0} s; cells: RMS (mean)",
        before.0, before.1, after.0, after.1
    );
    for (g, (name, _)) in groups.iter().enumerate() {
        println!(
            "\n{name:<24} {:>16} {:>16} {:>16} {:>16}",
            "laminar before", "laminar after", "turbulent before", "turbulent after"
        );
        for (r, (label, ..)) in RULES.iter().enumerate() {
            let cell = |turbulent: bool| {
                let i = jobs.iter().position(|&j| j == (turbulent, r)).unwrap_or(0);
                let ((rb, mb), (ra, ma)) = results[i][g];
                format!("{:>16} {:>16}", fmt(rb, mb), fmt(ra, ma))
            };
            println!("{label:<24} {} {}", cell(false), cell(true));
        }
    }
    Ok(())
}

fn fmt(rms: f64, mean: f64) -> String {
    format!("{rms:.1} ({mean:+.1})")
}
