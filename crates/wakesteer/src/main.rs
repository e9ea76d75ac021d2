//! The `wakesteer` command-line tool.

fn main() -> anyhow::Result<()> {
    wakesteer::cli::run()
}
