//! The model-adaptive feedforward (`ffa`, issue 24 item 4) in the closed loop, on the paper's
//! 3×3 in laminar inflow (what it estimates and what it does with it, not averages over
//! turbulence), short runs.

use farm_controller::PiGains;

use farm_controller::adapt::{AdaptiveEvent, Identifiability};
use rayon::prelude::*;
use wakesteer::closed_loop::{Record, RunSpec, Setup, run};
use wakesteer::config::StudyConfig;
use wakesteer::controller::{Case, FixedFeedforward};
use wakesteer::feedforward;
use wakesteer::study::energy;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");

fn short_study(end_time_s: f64) -> StudyConfig {
    let mut study = StudyConfig::from_path(STUDY).unwrap();
    study.turbulence.enabled = false;
    let s = &mut study.simulation;
    s.spin_up_s = 400.0;
    s.setpoint_window_s = 100.0;
    s.error_window_s = 200.0;
    s.end_time_s = end_time_s;
    study.disturbance.start_time_s = end_time_s;
    study.validate().unwrap();
    study
}

fn run_case(study: &StudyConfig, case: Case) -> Record {
    let gains = PiGains {
        kp_deg_per_m: 0.0,
        ki_deg_per_m_s: 0.0,
    };
    run_with_gains(study, case, gains)
}

fn run_with_gains(study: &StudyConfig, case: Case, gains: PiGains) -> Record {
    let optimum = feedforward::optimum(study).unwrap();
    let setup = Setup {
        study: study.clone(),
        fixed: FixedFeedforward::of_optimum(&optimum),
        table: None,
        gains,
        oracle_table: None,
    };
    let spec = RunSpec {
        case,
        cross_wind_mps: 0.0,
        snapshots: false,
        estimate_all: false,
        estimates_from_s: 0.0,
    };
    run(&setup, spec, &|_| {}).unwrap()
}

/// Under a vane bias of +6° with the plant equal to the model, the adaptive feedforward
/// identifies the offset and the gain from the nine wakes (the unyawed last row's gives the
/// offset alone) within 4 of its own standard deviations, logs the estimates coming into use,
/// and steers for the true direction: its gain over BL is within 1 pp of FF's, which holds
/// its yaws against the true 270° (measured on this laminar run: FF +8.98 %, FFA +8.86 % over
/// 2400 s). Its yaws are never NaN.
#[test]
fn ffa_identifies_a_vane_bias_and_steers_for_the_true_direction() {
    let mut study = short_study(2400.0);
    study.plant.vane_bias_deg = 6.0;
    let runs: Vec<Record> = [Case::Bl, Case::Ff, Case::Ffa]
        .into_par_iter()
        .map(|c| run_case(&study, c))
        .collect();
    let ffa = &runs[2];
    let e = ffa.adaptive_estimate.unwrap();
    println!("{e:?}");
    for l in &ffa.adaptive_log {
        println!("{l:?}");
    }
    assert_eq!(e.identifiability, Identifiability::Identified, "{e:?}");
    assert!((e.offset_deg - 6.0).abs() < 4.0 * e.offset_std_deg, "{e:?}");
    assert!((e.deflection_gain - 1.0).abs() < 4.0 * e.gain_std, "{e:?}");
    assert!(
        ffa.adaptive_log
            .iter()
            .any(|l| l.message.starts_with("estimates in use")),
        "{:?}",
        ffa.adaptive_log
    );
    assert!(ffa.yaw_deg.iter().flatten().all(|y| y.is_finite()));
    let gain = |r: &Record| {
        100.0 * (energy(r, &study).total_mwh / energy(&runs[0], &study).total_mwh - 1.0)
    };
    let (ff, ffa_gain) = (gain(&runs[1]), gain(ffa));
    println!("gain over BL: FF {ff:.2} %, FFA {ffa_gain:.2} %");
    assert!(ffa_gain > ff - 1.0, "FF {ff} %, FFA {ffa_gain} %");
}

