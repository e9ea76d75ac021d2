//! The tasks behind `wakesteer design` / `wakesteer study` / `wakesteer sweep` (and `cargo
//! xtask design` / `sim-3x3` / `sweep`, which call the same CLI): run the pipeline, report
//! progress through a [`Progress`] the caller renders (the CLI's bars), write the reports.
//!
//! Where files go: a design writes `gains.json`, `report.md` and its plots into its own output
//! directory — by default `out/design/` for the identified plant and `out/design-seed/` for
//! the seed's, so a seed design never overwrites the identified gains. The study reads the gains
//! file it is given (`--gains`) or the one its config names (`[controller] gains_file`,
//! default `out/design/gains.json`); relative paths are relative to the working directory.

use std::path::{Path, PathBuf};
use std::time::Instant;

use farm_controller::PiGains;

use crate::config::{CrossWindSign, DesignConfig, StudyConfig};
use crate::controller::Case;
use crate::design::{self, DesignResult};
use crate::error::{Result, StudyError};
use crate::gains::{self, RecordedPlant};
use crate::report::{Series, heat_map, line_plot, write_csv, write_text};
use crate::study::{self, CaseRun, Prepared, Progress, Summary};

/// Which plant a design tunes the PI on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Plant {
    /// Identified in the simulator from the design file's yaw-step experiments.
    Identified,
    /// The paper's plant: its Bode data (`plant_bode_mag.csv`, `plant_bode_phase.csv`) in this
    /// directory (`../shared/data` from the repository root).
    Seed(PathBuf),
}

impl Plant {
    /// The design's default output directory: `out/design` (identified) or `out/design-seed`.
    pub fn default_out_dir(&self) -> PathBuf {
        PathBuf::from(match self {
            Plant::Identified => "out/design",
            Plant::Seed(_) => "out/design-seed",
        })
    }
}

/// The gains file's name inside a design's output directory.
pub const GAINS_FILE_NAME: &str = "gains.json";

/// The study's default output directory.
pub const STUDY_OUT_DIR: &str = "out/sim-3x3";

/// Where a task reads its inputs and writes its outputs.
#[derive(Debug, Clone)]
pub struct Paths {
    /// The study file (`configs/3x3.toml`).
    pub study: PathBuf,
    /// The design file (`configs/design.toml`); the study reads it only when it has to run
    /// the design first.
    pub design: PathBuf,
    /// The task's own output directory ([`Plant::default_out_dir`], [`STUDY_OUT_DIR`]).
    pub out: PathBuf,
}

/// `wakesteer design`: runs the design on `plant` and writes `gains.json`, `report.md` and the
/// plots into `paths.out`. A seed design refuses to write over an identified design's gains.
pub fn design_task(paths: &Paths, plant: &Plant, progress: &dyn Progress) -> Result<DesignResult> {
    design_into(paths, plant, &paths.out.join(GAINS_FILE_NAME), progress)
}

/// The design, its report in `paths.out` and its gains in `gains_file`.
fn design_into(
    paths: &Paths,
    plant: &Plant,
    gains_file: &Path,
    progress: &dyn Progress,
) -> Result<DesignResult> {
    let study = StudyConfig::from_path(&paths.study)?;
    let design_config = DesignConfig::from_path(&paths.design)?;
    let seed_dir = match plant {
        Plant::Identified => None,
        Plant::Seed(dir) => {
            // Checked before the work: the identified gains took minutes of simulation.
            let identified = gains::read(gains_file)
                .is_ok_and(|g| matches!(g.plant, RecordedPlant::Identified(_)));
            if identified {
                return Err(StudyError::WouldOverwrite {
                    path: gains_file.to_path_buf(),
                    reason: "it holds an identified design's gains; write the seed design elsewhere (--out)",
                });
            }
            Some(dir.as_path())
        }
    };
    let result = design::run(&study, &design_config, seed_dir, progress)?;
    // Never write a file the study would refuse.
    result.gains.validate(gains_file)?;
    write_design_report(&paths.out, &result, &design_config)?;
    write_text(gains_file, &result.gains.to_json())?;
    Ok(result)
}

/// The gains file a study reads unless given another: its `[controller] gains_file`
/// (relative to the working directory).
pub fn gains_path(study: &StudyConfig) -> &Path {
    &study.controller.gains_file
}

