//! `cargo xtask soak [--hours H] [--gains FILE] [--out DIR]`: the closed-loop fault soak
//! (`wakesteer::soak`): the 3×3 FF+FB loop of configs/3x3.toml for H simulated hours (24 by
//! default) with every fault kind injected, every step checked. Writes `DIR/report.json` and
//! `DIR/faults.toml` (the schedule, as `[[faults]]` entries a study file takes; default
//! `out/soak`), prints the figures, and fails if any check failed.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::{Context, bail};
use wakesteer::config::StudyConfig;
use wakesteer::soak;

pub fn soak(root: &Path, args: Vec<String>) -> anyhow::Result<()> {
    let mut hours = 24.0;
    let mut gains_file: Option<PathBuf> = None;
    let mut out = root.join("out/soak");
    let mut it = args.into_iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().with_context(|| format!("{a} needs a value"));
        match a.as_str() {
            "--hours" => {
                let v = value()?;
                hours = v
                    .parse::<f64>()
                    .ok()
                    .filter(|h| h.is_finite() && *h > 0.0 && *h <= 240.0)
                    .with_context(|| format!("--hours {v}: expected a number in (0, 240]"))?;
            }
            "--gains" => gains_file = Some(value()?.into()),
            "--out" => out = value()?.into(),
            other => bail!("soak: unknown option `{other}` (--hours, --gains, --out)"),
        }
    }
    let mut study = StudyConfig::from_path(root.join("configs/3x3.toml"))?;
    let end_s = (hours * 3600.0).round();
    study.simulation.end_time_s = end_s;
    study.faults = soak::schedule(end_s, study.case.farm.len(), study.simulation.spin_up_s);
    study.validate()?;
    let gains = match &gains_file {
        Some(path) => {
            let g = wakesteer::gains::read(path)?;
            farm_controller_gains(g.kp, g.ki)
        }
        None => soak::PAPER_GAINS,
    };
    eprintln!(
        "soak: {hours} h, {} faults, PI kp = {} deg/m, ki = {} deg/(m s) ({})",
        study.faults.len(),
        gains.kp_deg_per_m,
        gains.ki_deg_per_m_s,
        gains_file
            .as_ref()
            .map_or("the paper's".to_string(), |p| p.display().to_string())
    );
    let setup = soak::setup(&study, gains)?;
    let done = AtomicU64::new(0);
    let hour_steps = (3600.0 / study.simulation.dt_s).round().max(1.0) as u64;
    let progress = |n: u64| {
        let d = done.fetch_add(n, Ordering::Relaxed) + n;
        if d.is_multiple_of(hour_steps) {
            eprintln!("soak: {} h simulated", d / hour_steps);
        }
    };
    let report = soak::run(&setup, &progress)?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    std::fs::write(out.join("report.json"), report.to_json())?;
    std::fs::write(out.join("faults.toml"), soak::faults_toml(&study.faults))?;
    println!("{}", report.summary());
    println!("report: {}", out.join("report.json").display());
    if !report.violations.is_empty() {
        for v in report.violations.iter().take(20) {
            eprintln!("FAILED: {v}");
        }
        bail!("soak: {} checks failed", report.violations.len());
    }
    Ok(())
}

fn farm_controller_gains(kp: f64, ki: f64) -> wakesteer::soak::Gains {
    wakesteer::soak::Gains {
        kp_deg_per_m: kp,
        ki_deg_per_m_s: ki,
    }
}
