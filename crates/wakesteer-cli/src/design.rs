//! `wakesteer design <study.toml> [--design configs/design.toml] [--plant identified|seed]
//! [--seed-data ../shared/data] [--out DIR] [--json]`: identify the plant (yaw → wake centre)
//! in the simulator, or take the paper's, and tune the PI by fixed-structure H∞
//! ([`wakesteer::tasks::design_task`]; `cargo xtask design` runs this command).
//!
//! Writes `gains.json`, `report.md` and the plots into `--out`: by default `out/design/` for
//! the identified plant and `out/design-seed/` for the seed's, so a seed design never
//! overwrites the gains the study reads by default.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use clap::{Args as ClapArgs, ValueEnum};

use crate::progress::Bars;
use wakesteer::study::{Progress, Quiet};
use wakesteer::tasks::{GAINS_FILE_NAME, Paths, Plant, design_task, gains_path};

/// Which plant to design on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlantArg {
    /// Identified from yaw-step experiments in the simulator (minutes of simulated time).
    Identified,
    /// The paper's plant, from its published Bode data (`--seed-data`); fast.
    Seed,
}

/// Arguments of `wakesteer design`.
#[derive(Debug, Clone, ClapArgs)]
pub struct Args {
    /// The study file (e.g. `configs/3x3.toml`): the farm, flow, turbulence and lidar the plant
    /// is identified in.
    pub study: PathBuf,
    /// The design file: the weights, the design grid and the identification experiments.
    #[arg(long, default_value = "configs/design.toml")]
    pub design: PathBuf,
    /// The plant the PI is tuned on.
    #[arg(long, value_enum, default_value_t = PlantArg::Identified)]
    pub plant: PlantArg,
    /// Directory of the paper's plant Bode data (`plant_bode_mag.csv`, `plant_bode_phase.csv`),
    /// for `--plant seed`.
    #[arg(long, default_value = "../shared/data")]
    pub seed_data: PathBuf,
    /// Output directory [default: `out/design`, or `out/design-seed` with `--plant seed`].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the gains file (JSON) instead of a summary, without progress bars.
    #[arg(long)]
    pub json: bool,
}

/// Runs `wakesteer design`.
pub fn run(args: Args) -> Result<()> {
    let plant = match args.plant {
        PlantArg::Identified => Plant::Identified,
        PlantArg::Seed => Plant::Seed(args.seed_data),
    };
    let paths = Paths {
        study: args.study,
        design: args.design,
        out: args.out.unwrap_or_else(|| plant.default_out_dir()),
    };
    let bars = Bars::default();
    let progress: &dyn Progress = if args.json { &Quiet } else { &bars };
    let r = design_task(&paths, &plant, progress)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&r.gains)?)?;
        return Ok(());
    }
    writeln!(
        out,
        "Kp = {:.4e} deg/m, Ki = {:.4e} deg/(m s), kappa = {:.3}; plant: {}",
        r.gains.kp,
        r.gains.ki,
        r.gains.kappa,
        r.gains.plant.source()
    )?;
    for f in &r.fits {
        writeln!(
            out,
            "  fit T{:?}: K = {:.3} m/deg, tau = {:?} s, delay = {:.1} s, VAF = {:.1} %",
            f.turbines.iter().map(|k| k + 1).collect::<Vec<_>>(),
            f.fit.gain,
            f.fit.time_constants_s,
            f.fit.delay_s,
            f.fit.vaf_percent
        )?;
    }
    let m = &r.design.margins;
    writeln!(
        out,
        "  margins: GM {:.2}, PM {:.1} deg, delay margin {:.0} s, Ms {:.2}",
        m.gain_margin, m.phase_margin_deg, m.delay_margin_s, m.peak_sensitivity
    )?;
    let gains_file = paths.out.join(GAINS_FILE_NAME);
    writeln!(
        out,
        "gains: {}; report and plots: {}",
        gains_file.display(),
        paths.out.display()
    )?;
    // Say so when the study would not pick these gains up by itself.
    if let Ok(study) = wakesteer::config::StudyConfig::from_path(&paths.study) {
        let read = gains_path(&study);
        if read != gains_file {
            writeln!(
                out,
                "the study reads {} ([controller] gains_file); use these gains with `wakesteer study {} --gains {}`",
                read.display(),
                paths.study.display(),
                gains_file.display()
            )?;
        }
    }
    Ok(())
}
