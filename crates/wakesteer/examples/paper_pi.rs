//! The 3×3 study with the paper's own PI (issue 5): how does it come out when the feedback is
//! the slow PI of Raach et al. instead of our H∞ design?
//!
//! 1. The paper's PI is *fitted* to its controller Bode plot (`../shared/data/
//!    controller_bode_{mag,phase}.csv`), K(jω) = Kp + Ki/(jω), by linear least squares on each
//!    published table at its own points (no interpolation between the two grids).
//! 2. A gains file for it on the seed plant (the paper's identified plant, fitted by
//!    `wakesteer design --plant seed`, which the study's Nyquist check needs): the seed design's
//!    file with kp/ki replaced by the fitted ones, κ and margins recomputed for them.
//! 3. Our PI: the identified design (`wakesteer design`, `configs/design.toml`) run into this
//!    example's own directory, so concurrent re-runs of `out/design` do not matter.
//! 4. The study with the paper's PI (`wakesteer study configs/3x3.toml --gains FILE --out
//!    out/sim-3x3-paper-pi`, the same code path: its table, CSV and PNGs there); then the
//!    feedback cases again with our PI on the same preparation and inflow. A side-by-side
//!    table (energies, wake-centre RMS error, T1's yaw) in
//!    `out/sim-3x3-paper-pi/comparison.md`.
//!
//! ```text
//! cargo run -p wakesteer --release --example paper_pi
//! ```

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use farm_controller::PiGains;
use hinf_tune::{BodeData, ControlLaw, Criterion, Plant, Problem, Structure, Tf, Weights};
use rayon::prelude::*;
use wakesteer::closed_loop::{self, RunSpec};
use wakesteer::config::{CrossWindSign, DesignConfig, StudyConfig};
use wakesteer::controller::Case;
use wakesteer::design::{self, DesignResult};
use wakesteer::gains::Gains;
use wakesteer::study::{self, CaseRun, Progress, Quiet};
use wakesteer::tasks::{self, Paths, SimResult};

/// The tasks' progress as one line per stage on stderr (the CLI's bars are wakesteer-cli's).
struct Stages;

impl Progress for Stages {
    fn stage(&self, name: &str, len: u64) {
        eprintln!("{name} ({len})");
    }
    fn inc(&self, _: u64) {}
    fn finish(&self) {}
}

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
const SHARED_DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

/// The PI as the paper's text prints it (Kp = 3.94e-4, Ki = 0.0014): shown beside the fit and
/// checked against it in the tests, never used in a computation.
const PAPER_STATED_PI: [f64; 2] = [3.94e-4, 0.0014];

/// Fitting a PI to published Bode data.
mod pi_fit {
    use hinf_tune::BodeData;

