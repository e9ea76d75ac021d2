//! `cargo xtask bench-scale [options]`: issue 28's scale table. FLORIS 4.7's Serial-Refine on
//! the 100-turbine farm first (`crates/floris-core/scripts/peer_scale.py` in the venv
//! `<target dir>/peer-venv`, created and filled from PyPI when missing; skipped with
//! `--no-peer`), then floris-core's `examples/bench_scale.rs` in release with the options given
//! (`--sizes`, `--models`, `--prefix-up-to`), which prints the table and the peer ratio.

use std::path::Path;
use std::process::Command;

use anyhow::Context;

use crate::test::{must, target_dir, venv};

/// FLORIS from PyPI, the version the parity tests hold.
const PEER_REQUIREMENTS: [&str; 1] = ["floris==4.7"];

pub fn bench_scale(root: &Path, args: Vec<String>) -> anyhow::Result<()> {
    let target = target_dir(root);
    let out = target.join("bench-scale");
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut example_args: Vec<String> = args.into_iter().filter(|a| a != "--no-peer").collect();
    if !std::env::args().any(|a| a == "--no-peer") {
        let bin = venv(&target, "peer-venv", &PEER_REQUIREMENTS)?;
        let peer = out.join("peer.json");
        let script = root.join("crates/floris-core/scripts/peer_scale.py");
        let output = Command::new(bin.join("python"))
            .arg(&script)
            .output()
            .with_context(|| format!("cannot run {}", script.display()))?;
        anyhow::ensure!(
            output.status.success(),
            "FLORIS's Serial-Refine failed: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        std::fs::write(&peer, &output.stdout)
            .with_context(|| format!("cannot write {}", peer.display()))?;
        example_args.push("--peer-json".into());
        example_args.push(peer.display().to_string());
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    must(
        Command::new(cargo)
            .args([
                "run",
                "--release",
                "-p",
                "floris-core",
                "--example",
                "bench_scale",
                "--",
            ])
            .args(&example_args),
        "the scale benchmark",
    )
}
