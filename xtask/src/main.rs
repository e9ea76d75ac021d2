//! Project tasks, run as `cargo xtask <task>` from anywhere in the repository. Each task is
//! the `wakesteer` CLI run from the repository root on the repository's configs, so the two
//! share one code path:
//!
//! - `design [--plant seed] [--json]` = `wakesteer design configs/3x3.toml --design
//!   configs/design.toml ...`: identify the plant in the simulator and tune the PI
//!   (`out/design/`; `--plant seed`: the paper's plant, `out/design-seed/`).
//! - `sim-3x3 [--json]` = `wakesteer study configs/3x3.toml --design configs/design.toml ...`:
//!   the closed-loop 3×3 study (BL / FF / FF+FB / FFS / FFS+FB), `out/sim-3x3/`.
//!
//! - `sweep [--quick] [--scenarios a,b] [--json]` = `wakesteer sweep configs/3x3.toml --design
//!   configs/design.toml ...`: the scenario families (cross-wind, mismatch, vane bias,
//!   direction drift, recovery mismatch, lidar dropout, conditions) × controllers × seeds,
//!   `out/sweep/`.
//!
//! Further options are passed on to the `wakesteer` subcommand (`cargo xtask design --help`).
//!
//! - `test [pytest options]`: every test, Rust and Python ([`mod@test`]).
//! - `soak [--hours H] [--gains FILE] [--out DIR]`: the closed-loop fault soak ([`soak`]).
//! - `tidy`: the crate graph of docs/architecture.md, checked ([`tidy`]; `.ci/run` runs it).
//! - `bench-scale [--sizes 100,300,1000] [--models gauss,gch] [--no-peer]`: Serial-Refine's
//!   time per condition with the number of turbines, against FLORIS 4.7 ([`bench_scale`]).
//!
//! `cargo xtask` alone lists the tasks; an unknown task is an error.

// Exact float comparisons must say why (an `#[allow]` with its reason).
#![cfg_attr(not(test), warn(clippy::float_cmp))]

mod bench_scale;
mod soak;
mod test;
mod tidy;

use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;

const USAGE: &str = "usage: cargo xtask <task> [options]

tasks:
  design [--plant seed] [--json]   identify the plant (yaw -> wake centre) in the simulator and
                                   tune the PI by fixed-structure H-infinity; writes out/design/.
                                   --plant seed uses the paper's plant data
                                   (../shared/data/plant_bode_*.csv) and writes out/design-seed/
  sim-3x3 [--json]                 run the closed-loop 3x3 study (BL, FF, FF+FB, FFS, FFS+FB;
                                   both cross-wind signs) with out/design/gains.json (designed
                                   first when missing); outputs under out/sim-3x3/
  test [pytest options]            run every test: cargo test --workspace --release, then build
                                   the Python package into <target>/py-venv (created and filled
                                   from PyPI when missing) and run pytest python/tests
  soak [--hours H] [--gains FILE]  the closed-loop fault soak: the 3x3 FF+FB loop for H
                                   simulated hours (24) with every fault kind injected, every
                                   step checked (bounds, rates, energy, feedback dropped to FF
                                   and resumed); writes out/soak/, fails if a check failed
  bench-scale [--sizes N,N] [--models gauss,gch] [--no-peer]
                                   Serial-Refine's time per condition at 100, 300, 1000
                                   turbines (gauss, GCH), wake reuse against the prefix path,
                                   the growth exponent, FLORIS 4.7 on 100 turbines as the peer
                                   (venv <target>/peer-venv from PyPI when missing)
  tidy                             check the crate graph (docs/architecture.md): which project
                                   crates each library may import, which it must never link
  sweep [--quick] [--scenarios a,b] [--json]
                                   which controller pays in which inflow: the scenario
                                   families of configs/3x3.toml [sweep] x controllers x seeds
                                   (antithetic pairs), the targets' verdicts; --quick: 4 runs
                                   per row; outputs under out/sweep/

options after the task go to `wakesteer design` / `wakesteer study` (see --help).";

/// The repository's inputs every task passes.
const INPUTS: [&str; 3] = ["configs/3x3.toml", "--design", "configs/design.toml"];

fn main() -> ExitCode {
    wakesteer_cli::exit_code(run())
}

fn run() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let task = args.next();
    // The CLI's relative defaults (configs/, out/, ../shared/data) are the repository's.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .context("xtask sits inside the repository")?;
    std::env::set_current_dir(root)
        .with_context(|| format!("cannot enter the repository root {}", root.display()))?;
    let subcommand = match task.as_deref() {
        Some("design") => "design",
        Some("sim-3x3") => "study",
        Some("sweep") => "sweep",
        Some("test") => return test::test(root, args.collect()),
        Some("soak") => return soak::soak(root, args.collect()),
        Some("tidy") => return tidy::tidy(root),
        Some("bench-scale") => return bench_scale::bench_scale(root, args.collect()),
        None | Some("help" | "--help" | "-h") => {
            println!("{USAGE}");
            return Ok(());
        }
        Some(other) => anyhow::bail!("unknown task `{other}`\n\n{USAGE}"),
    };
    let cli_args = ["wakesteer", subcommand]
        .into_iter()
        .chain(INPUTS)
        .map(String::from)
        .chain(args);
    wakesteer_cli::run_from(cli_args)
}
