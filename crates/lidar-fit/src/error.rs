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
/// The first variants are caller errors (the scan itself is malformed). The last five,
/// [`FitError::TooFewValidPoints`], [`FitError::BeamsAcrossWind`],
/// [`FitError::TooFewLateralPositions`], [`FitError::NoWakeDetected`] and
/// [`FitError::DidNotConverge`], are outcomes a controller must expect at run time and handle,
/// e.g. by holding its last estimate. [`FitError::is_geometry`] tells the two geometric ones
/// apart: they will not go away with the next scan unless the lidar or the wind turns.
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
    /// A background deficit fraction ([`crate::Fitter::fit_los_with_background`]) is outside
    /// [0, 1).
    #[error("background_deficit[{index}] = {value} is out of range: a deficit fraction in [0, 1)")]
    BackgroundOutOfRange {
        /// Index of the focus point.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// Too few finite measurements to determine the model's parameters.
    #[error("only {valid} valid points, the fit needs at least {required}")]
    TooFewValidPoints {
        /// Finite measurements seen.
        valid: usize,
        /// Minimum for this model.
        required: usize,
    },
    /// Too few valid points have a beam that sees the wind: a line-of-sight speed is
    /// `cos(beam, wind) × u`, and where `|cos(beam, wind)|` is below `threshold` it cannot be
    /// turned into an along-wind speed `u`. The samples may be fine; the geometry is not (e.g.
    /// every beam (nearly) perpendicular to the wind). `usable = 0` when no beam sees it.
    #[error(
        "only {usable} valid points have a beam that sees the wind (|cos(beam, wind)| >= {threshold}; \
         the largest is {max_projection}) with the wind at {wind_angle_deg} deg in the lidar frame; \
         the fit needs at least {required}"
    )]
    BeamsAcrossWind {
        /// Valid points with `|cos(beam, wind)| ≥ threshold`.
        usable: usize,
        /// Minimum for this model (as for [`FitError::TooFewValidPoints`]).
        required: usize,
        /// The largest `|cos(beam, wind)|` over the valid points.
        max_projection: f64,
        /// The projection a beam needs to count as seeing the wind.
        threshold: f64,
        /// The wind angle in the lidar frame the fit was given, degrees.
        wind_angle_deg: f64,
    },
    /// The points that see the wind lie at too few distinct lateral positions across it to
    /// resolve a wake profile: the scan does not cross the wind (e.g. range gates along one
    /// beam parallel to the wind, or a purely vertical scan).
    #[error(
        "the usable points lie at only {distinct} distinct lateral positions across the wind \
         (spanning {span_m} m); the fit needs at least {required}"
    )]
    TooFewLateralPositions {
        /// Distinct lateral positions (closer than 0.1 % of `sigma_min_m` counts as one).
        distinct: usize,
        /// Minimum for this model: one more than its free parameters.
        required: usize,
        /// Lateral extent of the usable points, m.
        span_m: f64,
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

impl FitError {
    /// True for the caller errors: the scan or the settings handed to the fitter are malformed
    /// ([`FitError::EmptyScan`], [`FitError::LengthMismatch`], [`FitError::NonFinite`],
    /// [`FitError::ZeroFocalDistance`], [`FitError::InvalidConfig`],
    /// [`FitError::BackgroundOutOfRange`]). These are bugs in the
    /// caller's wiring, to be propagated, never counted as a dropout; every other variant is
    /// an outcome of the measured data.
    pub fn is_caller_error(&self) -> bool {
        matches!(
            self,
            FitError::EmptyScan
                | FitError::LengthMismatch { .. }
                | FitError::NonFinite { .. }
                | FitError::ZeroFocalDistance { .. }
                | FitError::InvalidConfig { .. }
                | FitError::BackgroundOutOfRange { .. }
        )
    }

    /// True for the outcomes caused by the scan's geometry against the wind rather than by the
    /// measured speeds: [`FitError::BeamsAcrossWind`] and [`FitError::TooFewLateralPositions`].
    pub fn is_geometry(&self) -> bool {
        matches!(
            self,
            FitError::BeamsAcrossWind { .. } | FitError::TooFewLateralPositions { .. }
        )
    }
}
