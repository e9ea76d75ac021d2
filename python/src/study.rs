//! The closed-loop study (`wakesteer study` without its files): feedforward, the dynamic
//! simulator and the controller, summarised as the CLI's `--json` summary.

use std::path::Path;

use farm_controller::pi::PiGains;
use pyo3::prelude::*;
use wakesteer::StudyError;
use wakesteer::config::StudyConfig;
use wakesteer::gains;
use wakesteer::study::Quiet;
use wakesteer::tasks::{gains_path, sim_3x3};

use crate::errors::{Kind, RustError, detached};
use crate::pool;

impl From<StudyError> for RustError {
    fn from(e: StudyError) -> Self {
        // The study's own error text names the file, the key and the value.
        let kind = match &e {
            StudyError::Floris(f) => return RustError::from_floris_ref(f, e.to_string()),
            StudyError::Io { .. }
            | StudyError::Parse { .. }
            | StudyError::InvalidValue { .. }
            | StudyError::Controller(_)
            | StudyError::InvalidGain { .. } => Kind::Input,
            _ => Kind::Solve,
        };
        Self::new(kind, e.to_string())
    }
}

/// Runs the study in `text` (TOML; relative paths against `dir`) with PI gains `kp`, `ki`
/// (deg/m, deg/(m·s)) or, when not given, those of the study's gains file, and `seed`
/// replacing the study's seed. Returns the summary as JSON text.
#[pyfunction]
#[pyo3(signature = (text, dir, kp=None, ki=None, seed=None))]
pub fn run_study(
    py: Python<'_>,
    text: String,
    dir: String,
    kp: Option<f64>,
    ki: Option<f64>,
    seed: Option<u64>,
) -> PyResult<String> {
    detached(py, move || -> Result<String, RustError> {
        let mut study = StudyConfig::from_toml_str(&text, Path::new(&dir))?;
        if let Some(seed) = seed {
            study.seed = seed;
        }
        let gains = match (kp, ki) {
            (Some(kp), Some(ki)) => PiGains {
                kp_deg_per_m: kp,
                ki_deg_per_m_s: ki,
            },
            (None, None) => {
                let g = gains::read(&Path::new(&dir).join(gains_path(&study)))?;
                PiGains {
                    kp_deg_per_m: g.kp,
                    ki_deg_per_m_s: g.ki,
                }
            }
            _ => {
                return Err(RustError::new(
                    Kind::Input,
                    "give both kp and ki, or neither (then the study's gains file is read)",
                ));
            }
        };
        let result = pool::install(|| sim_3x3(&study, gains, &Quiet))?;
        serde_json::to_string(&result.summary)
            .map_err(|e| RustError::new(Kind::Internal, format!("cannot write the summary: {e}")))
    })
}
