//! The `wakesteer` command-line tool.

fn main() -> std::process::ExitCode {
    wakesteer::cli::exit_code(wakesteer::cli::run())
}