fn write_design_report(dir: &Path, r: &DesignResult, c: &DesignConfig) -> Result<()> {
    // Measured vs identified step responses.
    for (resp, fit) in r.responses.iter().zip(&r.fits) {
        let model: Vec<f64> = resp
            .time_s
            .iter()
            .map(|&t| design::unit_step(&fit.fit, t))
            .collect();
        let step = resp.input_deg.last().copied().unwrap_or(1.0);
        let t = &resp.time_s;
        line_plot(
            &dir.join(format!("step_T{}.png", resp.turbine + 1)),
            &format!(
                "T{}: wake centre after a {:+} deg yaw step (mean of {} segments), VAF {:.1} %",
                resp.turbine + 1,
                step,
                resp.segments,
                fit.fit.vaf_percent
            ),
            "time since step (s)",
            "wake centre change (m)",
            &[
                Series {
                    label: "measured (lidar fit)",
                    points: t
                        .iter()
                        .copied()
                        .zip(resp.output_m.iter().copied())
                        .collect(),
                    dashed: false,
                },
                Series {
                    label: "identified",
                    points: t
                        .iter()
                        .copied()
                        .zip(model.iter().map(|y| y * step))
                        .collect(),
                    dashed: true,
                },
            ],
            false,
        )?;
        write_csv(
            &dir.join(format!("step_T{}.csv", resp.turbine + 1)),
            &["time_s".into(), "input_deg".into(), "output_m".into()],
            &[&resp.time_s, &resp.input_deg, &resp.output_m],
        )?;
    }
    // Bode plots of G, K, S, U against the inverse weights.
    let w = hinf_tune::Problem::grid(c.grid_rad_s[0], c.grid_rad_s[1], 400);
    let mag = |f: &dyn Fn(f64) -> hinf_tune::c64| -> Vec<(f64, f64)> {
        w.iter()
            .map(|&om| {
                (
                    om / (2.0 * std::f64::consts::PI),
                    20.0 * f(om).norm().log10(),
                )
            })
            .collect()
    };
    use hinf_tune::FrequencyResponse;
    // S = 1/(1 + L), L = −G K, evaluated pointwise (the plant has a delay).
    let one = hinf_tune::c64::new(1.0, 0.0);
    let sens = |om: f64| one / (one - r.plant.response(om) * r.controller.response(om));
    let g_pts = mag(&|om| r.plant.response(om));
    let k_pts = mag(&|om| r.controller.response(om));
    line_plot(
        &dir.join("bode_g_k.png"),
        "Bode magnitude: plant G (yaw -> wake centre) and PI K",
        "frequency (Hz)",
        "magnitude (dB)",
        &[
            Series {
                label: "G (m/deg)",
                points: g_pts,
                dashed: false,
            },
            Series {
                label: "K (deg/m)",
                points: k_pts,
                dashed: false,
            },
        ],
        true,
    )?;
    let phase: Vec<(f64, f64)> = design::bode(&r.plant, &w)
        .into_iter()
        .map(|(f, _, p)| (f, p))
        .collect();
    line_plot(
        &dir.join("bode_g_phase.png"),
        "Bode phase of G",
        "frequency (Hz)",
        "phase (deg)",
        &[Series {
            label: "G",
            points: phase,
            dashed: false,
        }],
        true,
    )?;
    let kappa = r.design.kappa;
    let inv = |wt: &Option<hinf_tune::Tf>| -> Vec<(f64, f64)> {
        match wt {
            Some(t) => mag(&|om| hinf_tune::c64::new(kappa, 0.0) / t.response(om)),
            None => Vec::new(),
        }
    };
    line_plot(
        &dir.join("sensitivities.png"),
        &format!("S and U = KS against kappa/|W| (kappa = {kappa:.3})"),
        "frequency (Hz)",
        "magnitude (dB)",
        &[
            Series {
                label: "S",
                points: mag(&sens),
                dashed: false,
            },
            Series {
                label: "kappa / W_S",
                points: inv(&r.weights.ws),
                dashed: true,
            },
            Series {
                label: "U = K S",
                points: mag(&|om| r.controller.response(om) * sens(om)),
                dashed: false,
            },
            Series {
                label: "kappa / W_U",
                points: inv(&r.weights.wu),
                dashed: true,
            },
        ],
        true,
    )?;
    let mut text = format!(
        "# Design report\n\nplant: {}\n\nPI: Kp = {:.6e} deg/m, Ki = {:.6e} deg/(m s)\nkappa = {:.4}\nmargins (loop -G K): {}\n",
        r.gains.plant.source(),
        r.gains.kp,
        r.gains.ki,
        r.gains.kappa,
        serde_json::to_string(&r.design.margins).unwrap_or_default()
    );
    for f in &r.fits {
        text += &format!(
            "\nfit on turbines {:?}: gain {:.4} m/deg, time constants {:?} s, delay {:.1} s, VAF {:.1} %, rms {:.3} m",
            f.turbines.iter().map(|k| k + 1).collect::<Vec<_>>(),
            f.fit.gain,
            f.fit.time_constants_s,
            f.fit.delay_s,
            f.fit.vaf_percent,
            f.fit.rms_residual
        );
    }
    for (k, m) in &r.per_turbine_margins {
        text += &format!(
            "\nK on the T{} model: {}",
            k + 1,
            serde_json::to_string(m).unwrap_or_default()
        );
    }
    write_text(&dir.join("report.md"), &(text + "\n"))?;
    Ok(())
}

