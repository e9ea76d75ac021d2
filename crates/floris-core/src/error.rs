//! The one error type of the crate: every variant names the field and the offending value.

use std::path::PathBuf;

/// Everything that can go wrong when building or evaluating a farm model.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FlorisError {
    /// A number is NaN, infinite, or outside its allowed range.
    #[error("invalid value for `{field}`: {value} ({reason})")]
    InvalidValue {
        /// Dotted path of the field, e.g. `flow_field.wind_shear` or `yaw_deg[3]`.
        field: String,
        /// The offending value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A list has the wrong number of entries.
    #[error("`{field}` has {got} entries, expected {expected}")]
    WrongLength {
        /// The list's field name.
        field: String,
        /// How many entries were expected.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// Two turbines are closer than a rotor diameter.
    #[error(
        "turbines {first} and {second} are {distance_m:.3} m apart, closer than a rotor diameter ({diameter_m} m)"
    )]
    TurbinesTooClose {
        /// Index (input order) of the first turbine.
        first: usize,
        /// Index (input order) of the second turbine.
        second: usize,
        /// Their horizontal distance.
        distance_m: f64,
        /// The larger of their rotor diameters.
        diameter_m: f64,
    },
    /// A turbine type name that is neither built in nor given.
    #[error("unknown turbine type `{name}` (built-in: {known})")]
    UnknownTurbine {
        /// The name asked for.
        name: String,
        /// The names that exist.
        known: String,
    },
    /// A FLORIS option or model we do not implement.
    #[error("unsupported option `{option}` = {value}: {hint}")]
    Unsupported {
        /// Dotted path of the option.
        option: String,
        /// Its value as written.
        value: String,
        /// What is supported instead.
        hint: &'static str,
    },
    /// A key the input format does not know.
    #[error("unknown key `{path}`")]
    UnknownKey {
        /// Dotted path of the key.
        path: String,
    },
    /// A document that does not parse or does not match the schema.
    #[error("cannot parse {what}: {message}")]
    Parse {
        /// What was being read (file name or document kind).
        what: String,
        /// The parser's message, with the key path where known.
        message: String,
    },
    /// A file that cannot be read.
    #[error("cannot read `{path}`: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
    /// A count derived from input (grid points, turbines) refused before allocating.
    #[error(transparent)]
    Count(#[from] crate::count::CountError),
}

/// Short for `Result<T, FlorisError>`.
pub type Result<T> = std::result::Result<T, FlorisError>;

/// Checks that `value` is finite, naming `field` otherwise.
pub(crate) fn finite(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(FlorisError::InvalidValue {
            field: field.to_string(),
            value,
            reason: "must be finite",
        })
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &str, value: f64) -> Result<f64> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(FlorisError::InvalidValue {
            field: field.to_string(),
            value,
            reason: "must be > 0",
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<f64> {
    finite(field, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(FlorisError::InvalidValue {
            field: field.to_string(),
            value,
            reason: "must be >= 0",
        })
    }
}
