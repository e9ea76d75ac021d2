//! `wakesteer sweep <study.toml> [--gains FILE] [--design configs/design.toml] [--out DIR]
//! [--json]`: when do FF and FB pay — cross-winds × seeds × controllers, and plant deflection
//! mismatch ([`wakesteer::sweep`]; `cargo xtask sweep` runs this command). Outputs in `--out`
//! (default `out/sweep/`): `sweep.json`, `sweep.csv`, `gain_vs_cross_wind.png`.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args as ClapArgs;

use crate::progress::Bars;
use wakesteer::study::{Progress, Quiet};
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
    /// Print `{"rows": [...]}` (JSON) instead of the table, without progress bars.
    #[arg(long)]
    pub json: bool,
}

/// Runs `wakesteer sweep`.
pub fn run(args: Args) -> Result<()> {
    let paths = Paths {
        study: args.study,
        design: args.design,
        out: args.out,
    };
    let bars = Bars::default();
    let progress: &dyn Progress = if args.json { &Quiet } else { &bars };
    let (result, elapsed_s) = sweep_task(&paths, args.gains.as_deref(), progress)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&result)?)?;
        return Ok(());
    }
    write!(out, "{}", wakesteer::sweep::table_text(&result))?;
    writeln!(out, "outputs: {} ({elapsed_s:.1} s)", paths.out.display())?;
    Ok(())
}
