//! # wakesteer-cli
//!
//! The `wakesteer` command-line tool: one module per subcommand, each parsing its flags
//! (clap), running the task of the library crates (wakesteer's pipeline, floris-core,
//! hinf-tune, lidar-fit, rosco-link's ZeroMQ server) and printing its table or JSON. The
//! progress of the long tasks is rendered here ([`progress::Bars`]); errors are `anyhow` chains
//! printed on one line ([`exit_code`]). `cargo xtask` runs the same commands through
//! [`run_from`].
#![warn(missing_docs)]
// Exact float comparisons must say why (an `#[allow]` with its reason).
#![cfg_attr(not(test), warn(clippy::float_cmp))]

pub mod design;
pub mod eval;
pub mod flow;
pub mod lidar_fit;
pub mod optimize;
pub mod progress;
pub mod serve;
pub mod sim;
pub mod study;
pub mod sweep;
pub mod table;
pub mod tune;

use clap::{Parser, Subcommand};

/// wakesteer: wind-farm wake-steering control, feedforward to closed loop.
#[derive(Debug, Parser)]
#[command(name = "wakesteer", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Evaluate the steady wake model: per-turbine power, speeds, TI, Ct.
    Eval(eval::Args),
    /// Optimise yaw set-points for farm power (brute force or Serial-Refine).
    Optimize(optimize::Args),
    /// Build a yaw lookup table over wind directions × speeds × TIs.
    Table(table::Args),
    /// Draw the hub-height flow field to a PNG.
    Flow(flow::Args),
    /// Run the dynamic wake simulator open loop with fixed yaw (time series, CSV, PNG).
    Sim(sim::Args),
    /// Tune a fixed-structure controller (PI/PID) by mixed-sensitivity H∞ synthesis.
    Tune(tune::Args),
    /// Fit Gaussian wake deficits to one lidar scan and print the wake centre.
    LidarFit(lidar_fit::Args),
    /// Identify the plant (or take the paper's) and tune the wake-position PI; writes gains.json.
    Design(design::Args),
    /// Run the closed-loop study (BL, FF, FF+FB, FFS, FFS+FB; both cross-wind signs).
    Study(study::Args),
    /// Serve ROSCO-controlled turbines (OpenFAST / FAST.Farm) over ROSCO's ZeroMQ interface.
    Serve(serve::Args),
    /// Sweep cross-winds, seeds, controllers and plant deflection (when FF and FB pay).
    Sweep(sweep::Args),
}

/// Parses the command line and runs the chosen subcommand.
pub fn run() -> anyhow::Result<()> {
    run_from(std::env::args_os())
}

/// Parses `args` (the program name first) and runs the chosen subcommand; `cargo xtask`
/// calls the CLI through it.
pub fn run_from<I, T>(args: I) -> anyhow::Result<()>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = Cli::parse_from(args);
    match cli.command {
        Command::Eval(args) => eval::run(args),
        Command::Optimize(args) => optimize::run(args),
        Command::Table(args) => table::run(args),
        Command::Flow(args) => flow::run(args),
        Command::Sim(args) => sim::run(args),
        Command::Tune(args) => tune::run(args),
        Command::LidarFit(args) => lidar_fit::run(args),
        Command::Design(args) => design::run(args),
        Command::Study(args) => study::run(args),
        Command::Serve(args) => serve::run(args),
        Command::Sweep(args) => sweep::run(args),
    }
}

/// The process exit status of a command's result; an error is printed to stderr as one line,
/// with its whole cause chain (each error's message holds what it wraps, or returns it as its
/// `source()`, never both, so each cause appears once). A closed stdout (`wakesteer study ... |
/// head`) is not an error.
pub fn exit_code(result: anyhow::Result<()>) -> std::process::ExitCode {
    let Err(e) = result else {
        return std::process::ExitCode::SUCCESS;
    };
    let broken_pipe = |c: &(dyn std::error::Error + 'static)| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    };
    if e.chain().any(broken_pipe) {
        return std::process::ExitCode::SUCCESS;
    }
    eprintln!("error: {e:#}");
    std::process::ExitCode::FAILURE
}

/// Comma-separated numbers of a flag, e.g. `--bounds-deg -40,40`.
pub fn parse_list(text: &str, flag: &str) -> anyhow::Result<Vec<f64>> {
    use anyhow::Context;
    text.split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .with_context(|| format!("{flag}: `{s}` is not a number"))
        })
        .collect()
}

/// The yaw set-points of a command: `--yaw-deg a,b,...` (one per turbine) or the case's own.
pub fn yaw_deg_or_case(
    text: Option<&str>,
    case: &floris_core::input::Case,
) -> anyhow::Result<Vec<f64>> {
    let Some(text) = text else {
        return Ok(case.yaw_deg.clone());
    };
    let yaw = parse_list(text, "--yaw-deg")?;
    if yaw.len() != case.farm.len() {
        anyhow::bail!(
            "--yaw-deg has {} values, the farm has {} turbines",
            yaw.len(),
            case.farm.len()
        );
    }
    Ok(yaw)
}
