//! Typed errors: one enum per fallible operation, each naming the field and the value.

use std::path::PathBuf;

/// Why a yaw lookup table was rejected (reading, validating or selecting turbines).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TableError {
    /// The file could not be read.
    #[error("cannot read yaw table {path}: {error}")]
    Io {
        /// The path that was read.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The text is not JSON of the table's shape (a missing key, a string where a number belongs, ...).
    #[error("yaw table is not valid JSON of the expected shape: {0}")]
    Json(serde_json::Error),
    /// `format` is not `wakesteer-yaw-table`.
    #[error("yaw table `format` is {found:?}, expected \"wakesteer-yaw-table\"")]
    WrongFormat {
        /// The value found.
        found: String,
    },
    /// `version` is not one this reader understands.
    #[error("yaw table `version` is {found}, this reader understands versions 1 and 2")]
    WrongVersion {
        /// The value found.
        found: u64,
    },
    /// An axis has no values.
    #[error("yaw table axis `{axis}` is empty")]
    EmptyAxis {
        /// The axis key.
        axis: &'static str,
    },
    /// An axis is not strictly increasing.
    #[error(
        "yaw table axis `{axis}` is not strictly increasing: [{index}] = {value} after {previous}"
    )]
    NonMonotoneAxis {
        /// The axis key.
        axis: &'static str,
        /// Index of the offending value.
        index: usize,
        /// The offending value.
        value: f64,
        /// The value before it.
        previous: f64,
    },
    /// A value is outside its allowed range (directions in [0, 360), speeds and TI ≥ 0, distance > 0).
    #[error("yaw table `{field}` = {value} is out of range ({allowed})")]
    OutOfRange {
        /// The field, with its index where it has one.
        field: String,
        /// The offending value.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// A number is NaN or infinite.
    #[error("yaw table `{field}` = {value} is not finite")]
    NonFinite {
        /// The field, with its indices.
        field: String,
        /// The offending value.
        value: f64,
    },
    /// An array's length does not match its axis or the number of turbines.
    #[error("yaw table `{field}` has length {found}, expected {expected}")]
    ShapeMismatch {
        /// The field, with the indices of the array whose length is wrong.
        field: String,
        /// The expected length.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// Two turbines share a name.
    #[error("yaw table `turbine_names` has {name:?} twice")]
    DuplicateTurbine {
        /// The repeated name.
        name: String,
    },
    /// A turbine the controller needs is not in the table.
    #[error("turbine {name:?} is not in the yaw table (its turbines: {available:?})")]
    MissingTurbine {
        /// The missing name.
        name: String,
        /// The names the table has.
        available: Vec<String>,
    },
}

/// Why a controller configuration was rejected.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The config file could not be read.
    #[error("cannot read controller config {path}: {error}")]
    Io {
        /// The path that was read.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The TOML does not parse into the config schema (an unknown key, a wrong type, ...).
    #[error("controller config: {0}")]
    Toml(toml::de::Error),
    /// A number is out of its allowed range or not finite.
    #[error("controller config `{field}` = {value} is invalid: {reason}")]
    InvalidValue {
        /// The key path, e.g. `feedback.ts_s`.
        field: String,
        /// The offending value.
        value: f64,
        /// What is allowed.
        reason: &'static str,
    },
    /// A list has the wrong length.
    #[error(
        "controller config `{field}` has {found} entries, expected {expected} (one per turbine)"
    )]
    WrongLength {
        /// The key path.
        field: String,
        /// The expected length.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// A turbine name is unknown or repeated.
    #[error("controller config `{field}`: {reason} {name:?}")]
    BadTurbineName {
        /// The key path.
        field: String,
        /// The offending name.
        name: String,
        /// `unknown turbine` or `repeated turbine`.
        reason: &'static str,
    },
    /// The mode needs a section the config does not have.
    #[error("controller mode {mode} needs a `[{section}]` section")]
    MissingSection {
        /// The mode asked for.
        mode: &'static str,
        /// The missing section.
        section: &'static str,
    },
    /// [`crate::FarmController::new`] given a config whose table is [`crate::TableSource::InMemory`].
    #[error(
        "controller config `feedforward.table_path`: the table is in memory, not in a file; build the controller with `FarmController::with_table`"
    )]
    TableNotInFile,
    /// The feedforward table could not be used.
    #[error("controller config `feedforward.table_path`: {0}")]
    Table(TableError),
}

// The wrapped errors are in the messages above, so they are not also `source()`s: a
// one-line report of the cause chain then names each cause once (docs/architecture.md,
// "Errors").
impl From<serde_json::Error> for TableError {
    fn from(e: serde_json::Error) -> Self {
        Self::Json(e)
    }
}

impl From<toml::de::Error> for ConfigError {
    fn from(e: toml::de::Error) -> Self {
        Self::Toml(e)
    }
}

impl From<TableError> for ConfigError {
    fn from(e: TableError) -> Self {
        Self::Table(e)
    }
}

/// Why a measurement set was rejected at run time (the controller's state is left unchanged).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeasurementError {
    /// The number of turbines differs from the controller's.
    #[error("measurements are for {found} turbines, the controller has {expected}")]
    TurbineCount {
        /// The controller's number of turbines.
        expected: usize,
        /// The number measured.
        found: usize,
    },
    /// A measured quantity is wrong: infinite, or a negative speed or TI (NaN is a missing value,
    /// not an error, except for a nacelle direction at the first step).
    #[error("turbine {turbine} ({name}): measured `{field}` = {value} is invalid ({reason})")]
    InvalidValue {
        /// Turbine index.
        turbine: usize,
        /// Turbine name.
        name: String,
        /// The measured field.
        field: &'static str,
        /// The value.
        value: f64,
        /// What is allowed.
        reason: &'static str,
    },
    /// At the first step no reference turbine measured this quantity (all NaN): the schedule
    /// has nothing to start from. Later steps hold the scheduled value instead.
    #[error(
        "no reference turbine measured `{field}` at the first step: the schedule has nothing to start from"
    )]
    NoReferenceMeasurement {
        /// The measured field.
        field: &'static str,
    },
    /// Time is not finite or does not advance.
    #[error("time_s = {time_s} does not advance past the previous step's {previous_s}")]
    Time {
        /// The time given.
        time_s: f64,
        /// The previous step's time (NaN before the first step).
        previous_s: f64,
    },
}