/// With the model's upstream wakes in the fit (`[lidar] upstream_background`) the background
/// is predicted at the direction the wakes travel, the measured one less the offset in use
/// (`WakeEstimator::set_direction_offset_deg`), so the vane bias does not pull the estimates
/// toward where the biased vane puts the upstream wakes: the +6° offset stays within 4 of its
/// standard deviations (measured 5.70 ± 0.13°, gain 0.903 ± 0.053; predicted at the measured
/// direction 5.24 ± 0.13°, 5.7 σ off, gain 0.874).
#[test]
fn ffa_with_the_upstream_background_still_identifies_a_vane_bias() {
    let mut study = short_study(2400.0);
    study.plant.vane_bias_deg = 6.0;
    study.lidar.upstream_background = true;
    let e = run_case(&study, Case::Ffa).adaptive_estimate.unwrap();
    println!("{e:?}");
    assert_eq!(e.identifiability, Identifiability::Identified, "{e:?}");
    assert!((e.offset_deg - 6.0).abs() < 4.0 * e.offset_std_deg, "{e:?}");
    assert!((e.deflection_gain - 1.0).abs() < 4.0 * e.gain_std, "{e:?}");
}

/// A divergent estimate falls back to the model's values with a logged event: here the
/// divergence limit on the offset is set below the 6° bias the estimator finds.
#[test]
fn ffa_falls_back_to_the_model_on_a_divergent_estimate_and_logs_it() {
    let mut study = short_study(1200.0);
    study.plant.vane_bias_deg = 6.0;
    study.feedforward.adaptive.max_offset_deg = 3.0;
    study.validate().unwrap();
    let ffa = run_case(&study, Case::Ffa);
    let diverged: Vec<_> = ffa
        .adaptive_log
        .iter()
        .filter(|l| l.message.starts_with("estimate diverged"))
        .collect();
    println!("{diverged:?}");
    assert!(!diverged.is_empty(), "{:?}", ffa.adaptive_log);
    let fell_back = ffa
        .adaptive_updates
        .iter()
        .filter(|u| matches!(u.event, Some(AdaptiveEvent::Diverged { .. })));
    for u in fell_back {
        assert_eq!((u.offset_deg, u.deflection_gain), (0.0, 1.0), "{u:?}");
    }
    assert!(ffa.yaw_deg.iter().flatten().all(|y| y.is_finite()));
}

/// Bad adaptive keys name the key and the value.
#[test]
fn bad_adaptive_keys_are_refused_by_name() {
    let grid = "[farm]\ngrid = { rows = 1, columns = 2, spacing_x_d = 5.0, spacing_y_d = 5.0 }\n";
    for (key, value) in [
        ("update_period_s", "0.0"),
        ("update_period_s", "nan"),
        ("max_offset_deg", "-1.0"),
        ("estimator.forgetting_time_s", "0.0"),
        ("estimator.forgetting_time_s", "-5.0"),
    ] {
        let (section, leaf) = match key.rsplit_once('.') {
            Some((s, l)) => (format!("feedforward.adaptive.{s}"), l),
            None => ("feedforward.adaptive".to_string(), key),
        };
        let text = format!("{grid}[{section}]\n{leaf} = {value}\n");
        let e = StudyConfig::from_toml_str(&text, std::path::Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(leaf) && e.to_lowercase().contains(value.trim_end_matches(".0")),
            "{key} = {value}: {e}"
        );
    }
}

