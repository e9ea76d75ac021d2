//! `wakesteer tune --plant <tf.toml|frd.csv> --weights <weights.toml> [--structure pi|pid]
//! [--criterion stacked|max] [--json] [--plot <dir>]`: fixed-structure mixed-sensitivity design
//! with `hinf-tune`.
//!
//! `tf.toml`: `num = [...]`, `den = [...]` (descending powers of s), `delay_s = 0.0`.
//! `frd.csv`: `freq_hz,mag_db,phase_deg` (header row; extra columns ignored).
//! `weights.toml`: `[ws]`, `[wt]`, `[wu]`, each with `num`/`den`; any may be absent.
//! The loop is closed as u = −K e when the plant's DC gain is negative (`--law auto`,
//! docs/conventions.md), so the printed gains are for `yaw_fb = −K e`.
//! `--plot <dir>` writes `bode_g_k.<png|svg>` (G, the published data for a `.csv` plant, and K)
//! and `sensitivity.<png|svg>` (|S|, |T|, |U| with the inverse weights and κ/|W|).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Args as ClapArgs, ValueEnum};
use hinf_tune::plot::{self, Curve, FrequencyUnit};
use hinf_tune::{
    BodeData, ControlLaw, Criterion, Design, Frd, FrequencyResponse, Options, Plant, Problem,
    Structure, Tf, Weights, fit_rational,
};
use serde::Serialize;

/// Controller structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StructureArg {
    /// Kp + Ki/s.
    Pi,
    /// Kp + Ki/s + Kd s/(τ_f s + 1).
    Pid,
}

/// Criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CriterionArg {
    /// ‖[W_S S; W_T T; W_U U]‖∞ (the paper's).
    Stacked,
    /// max of the channels' H∞ norms.
    Max,
}

/// Loop sign.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LawArg {
    /// Reversed (u = −K e) when the plant's DC gain is negative, else direct.
    Auto,
    /// u = K e.
    Direct,
    /// u = −K e (design on −G).
    Reversed,
}

/// Frequency axis of the plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlotUnitArg {
    /// Hertz (the published Bode data's unit).
    Hz,
    /// Radians per second (the weights' unit).
    RadS,
}

/// Image format of the plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlotFormatArg {
    /// Bitmap.
    Png,
    /// Vector.
    Svg,
}

/// Arguments of `wakesteer tune`.
#[derive(Debug, Clone, ClapArgs)]
pub struct Args {
    /// The plant: a transfer function (`.toml`) or frequency-response data (`.csv`, Hz).
    #[arg(long)]
    pub plant: PathBuf,
    /// The weights (`.toml` with `[ws]`, `[wt]`, `[wu]`).
    #[arg(long)]
    pub weights: PathBuf,
    /// Controller structure.
    #[arg(long, value_enum, default_value_t = StructureArg::Pi)]
    pub structure: StructureArg,
    /// Derivative filter time constant for `pid` (s).
    #[arg(long, default_value_t = 1.0)]
    pub filter_time_constant_s: f64,
    /// Criterion.
    #[arg(long, value_enum, default_value_t = CriterionArg::Stacked)]
    pub criterion: CriterionArg,
    /// Loop sign.
    #[arg(long, value_enum, default_value_t = LawArg::Auto)]
    pub law: LawArg,
    /// For a `.csv` plant: fit a rational model `num_degree/den_degree` first (e.g. `2/5`) and
    /// design on it (exact κ), instead of designing on the data.
    #[arg(long)]
    pub fit: Option<String>,
    /// Design-grid points.
    #[arg(long, default_value_t = 200)]
    pub points: usize,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write the Bode plot of G and K and the mixed-sensitivity plot into this directory.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Frequency axis of the plots.
    #[arg(long, value_enum, default_value_t = PlotUnitArg::Hz)]
    pub plot_unit: PlotUnitArg,
    /// Image format of the plots.
    #[arg(long, value_enum, default_value_t = PlotFormatArg::Png)]
    pub plot_format: PlotFormatArg,
}

