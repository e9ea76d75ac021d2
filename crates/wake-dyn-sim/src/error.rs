//! The simulator's one error type: every bad input names the field and the value.

/// What went wrong when configuring or stepping a [`crate::Simulation`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A count derived from input (a snapshot's resolution) over its limit or ill-formed.
    #[error(transparent)]
    Count(#[from] floris_core::count::CountError),
    /// A number that must be finite was NaN or infinite.
    #[error("{field} must be finite, got {value}")]
    NonFinite {
        /// The offending field, e.g. `yaw_commands_deg[3]`.
        field: String,
        /// The value given.
        value: f64,
    },
    /// A number outside its allowed range.
    #[error("{field} = {value} is out of range: {expected}")]
    OutOfRange {
        /// The offending field.
        field: String,
        /// The value given.
        value: f64,
        /// What the field accepts, in words.
        expected: &'static str,
    },
    /// A turbine lies outside the simulation domain.
    #[error(
        "turbine {index} at (x = {x_m} m, y = {y_m} m) lies outside the domain \
         x in [{x_min_m}, {x_max_m}] m, y in [{y_min_m}, {y_max_m}] m"
    )]
    TurbineOutsideDomain {
        /// Index of the turbine in the layout.
        index: usize,
        /// Its x coordinate (m).
        x_m: f64,
        /// Its y coordinate (m).
        y_m: f64,
        /// Domain bounds (m).
        x_min_m: f64,
        /// Domain bounds (m).
        x_max_m: f64,
        /// Domain bounds (m).
        y_min_m: f64,
        /// Domain bounds (m).
        y_max_m: f64,
    },
    /// Two arrays that must have the same length do not.
    #[error("{field} has {got} entries, expected {expected}")]
    LengthMismatch {
        /// The offending field.
        field: String,
        /// The length given.
        got: usize,
        /// The length required.
        expected: usize,
    },
    /// A time series whose times are not non-decreasing.
    #[error("{field}: time_s[{index}] = {value} is earlier than the sample before it")]
    NonMonotoneTime {
        /// The series.
        field: String,
        /// Index of the offending sample.
        index: usize,
        /// The time given (s).
        value: f64,
    },
    /// An error from `floris-core` (turbine tables, wake parameters).
    #[error(transparent)]
    Floris(#[from] floris_core::FlorisError),
    /// An error from `lidar-fit` (scan pattern, noise settings).
    #[error(transparent)]
    Lidar(#[from] lidar_fit::LidarError),
    /// A file could not be read or parsed.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: impl Into<String>, value: f64) -> Result<f64, SimError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SimError::NonFinite {
            field: field.into(),
            value,
        })
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: impl Into<String>, value: f64) -> Result<f64, SimError> {
    let field = field.into();
    finite(field.clone(), value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(SimError::OutOfRange {
            field,
            value,
            expected: "> 0",
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(field: impl Into<String>, value: f64) -> Result<f64, SimError> {
    let field = field.into();
    finite(field.clone(), value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(SimError::OutOfRange {
            field,
            value,
            expected: ">= 0",
        })
    }
}
