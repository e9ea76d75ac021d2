//! `wakesteer lidar-fit <profile.csv> [--gaussians N] [--loss linear|huber|soft-l1] [--json]`:
//! the wake centre of one lidar scan with `lidar-fit` (docs/lidar-fit.md).
//!
//! The CSV has a header naming its form ([`lidar_fit::profile`], which reads it):
//! - `y_m,u_mps`: a reconstructed along-wind profile (lateral position, speed), fitted directly;
//! - `x_m,y_m,z_m,vlos_mps`: focus points in the lidar frame (lidar at the origin) and their
//!   line-of-sight speeds, fitted through the measurement equation with the wind at
//!   `--wind-angle-deg` to the lidar axis (`−yaw`; 0 when aligned).
//!
//! An empty or `NaN` speed is a dropout. Extra columns are ignored.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args as ClapArgs, ValueEnum};
use lidar_fit::{CentreRule, FitConfig, Fitter, Loss, ScanFile, WakeFit};
use serde::Serialize;

/// Loss on the residuals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LossArg {
    /// Plain least squares (the paper's).
    Linear,
    /// Huber.
    Huber,
    /// Soft-L1 (pseudo-Huber).
    SoftL1,
}

/// Arguments of `wakesteer lidar-fit`.
#[derive(Debug, Clone, ClapArgs)]
pub struct Args {
    /// The scan: CSV `y_m,u_mps` or `x_m,y_m,z_m,vlos_mps`.
    pub profile: PathBuf,
    /// Gaussian components, 1 or 2.
    #[arg(long, default_value_t = 2)]
    pub gaussians: usize,
    /// Loss on the residuals.
    #[arg(long, value_enum, default_value_t = LossArg::Linear)]
    pub loss: LossArg,
    /// Scale of the robust losses, m/s.
    #[arg(long, default_value_t = 0.25)]
    pub loss_scale_mps: f64,
    /// Rotor diameter, m: bounds each σ to [0.05 D, 2 D] (default: DTU 10 MW).
    #[arg(long, default_value_t = 178.3)]
    pub rotor_diameter_m: f64,
    /// LOS form only: the mean wind's angle to the lidar x-axis, degrees counter-clockwise
    /// (`−yaw`).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub wind_angle_deg: f64,
    /// Report the centre of the component nearest this lateral position (m) instead of the
    /// amplitude-weighted mean (paper Eq. 3).
    #[arg(long, allow_negative_numbers = true)]
    pub expected_m: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// One fitted Gaussian, as printed.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Component {
    /// Deficit amplitude, m/s.
    pub amplitude_mps: f64,
    /// Centre, m.
    pub centre_m: f64,
    /// Width σ, m.
    pub sigma_m: f64,
}

/// What `wakesteer lidar-fit` prints.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Report {
    /// The reported wake centre, m (weighted mean, or nearest `--expected-m`).
    pub wake_centre_m: f64,
    /// Paper Eq. 3 without its 1/N factor, m.
    pub weighted_centre_m: f64,
    /// Standard error of the weighted centre, m (null when undetermined).
    pub weighted_centre_std_m: Option<f64>,
    /// Components, deepest first.
    pub components: Vec<Component>,
    /// Free-stream speed, m/s.
    pub u_inf_mps: f64,
    /// Root-mean-square residual, m/s.
    pub rmse_mps: f64,
    /// Coefficient of determination.
    pub r_squared: f64,
    /// Finite measurements used.
    pub valid_points: usize,
}

/// Fits a parsed scan with the settings of `args`.
pub fn fit_scan(scan: &ScanFile, args: &Args) -> Result<Report> {
    let loss = match args.loss {
        LossArg::Linear => Loss::Linear,
        LossArg::Huber => Loss::Huber,
        LossArg::SoftL1 => Loss::SoftL1,
    };
    let config = FitConfig {
        gaussians: args.gaussians,
        loss,
        loss_scale_mps: args.loss_scale_mps,
        centre_rule: match args.expected_m {
            Some(_) => CentreRule::NearestSetpoint,
            None => CentreRule::WeightedMean,
        },
        expected_m: args.expected_m,
        ..FitConfig::for_rotor(args.rotor_diameter_m)
    };
    let mut fitter = Fitter::new(config)?;
    let fit = match scan {
        ScanFile::Profile { y_m, u_mps } => fitter.fit_profile(y_m, u_mps)?,
        ScanFile::Los { points_m, vlos_mps } => {
            fitter.fit_los(points_m, vlos_mps, args.wind_angle_deg)?
        }
    };
    Ok(report(&fit))
}