/// The result of `sim-3x3`.
pub struct SimResult {
    /// The prepared study.
    pub prepared: Prepared,
    /// Every run.
    pub runs: Vec<CaseRun>,
    /// The summary.
    pub summary: Summary,
    /// Wall time of the task (s).
    pub elapsed_s: f64,
}

/// `wakesteer study`: the study with the PI gains of `gains_file`, or of the study's own
/// gains file ([`gains_path`]) — running the identified design into that file first when it
/// is missing; its table, CSV and PNG outputs in `paths.out`.
pub fn sim_3x3_task(
    paths: &Paths,
    gains_file: Option<&Path>,
    progress: &dyn Progress,
) -> Result<SimResult> {
    let start = Instant::now();
    let study = StudyConfig::from_path(&paths.study)?;
    let gains = resolve_gains(paths, &study, gains_file, progress)?;
    let result = sim_3x3(
        &study,
        PiGains {
            kp_deg_per_m: gains.kp,
            ki_deg_per_m_s: gains.ki,
        },
        progress,
    )?;
    write_sim_outputs(&paths.out, &result)?;
    Ok(SimResult {
        elapsed_s: start.elapsed().as_secs_f64(),
        ..result
    })
}

/// The PI gains of `gains_file`, or of the study's own gains file ([`gains_path`]), running
/// the identified design into that file first when it is missing.
pub fn resolve_gains(
    paths: &Paths,
    study: &StudyConfig,
    gains_file: Option<&Path>,
    progress: &dyn Progress,
) -> Result<gains::Gains> {
    match gains_file {
        Some(file) => gains::read(file),
        None => {
            let file = gains_path(study);
            match gains::read(file) {
                Err(StudyError::Io { ref error, .. })
                    if error.kind() == std::io::ErrorKind::NotFound =>
                {
                    let design_paths = Paths {
                        out: file.parent().unwrap_or(Path::new(".")).to_path_buf(),
                        ..paths.clone()
                    };
                    Ok(design_into(&design_paths, &Plant::Identified, file, progress)?.gains)
                }
                other => other,
            }
        }
    }
}

/// `wakesteer sweep`: the sweep of the study's `[sweep]` section, changed by `overrides`, with
/// the study's gains ([`resolve_gains`]); `sweep.json`, `sweep.csv` and one gain plot per
/// family in `paths.out`.
pub fn sweep_task(
    paths: &Paths,
    gains_file: Option<&Path>,
    overrides: &crate::sweep::Overrides,
    progress: &dyn Progress,
) -> Result<(crate::sweep::SweepResult, f64)> {
    let start = Instant::now();
    let mut study = StudyConfig::from_path(&paths.study)?;
    overrides.apply(&mut study)?;
    let gains = resolve_gains(paths, &study, gains_file, progress)?;
    let result = crate::sweep::sweep(
        &study,
        PiGains {
            kp_deg_per_m: gains.kp,
            ki_deg_per_m_s: gains.ki,
        },
        progress,
    )?;
    crate::sweep::write_outputs(&paths.out, &result)?;
    Ok((result, start.elapsed().as_secs_f64()))
}