    /// K(s) = Kp + Ki/s fitted to a Bode table, with how well it reproduces the published points.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct PiFit {
        /// Kp (the table's units, here deg/m).
        pub kp: f64,
        /// Ki (per second, here deg/(m s)).
        pub ki: f64,
        /// Largest |fitted − published| magnitude over the magnitude table (dB).
        pub max_mag_err_db: f64,
        /// Largest |fitted − published| phase over the phase table (deg).
        pub max_phase_err_deg: f64,
    }

    /// Why a table is not a PI's.
    #[derive(Debug, thiserror::Error)]
    #[non_exhaustive]
    pub enum PiFitError {
        /// A phase a PI with Kp > 0, Ki ≥ 0 cannot have.
        #[error(
            "phase_deg[{index}] = {value} deg at {freq_hz} Hz: a PI with Kp > 0, Ki >= 0 has its phase in (-90, 0] deg"
        )]
        PhaseNotPi {
            /// Row of the phase table (0-based).
            index: usize,
            /// Its frequency (Hz).
            freq_hz: f64,
            /// Its phase (deg).
            value: f64,
        },
    }

    /// Fits K(jω) = Kp + Ki/(jω) (ω = 2π f) to `data`, each table at its own published points.
    ///
    /// Phase: φ = −atan(r/ω) with the corner r = Ki/Kp, i.e. sin φ + (r/ω) cos φ = 0; each
    /// row is scaled by cos φ so its residual is ≈ sin(φ − φ_model), linear in r. Magnitude:
    /// |K| = Kp·√(1 + r²/ω²), linear in 20·log10 Kp once r is known. Exact data give the
    /// exact gains; nothing is interpolated between the two grids (the plot export dropped
    /// points, so interpolating would bias the fit).
    pub fn fit_pi(data: &BodeData) -> Result<PiFit, PiFitError> {
        let omega = |f_hz: f64| 2.0 * std::f64::consts::PI * f_hz;
        let (mut ab, mut aa) = (0.0, 0.0);
        for (index, (&freq_hz, &value)) in
            data.phase_freq_hz.iter().zip(&data.phase_deg).enumerate()
        {
            if !(value > -90.0 && value <= 0.0) {
                return Err(PiFitError::PhaseNotPi {
                    index,
                    freq_hz,
                    value,
                });
            }
            let (s, c) = value.to_radians().sin_cos();
            let a = c * c / omega(freq_hz);
            ab += a * s * c;
            aa += a * a;
        }
        // aa > 0: every cos φ > 0 on (−90°, 0°]; ab ≤ 0, so the corner is ≥ 0.
        let corner_rad_s = -ab / aa;
        let shape_db = |f_hz: f64| 10.0 * (1.0 + (corner_rad_s / omega(f_hz)).powi(2)).log10();
        let kp_db = data
            .mag_freq_hz
            .iter()
            .zip(&data.mag_db)
            .map(|(&f, &m)| m - shape_db(f))
            .sum::<f64>()
            / data.mag_db.len() as f64;
        let kp = 10f64.powf(kp_db / 20.0);
        let ki = corner_rad_s * kp;
        let max_mag_err_db = data
            .mag_freq_hz
            .iter()
            .zip(&data.mag_db)
            .map(|(&f, &m)| (kp_db + shape_db(f) - m).abs())
            .fold(0.0, f64::max);
        let max_phase_err_deg = data
            .phase_freq_hz
            .iter()
            .zip(&data.phase_deg)
            .map(|(&f, &p)| (-(corner_rad_s / omega(f)).atan().to_degrees() - p).abs())
            .fold(0.0, f64::max);
        Ok(PiFit {
            kp,
            ki,
            max_mag_err_db,
            max_phase_err_deg,
        })
    }
}

use pi_fit::{PiFit, fit_pi};

/// The seed design's mixed-sensitivity problem (the paper's weights from the design file, its
/// grid), to score any PI on it as `design::synthesize` scores its optimum.
fn seed_problem(plant: &Tf, c: &DesignConfig) -> anyhow::Result<Problem> {
    let weights = Weights::paper(c.omega_b_rad_s, c.a, c.m, c.omega_d_rad_s, c.r)?;
    let grid = Problem::grid(c.grid_rad_s[0], c.grid_rad_s[1], c.grid_points);
    Ok(Problem::new(
        Plant::Tf(plant.clone()),
        ControlLaw::Reversed,
        weights,
        Structure::pi(),
        Criterion::Stacked,
        grid,
    )?)
}

fn pi(kp: f64, ki: f64) -> anyhow::Result<Tf> {
    Ok(Tf::rational(&[kp, ki], &[1.0, 0.0])?)
}

/// Margins of the loop −G·K on a dense grid.
fn margins(plant: &Tf, kp: f64, ki: f64) -> anyhow::Result<hinf_tune::Margins> {
    let grid = Problem::grid(1e-5, 1e2, 2000);
    Ok(hinf_tune::margins(&plant.neg().series(&pi(kp, ki)?), &grid))
}

