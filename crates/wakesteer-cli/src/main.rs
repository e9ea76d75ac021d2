//! The `wakesteer` command-line tool.

fn main() -> std::process::ExitCode {
    restore_sigpipe();
    wakesteer_cli::exit_code(wakesteer_cli::run())
}

/// Rust starts programs with SIGPIPE ignored, so a write to a closed pipe (`wakesteer eval case
/// | head`) fails and `println!` panics. A command-line filter should instead end quietly, as
/// the Unix tools do: restore the default action.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first in main, before any thread exists; SIG_DFL is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
