//! Wake-centre fitting (lidar-fit) and PI tuning (hinf-tune through wakesteer's design
//! step), results as JSON documents of the crates' own serialised types.

use ::lidar_fit::nalgebra::Point3;
use ::lidar_fit::{FitConfig, FitError, Fitter};
use hinf_tune::ident::{StepModel, fit_step};
use pyo3::prelude::*;
use wakesteer::config::DesignConfig;
use wakesteer::design::synthesize;

use crate::errors::{Kind, RustError, detached};

impl From<FitError> for RustError {
    fn from(e: FitError) -> Self {
        let kind = match e {
            FitError::InvalidConfig { .. }
            | FitError::EmptyScan
            | FitError::LengthMismatch { .. }
            | FitError::NonFinite { .. }
            | FitError::ZeroFocalDistance { .. } => Kind::Input,
            _ => Kind::Solve,
        };
        Self::new(kind, format!("lidar fit: {e}"))
    }
}

/// `FitConfig::for_rotor(D)` with the keys of `overrides` (a JSON object of `FitConfig`
/// fields) replaced.
fn fit_config(rotor_diameter_m: f64, overrides: &str) -> Result<FitConfig, RustError> {
    let bad =
        |e: serde_json::Error| RustError::new(Kind::Input, format!("lidar fit settings: {e}"));
    let mut config = serde_json::to_value(FitConfig::for_rotor(rotor_diameter_m)).map_err(bad)?;
    let given: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(overrides).map_err(bad)?;
    let obj = config.as_object_mut().expect("FitConfig is a struct");
    for (k, v) in given {
        if !obj.contains_key(&k) {
            return Err(RustError::new(
                Kind::Input,
                format!(
                    "lidar fit settings: unknown key `{k}` (known: {})",
                    obj.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        obj.insert(k, v);
    }
    serde_json::from_value(config).map_err(bad)
}

/// Fits the Gaussian wake pattern: to a speed profile `u(y')` (`points` None) or to
/// line-of-sight speeds at lidar-frame focus points (`points`, n × 3, with `wind_angle_deg`).
/// Returns the `WakeFit` as JSON.
#[pyfunction]
#[pyo3(signature = (values, rotor_diameter, settings_json, y=None, points=None, wind_angle_deg=0.0))]
pub fn fit_wake(
    py: Python<'_>,
    values: Vec<f64>,
    rotor_diameter: f64,
    settings_json: String,
    y: Option<Vec<f64>>,
    points: Option<Vec<[f64; 3]>>,
    wind_angle_deg: f64,
) -> PyResult<String> {
    detached(py, move || -> Result<String, RustError> {
        let mut fitter = Fitter::new(fit_config(rotor_diameter, &settings_json)?)?;
        let fit = match (y, points) {
            (Some(y), None) => fitter.fit_profile(&y, &values)?,
            (None, Some(p)) => {
                let p: Vec<Point3<f64>> = p.iter().map(|q| Point3::new(q[0], q[1], q[2])).collect();
                fitter.fit_los(&p, &values, wind_angle_deg)?
            }
            _ => {
                return Err(RustError::new(
                    Kind::Input,
                    "give either y (a speed profile) or points (lidar focus points), not both",
                ));
            }
        };
        serde_json::to_string(&fit).map_err(|e| RustError::new(Kind::Internal, e.to_string()))
    })
}

/// Identifies a step model on (time, input, output) and tunes a PI for it by fixed-structure
/// H∞ with the weights of `design_toml` (wakesteer's design file; empty = the paper's).
/// Returns {"plant": StepFit, "design": Design} as JSON.
#[pyfunction]
#[pyo3(signature = (time_s, input, output, design_toml=String::new(), model="fopdt".to_string()))]
pub fn tune(
    py: Python<'_>,
    time_s: Vec<f64>,
    input: Vec<f64>,
    output: Vec<f64>,
    design_toml: String,
    model: String,
) -> PyResult<String> {
    detached(py, move || -> Result<String, RustError> {
        let step_model = match model.as_str() {
            "fopdt" => StepModel::Fopdt,
            "sopdt" => StepModel::Sopdt,
            other => {
                return Err(RustError::new(
                    Kind::Input,
                    format!("model = `{other}`: fopdt or sopdt"),
                ));
            }
        };
        let design = DesignConfig::from_toml_str(&design_toml)?;
        let fit = fit_step(&time_s, &input, &output, step_model)
            .map_err(|e| RustError::new(Kind::Solve, format!("identification: {e}")))?;
        let tf = fit
            .tf()
            .map_err(|e| RustError::new(Kind::Solve, format!("model: {e}")))?;
        let (synth, _) = crate::pool::install(|| synthesize(&[tf], &design))?;
        serde_json::to_string(&serde_json::json!({"plant": fit, "design": synth}))
            .map_err(|e| RustError::new(Kind::Internal, e.to_string()))
    })
}
