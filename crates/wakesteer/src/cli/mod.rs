//! Command-line interface: one module per subcommand.

use clap::{Parser, Subcommand};

/// wakesteer: wind-farm wake-steering control, feedforward to closed loop.
#[derive(Debug, Parser)]
#[command(name = "wakesteer", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {}

/// Parses the command line and runs the chosen subcommand.
pub fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {}
}