#[derive(Debug, Serialize)]
struct Report {
    structure: String,
    criterion: String,
    law: String,
    kp: f64,
    ki: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    kd: Option<f64>,
    kappa: f64,
    kappa_grid: f64,
    gain_margin: f64,
    phase_margin_deg: f64,
    delay_margin_s: f64,
    peak_sensitivity: f64,
    bandwidth_rad_s: f64,
    iterations: usize,
    grid_points: usize,
}

/// Reads `--plant`: a `.toml` transfer function or a `.csv` FRD (fitted first with `fit`,
/// `num_degree/den_degree`).
fn read_plant(path: &Path, fit: Option<&str>) -> Result<Plant> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "toml" => Ok(Plant::Tf(Tf::from_toml_file(path)?)),
        "csv" => {
            let frd = Frd::from_csv(path)?;
            match fit {
                None => Ok(Plant::Frd {
                    frd,
                    unstable_poles: 0,
                }),
                Some(spec) => {
                    let (n, d) = spec
                        .split_once('/')
                        .context("--fit must be num_degree/den_degree, e.g. 2/5")?;
                    let (n, d): (usize, usize) = (n.trim().parse()?, d.trim().parse()?);
                    let hz: Vec<f64> = frd
                        .omega_rad_s()
                        .iter()
                        .map(|w| w / (2.0 * std::f64::consts::PI))
                        .collect();
                    let data = BodeData::new(
                        hz.clone(),
                        frd.mag_db().to_vec(),
                        hz,
                        frd.phase_deg().to_vec(),
                    )?;
                    let f = fit_rational(&data, n, d)?;
                    eprintln!(
                        "fitted {n}/{d} model: max error {:.3e} dB, {:.3e} deg, VAF {:.4} %",
                        f.max_mag_err_db, f.max_phase_err_deg, f.vaf_percent
                    );
                    Ok(Plant::Tf(f.tf))
                }
            }
        }
        _ => bail!(
            "--plant {}: expected a .toml transfer function or a .csv FRD",
            path.display()
        ),
    }
}

/// Writes `bode_g_k` and `sensitivity` plots of the design into `dir`.
fn write_plots(
    args: &Args,
    dir: &Path,
    problem: &Problem,
    d: &Design,
    plant: &Plant,
    law: ControlLaw,
    weights: &Weights,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let unit = match args.plot_unit {
        PlotUnitArg::Hz => FrequencyUnit::Hz,
        PlotUnitArg::RadS => FrequencyUnit::RadPerSecond,
    };
    let ext = match args.plot_format {
        PlotFormatArg::Png => "png",
        PlotFormatArg::Svg => "svg",
    };
    // Denser than the design grid: the plot should resolve every resonance it shows.
    let grid = Problem::default_grid(plant, weights, 600)?;
    let k = problem.structure().controller(&d.params)?;
    // For a .csv plant the published points are drawn as well, also when a fit was designed on.
    let data = match plant {
        Plant::Frd { frd, .. } => Some(frd.clone()),
        Plant::Tf(_) if args.plant.extension().is_some_and(|e| e == "csv") => {
            Some(Frd::from_csv(&args.plant)?)
        }
        Plant::Tf(_) => None,
    };
    let k_label = match law {
        ControlLaw::Direct => "K (u = K e)",
        ControlLaw::Reversed => "K (u = -K e)",
    };
    let mut curves = Vec::new();
    if let Plant::Tf(g) = plant {
        curves.push(Curve::model("G (model)", g));
    }
    if let Some(frd) = &data {
        curves.push(Curve::data("G (data)", frd));
    }
    curves.push(Curve::model(k_label, &k));
    let bode = dir.join(format!("bode_g_k.{ext}"));
    plot::bode(&bode, "plant G and controller K", unit, &grid, &curves)
        .with_context(|| format!("plotting {}", bode.display()))?;
    let sens = dir.join(format!("sensitivity.{ext}"));
    plot::mixed_sensitivity(&sens, unit, &grid, plant, law, &k, weights, Some(d.kappa))
        .with_context(|| format!("plotting {}", sens.display()))?;
    eprintln!("wrote {} and {}", bode.display(), sens.display());
    Ok(())
}