fn report(fit: &WakeFit) -> Report {
    Report {
        wake_centre_m: fit.wake_centre_m,
        weighted_centre_m: fit.weighted_centre_m,
        weighted_centre_std_m: fit
            .std_errors
            .map(|e| e.weighted_centre_m)
            .filter(|s| s.is_finite()),
        components: fit
            .profile
            .components()
            .iter()
            .map(|g| Component {
                amplitude_mps: g.amplitude_mps,
                centre_m: g.centre_m,
                sigma_m: g.sigma_m,
            })
            .collect(),
        u_inf_mps: fit.profile.u_inf_mps,
        rmse_mps: fit.rmse_mps,
        r_squared: fit.r_squared,
        valid_points: fit.valid_points,
    }
}

/// Runs `wakesteer lidar-fit`.
pub fn run(args: Args) -> Result<()> {
    let scan = ScanFile::from_path(&args.profile)?;
    let r =
        fit_scan(&scan, &args).with_context(|| format!("fitting {}", args.profile.display()))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    println!("wake centre      {:10.3} m", r.wake_centre_m);
    match r.weighted_centre_std_m {
        Some(se) => println!(
            "weighted centre  {:10.3} m  (± {se:.3} m)",
            r.weighted_centre_m
        ),
        None => println!("weighted centre  {:10.3} m", r.weighted_centre_m),
    }
    println!("free stream U∞   {:10.3} m/s", r.u_inf_mps);
    for (j, c) in r.components.iter().enumerate() {
        println!(
            "component {}      A {:7.3} m/s   μ {:9.3} m   σ {:8.3} m",
            j + 1,
            c.amplitude_mps,
            c.centre_m,
            c.sigma_m
        );
    }
    println!("rmse             {:10.4} m/s", r.rmse_mps);
    println!("R²               {:10.4}", r.r_squared);
    println!("valid points     {:10}", r.valid_points);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Wrapper {
        #[command(flatten)]
        args: Args,
    }

    fn args(extra: &[&str]) -> Args {
        let mut argv = vec!["lidar-fit", "scan.csv"];
        argv.extend_from_slice(extra);
        Wrapper::parse_from(argv).args
    }

    const EXAMPLE: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/lidar_example_profile.csv"
    );

    #[test]
    fn paper_example_one_gaussian() {
        let r = fit_scan(
            &ScanFile::from_path(EXAMPLE).unwrap(),
            &args(&["--gaussians", "1"]),
        )
        .unwrap();
        assert!((r.wake_centre_m - 214.81).abs() < 1.0, "{r:?}");
        assert_eq!(r.components.len(), 1);
        let json = serde_json::to_value(&r).unwrap();
        for key in ["wake_centre_m", "components", "u_inf_mps", "rmse_mps"] {
            assert!(json.get(key).is_some(), "{key}");
        }
        for key in ["amplitude_mps", "centre_m", "sigma_m"] {
            assert!(json["components"][0].get(key).is_some(), "{key}");
        }
    }

    #[test]
    fn los_form_with_dropouts_is_fitted_through_the_measurement_equation() {
        // A wake at y' = 20 m measured by a lidar aligned with the wind, one dropout.
        let mut text = String::from("x_m,y_m,z_m,vlos_mps\n");
        for k in 0..41 {
            let (x, y) = (535.0, -267.0 + 13.35 * k as f64);
            let u = 8.0 - 3.0 * (-0.5 * ((y - 20.0) / 50.0f64).powi(2)).exp();
            let v = if k == 5 {
                String::new()
            } else {
                (u * x / (x * x + y * y).sqrt()).to_string()
            };
            text.push_str(&format!("{x},{y},0,{v}\n"));
        }
        let scan = ScanFile::parse_csv(&text).unwrap();
        let r = fit_scan(&scan, &args(&["--gaussians", "1", "--loss", "huber"])).unwrap();
        assert!((r.wake_centre_m - 20.0).abs() < 1e-3, "{r:?}");
        assert_eq!(r.valid_points, 40);
    }

    #[test]
    fn an_empty_scan_is_an_error() {
        let empty = ScanFile::parse_csv("y_m,u_mps\n").unwrap();
        assert!(fit_scan(&empty, &args(&[])).is_err());
    }
}
