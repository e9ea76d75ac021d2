//! `wakesteer table`: a yaw lookup table over wind directions × speeds × TIs
//! (`docs/yaw-table-format.md`), optimised in parallel with a progress bar.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args as ClapArgs;
use floris_core::table::{TableAxes, TableOptions, build_table_with};
use indicatif::{ProgressBar, ProgressStyle};

use crate::optimize::OptimizerArgs;
use crate::parse_list;

/// `wakesteer table` arguments.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// A wakesteer TOML case or a FLORIS v4 input YAML file; its first condition gives the
    /// inflow settings the axes do not (air density, shear, reference height).
    pub case: PathBuf,
    /// Wind directions: `a:b:step` (inclusive) or `a,b,c` (degrees, each in [0, 360)).
    #[arg(long, allow_hyphen_values = true)]
    pub directions_deg: String,
    /// Wind speeds: `a:b:step` or `a,b,c` (m/s).
    #[arg(long)]
    pub speeds_mps: String,
    /// Turbulence intensities (fractions): `a:b:step` or `a,b,c`.
    #[arg(long)]
    pub tis: String,
    /// Optimiser options.
    #[command(flatten)]
    pub optimizer: OptimizerArgs,
    /// Robust set-points: maximise the expected farm power over a wind-direction uncertainty of
    /// this standard deviation (deg; FLORIS's UncertainFlorisModel, Serial-Refine only); 0: the
    /// nominal power.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub direction_std_deg: f64,
    /// A branch-consistent table: at each direction the set-point nearest the previous
    /// direction's among those within this percentage of the best (docs/yaw-table-format.md);
    /// unset: each condition's optimum alone.
    #[arg(long, allow_hyphen_values = true)]
    pub continuity_tolerance_pct: Option<f64>,
    /// Output file.
    #[arg(long)]
    pub out: PathBuf,
}

/// `a:b:step` (inclusive of b within half a step's rounding) or a comma list.
fn parse_axis(text: &str, flag: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    match parts.as_slice() {
        [_] => parse_list(text, flag),
        [a, b, step] => {
            let num = |s: &str| {
                s.trim()
                    .parse::<f64>()
                    .with_context(|| format!("{flag}: `{s}` is not a number"))
            };
            let (a, b, step) = (num(a)?, num(b)?, num(step)?);
            if !(step > 0.0 && step.is_finite() && a.is_finite() && b.is_finite() && b >= a) {
                bail!("{flag}: `{text}` needs a finite start ≤ end and a step > 0");
            }
            let n = floris_core::count::grid_points(
                flag,
                a,
                b,
                step,
                wakesteer::limits::MAX_TABLE_CONDITIONS,
            )?;
            Ok((0..n).map(|i| a + i as f64 * step).collect())
        }
        _ => bail!("{flag}: `{text}` is neither `a:b:step` nor `a,b,c`"),
    }
}

/// Runs `wakesteer table`.
pub fn run(args: Args) -> Result<()> {
    let case = wakesteer::config::load_case(&args.case)
        .with_context(|| format!("reading {}", args.case.display()))?;
    let method = args.optimizer.method()?;
    let axes = TableAxes {
        wind_directions_deg: parse_axis(&args.directions_deg, "--directions-deg")?,
        wind_speeds_mps: parse_axis(&args.speeds_mps, "--speeds-mps")?,
        turbulence_intensities: parse_axis(&args.tis, "--tis")?,
    };
    // All axes together: one row per combination.
    let rows = floris_core::count::product(
        "--directions-deg x --speeds-mps",
        axes.wind_directions_deg.len(),
        axes.wind_speeds_mps.len(),
        "table rows",
        wakesteer::limits::MAX_TABLE_CONDITIONS,
    )?;
    floris_core::count::product(
        "--directions-deg x --speeds-mps x --tis",
        rows,
        axes.turbulence_intensities.len(),
        "table rows",
        wakesteer::limits::MAX_TABLE_CONDITIONS,
    )?;
    if case.heterogeneous_inflow.is_some() || case.heterogeneous_direction.is_some() {
        bail!(
            "a yaw table sweeps conditions the case does not list, and the case's \
             heterogeneous_inflow_config gives multipliers (or direction offsets) only for its \
             own conditions: remove it to build a table"
        );
    }
    let base = case.conditions.first().copied().unwrap_or_default();
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} conditions, {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let options = TableOptions {
        direction_std_deg: args.direction_std_deg,
        continuity_tolerance_pct: args.continuity_tolerance_pct,
        abreast: None,
    };
    let table = build_table_with(
        &case.farm,
        &case.model,
        &base,
        &axes,
        &method,
        &options,
        &|done, total| {
            bar.set_length(total as u64);
            // Workers finish out of order; never move the bar back.
            if done as u64 > bar.position() {
                bar.set_position(done as u64);
            }
        },
    )?
    .table;
    bar.finish();
    table.write(&args.out)?;
    println!(
        "wrote {} ({} × {} × {} conditions, {} turbines)",
        args.out.display(),
        axes.wind_directions_deg.len(),
        axes.wind_speeds_mps.len(),
        axes.turbulence_intensities.len(),
        table.turbine_names.len()
    );
    Ok(())
}