/// Runs `wakesteer tune`.
pub fn run(args: Args) -> Result<()> {
    let plant = read_plant(&args.plant, args.fit.as_deref())?;
    let weights = Weights::from_toml_file(&args.weights)?;
    let structure = match args.structure {
        StructureArg::Pi => Structure::pi(),
        StructureArg::Pid => Structure::pid(args.filter_time_constant_s)?,
    };
    let criterion = match args.criterion {
        CriterionArg::Stacked => Criterion::Stacked,
        CriterionArg::Max => Criterion::MaxOfChannels,
    };
    let law = match args.law {
        LawArg::Direct => ControlLaw::Direct,
        LawArg::Reversed => ControlLaw::Reversed,
        LawArg::Auto => {
            // Sign of the plant at the lowest frequency it is known at.
            let dc = match &plant {
                Plant::Tf(g) => {
                    g.response(
                        1e-9 * (1.0 + g.poles()?.iter().map(|p| p.norm()).fold(0.0, f64::max)),
                    )
                    .re
                }
                Plant::Frd { frd, .. } => frd.response(frd.omega_rad_s()[0]).re,
            };
            if dc < 0.0 {
                ControlLaw::Reversed
            } else {
                ControlLaw::Direct
            }
        }
    };
    let grid = Problem::default_grid(&plant, &weights, args.points)?;
    // The problem owns its inputs; the plots need them afterwards.
    let plot_inputs = args.plot.as_ref().map(|_| (plant.clone(), weights.clone()));
    let problem = Problem::new(plant, law, weights, structure, criterion, grid)?;
    let d = problem.synthesize(&Options::default())?;
    if let (Some(dir), Some((plant, weights))) = (&args.plot, plot_inputs) {
        write_plots(&args, dir, &problem, &d, &plant, law, &weights)?;
    }
    let report = Report {
        structure: d.structure.clone(),
        criterion: format!("{criterion:?}"),
        law: match law {
            ControlLaw::Direct => "u = K e".into(),
            ControlLaw::Reversed => "u = -K e (designed on -G)".into(),
        },
        kp: d.params[0],
        ki: d.params[1],
        kd: d.params.get(2).copied(),
        kappa: d.kappa,
        kappa_grid: d.kappa_grid,
        gain_margin: d.margins.gain_margin,
        phase_margin_deg: d.margins.phase_margin_deg,
        delay_margin_s: d.margins.delay_margin_s,
        peak_sensitivity: d.margins.peak_sensitivity,
        bandwidth_rad_s: d.margins.bandwidth_rad_s,
        iterations: d.iterations,
        grid_points: d.grid_points,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "structure {} ({}), criterion {}, loop {}",
            report.structure,
            d.param_names.join(", "),
            report.criterion,
            report.law
        );
        println!("kp = {:.6e}", report.kp);
        println!("ki = {:.6e}", report.ki);
        if let Some(kd) = report.kd {
            println!("kd = {kd:.6e}");
        }
        println!(
            "kappa = {:.6} (design grid {:.6}, {} points, {} iterations)",
            report.kappa, report.kappa_grid, report.grid_points, report.iterations
        );
        println!("gain margin = {:.4}", report.gain_margin);
        println!("phase margin = {:.3} deg", report.phase_margin_deg);
        println!("delay margin = {:.3} s", report.delay_margin_s);
        println!(
            "peak |S| = {:.4}, bandwidth = {:.4e} rad/s",
            report.peak_sensitivity, report.bandwidth_rad_s
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plot_flag_writes_both_figures() {
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
        let dir = std::env::temp_dir().join(format!("wakesteer-tune-plot-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let args = Args {
            plant: PathBuf::from(format!("{root}/../shared/data/plant_bode.csv")),
            weights: PathBuf::from(format!("{root}/configs/weights_paper.toml")),
            structure: StructureArg::Pi,
            filter_time_constant_s: 1.0,
            criterion: CriterionArg::Stacked,
            law: LawArg::Auto,
            fit: Some("2/5".into()),
            points: 200,
            json: true,
            plot: Some(dir.clone()),
            plot_unit: PlotUnitArg::Hz,
            plot_format: PlotFormatArg::Png,
        };
        run(args).unwrap();
        for name in ["bode_g_k.png", "sensitivity.png"] {
            let bytes = std::fs::read(dir.join(name)).unwrap();
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}");
            assert!(bytes.len() > 20_000, "{name}: {} bytes", bytes.len());
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
