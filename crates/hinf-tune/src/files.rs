//! The model files of `wakesteer tune` (TOML): a transfer function and the mixed-sensitivity
//! weights. A frequency response is read from CSV by [`crate::Frd::from_csv`].
//!
//! - transfer function: `num = [...]`, `den = [...]` (descending powers of s), `delay_s`
//!   (default 0);
//! - weights: `[ws]`, `[wt]`, `[wu]`, each a transfer function; any may be absent.
//!
//! Unknown keys are errors; every error names the file ([`ModelError::Read`] for what does not
//! parse, [`ModelError::InFile`] for a model that is not valid).

use std::path::Path;

use serde::Deserialize;

use crate::error::ModelError;
use crate::synth::Weights;
use crate::tf::Tf;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TfFile {
    num: Vec<f64>,
    den: Vec<f64>,
    #[serde(default)]
    delay_s: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WeightsFile {
    ws: Option<TfFile>,
    wt: Option<TfFile>,
    wu: Option<TfFile>,
}

/// The text of `path`.
fn read(path: &Path) -> Result<String, ModelError> {
    std::fs::read_to_string(path).map_err(|e| ModelError::Read {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}

fn parse<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T, ModelError> {
    toml::from_str(text).map_err(|e| ModelError::Read {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}

fn build(path: &Path, what: &'static str, t: TfFile) -> Result<Tf, ModelError> {
    Tf::new(&t.num, &t.den, t.delay_s).map_err(|error| ModelError::InFile {
        path: path.display().to_string(),
        what,
        error: Box::new(error),
    })
}

impl Tf {
    /// Reads a transfer-function file (`num`, `den`, `delay_s`).
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        let path = path.as_ref();
        Self::from_toml_str(&read(path)?, path)
    }

    /// Parses a transfer-function file's text; `path` names it in errors.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ModelError> {
        build(path, "transfer function", parse(path, text)?)
    }
}

impl Weights {
    /// Reads a weights file (`[ws]`, `[wt]`, `[wu]`).
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        let path = path.as_ref();
        Self::from_toml_str(&read(path)?, path)
    }

    /// Parses a weights file's text; `path` names it in errors.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ModelError> {
        let w: WeightsFile = parse(path, text)?;
        let one = |t: Option<TfFile>, what| t.map(|t| build(path, what, t)).transpose();
        Ok(Weights {
            ws: one(w.ws, "weight ws")?,
            wt: one(w.wt, "weight wt")?,
            wu: one(w.wu, "weight wu")?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_read_and_errors_name_the_file_and_the_model() {
        let p = Path::new("plant.toml");
        let tf = Tf::from_toml_str("num = [2.0]\nden = [10.0, 1.0]\ndelay_s = 3.0\n", p).unwrap();
        assert_eq!(tf.delay_s(), 3.0);
        let e = Tf::from_toml_str("num = [1.0]\nden = [0.0]\n", p).unwrap_err();
        assert!(
            matches!(&e, ModelError::InFile { what: "transfer function", error, .. }
                if matches!(**error, ModelError::ZeroDenominator { .. })),
            "{e}"
        );
        assert!(e.to_string().contains("plant.toml"), "{e}");
        let e = Tf::from_toml_str("num = [1.0]\nden = [1.0]\ngain = 2\n", p).unwrap_err();
        assert!(e.to_string().contains("gain"), "{e}");
        let w = Path::new("weights.toml");
        let weights = Weights::from_toml_str("[ws]\nnum = [1.0]\nden = [1.0, 1.0]\n", w).unwrap();
        assert!(weights.ws.is_some() && weights.wt.is_none() && weights.wu.is_none());
        let e = Weights::from_toml_str("[wu]\nnum = [1.0, 2.0, 3.0]\nden = [1.0]\n", w)
            .unwrap_err()
            .to_string();
        assert!(e.contains("weights.toml") && e.contains("weight wu"), "{e}");
        let e = Weights::from_toml_file("/nonexistent/w.toml").unwrap_err();
        assert!(e.to_string().contains("/nonexistent/w.toml"), "{e}");
    }
}
