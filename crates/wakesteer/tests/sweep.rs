//! The sweep's bookkeeping (`wakesteer::sweep`, `wakesteer sweep`, `cargo xtask sweep`) on a
//! reduced grid of the paper's 3×3 (turbulent, so the runs differ): one variant of every
//! family, six controllers (BL, FF, FF+FB in the reference frame, FFS+FB in the flow frame,
//! the model-adaptive FF and the oracle), two antithetic pairs, a short run. Every row of the grid is there once with its
//! four runs' energies; each row's mean, std, standard error and gain over BL are those
//! energies paired with BL's of the same variant run by run (recomputed here); BL's own gain
//! is 0; every parameter a family does not vary is the study's; the oracle fractions and the
//! targets' verdicts are the rows' own numbers; the JSON rows have the flat keys.

use std::time::Instant;

use farm_controller::PiGains;
use wake_dyn_sim::DirectionDrift;
use wakesteer::config::{StudyConfig, YawReference};
use wakesteer::scenario::{ConditionSpec, Scenario, SweepController};
use wakesteer::study::Quiet;
use wakesteer::sweep::{Row, SeedEnergy, Setpoints, sweep};

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");
const CROSS_WIND_MPS: f64 = 0.5;
const DEFLECTION_SCALE: f64 = 1.3;
const VANE_BIAS_DEG: f64 = 6.0;
const EXPANSION_SCALE: f64 = 1.2;
const DROPOUT: f64 = 0.5;
const WIND_SPEED_MPS: f64 = 10.0;
const RAMP_DEG: f64 = 10.0;
const CONTROLLERS: [SweepController; 6] = [
    SweepController::Bl,
    SweepController::Ff,
    SweepController::FfFb,
    SweepController::FfsFb,
    SweepController::Ffa,
    SweepController::Oracle,
];

