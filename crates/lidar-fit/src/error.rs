//! Error and outcome types: one enum for building and running the lidar model, one for fitting.

use thiserror::Error;

/// Bad input to the lidar geometry, the measurement model or the noise model.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LidarError {
    /// The scan pattern has no measurement points.
    #[error("the scan pattern is empty: give at least one focus point or beam and range gate")]
    EmptyPattern,
    /// A coordinate, angle or parameter is NaN or infinite.
    #[error("{field}[{index}] is not finite: {value}")]
    NonFinite {
        /// The offending input.
        field: &'static str,
        /// Index into it (0 for a scalar).
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A focus point lies at the lidar itself, so it has no beam direction.
    #[error("focus point {index} is at the lidar (focal distance {focal_distance_m} m)")]
    ZeroFocalDistance {
        /// Index of the focus point.
        index: usize,
        /// Its distance from the lidar.
        focal_distance_m: f64,
    },
    /// A scalar parameter is outside its valid range.
    #[error("{field} = {value} is out of range: {expected}")]
    InvalidParameter {
        /// The parameter.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// An output or companion slice has the wrong length.
    #[error("{field} has length {found}, expected {expected}")]
    LengthMismatch {
        /// The slice.
        field: &'static str,
        /// Length required.
        expected: usize,
        /// Length given.
        found: usize,
    },
}

/// Why a wake fit gave no estimate: bad input, or a typed outcome of the data.
///
/// The first variants are caller errors (the scan itself is malformed). The last three,
/// [`FitError::TooFewValidPoints`], [`FitError::NoWakeDetected`] and
/// [`FitError::DidNotConverge`], are outcomes a controller must expect at run time and handle,
/// e.g. by holding its last estimate.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FitError {
    /// No measurement points at all.
    #[error("the scan is empty")]
    EmptyScan,
    /// Two companion slices differ in length.
    #[error("{field} has length {found}, expected {expected} (one per focus point)")]
    LengthMismatch {
        /// The slice.
        field: &'static str,
        /// Length required.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// A geometric input (coordinate, angle) is NaN or infinite. Measured speeds may be NaN
    /// (dropouts); positions may not.
    #[error("{field}[{index}] is not finite: {value}")]
    NonFinite {
        /// The offending input.
        field: &'static str,
        /// Index into it.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A focus point is at the lidar: the measurement equation divides by its distance.
    #[error("focus point {index} has zero focal distance")]
    ZeroFocalDistance {
        /// Index of the focus point.
        index: usize,
    },
    /// A fit setting is outside its valid range.
    #[error("fit setting {field} = {value} is out of range: {expected}")]
    InvalidConfig {
        /// The setting.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// Too few finite measurements to determine the model's parameters.
    #[error("only {valid} valid points, the fit needs at least {required}")]
    TooFewValidPoints {
        /// Finite measurements seen.
        valid: usize,
        /// Minimum for this model.
        required: usize,
    },
    /// The best fit has no deficit distinguishable from the measurement noise.
    #[error(
        "no wake detected: fitted deficit {deficit_mps} m/s is below the threshold {threshold_mps} m/s"
    )]
    NoWakeDetected {
        /// Largest fitted deficit.
        deficit_mps: f64,
        /// The detection threshold it was compared with.
        threshold_mps: f64,
    },
    /// No start of the Levenberg–Marquardt iteration met the convergence tests.
    #[error("the fit did not converge within {iterations} iterations from {starts} starts")]
    DidNotConverge {
        /// Iteration limit per start.
        iterations: usize,
        /// Starts tried.
        starts: usize,
    },
}
