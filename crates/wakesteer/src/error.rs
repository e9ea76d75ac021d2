//! The crate's error type: every variant names what went wrong and where.

use std::path::PathBuf;

/// Everything the pipeline can fail on.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A file that cannot be read or written.
    #[error("cannot access `{path}`: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
    /// A config document that does not parse or does not match the schema (unknown key, wrong
    /// type); `path` is the dotted key path.
    #[error("{what}: key `{path}`: {message}")]
    Parse {
        /// The document.
        what: String,
        /// Dotted key path of the offending entry.
        path: String,
        /// The parser's message.
        message: String,
    },
    /// A value outside its allowed range.
    #[error("invalid value for `{field}`: {value} ({expected})")]
    InvalidValue {
        /// Dotted key path.
        field: String,
        /// The offending value.
        value: f64,
        /// What it must satisfy.
        expected: &'static str,
    },
    /// A count derived from input (steps, grid points, table rows) refused before allocating.
    #[error(transparent)]
    Count(#[from] floris_core::count::CountError),
    /// The floris-core sections of the study.
    #[error(transparent)]
    Floris(#[from] floris_core::FlorisError),
    /// The simulator refused its configuration or a step.
    #[error(transparent)]
    Sim(#[from] wake_dyn_sim::SimError),
    /// The farm controller refused its configuration.
    #[error(transparent)]
    Controller(#[from] farm_controller::ConfigError),
    /// The farm controller refused a measurement.
    #[error(transparent)]
    ControllerStep(#[from] farm_controller::MeasurementError),
    /// The yaw table could not be handed to the controller.
    #[error(transparent)]
    Table(#[from] farm_controller::TableError),
    /// Identification failed.
    #[error(transparent)]
    Ident(#[from] hinf_tune::IdentError),
    /// A model could not be built.
    #[error(transparent)]
    Model(#[from] hinf_tune::ModelError),
    /// The H∞ synthesis failed.
    #[error(transparent)]
    Synth(#[from] hinf_tune::SynthError),
    /// The lidar fitter refused its settings.
    #[error(transparent)]
    Fit(#[from] lidar_fit::FitError),
    /// A name (a controller, a scenario) that is not one of the known ones.
    #[error("unknown {what} `{name}`; expected one of {expected}")]
    UnknownName {
        /// What the name names (`controller`).
        what: &'static str,
        /// The name given.
        name: String,
        /// The known names.
        expected: String,
    },
    /// A controller built without an input its case needs.
    #[error("controller `{case}` needs {input}")]
    MissingInput {
        /// The case's key.
        case: &'static str,
        /// What is missing (`a yaw table`, `PI gains`).
        input: &'static str,
    },
    /// A request the host or the set-up cannot serve.
    #[error("{what} is not available here: {reason}")]
    Unsupported {
        /// What was asked for (`controller `oracle``).
        what: &'static str,
        /// Why not.
        reason: &'static str,
    },
    /// An experiment produced no usable data.
    #[error("{0}")]
    NoData(String),
    /// A gains file holding a gain the loop cannot use (non-finite or negative).
    #[error("gains file `{path}`: `{field}` = {value} ({expected})")]
    InvalidGain {
        /// The gains file.
        path: PathBuf,
        /// `kp` or `ki`.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What it must satisfy.
        expected: &'static str,
    },
    /// Gains that do not stabilise the loop −G·K on one of the models their file records.
    #[error(
        "gains file `{path}`: Kp = {kp} deg/m, Ki = {ki} deg/(m s) do not stabilise the loop -G K on the file's {model}"
    )]
    UnstableGains {
        /// The gains file.
        path: PathBuf,
        /// Kp (deg/m).
        kp: f64,
        /// Ki (deg/(m s)).
        ki: f64,
        /// The model: `seed plant`, `identified T1 model`, `identified pooled T1+T4 model`.
        model: String,
    },
    /// A task refused to write over a file another task made.
    #[error("refusing to overwrite `{path}`: {reason}")]
    WouldOverwrite {
        /// The file.
        path: PathBuf,
        /// Why it is kept.
        reason: &'static str,
    },
    /// A report (CSV, JSON, PNG) could not be written.
    #[error("report `{path}`: {message}")]
    Report {
        /// The output file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

/// The crate's result type.
pub type Result<T, E = StudyError> = std::result::Result<T, E>;

/// `value` if it is finite and > 0, else an error naming `field`.
pub(crate) fn positive(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(StudyError::InvalidValue {
            field: field.into(),
            value,
            expected: "finite and > 0",
        })
    }
}

/// `value` if it is finite and ≥ 0, else an error naming `field`.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(StudyError::InvalidValue {
            field: field.into(),
            value,
            expected: "finite and >= 0",
        })
    }
}

/// `value` if it is finite, else an error naming `field`.
pub(crate) fn finite(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(StudyError::InvalidValue {
            field: field.into(),
            value,
            expected: "finite",
        })
    }
}
