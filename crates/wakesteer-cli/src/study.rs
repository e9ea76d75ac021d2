//! `wakesteer study <study.toml> [--gains FILE] [--design configs/design.toml] [--out DIR]
//! [--json]`: the closed-loop study — BL, FF, FF+FB, FFS, FFS+FB under both signs of the
//! cross-wind ([`wakesteer::tasks::sim_3x3_task`]; `cargo xtask sim-3x3` runs this command).
//!
//! The PI gains come from `--gains`, else from the study's `[controller] gains_file` (default
//! `out/design/gains.json`); when that file is missing the identified design runs first and
//! writes it. A gains file is checked before any simulation: finite, non-negative gains that
//! stabilise the loop on the plant the file records. Outputs: `--out` (default
//! `out/sim-3x3/`): `table.txt`, `summary.json`, CSV time series and PNGs.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args as ClapArgs;

use crate::progress::Bars;
use wakesteer::study::{Progress, Quiet, table_text};
use wakesteer::tasks::{Paths, STUDY_OUT_DIR, sim_3x3_task};

/// Arguments of `wakesteer study`.
#[derive(Debug, Clone, ClapArgs)]
pub struct Args {
    /// The study file (e.g. `configs/3x3.toml`).
    pub study: PathBuf,
    /// A gains file (`wakesteer design`'s `gains.json`) [default: the study's
    /// `[controller] gains_file`].
    #[arg(long)]
    pub gains: Option<PathBuf>,
    /// The design file, used only when the study's gains file is missing and the design runs
    /// first.
    #[arg(long, default_value = "configs/design.toml")]
    pub design: PathBuf,
    /// Output directory.
    #[arg(long, default_value = STUDY_OUT_DIR)]
    pub out: PathBuf,
    /// Print the summary (JSON) instead of the table, without progress bars.
    #[arg(long)]
    pub json: bool,
}

/// Runs `wakesteer study`.
pub fn run(args: Args) -> Result<()> {
    let paths = Paths {
        study: args.study,
        design: args.design,
        out: args.out,
    };
    let bars = Bars::default();
    let progress: &dyn Progress = if args.json { &Quiet } else { &bars };
    let r = sim_3x3_task(&paths, args.gains.as_deref(), progress)?;
    let mut out = std::io::stdout().lock();
    let s = &r.summary;
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(s)?)?;
        return Ok(());
    }
    write!(out, "{}", table_text(s))?;
    writeln!(
        out,
        "feedforward yaw {:?} deg (FLORIS steady gain {:+.2} %); Kp = {:.4e}, Ki = {:.4e}",
        s.ff_yaw_deg, s.floris_gain_pct, s.kp, s.ki
    )?;
    writeln!(
        out,
        "wake-centre RMS error over the last {:.0} s: {}",
        r.prepared.setup.study.simulation.error_window_s,
        serde_json::to_string(&s.wake_error_rms_m)?
    )?;
    writeln!(
        out,
        "outputs: {} ({:.1} s)",
        paths.out.display(),
        r.elapsed_s
    )?;
    Ok(())
}
