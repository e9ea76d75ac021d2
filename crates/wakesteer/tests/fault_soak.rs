//! The closed-loop fault soak, short (issue 13 item 5; the 24 h run is `cargo xtask soak`):
//! the 3×3 FF+FB loop with every fault kind of `[[faults]]` injected, every step checked by
//! `wakesteer::soak::run`. And the `[[faults]]` section's own errors.

use std::collections::BTreeSet;
use std::path::Path;

use wakesteer::config::StudyConfig;
use wakesteer::faults::FaultKind;
use wakesteer::soak;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");

#[test]
fn short_soak_with_every_fault_kind_passes_its_checks() {
    let mut study = StudyConfig::from_path(STUDY).unwrap();
    // 600 s spin-up, one round of every fault (3600 s), 600 s to recover.
    let end_s = 4800.0;
    study.simulation.end_time_s = end_s;
    study.faults = soak::schedule(end_s, 9, study.simulation.spin_up_s);
    study.validate().unwrap();
    let kinds: BTreeSet<_> = study.faults.iter().map(|f| f.kind.key()).collect();
    assert_eq!(kinds.len(), 6, "{kinds:?}");
    let quantities: BTreeSet<_> = study
        .faults
        .iter()
        .filter_map(|f| {
            f.quantity
                .map(|q| (format!("{q:?}"), format!("{:?}", f.value)))
        })
        .collect();
    assert_eq!(quantities.len(), 18, "six quantities x NaN, +inf, -inf");

    let setup = soak::setup(&study, soak::PAPER_GAINS).unwrap();
    let r = soak::run(&setup, &|_| {}).unwrap();
    eprintln!("{}", r.summary());
    assert!(r.violations.is_empty(), "{:#?}", r.violations);
    assert_eq!(r.steps, 4800);
    assert!(r.worst_command_rate_deg_s <= 0.3 + 1e-9);
    assert!(r.non_finite_samples > 0);
    // The checks were not vacuous: a fault took a tracking feedback off, it came back, and the
    // biased vane was rejected and readmitted.
    let dropped: Vec<_> = r
        .outcomes
        .iter()
        .filter(|o| o.fault.kind.drops_feedback(o.fault.quantity) && o.tracking_at_start)
        .collect();
    assert!(
        dropped.iter().any(|o| o.decay_after_s.is_some()),
        "{dropped:#?}"
    );
    assert!(dropped.iter().any(|o| o.resumed_after_end_s.is_some()));
    let shutdown = r
        .outcomes
        .iter()
        .find(|o| o.fault.kind == FaultKind::Shutdown)
        .unwrap();
    assert!(
        shutdown.hold_after_s.is_some_and(|t| t <= 2.0),
        "{shutdown:#?}"
    );
    let vane = r
        .outcomes
        .iter()
        .find(|o| o.fault.kind == FaultKind::VaneBias)
        .unwrap();
    assert!(vane.rejected_after_s.is_some() && vane.readmitted_after_end_s.is_some());
}

fn study_with(faults: &str) -> Result<StudyConfig, wakesteer::StudyError> {
    let text = format!(
        "[farm]\ngrid = {{ rows = 1, columns = 3, spacing_x_d = 7.0, spacing_y_d = 5.0 }}\n{faults}"
    );
    StudyConfig::from_toml_str(&text, Path::new("."))
}

#[test]
fn faults_section_parses_and_errors_name_the_entry_and_key() {
    let ok = study_with(
        "[[faults]]\nkind = \"non_finite\"\nquantity = \"lidar_los\"\nvalue = \"-inf\"\n\
         turbines = [\"T2\"]\nstart_s = 10.0\nend_s = 20.0\n\
         [[faults]]\nkind = \"vane_bias\"\nbias_deg = 5.0\nturbines = [\"T1\", \"T3\"]\n\
         start_s = 0.0\nend_s = 5.0\n",
    )
    .unwrap();
    assert_eq!(ok.faults.len(), 2);
    assert!(ok.faults[0].active(10.0) && !ok.faults[0].active(20.0));
    for (entry, needle) in [
        (
            "kind = \"stuck_yaw\"\nturbines = [\"T4\"]\nstart_s = 0.0\nend_s = 1.0",
            "faults[0].turbines[0]",
        ),
        (
            "kind = \"stuck_yaw\"\nturbines = [\"T1\"]\nstart_s = 5.0\nend_s = 1.0",
            "faults[0].end_s",
        ),
        (
            "kind = \"non_finite\"\nturbines = [\"T1\"]\nstart_s = 0.0\nend_s = 1.0",
            "faults[0].quantity",
        ),
        (
            "kind = \"shutdown\"\nbias_deg = 5.0\nturbines = [\"T1\"]\nstart_s = 0.0\nend_s = 1.0",
            "faults[0].bias_deg",
        ),
        (
            "kind = \"lidar_misalignment\"\noffset_deg = 60.0\nturbines = [\"T1\"]\nstart_s = 0.0\nend_s = 1.0",
            "faults[0].offset_deg",
        ),
        (
            "kind = \"melt\"\nturbines = [\"T1\"]\nstart_s = 0.0\nend_s = 1.0",
            "melt",
        ),
        (
            "kind = \"shutdown\"\nturbine = [\"T1\"]\nstart_s = 0.0\nend_s = 1.0",
            "turbine",
        ),
    ] {
        let e = study_with(&format!("[[faults]]\n{entry}\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{entry}: {e}");
    }
}
