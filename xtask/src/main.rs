//! Project tasks, run as `cargo xtask <task>`.

fn main() -> anyhow::Result<()> {
    let task = std::env::args().nth(1);
    match task.as_deref() {
        _ => {
            eprintln!("usage: cargo xtask <task>\n\ntasks:\n  design    identify the plant and tune the PI gains\n  sim-3x3   run the closed-loop 3x3 study (BL / FF / FF+FB)");
            Ok(())
        }
    }
}
