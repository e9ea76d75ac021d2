//! `wakesteer eval <case.toml|floris.yaml> [--yaw-deg a,b,...] [--json]`: farm and turbine
//! results of the steady wake model, one block per condition of the case.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args as ClapArgs;
use floris_core::{FarmEvaluator, FarmResult};
use serde::Serialize;

/// Arguments of `wakesteer eval`.
#[derive(Debug, Clone, ClapArgs)]
pub struct Args {
    /// A wakesteer case (`.toml`, docs/case-format.md) or a FLORIS v4 input file (`.yaml`).
    pub case: PathBuf,
    /// Yaw set-points per turbine, comma-separated degrees (FLORIS sign); default: the case's.
    #[arg(long, allow_hyphen_values = true)]
    pub yaw_deg: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct ConditionReport<'a> {
    wind_speed_mps: f64,
    wind_direction_deg: f64,
    turbulence_intensity: f64,
    farm_power_w: f64,
    turbines: &'a [floris_core::TurbineResult],
}

#[derive(Serialize)]
struct Report<'a> {
    case: &'a str,
    wake_model: String,
    conditions: Vec<ConditionReport<'a>>,
}

/// Runs `wakesteer eval`.
pub fn run(args: Args) -> Result<()> {
    let case = wakesteer::config::load_case(&args.case)
        .with_context(|| format!("reading {}", args.case.display()))?;
    let yaw_deg = crate::yaw_deg_or_case(args.yaw_deg.as_deref(), &case)?;
    let mut ev = FarmEvaluator::new(&case.farm, &case.model)?;
    let mut results = Vec::with_capacity(case.conditions.len());
    for k in 0..case.conditions.len() {
        case.set_condition(&mut ev, k)?;
        let mut r = FarmResult::default();
        ev.evaluate(&yaw_deg, &mut r)?;
        results.push(r);
    }
    let report = Report {
        case: &case.name,
        wake_model: case.model.wake.name(),
        conditions: case
            .conditions
            .iter()
            .zip(&results)
            .map(|(c, r)| ConditionReport {
                wind_speed_mps: c.wind_speed_mps,
                wind_direction_deg: c.wind_direction_deg,
                turbulence_intensity: c.turbulence_intensity,
                farm_power_w: r.farm_power_w,
                turbines: &r.turbines,
            })
            .collect(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!("{} ({})", report.case, report.wake_model);
    for c in &report.conditions {
        println!(
            "\nwind {:.2} m/s from {:.1} deg, TI {:.3}: farm power {:.4} MW",
            c.wind_speed_mps,
            c.wind_direction_deg,
            c.turbulence_intensity,
            c.farm_power_w / 1e6
        );
        println!(" turbine  yaw_deg  power_MW  v_avg_mps  v_eff_mps     TI     Ct");
        for (k, t) in c.turbines.iter().enumerate() {
            println!(
                " {k:7}  {:7.2}  {:8.4}  {:9.4}  {:9.4}  {:5.3}  {:5.3}",
                t.yaw_deg,
                t.power_w / 1e6,
                t.rotor_average_velocity_mps,
                t.rotor_effective_velocity_mps,
                t.turbulence_intensity,
                t.thrust_coefficient
            );
        }
    }
    Ok(())
}