fn reduced_study() -> StudyConfig {
    let mut study = StudyConfig::from_path(STUDY).unwrap();
    let sw = &mut study.sweep;
    sw.controllers = CONTROLLERS.to_vec();
    sw.cross_winds_mps = vec![CROSS_WIND_MPS];
    sw.seeds = 4;
    sw.antithetic = true;
    sw.deflection_scales = vec![DEFLECTION_SCALE];
    sw.vane_biases_deg = vec![VANE_BIAS_DEG];
    sw.drifts = vec![DirectionDrift::Ramp {
        start_time_s: 250.0,
        ramp_deg: RAMP_DEG,
        ramp_s: 100.0,
    }];
    sw.expansion_scales = vec![EXPANSION_SCALE];
    sw.dropout_probabilities = vec![DROPOUT];
    sw.conditions = vec![ConditionSpec {
        wind_speed_mps: Some(WIND_SPEED_MPS),
        turbulence_intensity: None,
    }];
    study.feedforward.table_directions_deg = [265.0, 275.0, 5.0];
    // The ramp turns the flow 10°: the oracle's table covers it.
    study.feedforward.oracle_directions_deg = [262.0, 282.0, 1.0];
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

/// The parameter a family varies, as the row shows it (the study's elsewhere).
fn varied(r: &Row) -> f64 {
    let p = &r.params;
    match r.scenario {
        Scenario::Crosswind => p.cross_wind_mps,
        Scenario::Mismatch => p.deflection_scale,
        Scenario::VaneBias => p.vane_bias_deg,
        Scenario::DirectionDrift => p.drift.and_then(|d| d.ramp_deg).unwrap_or(f64::NAN),
        Scenario::RecoveryMismatch => p.expansion_scale,
        Scenario::LidarDropout => p.dropout_probability,
        Scenario::Conditions => p.wind_speed_mps,
    }
}

#[test]
fn reduced_sweep_rows_are_complete_and_gains_are_paired_by_run() {
    let started = Instant::now();
    let study = reduced_study();
    // The design's gains (docs/validation.md); any stabilising PI does for the bookkeeping.
    let gains = PiGains {
        kp_deg_per_m: 8.73e-2,
        ki_deg_per_m_s: 5.25e-3,
    };
    let result = sweep(&study, gains, &Quiet).unwrap();
    let runs = [
        (study.seed, false),
        (study.seed, true),
        (study.seed + 1, false),
        (study.seed + 1, true),
    ];

    // The grid: every family's one variant, every controller once; the feedback controllers
    // of the mismatch families once per set-point source.
    let families = [
        (Scenario::Crosswind, CROSS_WIND_MPS, false),
        (Scenario::Mismatch, DEFLECTION_SCALE, true),
        (Scenario::VaneBias, VANE_BIAS_DEG, false),
        (Scenario::DirectionDrift, RAMP_DEG, false),
        (Scenario::RecoveryMismatch, EXPANSION_SCALE, true),
        (Scenario::LidarDropout, DROPOUT, false),
        (Scenario::Conditions, WIND_SPEED_MPS, false),
    ];
    let mut expected = Vec::new();
    for (scenario, value, both) in families {
        for c in CONTROLLERS {
            let (case, _) = c.case_and_frame();
            let sources: &[Setpoints] = if both && case.feedback() {
                &[Setpoints::OpenLoop, Setpoints::Model]
            } else {
                &[Setpoints::OpenLoop]
            };
            for &s in sources {
                let labelled = !matches!(c, SweepController::Ffa | SweepController::Oracle);
                expected.push((scenario, value, labelled.then_some(s), c));
            }
        }
    }
    let keys: Vec<_> = result
        .rows
        .iter()
        .map(|r| (r.scenario, varied(r), r.setpoints, r.controller))
        .collect();
    assert_eq!(keys, expected);

    // Every parameter a family does not vary is the study's.
    let flow = study.flow();
    for r in &result.rows {
        let p = &r.params;
        let s = r.scenario;
        let neutral = |family: Scenario, value: f64, study_value: f64| {
            s == family || close(value, study_value)
        };
        assert!(neutral(Scenario::Crosswind, p.cross_wind_mps, 0.0), "{r:?}");
        assert!(
            neutral(Scenario::Mismatch, p.deflection_scale, 1.0),
            "{r:?}"
        );
        assert!(neutral(Scenario::VaneBias, p.vane_bias_deg, 0.0), "{r:?}");
        assert!(neutral(Scenario::RecoveryMismatch, p.expansion_scale, 1.0));
        assert!(neutral(
            Scenario::LidarDropout,
            p.dropout_probability,
            study.lidar.scan_dropout_probability
        ));
        assert!(neutral(
            Scenario::Conditions,
            p.wind_speed_mps,
            flow.wind_speed_mps
        ));
        assert!(close(p.turbulence_intensity, flow.turbulence_intensity));
        assert_eq!(p.drift.is_some(), s == Scenario::DirectionDrift, "{r:?}");
        let vane = matches!(s, Scenario::VaneBias | Scenario::DirectionDrift);
        assert_eq!(
            p.yaw_reference,
            if vane {
                YawReference::Vane
            } else {
                YawReference::Ground
            },
            "{r:?}"
        );
    }

    let bl_of = |r: &Row| {
        result
            .rows
            .iter()
            .find(|b| {
                b.controller == SweepController::Bl
                    && b.scenario == r.scenario
                    && b.params == r.params
            })
            .expect("the row's BL")
    };
    for r in &result.rows {
        let by_run: Vec<(u64, bool)> = r
            .energy_mwh_by_seed
            .iter()
            .map(|e| (e.seed, e.antithetic))
            .collect();
        assert_eq!(by_run, runs, "{r:?}");
        assert_eq!(r.seeds, 4);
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
                .find(|b| (b.seed, b.antithetic) == (s.seed, s.antithetic))
                .unwrap();
            100.0 * (s.energy_mwh / b.energy_mwh - 1.0)
        };
        let gains: Vec<f64> = r.energy_mwh_by_seed.iter().map(paired).collect();
        let (g, gs) = mean_std(&gains);
        assert!(close(r.gain_pct_mean, g), "{r:?}: gain {g} paired by run");
        assert!(close(r.gain_pct_std, gs), "{r:?}: gain std {gs}");
        // The standard error over the two pair means.
        let pairs = [0.5 * (gains[0] + gains[1]), 0.5 * (gains[2] + gains[3])];
        let sem = (pairs[0] - pairs[1]).abs() / 2.0;
        assert!(close(r.gain_pct_sem, sem), "{r:?}: SEM {sem}");
        // The fraction of the oracle's gain in the same variant, where the oracle gains.
        let oracle = result
            .rows
            .iter()
            .find(|o| {
                o.controller == SweepController::Oracle
                    && o.scenario == r.scenario
                    && o.params == r.params
            })
            .expect("the row's oracle");
        let expected = (!matches!(r.controller, SweepController::Bl | SweepController::Oracle)
            && oracle.gain_pct_mean > 0.0)
            .then(|| r.gain_pct_mean / oracle.gain_pct_mean);
        assert_eq!(r.oracle_fraction, expected, "{r:?}");
        // FF holds its nacelles (no travel once they reach it), the feedback moves them.
        let travel = r.yaw_travel_deg_mean;
        assert!(travel.is_finite() && travel >= 0.0, "{r:?}");
        if r.controller.case_and_frame().0.feedback() {
            assert!(travel > 0.0, "{r:?}");
        }
        if r.controller == SweepController::Bl {
            assert_eq!(
                (r.gain_pct_mean, r.gain_pct_std, r.gain_pct_sem),
                (0.0, 0.0, 0.0),
                "{r:?}"
            );
            assert_eq!(r.wake_bias_flow_m_mean, None);
            assert_eq!(r.wake_error_rms_reference_m_mean, None);
        } else {
            // FF and FFS track in both frames (one run, both estimates), a feedback in the
            // frame it holds only (`ff_fb` the reference frame, the others the study's flow
            // frame); ffa and the oracle hold none.
            let tracking = [
                (
                    r.wake_bias_flow_m_mean,
                    r.wake_error_rms_flow_m_mean,
                    "flow",
                ),
                (
                    r.wake_bias_reference_m_mean,
                    r.wake_error_rms_reference_m_mean,
                    "reference",
                ),
            ];
            for (bias, rms, frame) in tracking {
                let held = match r.controller {
                    SweepController::FfFb => "reference",
                    c if c.case_and_frame().0.feedback() => "flow",
                    _ => frame,
                };
                if matches!(r.controller, SweepController::Ffa | SweepController::Oracle)
                    || held != frame
                {
                    assert_eq!((bias, rms), (None, None), "{r:?}");
                } else {
                    let (bias, rms) = (bias.expect("a bias"), rms.expect("an RMS"));
                    assert!(bias >= 0.0 && rms >= bias, "{r:?}");
                }
            }
            // Pairing across runs would give another gain: the pairing is tested.
            let crossed = 100.0
                * (r.energy_mwh_by_seed[0].energy_mwh / bl.energy_mwh_by_seed[1].energy_mwh - 1.0);
            assert!(!close(crossed, gains[0]), "{r:?}: runs do not differ");
        }
    }
    // The antithetic partner is another turbulence, so the pairing matters.
    let bl = &result.rows[0];
    assert!(!close(
        bl.energy_mwh_by_seed[0].energy_mwh,
        bl.energy_mwh_by_seed[1].energy_mwh
    ));
    // The targets: the best non-oracle controller against the oracle and ffa against the
    // better feedforward in every variant, ffa's margin in the mismatch and vane-bias ones;
    // each verdict's figures are its rows' and its verdict the 2-SEM rule on them.
    let count = |t: &str| result.targets.iter().filter(|v| v.target == t).count();
    assert_eq!(count("best_vs_oracle"), families.len());
    assert_eq!(count("ffa_vs_feedforward"), families.len());
    assert_eq!(count("ffa_beyond_feedforward"), 2);
    for v in &result.targets {
        let d = v.value - v.threshold;
        let met = if v.target == "fb_bias_below_ff" {
            d <= 2.0 * v.sem
        } else {
            d >= -2.0 * v.sem
        };
        // The mean difference is the difference of the means up to rounding.
        assert!(
            met == v.met || (d.abs() - 2.0 * v.sem).abs() < 1e-9,
            "{v:?}"
        );
        // A feedback's bias is held to FF's in the frame it holds, never in the other.
        if v.target == "fb_bias_below_ff" {
            let held = if v.subject.starts_with("ff_fb ") {
                "(reference frame)"
            } else {
                "(flow frame)"
            };
            assert!(v.subject.contains(held), "{v:?}");
        }
        if v.target == "best_vs_oracle" {
            let in_v = |r: &&Row| wakesteer::sweep::variant_label(r) == v.variant;
            let rows: Vec<&Row> = result.rows.iter().filter(in_v).collect();
            let best = rows
                .iter()
                .filter(|r| r.controller != SweepController::Oracle)
                .map(|r| r.gain_pct_mean)
                .fold(f64::NEG_INFINITY, f64::max);
            let oracle = rows
                .iter()
                .find(|r| r.controller == SweepController::Oracle)
                .unwrap();
            assert!(close(v.value, best), "{v:?}");
            assert!(close(v.threshold, 0.8 * oracle.gain_pct_mean), "{v:?}");
        }
    }
    // One variance ratio per family and one for all.
    assert_eq!(result.variance_reduction.len(), families.len() + 1);
    assert!(
        result
            .variance_reduction
            .iter()
            .all(|v| v.variance_ratio.is_finite() && v.variance_ratio >= 0.0)
    );

    // The JSON rows: the flat keys, the drift an object with every parameter key.
    let json = serde_json::to_value(&result).unwrap();
    let mut keys: Vec<&str> = json["rows"][0]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    let mut want = vec![
        "scenario",
        "cross_wind_mps",
        "deflection_scale",
        "expansion_scale",
        "vane_bias_deg",
        "dropout_probability",
        "wind_speed_mps",
        "turbulence_intensity",
        "drift",
        "yaw_reference",
        "setpoints",
        "controller",
        "seeds",
        "energy_mwh_mean",
        "energy_mwh_std",
        "energy_mwh_by_seed",
        "gain_pct_mean",
        "gain_pct_std",
        "gain_pct_sem",
        "oracle_fraction",
        "wake_bias_flow_m_mean",
        "wake_bias_reference_m_mean",
        "wake_error_rms_flow_m_mean",
        "wake_error_rms_reference_m_mean",
        "yaw_travel_deg_mean",
        "time_at_bound_pct",
    ];
    want.sort_unstable();
    assert_eq!(keys, want);
    let drift = json["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["scenario"] == "direction_drift")
        .unwrap()["drift"]
        .clone();
    assert_eq!(drift["kind"], "ramp");
    assert_eq!(drift["ramp_deg"], RAMP_DEG);
    for k in ["std_deg", "time_scale_s"] {
        assert!(drift[k].is_null(), "{drift}");
    }
    assert_eq!(json["rows"][0]["drift"], serde_json::Value::Null);
    eprintln!("reduced sweep: {:.1} s", started.elapsed().as_secs_f64());
}

/// The sweep's lidars of FF and FFS scan only from a lead-in before the tracking window
/// (`sweep::tracking_lead_in_start_s`): the plant is the same bits, the estimates before it
/// are missing, and the tracking figures over the window match the run that scanned
/// throughout to what the flow axis's start leaves after five time constants (a start at most
/// 5° off, e⁻⁵ of it, 3 D downstream); a controller that feeds its estimates back scans from
/// the start whatever it is asked.
#[test]
fn scanning_only_for_the_tracking_window_leaves_the_plant_and_the_figures() {
    use wakesteer::closed_loop::{RunSpec, feedback_mask, run};
    use wakesteer::controller::Case;
    use wakesteer::figures::run_figures;

    let mut study = reduced_study();
    study.lidar.flow_time_constant_s = 20.0;
    let from_s = wakesteer::sweep::tracking_lead_in_start_s(&study);
    assert!(from_s > 0.0, "{from_s}");
    let gains = PiGains {
        kp_deg_per_m: 8.73e-2,
        ki_deg_per_m_s: 5.25e-3,
    };
    let setup = wakesteer::study::prepare(&study, gains, &Quiet)
        .unwrap()
        .setup;
    let mask = feedback_mask(&study).unwrap();
    let d = study.case.farm.turbine(0).rotor_diameter_m;
    let tolerance_m = 3.0 * d * (5f64.to_radians() * (-5f64).exp()).sin();
    for case in [Case::Ff, Case::Ffs, Case::FfFb] {
        let spec = |estimates_from_s| RunSpec {
            case,
            cross_wind_mps: CROSS_WIND_MPS,
            snapshots: false,
            estimate_all: false,
            estimates_from_s,
        };
        let full = run(&setup, spec(0.0), &|_| {}).unwrap();
        let late = run(&setup, spec(from_s), &|_| {}).unwrap();
        let bits = |v: &[Vec<f64>]| -> Vec<Vec<u64>> {
            v.iter()
                .map(|x| x.iter().map(|y| y.to_bits()).collect())
                .collect()
        };
        assert!(full.farm_power_w == late.farm_power_w, "{case:?}");
        assert!(bits(&full.yaw_deg) == bits(&late.yaw_deg), "{case:?}");
        if case.feedback() {
            let same = bits(&full.wake_estimate_m) == bits(&late.wake_estimate_m);
            assert!(same, "{case:?}");
            continue;
        }
        let k = mask.iter().position(|&on| on).unwrap();
        let before = late.time_s.iter().zip(&late.wake_estimate_m[k]);
        assert!(
            before
                .filter(|(t, _)| **t <= from_s)
                .all(|(_, e)| e.is_nan())
        );
        let (f, l) = (
            run_figures(&full, &study, &mask),
            run_figures(&late, &study, &mask),
        );
        for frame in [lidar_fit::Frame::Flow, lidar_fit::Frame::Reference] {
            let (a, b) = (f.tracking(frame).unwrap(), l.tracking(frame).unwrap());
            assert!(
                (a.bias_m - b.bias_m).abs() <= tolerance_m
                    && (a.rms_m - b.rms_m).abs() <= tolerance_m,
                "{case:?} {frame:?}: {a:?} vs {b:?} (±{tolerance_m} m)"
            );
        }
    }
}
