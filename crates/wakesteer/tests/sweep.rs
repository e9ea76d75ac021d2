//! The sweep's bookkeeping (`wakesteer::sweep`, `wakesteer sweep`, `cargo xtask sweep`) on a
//! reduced grid of the paper's 3×3 (turbulent, so the seeds differ): 2 seeds, one cross-wind,
//! one plant deflection scale, a short run. Every row of the grid is there once with both
//! seeds' energies; each row's mean, std and gain over BL are those energies paired with BL's
//! by seed (recomputed here); BL's own gain is 0.

use std::time::Instant;

use farm_controller::PiGains;
use wakesteer::config::StudyConfig;
use wakesteer::study::Quiet;
use wakesteer::sweep::{Row, SeedEnergy, sweep};

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");
const CROSS_WIND_MPS: f64 = 0.5;
const DEFLECTION_SCALE: f64 = 1.3;
const CONTROLLERS: [&str; 6] = ["bl", "ff", "ff_fb", "ff_fb_flow", "ffs", "ffs_fb"];
const MISMATCH_CONTROLLERS: [&str; 4] = ["bl", "ff", "ff_fb", "ff_fb_flow"];

fn reduced_study() -> StudyConfig {
    let mut study = StudyConfig::from_path(STUDY).unwrap();
    study.sweep.cross_winds_mps = vec![CROSS_WIND_MPS];
    study.sweep.seeds = 2;
    study.sweep.deflection_scales = vec![DEFLECTION_SCALE];
    study.feedforward.table_directions_deg = [265.0, 275.0, 5.0];
    let s = &mut study.simulation;
    s.spin_up_s = 200.0;
    s.setpoint_window_s = 100.0;
    s.error_window_s = 200.0;
    s.end_time_s = 500.0;
    study.disturbance.start_time_s = 250.0;
    study.validate().unwrap();
    study
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, v.sqrt())
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn reduced_sweep_rows_are_complete_and_gains_are_paired_by_seed() {
    let started = Instant::now();
    let study = reduced_study();
    // The design's gains (docs/validation.md); any stabilising PI does for the bookkeeping.
    let gains = PiGains {
        kp_deg_per_m: 8.73e-2,
        ki_deg_per_m_s: 5.25e-3,
    };
    let result = sweep(&study, gains, &Quiet).unwrap();
    let seeds = [study.seed, study.seed + 1];

    // The grid: the cross-wind scenario's 6 controllers on the study's plant, then the scaled
    // plant's 4 controllers for each set-point source — each once.
    let mut expected: Vec<(&str, f64, f64, &str, &str)> = CONTROLLERS
        .iter()
        .map(|&c| ("crosswind", CROSS_WIND_MPS, 1.0, "open_loop", c))
        .collect();
    for setpoints in ["model", "open_loop"] {
        for &c in &MISMATCH_CONTROLLERS {
            expected.push(("mismatch", 0.0, DEFLECTION_SCALE, setpoints, c));
        }
    }
    let key = |r: &Row| {
        (
            r.scenario,
            r.cross_wind_mps,
            r.deflection_scale,
            r.setpoints,
            r.controller,
        )
    };
    let keys: Vec<_> = result.rows.iter().map(key).collect();
    assert_eq!(keys, expected);

    let bl_of = |r: &Row| {
        result
            .rows
            .iter()
            .find(|b| {
                b.controller == "bl"
                    && (b.scenario, b.setpoints) == (r.scenario, r.setpoints)
                    && close(b.cross_wind_mps, r.cross_wind_mps)
                    && close(b.deflection_scale, r.deflection_scale)
            })
            .expect("the row's BL")
    };
    for r in &result.rows {
        let by_seed: Vec<u64> = r.energy_mwh_by_seed.iter().map(|e| e.seed).collect();
        assert_eq!(by_seed, seeds, "{r:?}");
        assert_eq!(r.seeds, 2);
        let energies: Vec<f64> = r.energy_mwh_by_seed.iter().map(|e| e.energy_mwh).collect();
        assert!(energies.iter().all(|&e| e.is_finite() && e > 0.0), "{r:?}");
        let (e, es) = mean_std(&energies);
        assert!(
            close(r.energy_mwh_mean, e) && close(r.energy_mwh_std, es),
            "{r:?}"
        );

        let bl = bl_of(r);
        let paired = |s: &SeedEnergy| {
            let b = bl
                .energy_mwh_by_seed
                .iter()
                .find(|b| b.seed == s.seed)
                .unwrap();
            100.0 * (s.energy_mwh / b.energy_mwh - 1.0)
        };
        let gains: Vec<f64> = r.energy_mwh_by_seed.iter().map(paired).collect();
        let (g, gs) = mean_std(&gains);
        assert!(close(r.gain_pct_mean, g), "{r:?}: gain {g} paired by seed");
        assert!(close(r.gain_pct_std, gs), "{r:?}: gain std {gs}");
        if r.controller == "bl" {
            assert_eq!((r.gain_pct_mean, r.gain_pct_std), (0.0, 0.0), "{r:?}");
            assert_eq!(r.wake_error_rms_m_mean, None);
        } else {
            // Pairing across seeds would give another gain: the pairing is tested.
            let crossed = 100.0
                * (r.energy_mwh_by_seed[0].energy_mwh / bl.energy_mwh_by_seed[1].energy_mwh - 1.0);
            assert!(!close(crossed, gains[0]), "{r:?}: seeds do not differ");
        }
    }
    // The seeds differ (turbulence), so the pairing matters.
    let bl = &result.rows[0];
    assert!(!close(
        bl.energy_mwh_by_seed[0].energy_mwh,
        bl.energy_mwh_by_seed[1].energy_mwh
    ));
    eprintln!("reduced sweep: {:.1} s", started.elapsed().as_secs_f64());
}