/// The seed design's gains file with the fitted PI in place of its optimum: κ and margins
/// recomputed for the fitted gains, the plant (the study's Nyquist check) kept.
fn paper_gains(seed: &DesignResult, fit: &PiFit, c: &DesignConfig) -> anyhow::Result<Gains> {
    let kappa = seed_problem(&seed.plant, c)?.kappa(&[fit.kp, fit.ki])?;
    Ok(Gains {
        kp: fit.kp,
        ki: fit.ki,
        kappa,
        margins: margins(&seed.plant, fit.kp, fit.ki)?.into(),
        ..seed.gains.clone()
    })
}

/// Mean and standard deviation of `values` at times in `(lo, hi]`.
fn mean_std_over(time_s: &[f64], values: &[f64], (lo, hi): (f64, f64)) -> (f64, f64) {
    let x: Vec<f64> = time_s
        .iter()
        .zip(values)
        .filter(|(t, v)| **t > lo && **t <= hi && v.is_finite())
        .map(|(_, v)| *v)
        .collect();
    let n = x.len().max(1) as f64;
    let mean = x.iter().sum::<f64>() / n;
    (
        mean,
        (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt(),
    )
}

/// T1's yaw (deg; mean, std) of one case and sign before the disturbance and over the last
/// `error_window_s` (the wake error's window).
fn t1_yaw_deg(r: &SimResult, sign: CrossWindSign, case: Case) -> [(f64, f64); 2] {
    let study = &r.prepared.setup.study;
    let Some(run) = r.runs.iter().find(|x| x.sign == sign && x.case == case) else {
        return [(f64::NAN, f64::NAN); 2];
    };
    let (t, yaw) = (&run.record.time_s, &run.record.yaw_deg[0]);
    let end = study.simulation.end_time_s;
    [
        mean_std_over(
            t,
            yaw,
            (study.simulation.spin_up_s, study.disturbance.start_time_s),
        ),
        mean_std_over(t, yaw, (end - study.simulation.error_window_s, end)),
    ]
}

/// The side-by-side table (markdown).
fn comparison(ours: &SimResult, paper: &SimResult) -> String {
    let mut out = String::from(
        "| cross-wind | case | PI | total MWh (vs BL) | before | after | wake RMS (m) | T1 yaw mean ± std (deg): before | last 1000 s |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for sign in CrossWindSign::BOTH {
        let key = sign.key();
        for case in Case::ALL {
            let pis: &[(&str, &SimResult)] = if case.feedback() {
                &[("ours", ours), ("paper", paper)]
            } else {
                &[("-", paper)]
            };
            for (label, r) in pis {
                let s = &r.summary.by_sign[key];
                let (Some(e), Some(bl)) = (s.windows.get(case.key()), s.windows.get("bl")) else {
                    continue;
                };
                let pct = |x: f64, b: f64| {
                    if case == Case::Bl {
                        String::new()
                    } else {
                        format!(" ({:+.1} %)", 100.0 * (x / b - 1.0))
                    }
                };
                let rms = s
                    .wake_error_rms_m
                    .get(case.key())
                    .map_or("-".into(), |v| format!("{v:.1}"));
                let [before, last] = t1_yaw_deg(r, sign, case);
                let _ = writeln!(
                    out,
                    "| {key} | {} | {label} | {:.2}{} | {:.2}{} | {:.2}{} | {rms} | {:.1} ± {:.2} | {:.1} ± {:.2} |",
                    case.label(),
                    e.total_mwh,
                    pct(e.total_mwh, bl.total_mwh),
                    e.before_mwh,
                    pct(e.before_mwh, bl.before_mwh),
                    e.after_mwh,
                    pct(e.after_mwh, bl.after_mwh),
                    before.0,
                    before.1,
                    last.0,
                    last.1,
                );
            }
        }
    }
    out
}

/// The study with other gains, from `base`'s preparation (the feedforward, the set-points and
/// the table do not depend on the PI): only the feedback cases run again; BL, FF and FFS are
/// `base`'s runs.
fn with_gains(base: &SimResult, gains: PiGains, bars: &dyn Progress) -> anyhow::Result<SimResult> {
    let start = std::time::Instant::now();
    let mut prepared = base.prepared.clone();
    prepared.setup.gains = gains;
    let setup = &prepared.setup;
    let fb: Vec<(CrossWindSign, Case)> = base
        .runs
        .iter()
        .filter(|r| r.case.feedback())
        .map(|r| (r.sign, r.case))
        .collect();
    let steps = (setup.study.simulation.end_time_s / setup.study.simulation.dt_s).round() as u64;
    bars.stage("feedback runs with our PI", steps * fb.len() as u64);
    let mut runs = fb
        .par_iter()
        .map(|&(sign, case)| {
            let spec = RunSpec {
                case,
                cross_wind_mps: sign.factor() * setup.study.disturbance.cross_wind_mps,
                snapshots: false,
                estimate_all: true,
                estimates_from_s: 0.0,
            };
            let record = closed_loop::run(setup, spec, &|n| bars.inc(n))?;
            Ok(CaseRun { sign, case, record })
        })
        .collect::<wakesteer::Result<Vec<_>>>()?;
    bars.finish();
    runs.extend(base.runs.iter().filter(|r| !r.case.feedback()).cloned());
    let summary = study::summarize(&prepared, &runs);
    Ok(SimResult {
        prepared,
        runs,
        summary,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}

fn margins_line(name: &str, m: &hinf_tune::Margins) -> String {
    format!(
        "{name}: crossover {:.2e} rad/s, PM {:.1} deg, GM {:.2}, delay margin {:.0} s, Ms {:.3}",
        m.gain_crossover_rad_s,
        m.phase_margin_deg,
        m.gain_margin,
        m.delay_margin_s,
        m.peak_sensitivity
    )
}

fn main() -> anyhow::Result<()> {
    let root = PathBuf::from(ROOT);
    let out = root.join("out/sim-3x3-paper-pi");
    let paths = |dir: PathBuf| Paths {
        study: root.join("configs/3x3.toml"),
        design: root.join("configs/design.toml"),
        out: dir,
    };
    let shared = Path::new(SHARED_DATA);
    let mut report = String::from("# The 3x3 study with the paper's PI\n\n");

    // 1. The paper's PI from its Bode plot.
    let data = BodeData::from_csv_pair(
        shared.join("controller_bode_mag.csv"),
        shared.join("controller_bode_phase.csv"),
    )?;
    let fit = fit_pi(&data)?;
    let _ = writeln!(
        report,
        "fitted to controller_bode_{{mag,phase}}.csv ({} + {} points): Kp = {:.6e} deg/m, Ki = {:.6e} deg/(m s); \
         max error on the published points {:.1e} dB, {:.1e} deg\n\
         paper's text: Kp = {:.2e}, Ki = {:.1e} (fit / stated: {:.4}, {:.4})\n",
        data.mag_db.len(),
        data.phase_deg.len(),
        fit.kp,
        fit.ki,
        fit.max_mag_err_db,
        fit.max_phase_err_deg,
        PAPER_STATED_PI[0],
        PAPER_STATED_PI[1],
        fit.kp / PAPER_STATED_PI[0],
        fit.ki / PAPER_STATED_PI[1],
    );

    // 2. Its gains file on the seed plant.
    let design_config = DesignConfig::from_path(root.join("configs/design.toml"))?;
    let study = StudyConfig::from_path(root.join("configs/3x3.toml"))?;
    let seed = design::run(&study, &design_config, Some(shared), &Quiet)?;
    let gains = paper_gains(&seed, &fit, &design_config)?;
    let gains_file = out.join("paper_pi_gains.json");
    std::fs::create_dir_all(&out)?;
    std::fs::write(&gains_file, gains.to_json())?;

    // 3. Our PI: the identified design, into our own directory.
    let bars = Stages;
    let ours_design = tasks::design_task(
        &paths(out.join("design-ours")),
        &tasks::Plant::Identified,
        &bars,
    )?;
    let ours_gains = &ours_design.gains;
    let _ = writeln!(
        report,
        "our PI (identified design): Kp = {:.4e} deg/m, Ki = {:.4e} deg/(m s); paper's PI: Kp/ours {:.3}, Ki/ours {:.3}\n",
        ours_gains.kp,
        ours_gains.ki,
        fit.kp / ours_gains.kp,
        fit.ki / ours_gains.ki
    );
    let problem = seed_problem(&seed.plant, &design_config)?;
    let _ = writeln!(
        report,
        "kappa on the seed problem (paper's weights): paper's PI {:.3}, ours {:.3}, the seed optimum {:.3}\n",
        gains.kappa,
        problem.kappa(&[ours_gains.kp, ours_gains.ki])?,
        seed.gains.kappa
    );
    let mut models: Vec<(String, Tf)> = vec![("seed plant".into(), seed.plant.clone())];
    for f in &ours_design.fits {
        let who: Vec<String> = f.turbines.iter().map(|k| format!("T{}", k + 1)).collect();
        models.push((format!("identified {}", who.join("+")), f.fit.tf()?));
    }
    for (name, plant) in &models {
        for (who, kp, ki) in [
            ("paper", fit.kp, fit.ki),
            ("ours", ours_gains.kp, ours_gains.ki),
        ] {
            let line = margins_line(&format!("{who} PI on {name}"), &margins(plant, kp, ki)?);
            let _ = writeln!(report, "- {line}");
        }
    }

    // 4. The study with each.
    let paper = tasks::sim_3x3_task(&paths(out.clone()), Some(&gains_file), &bars)?;
    let ours = with_gains(
        &paper,
        PiGains {
            kp_deg_per_m: ours_gains.kp,
            ki_deg_per_m_s: ours_gains.ki,
        },
        &bars,
    )?;
    let _ = writeln!(
        report,
        "\n{}\nBL, FF and FFS do not use the PI (one run each, shown once).\n\
         wake RMS: estimate - set-point over the feedback turbines, last {:.0} s; \"before\" = {:.0}..{:.0} s.\n\
         wall time: the study with the paper's PI {:.0} s, our PI's feedback runs {:.0} s",
        comparison(&ours, &paper),
        study.simulation.error_window_s,
        study.simulation.spin_up_s,
        study.disturbance.start_time_s,
        paper.elapsed_s,
        ours.elapsed_s,
    );
    std::fs::write(out.join("comparison.md"), &report)?;
    print!("{report}");
    println!("outputs: {}", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::pi_fit::{PiFitError, fit_pi};
    use super::*;
    use proptest::prelude::*;

    fn paper_data() -> BodeData {
        let shared = Path::new(SHARED_DATA);
        BodeData::from_csv_pair(
            shared.join("controller_bode_mag.csv"),
            shared.join("controller_bode_phase.csv"),
        )
        .unwrap()
    }

    /// A PI's exact Bode tables on two different grids.
    fn pi_data(kp: f64, ki: f64, mag_hz: Vec<f64>, phase_hz: Vec<f64>) -> BodeData {
        let k = |f: f64| {
            let w = 2.0 * std::f64::consts::PI * f;
            (kp.hypot(ki / w), (-ki / w).atan2(kp).to_degrees())
        };
        let mag = mag_hz.iter().map(|&f| 20.0 * k(f).0.log10()).collect();
        let phase = phase_hz.iter().map(|&f| k(f).1).collect();
        BodeData::new(mag_hz, mag, phase_hz, phase).unwrap()
    }

    #[test]
    fn the_papers_bode_plot_is_a_pi_with_its_stated_gains() {
        let fit = fit_pi(&paper_data()).unwrap();
        // The published points are reproduced to their printed precision (data/README.md).
        assert!(fit.max_mag_err_db < 1e-9, "{fit:?}");
        assert!(fit.max_phase_err_deg < 1e-9, "{fit:?}");
        // Rounded as the paper prints them (3 and 2 significant digits), the stated gains.
        assert_eq!(
            format!("{:.2e}", fit.kp),
            format!("{:.2e}", PAPER_STATED_PI[0])
        );
        assert_eq!(
            format!("{:.1e}", fit.ki),
            format!("{:.1e}", PAPER_STATED_PI[1])
        );
    }

    #[test]
    fn a_proportional_controller_has_no_integral_gain() {
        let fit = fit_pi(&pi_data(2e-3, 0.0, vec![1e-3, 1.0], vec![1e-2, 0.5])).unwrap();
        assert!(
            (fit.kp / 2e-3 - 1.0).abs() < 1e-12 && fit.ki == 0.0,
            "{fit:?}"
        );
    }

    #[test]
    fn a_phase_no_pi_has_is_a_typed_error_naming_the_row() {
        let mut data = pi_data(1e-3, 1e-3, vec![1e-3, 1.0], vec![1e-3, 1e-2, 1.0]);
        data.phase_deg[1] = 5.0;
        let err = fit_pi(&data).unwrap_err();
        assert!(matches!(err, PiFitError::PhaseNotPi { index: 1, value, .. } if value == 5.0));
        assert!(err.to_string().contains("phase_deg[1] = 5"), "{err}");
        data.phase_deg[1] = -90.0; // a pure integrator: no Kp > 0
        assert!(matches!(
            fit_pi(&data),
            Err(PiFitError::PhaseNotPi { index: 1, .. })
        ));
    }

    #[test]
    fn the_fitted_pi_stabilises_the_seed_plant_and_scores_worse_than_the_seed_optimum() {
        let c = DesignConfig::from_path(Path::new(ROOT).join("configs/design.toml")).unwrap();
        let study = StudyConfig::from_path(Path::new(ROOT).join("configs/3x3.toml")).unwrap();
        let seed = design::run(&study, &c, Some(Path::new(SHARED_DATA)), &Quiet).unwrap();
        let fit = fit_pi(&paper_data()).unwrap();
        let gains = paper_gains(&seed, &fit, &c).unwrap();
        assert_eq!(gains.plant.source(), "seed");
        assert_eq!(gains.plant, seed.gains.plant);
        assert!(gains.kappa.is_finite() && gains.kappa > seed.gains.kappa);
        // The study's own check on the file it will read.
        let dir = std::env::temp_dir().join(format!("paper_pi_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("gains.json");
        std::fs::write(&file, gains.to_json()).unwrap();
        let loaded = wakesteer::gains::read(&file).unwrap();
        assert_eq!([loaded.kp, loaded.ki], [fit.kp, fit.ki]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    proptest! {
        #[test]
        fn recovers_any_pi_from_tables_on_different_grids(
            log_kp in -6.0f64..0.0,
            log_ki in -6.0f64..0.0,
            mut mag_log_hz in proptest::collection::vec(-5.0f64..1.0, 1..30),
            mut phase_log_hz in proptest::collection::vec(-5.0f64..1.0, 1..30),
        ) {
            let (kp, ki) = (10f64.powf(log_kp), 10f64.powf(log_ki));
            let grid = |v: &mut Vec<f64>| {
                v.sort_by(f64::total_cmp);
                v.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
                v.iter().map(|x| 10f64.powf(*x)).collect::<Vec<f64>>()
            };
            let data = pi_data(kp, ki, grid(&mut mag_log_hz), grid(&mut phase_log_hz));
            // Far above the corner the phase is within rounding of 0: the corner is not
            // observable there, so the property is asked only where the phase says something.
            let corner_hz = ki / kp / (2.0 * std::f64::consts::PI);
            prop_assume!(data.phase_freq_hz[0] < 1e3 * corner_hz);
            let fit = fit_pi(&data).unwrap();
            prop_assert!((fit.kp / kp - 1.0).abs() < 1e-6, "{fit:?} vs {kp} {ki}");
            prop_assert!((fit.ki / ki - 1.0).abs() < 1e-6, "{fit:?} vs {kp} {ki}");
            prop_assert!(fit.max_mag_err_db < 1e-6 && fit.max_phase_err_deg < 1e-6);
        }
    }
}
