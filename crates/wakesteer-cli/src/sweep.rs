//! `wakesteer sweep <study.toml> [--gains FILE] [--design configs/design.toml] [--out DIR]
//! [--quick] [--scenarios a,b] [--controllers a,b] [--json]`: which controller pays in which
//! inflow — the scenario families of the study's `[sweep]` × controllers × seeds
//! ([`wakesteer::sweep`]; `cargo xtask sweep` runs this command). Outputs in `--out` (default
//! `out/sweep/`): `sweep.json`, `sweep.csv`, `sweep_<family>.png`.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args as ClapArgs;

use crate::progress::Bars;
use wakesteer::scenario::{Scenario, SweepController};
use wakesteer::sweep::{Overrides, QUICK_SEEDS};
use wakesteer::tasks::{Paths, sweep_task};

/// Arguments of `wakesteer sweep`.
#[derive(Debug, Clone, ClapArgs)]
pub struct Args {
    /// The study file (e.g. `configs/3x3.toml`); its `[sweep]` section sets the sweep.
    pub study: PathBuf,
    /// A gains file [default: the study's `[controller] gains_file`].
    #[arg(long)]
    pub gains: Option<PathBuf>,
    /// The design file, used only when the study's gains file is missing.
    #[arg(long, default_value = "configs/design.toml")]
    pub design: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Two antithetic pairs (4 runs) per row instead of `[sweep] seeds`, every family.
    #[arg(long)]
    pub quick: bool,
    /// Only these families, comma-separated (crosswind, mismatch, vane_bias,
    /// direction_drift, recovery_mismatch, lidar_dropout, conditions).
    #[arg(long, value_delimiter = ',')]
    pub scenarios: Option<Vec<String>>,
    /// Only these controllers, comma-separated (bl is always run: every gain is paired with
    /// it).
    #[arg(long, value_delimiter = ',')]
    pub controllers: Option<Vec<String>>,
    /// Print `{"rows": [...], "targets": [...], "variance_reduction": [...]}` (JSON) instead
    /// of the table; the progress bar stays on stderr.
    #[arg(long)]
    pub json: bool,
}

/// Every name of a list flag, or an error naming the flag and the value.
fn names<T>(
    flag: &str,
    values: Option<&[String]>,
    from_key: fn(&str) -> wakesteer::Result<T>,
) -> Result<Option<Vec<T>>> {
    values
        .map(|v| {
            v.iter()
                .map(|s| from_key(s.trim()).map_err(|e| anyhow::anyhow!("{flag}: {e}")))
                .collect()
        })
        .transpose()
}

/// Runs `wakesteer sweep`.
pub fn run(args: Args) -> Result<()> {
    let overrides = Overrides {
        seeds: args.quick.then_some(QUICK_SEEDS),
        scenarios: names("--scenarios", args.scenarios.as_deref(), Scenario::from_key)?,
        controllers: names(
            "--controllers",
            args.controllers.as_deref(),
            SweepController::from_key,
        )?,
    };
    let paths = Paths {
        study: args.study,
        design: args.design,
        out: args.out,
    };
    // The bar is on stderr (hidden when that is not a terminal), so `--json` keeps it too.
    let bars = Bars::default();
    let (result, elapsed_s) = sweep_task(&paths, args.gains.as_deref(), &overrides, &bars)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&result)?)?;
        return Ok(());
    }
    write!(out, "{}", wakesteer::sweep::table_text(&result))?;
    writeln!(out, "outputs: {} ({elapsed_s:.1} s)", paths.out.display())?;
    Ok(())
}
