//! Command-line interface: one module per subcommand.

pub mod eval;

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
}

/// Parses the command line and runs the chosen subcommand.
pub fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Eval(args) => eval::run(args),
    }
}
