//! `cargo xtask tidy`: the crate graph of docs/architecture.md, checked (`.ci/run` runs it).
//!
//! For every library crate of the workspace, its normal dependencies as cargo resolves them for
//! that crate alone (`cargo tree -p <crate> -e normal`, the features it builds with) against
//! [`RULES`]: the project crates it may import directly, and the crates it must never link,
//! directly or through another. A crate of the workspace missing from [`RULES`] is an error
//! too, so a new crate is placed in the graph when it is added.

use std::path::Path;
use std::process::Command;

use anyhow::{Context, bail};

/// The project's library crates.
const PROJECT: [&str; 9] = [
    "floris-core",
    "lidar-fit",
    "hinf-tune",
    "farm-controller",
    "wake-dyn-sim",
    "rosco-link",
    "wakesteer",
    "wakesteer-cli",
    "xtask",
];

/// What the command-line and the network bring: never in a library that a program, the Python
/// package or a fuzz target links for its computations.
const FRONT_END: [&str; 6] = [
    "clap",
    "indicatif",
    "anyhow",
    "zmq",
    "zmq-sys",
    "signal-hook",
];

/// One crate's place in the graph.
struct Rule {
    krate: &'static str,
    /// The project crates it may depend on directly.
    may_import: &'static [&'static str],
    /// Crates it must not link at all (its whole normal dependency tree).
    never_links: &'static [&'static str],
}

/// The graph (docs/architecture.md, "Crate map").
const RULES: [Rule; 9] = [
    // The four leaves: no project crate at all, so each works alone (on a real farm's data,
    // in another program); none links the front end.
    Rule {
        krate: "floris-core",
        may_import: &[],
        never_links: &FRONT_END,
    },
    Rule {
        krate: "lidar-fit",
        may_import: &[],
        never_links: &FRONT_END,
    },
    Rule {
        krate: "hinf-tune",
        may_import: &[],
        never_links: &FRONT_END,
    },
    Rule {
        krate: "farm-controller",
        may_import: &[],
        never_links: &FRONT_END,
    },
    // The simulator calls floris-core's wake equations and simulates lidar-fit's lidars.
    Rule {
        krate: "wake-dyn-sim",
        may_import: &["floris-core", "lidar-fit"],
        never_links: &FRONT_END,
    },
    // The ZeroMQ link: farm-controller behind ROSCO's interface, lidar-fit's estimator on
    // raw scans; zmq is its own (it is the server), never the orchestrator's.
    Rule {
        krate: "rosco-link",
        may_import: &["farm-controller", "lidar-fit"],
        never_links: &["clap", "indicatif", "anyhow"],
    },
    // The orchestrator: every computing crate, no front end and no socket.
    Rule {
        krate: "wakesteer",
        may_import: &[
            "floris-core",
            "lidar-fit",
            "hinf-tune",
            "wake-dyn-sim",
            "farm-controller",
        ],
        never_links: &[
            "clap",
            "indicatif",
            "anyhow",
            "zmq",
            "zmq-sys",
            "signal-hook",
            "rosco-link",
        ],
    },
    // The programs: anything of the project.
    Rule {
        krate: "wakesteer-cli",
        may_import: &PROJECT,
        never_links: &[],
    },
    Rule {
        krate: "xtask",
        may_import: &PROJECT,
        never_links: &[],
    },
];

/// The crate names `cargo tree` prints with `args` (one package per line, its name first).
fn cargo_tree(root: &Path, args: &[&str]) -> anyhow::Result<Vec<String>> {
    let out = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
        .current_dir(root)
        .args([
            "tree", "-e", "normal", "--prefix", "none", "--format", "{p}",
        ])
        .args(args)
        .output()
        .with_context(|| format!("running cargo tree {}", args.join(" ")))?;
    if !out.status.success() {
        bail!(
            "cargo tree {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let text = String::from_utf8(out.stdout).context("cargo tree's output is not UTF-8")?;
    Ok(text
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(String::from)
        .collect())
}

/// The normal dependencies of `krate` built alone (without the crate itself), to `depth` if
/// given, sorted.
fn tree(root: &Path, krate: &str, depth: Option<usize>) -> anyhow::Result<Vec<String>> {
    let depth = depth.map(|d| d.to_string());
    let mut args = vec!["-p", krate];
    if let Some(d) = &depth {
        args.extend(["--depth", d.as_str()]);
    }
    let mut names = cargo_tree(root, &args)?;
    names.retain(|n| n != krate);
    names.sort();
    names.dedup();
    Ok(names)
}

/// The workspace's members.
fn members(root: &Path) -> anyhow::Result<Vec<String>> {
    cargo_tree(root, &["--workspace", "--depth", "0"])
}

/// Every violation of `rule` given the crate's direct and transitive dependencies.
fn violations(rule: &Rule, direct: &[String], all: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    for d in direct {
        if PROJECT.contains(&d.as_str()) && !rule.may_import.contains(&d.as_str()) {
            out.push(format!(
                "{} depends on {d}; it may import only {:?}",
                rule.krate, rule.may_import
            ));
        }
    }
    for d in all {
        if rule.never_links.contains(&d.as_str()) {
            out.push(format!(
                "{} links {d}, which it must never link",
                rule.krate
            ));
        }
    }
    out
}

/// Checks the crate graph; an error lists every violation.
pub fn tidy(root: &Path) -> anyhow::Result<()> {
    let mut problems = Vec::new();
    for m in members(root)? {
        if !RULES.iter().any(|r| r.krate == m) {
            problems.push(format!(
                "workspace member {m} has no place in xtask's crate graph (tidy.rs RULES)"
            ));
        }
    }
    for rule in &RULES {
        let direct = tree(root, rule.krate, Some(1))?;
        let all = tree(root, rule.krate, None)?;
        problems.extend(violations(rule, &direct, &all));
        println!(
            "{:<16} imports {:?}",
            rule.krate,
            direct
                .iter()
                .filter(|d| PROJECT.contains(&d.as_str()))
                .collect::<Vec<_>>()
        );
    }
    if !problems.is_empty() {
        bail!("the crate graph is broken:\n  {}", problems.join("\n  "));
    }
    println!("crate graph: every rule holds");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn a_forbidden_import_or_link_is_named() {
        let wakesteer = RULES.iter().find(|r| r.krate == "wakesteer").unwrap();
        let direct = names(&["floris-core", "rosco-link", "serde"]);
        let all = names(&["floris-core", "rosco-link", "serde", "zmq", "clap"]);
        let v = violations(wakesteer, &direct, &all);
        assert_eq!(v.len(), 4, "{v:?}");
        assert!(v[0].contains("wakesteer depends on rosco-link"), "{v:?}");
        assert!(v.iter().any(|m| m.contains("links zmq")), "{v:?}");
        let lidar = RULES.iter().find(|r| r.krate == "lidar-fit").unwrap();
        let v = violations(lidar, &names(&["floris-core"]), &names(&["floris-core"]));
        assert_eq!(v.len(), 1, "{v:?}");
        assert!(violations(lidar, &names(&["nalgebra"]), &names(&["nalgebra"])).is_empty());
    }

    #[test]
    fn every_project_crate_has_a_rule() {
        for p in PROJECT {
            assert!(RULES.iter().any(|r| r.krate == p), "{p}");
        }
    }
}