/// The study without files: prepare, run every case, summarise.
pub fn sim_3x3(study: &StudyConfig, gains: PiGains, progress: &dyn Progress) -> Result<SimResult> {
    let start = Instant::now();
    let prepared = study::prepare(study, gains, progress)?;
    let runs = study::run_cases(&prepared, progress)?;
    let summary = study::summarize(&prepared, &runs);
    Ok(SimResult {
        prepared,
        runs,
        summary,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}

fn write_sim_outputs(dir: &Path, r: &SimResult) -> Result<()> {
    let study = &r.prepared.setup.study;
    write_text(&dir.join("table.txt"), &study::table_text(&r.summary))?;
    write_text(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&r.summary).unwrap_or_default(),
    )?;
    for sign in CrossWindSign::BOTH {
        let tag = sign.tag();
        let runs: Vec<&CaseRun> = r.runs.iter().filter(|x| x.sign == sign).collect();
        // CSV: time, farm power per case, yaw of T1/T4, estimate/set-point/truth of T1/T4.
        let mut header = vec!["time_s".to_string()];
        let mut cols: Vec<&[f64]> = Vec::new();
        let Some(first) = runs.first() else { continue };
        cols.push(&first.record.time_s);
        for run in &runs {
            let c = run.case.key();
            header.push(format!("{c}_farm_power_w"));
            cols.push(&run.record.farm_power_w);
            for k in [0usize, 3] {
                if k < run.record.yaw_deg.len() {
                    header.push(format!("{c}_yaw_T{}_deg", k + 1));
                    cols.push(&run.record.yaw_deg[k]);
                    header.push(format!("{c}_wake_estimate_T{}_m", k + 1));
                    cols.push(&run.record.wake_estimate_m[k]);
                    header.push(format!("{c}_wake_setpoint_T{}_m", k + 1));
                    cols.push(&run.record.wake_setpoint_m[k]);
                    header.push(format!("{c}_wake_truth_T{}_m", k + 1));
                    cols.push(&run.record.wake_truth_m[k]);
                }
            }
        }
        write_csv(&dir.join(format!("timeseries_{tag}.csv")), &header, &cols)?;

        // Farm power, smoothed over 60 s so the cases can be told apart through turbulence.
        let smooth = |t: &[f64], p: &[f64]| -> Vec<(f64, f64)> {
            let w = (60.0 / study.simulation.dt_s).round().max(1.0) as usize;
            (w..=p.len())
                .step_by(w / 2 + 1)
                .map(|i| (t[i - 1], p[i - w..i].iter().sum::<f64>() / w as f64 / 1e6))
                .collect()
        };
        let series: Vec<Series<'_>> = runs
            .iter()
            .map(|run| Series {
                label: run.case.label(),
                points: smooth(&run.record.time_s, &run.record.farm_power_w),
                dashed: false,
            })
            .collect();
        line_plot(
            &dir.join(format!("farm_power_{tag}.png")),
            &format!("Farm power (60 s mean), cross-wind {} m/s", sign.key()),
            "time (s)",
            "farm power (MW)",
            &series,
            false,
        )?;
        // T1 and T4, the paper's figures' turbines, where the farm has them.
        for k in [0usize, 3]
            .into_iter()
            .filter(|&k| k < r.prepared.optimum.yaw_deg.len())
        {
            let series: Vec<Series<'_>> = runs
                .iter()
                .filter(|run| k < run.record.yaw_deg.len())
                .map(|run| Series {
                    label: run.case.label(),
                    points: run
                        .record
                        .time_s
                        .iter()
                        .copied()
                        .zip(run.record.yaw_deg[k].iter().copied())
                        .collect(),
                    dashed: false,
                })
                .collect();
            line_plot(
                &dir.join(format!("yaw_T{}_{tag}.png", k + 1)),
                &format!(
                    "Yaw of T{} (FLORIS sign), cross-wind {} m/s",
                    k + 1,
                    sign.key()
                ),
                "time (s)",
                "yaw (deg)",
                &series,
                false,
            )?;
            let mut series = Vec::new();
            for run in runs
                .iter()
                .filter(|r| matches!(r.case, Case::Ff | Case::FfFb))
            {
                let t = &run.record.time_s;
                series.push(Series {
                    label: if run.case == Case::Ff {
                        "FF estimate"
                    } else {
                        "FF+FB estimate"
                    },
                    points: t
                        .iter()
                        .copied()
                        .zip(run.record.wake_estimate_m[k].iter().copied())
                        .collect(),
                    dashed: false,
                });
                if run.case == Case::FfFb {
                    series.push(Series {
                        label: "set-point",
                        points: t
                            .iter()
                            .copied()
                            .zip(run.record.wake_setpoint_m[k].iter().copied())
                            .collect(),
                        dashed: true,
                    });
                }
            }
            line_plot(
                &dir.join(format!("wake_T{}_{tag}.png", k + 1)),
                &format!(
                    "Wake centre of T{} at 3 D (lidar estimate), cross-wind {} m/s",
                    k + 1,
                    sign.key()
                ),
                "time (s)",
                "wake centre y' (m)",
                &series,
                false,
            )?;
        }
        for run in runs.iter().filter(|r| r.case == Case::FfFb) {
            for (i, snap) in run.record.snapshots.iter().enumerate() {
                let speed: Vec<f64> = snap
                    .u_mps
                    .iter()
                    .zip(&snap.v_mps)
                    .map(|(u, v)| u.hypot(*v))
                    .collect();
                let when = if i == 0 { "before" } else { "after" };
                heat_map(
                    &dir.join(format!("flow_{when}_{tag}.png")),
                    &format!(
                        "FF+FB hub-height wind speed at t = {:.0} s ({when} the disturbance)",
                        snap.time_s
                    ),
                    &snap.x_m,
                    &snap.y_m,
                    &speed,
                )?;
            }
        }
    }
    Ok(())
}