/// FFA+FB (`ffa_fb`): the adaptive feedforward with a PI (`configs/design.toml` on this
/// shortened laminar study) holding the adapted model's wake centres, the plant's deflection
/// ×1.3 and, apart, a +6° vane bias. It runs without a NaN yaw; its PI acts (its correction's
/// mean magnitude over the last 600 s exceeds 0.5° on some fed-back turbine, FFA's is 0); the
/// estimator, fed the yaw the nacelles really have, still finds the plant's gain within 4 of
/// its standard deviations (fed the feedforward's yaw it would see the PI's moves as the
/// model being right); and the PI holds the adapted set-points in the study's (flow) frame:
/// the mean |estimate − set-point| over the last 600 s is below 3 m, where a set-point in the
/// wrong frame under the 6° bias would be 3 D·tan 6° ≈ 56 m off.
#[test]
fn ffa_fb_holds_the_adapted_setpoints_and_its_pi_acts() {
    let design_study = short_study(2400.0);
    let seed_data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");
    let d = wakesteer::design::run(
        &design_study,
        &wakesteer::config::DesignConfig::default(),
        Some(std::path::Path::new(seed_data)),
        &wakesteer::study::Quiet,
    )
    .unwrap();
    let gains = PiGains {
        kp_deg_per_m: d.gains.kp,
        ki_deg_per_m_s: d.gains.ki,
    };
    println!("gains {gains:?}");
    let mut stronger = short_study(2400.0);
    stronger.plant.deflection_scale = 1.3;
    let mut biased = short_study(2400.0);
    biased.plant.vane_bias_deg = 6.0;
    let plants = [(stronger, "deflection x1.3"), (biased, "vane bias +6 deg")];
    let jobs: Vec<(usize, Case)> = (0..plants.len())
        .flat_map(|p| [(p, Case::Ffa), (p, Case::FfaFb)])
        .collect();
    let runs: Vec<Record> = jobs
        .par_iter()
        .map(|&(p, case)| run_with_gains(&plants[p].0, case, gains))
        .collect();
    let window_s = 600.0;
    for (p, (study, name)) in plants.iter().enumerate() {
        let (ffa, fb) = (&runs[2 * p], &runs[2 * p + 1]);
        assert!(fb.yaw_deg.iter().flatten().all(|y| y.is_finite()), "{name}");
        let included = wakesteer::closed_loop::feedback_mask(study).unwrap();
        let t_end = *fb.time_s.last().unwrap();
        // Per fed-back turbine, the mean |correction| over the window (deg).
        let correction = |r: &Record| -> Vec<f64> {
            (0..included.len())
                .filter(|&k| included[k])
                .map(|k| {
                    let late: Vec<f64> = r
                        .time_s
                        .iter()
                        .zip(&r.feedback_yaw_deg[k])
                        .filter(|(t, _)| **t > t_end - window_s)
                        .map(|(_, c)| c.abs())
                        .collect();
                    late.iter().sum::<f64>() / late.len() as f64
                })
                .collect()
        };
        let (of_ffa, of_fb) = (correction(ffa), correction(fb));
        println!("{name}: mean |correction| FFA {of_ffa:.2?}, FFA+FB {of_fb:.2?}");
        assert!(of_ffa.iter().all(|c| *c == 0.0), "{name}: {of_ffa:?}");
        assert!(of_fb.iter().any(|c| *c > 0.5), "{name}: {of_fb:?}");
        println!("{name}: FFA {:?}", ffa.adaptive_estimate.unwrap());
        let e = fb.adaptive_estimate.unwrap();
        println!("{name}: FFA+FB {e:?}");
        let true_gain = study.plant.deflection_scale;
        assert!(
            (e.deflection_gain - true_gain).abs() < 4.0 * e.gain_std,
            "{name}: {e:?}"
        );
        let tracking = wakesteer::figures::tracking(fb, window_s, &included, study.lidar.frame)
            .expect("FFA+FB holds set-points");
        println!("{name}: tracking {tracking:?}");
        assert!(tracking.bias_m < 3.0, "{name}: {tracking:?}");
        let mwh = |r: &Record| energy(r, study).total_mwh;
        println!("{name}: FFA {:.4} MWh, FFA+FB {:.4} MWh", mwh(ffa), mwh(fb));
    }
}
