//! `wakesteer optimize`: the yaw set-points that maximise farm power, per condition of a case.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Args as ClapArgs, ValueEnum};
use floris_core::FarmEvaluator;
use floris_core::optimize::{BruteForce, Method, SerialRefine, YawBounds};

use crate::parse_list;

/// Optimisation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodName {
    /// Exhaustive search over the yaw grid.
    Brute,
    /// FLORIS's Serial-Refine, for large farms.
    SerialRefine,
}

/// The optimiser options shared by `optimize` and `table`.
#[derive(Debug, Clone, ClapArgs)]
pub struct OptimizerArgs {
    /// Optimisation method.
    #[arg(long, value_enum, default_value = "brute")]
    pub method: MethodName,
    /// Brute-force grid step (degrees).
    #[arg(long, default_value_t = 1.0)]
    pub step_deg: f64,
    /// Brute force: refine on this finer step over ±step around the coarse optimum.
    #[arg(long)]
    pub refine_step_deg: Option<f64>,
    /// Yaw bounds for every turbine, `LO,HI` (degrees, FLORIS sign).
    #[arg(long, default_value = "-40,40", allow_hyphen_values = true)]
    pub bounds_deg: String,
    /// Brute force: tie the turbines of each row (same downstream coordinate) to one yaw.
    #[arg(long)]
    pub tie_rows: bool,
    /// Brute force: solve every combination, also for the turbines that wake nobody (by
    /// default those are optimised from their operating points: exact, and fewer solves).
    #[arg(long)]
    pub enumerate_all: bool,
    /// Serial-Refine: candidates per turbine in each pass, e.g. `5,4`.
    #[arg(long, default_value = "5,4")]
    pub ny_passes: String,
}

impl OptimizerArgs {
    /// The method these options describe.
    pub fn method(&self) -> Result<Method> {
        let b = parse_list(&self.bounds_deg, "--bounds-deg")?;
        if b.len() != 2 {
            bail!("--bounds-deg takes LO,HI, got `{}`", self.bounds_deg);
        }
        let bounds_deg = YawBounds::Uniform([b[0], b[1]]);
        Ok(match self.method {
            MethodName::Brute => Method::BruteForce(BruteForce {
                bounds_deg,
                step_deg: self.step_deg,
                tie_rows: self.tie_rows,
                refine_step_deg: self.refine_step_deg,
                separate_terminal_groups: !self.enumerate_all,
                ..BruteForce::default()
            }),
            MethodName::SerialRefine => Method::SerialRefine(SerialRefine {
                bounds_deg,
                ny_passes: self
                    .ny_passes
                    .split(',')
                    .map(|s| s.trim().parse::<usize>())
                    .collect::<std::result::Result<_, _>>()
                    .with_context(|| {
                        format!(
                            "--ny-passes: `{}` is not a list of integers",
                            self.ny_passes
                        )
                    })?,
                ..SerialRefine::default()
            }),
        })
    }
}

/// `wakesteer optimize` arguments.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// A wakesteer TOML case or a FLORIS v4 input YAML file.
    pub case: PathBuf,
    /// Optimiser options.
    #[command(flatten)]
    pub optimizer: OptimizerArgs,
    /// Print JSON (an array with one object per condition, also for a single condition)
    /// instead of a table. `elapsed_s` is the optimisation's wall time.
    #[arg(long)]
    pub json: bool,
}

/// Runs `wakesteer optimize`.
pub fn run(args: Args) -> Result<()> {
    let case = wakesteer::config::load_case(&args.case)
        .with_context(|| format!("reading {}", args.case.display()))?;
    let method = args.optimizer.method()?;
    let mut ev = FarmEvaluator::new(&case.farm, &case.model)?;
    let mut reports = Vec::new();
    for (k, cond) in case.conditions.iter().enumerate() {
        case.set_condition(&mut ev, k)?;
        let start = Instant::now();
        let opt = method.optimize(&mut ev)?;
        let elapsed_s = start.elapsed().as_secs_f64();
        if args.json {
            reports.push(serde_json::json!({
                "wind_direction_deg": cond.wind_direction_deg,
                "wind_speed_mps": cond.wind_speed_mps,
                "turbulence_intensity": cond.turbulence_intensity,
                "method": method.name(),
                "yaw_deg": opt.yaw_deg,
                "baseline_farm_power_w": opt.baseline_farm_power_w,
                "farm_power_w": opt.farm_power_w,
                "gain_pct": opt.gain_pct,
                "wake_centre_3d_m": opt.wake_centre_m,
                "wake_centre_distance_m": opt.wake_centre_distance_m,
                "evaluations": opt.evaluations,
                "elapsed_s": elapsed_s,
            }));
            continue;
        }
        println!(
            "{}: {} from {:.1}°, {:.2} m/s, TI {:.3}",
            case.name,
            method.name(),
            cond.wind_direction_deg,
            cond.wind_speed_mps,
            cond.turbulence_intensity
        );
        println!(
            "turbine   yaw_deg   wake_centre_m @ {:.1} m",
            opt.wake_centre_distance_m
        );
        for (k, (y, c)) in opt.yaw_deg.iter().zip(&opt.wake_centre_m).enumerate() {
            println!("{k:>7} {y:>9.2} {c:>15.2}");
        }
        println!(
            "farm power {:.1} kW (baseline {:.1} kW), gain {:+.3} %; {} evaluations in {:.3} s",
            opt.farm_power_w / 1e3,
            opt.baseline_farm_power_w / 1e3,
            opt.gain_pct,
            opt.evaluations,
            elapsed_s
        );
    }
    if args.json {
        // Always an array, one object per condition, so a reader parses one shape (issue 13).
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::Value::Array(reports))?
        );
    }
    Ok(())
}
