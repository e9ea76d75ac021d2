//! `cargo xtask test`: every test of the repository, Rust and Python, on a fresh machine.
//!
//! 1. `cargo test --workspace --release --no-fail-fast`.
//! 2. A Python venv at `<target dir>/py-venv` (created when missing, from `python3` or
//!    `$WAKESTEER_PYTHON`), with the test requirements from PyPI (installed again only when
//!    the list below changes).
//! 3. `maturin develop --release` of `python/` into it, with the workspace's target dir so the
//!    registry crates already built for step 1 are reused.
//! 4. `pytest python/tests`; "no tests collected" (exit 5) counts as a failure.
//!
//! Every stage runs even when an earlier test stage failed; the task fails if any stage did.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail};

/// What the Python tests need, pinned where results depend on it (FLORIS's version).
const REQUIREMENTS: [&str; 6] = [
    "maturin>=1.7,<2",
    "pytest>=8",
    "numpy>=2",
    "floris==4.7",
    "dask[distributed]",
    "pandas",
];

/// Runs `cmd`, echoing it and its wall time; returns whether it exited 0 (its exit code
/// otherwise).
fn run(cmd: &mut Command) -> anyhow::Result<Result<(), i32>> {
    eprintln!("xtask: {cmd:?}");
    let start = std::time::Instant::now();
    let status = cmd
        .status()
        .with_context(|| format!("cannot start {:?}", cmd.get_program()))?;
    eprintln!(
        "xtask: {:?} took {:.1} s",
        cmd.get_program(),
        start.elapsed().as_secs_f64()
    );
    Ok(if status.success() {
        Ok(())
    } else {
        Err(status.code().unwrap_or(-1))
    })
}

pub(crate) fn must(cmd: &mut Command, what: &str) -> anyhow::Result<()> {
    match run(cmd)? {
        Ok(()) => Ok(()),
        Err(code) => bail!("{what} failed (exit code {code})"),
    }
}

/// The workspace's target dir: `$CARGO_TARGET_DIR` (relative to the root) or `<root>/target`.
pub(crate) fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) => root.join(dir),
        None => root.join("target"),
    }
}

/// Creates the venv `<target>/<name>` if missing and installs `requirements` if they changed;
/// returns its `bin` directory.
pub(crate) fn venv(target: &Path, name: &str, requirements: &[&str]) -> anyhow::Result<PathBuf> {
    let venv = target.join(name);
    let bin = venv.join("bin");
    if !bin.join("python").exists() {
        let python = std::env::var_os("WAKESTEER_PYTHON").unwrap_or_else(|| "python3".into());
        must(
            Command::new(&python).args(["-m", "venv"]).arg(&venv),
            "creating the Python venv (needs python3 >= 3.10 with venv)",
        )?;
    }
    let stamp = venv.join("wakesteer-requirements.txt");
    let wanted = requirements.join("\n");
    if std::fs::read_to_string(&stamp).ok().as_deref() != Some(wanted.as_str()) {
        must(
            Command::new(bin.join("python"))
                .args([
                    "-m",
                    "pip",
                    "install",
                    "--quiet",
                    "--disable-pip-version-check",
                ])
                .args(requirements),
            "installing the Python requirements",
        )?;
        std::fs::write(&stamp, &wanted)
            .with_context(|| format!("cannot write {}", stamp.display()))?;
    }
    Ok(bin)
}

/// The whole task, from the repository root.
pub fn test(root: &Path, extra_pytest_args: Vec<String>) -> anyhow::Result<()> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut failed = Vec::new();

    if let Err(code) =
        run(Command::new(&cargo).args(["test", "--workspace", "--release", "--no-fail-fast"]))?
    {
        failed.push(format!("cargo test (exit code {code})"));
    }

    let target = target_dir(root);
    let bin = venv(&target, "py-venv", &REQUIREMENTS)?;
    let path = std::env::join_paths(std::iter::once(bin.clone()).chain(std::env::split_paths(
        &std::env::var_os("PATH").unwrap_or_default(),
    )))?;
    let venv_dir: OsString = bin.parent().context("venv bin has a parent")?.into();
    must(
        Command::new(bin.join("maturin"))
            .args(["develop", "--release", "--quiet", "--manifest-path"])
            .arg(root.join("python/Cargo.toml"))
            .env("CARGO_TARGET_DIR", &target)
            .env("VIRTUAL_ENV", &venv_dir)
            .env("PATH", &path)
            .env("CARGO", &cargo),
        "building the Python module (maturin develop)",
    )?;
    match run(Command::new(bin.join("python"))
        .args(["-m", "pytest", "python/tests", "-q"])
        .args(extra_pytest_args)
        .env("PATH", &path)
        .current_dir(root))?
    {
        Ok(()) => {}
        Err(5) => failed.push("pytest collected no tests (exit code 5)".into()),
        Err(code) => failed.push(format!("pytest (exit code {code})")),
    }

    if failed.is_empty() {
        eprintln!("xtask test: all stages passed");
        Ok(())
    } else {
        bail!("failed: {}", failed.join("; "))
    }
}
