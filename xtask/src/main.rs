//! Project tasks, run as `cargo xtask <task>`:
//!
//! - `design [--plant seed] [--json]`: identify the plant in the simulator and tune the PI.
//! - `sim-3x3 [--json]`: the closed-loop 3×3 study (BL / FF / FF+FB / FFS / FFS+FB).

use std::path::PathBuf;

use wakesteer::study::{Progress, Quiet};
use wakesteer::tasks::{Bars, Paths, design_task, sim_3x3_task};

const USAGE: &str = "usage: cargo xtask <task> [options]

tasks:
  design [--plant seed] [--json]   identify the plant (yaw -> wake centre) in the simulator and
                                   tune the PI by fixed-structure H-infinity; --plant seed uses
                                   the paper's plant data (../shared/data/plant_bode_*.csv)
  sim-3x3 [--json]                 run the closed-loop 3x3 study (BL, FF, FF+FB, FFS, FFS+FB;
                                   both cross-wind signs); outputs under out/sim-3x3/";

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."));
    let paths = Paths::in_repo(&root);
    let json = args.iter().any(|a| a == "--json");
    let bars = Bars::default();
    let progress: &dyn Progress = if json { &Quiet } else { &bars };
    match args.first().map(String::as_str) {
        Some("design") => {
            let seed = match args.iter().position(|a| a == "--plant") {
                Some(i) => match args.get(i + 1).map(String::as_str) {
                    Some("seed") => true,
                    other => anyhow::bail!("--plant takes `seed`, got {other:?}\n\n{USAGE}"),
                },
                None => false,
            };
            let r = design_task(&paths, seed, progress)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r.gains)?);
            } else {
                println!(
                    "Kp = {:.4e} deg/m, Ki = {:.4e} deg/(m s), kappa = {:.3}; plant: {}",
                    r.gains.kp, r.gains.ki, r.gains.kappa, r.gains.plant_source
                );
                for f in &r.fits {
                    println!(
                        "  fit T{:?}: K = {:.3} m/deg, tau = {:?} s, delay = {:.1} s, VAF = {:.1} %",
                        f.turbines.iter().map(|k| k + 1).collect::<Vec<_>>(),
                        f.fit.gain,
                        f.fit.time_constants_s,
                        f.fit.delay_s,
                        f.fit.vaf_percent
                    );
                }
                println!(
                    "  margins: GM {:.2}, PM {:.1} deg, delay margin {:.0} s, Ms {:.2}",
                    r.design.margins.gain_margin,
                    r.design.margins.phase_margin_deg,
                    r.design.margins.delay_margin_s,
                    r.design.margins.peak_sensitivity
                );
                println!("report and plots: {}", paths.out.join("design").display());
            }
        }
        Some("sim-3x3") => {
            let r = sim_3x3_task(&paths, progress)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r.summary)?);
            } else {
                print!("{}", wakesteer::study::table_text(&r.summary));
                println!(
                    "feedforward yaw {:?} deg (FLORIS steady gain {:+.2} %); Kp = {:.4e}, Ki = {:.4e}",
                    r.summary.ff_yaw_deg, r.summary.floris_gain_pct, r.summary.kp, r.summary.ki
                );
                println!(
                    "wake-centre RMS error over the last {:.0} s: {}",
                    r.prepared.setup.study.simulation.error_window_s,
                    serde_json::to_string(&r.summary.wake_error_rms_m)?
                );
                println!(
                    "outputs: {} ({:.1} s)",
                    paths.out.join("sim-3x3").display(),
                    r.elapsed_s
                );
            }
        }
        _ => println!("{USAGE}"),
    }
    Ok(())
}
