//! The adaptive feedforward's run-time errors, each naming the field and the value. (Its
//! configuration errors are the crate's [`crate::ConfigError`].)

/// Why an estimator update was rejected (the estimator's state is left unchanged).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EstimatorError {
    /// The number of observations differs from the estimator's number of turbines.
    #[error("estimator update has {found} observations, the estimator has {expected} turbines")]
    TurbineCount {
        /// The estimator's number of turbines.
        expected: usize,
        /// The number given.
        found: usize,
    },
    /// Time is not finite or does not advance.
    #[error("estimator time_s = {time_s} does not advance past the previous update's {previous_s}")]
    Time {
        /// The time given.
        time_s: f64,
        /// The previous update's time (NaN before the first).
        previous_s: f64,
    },
    /// An observation's field is wrong.
    #[error("turbine {turbine}: observation `{field}` = {value} is invalid ({reason})")]
    InvalidObservation {
        /// Turbine index (position in the observations).
        turbine: usize,
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
        /// What is allowed.
        reason: &'static str,
    },
    /// The caller's deflection model returned a non-finite value.
    #[error("turbine {turbine}: the deflection model's `{field}` = {value} is not finite")]
    InvalidModel {
        /// Turbine index.
        turbine: usize,
        /// `deflection_m` or `slope_m_per_deg`.
        field: &'static str,
        /// The value.
        value: f64,
    },
}

/// Why an adaptive-feedforward update failed. The set-points in use are kept (never a NaN
/// yaw); the next update is tried one update period later.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AdaptiveError<E> {
    /// The re-optimiser failed.
    #[error("set-point re-optimisation failed: {0}")]
    Optimiser(E),
    /// The re-optimiser returned a non-finite yaw.
    #[error("set-point re-optimisation returned yaw_deg[{turbine}] = {value}")]
    NonFiniteYaw {
        /// Turbine index.
        turbine: usize,
        /// The value.
        value: f64,
    },
    /// The re-optimiser returned a farm power that is not finite and ≥ 0.
    #[error("set-point re-optimisation returned `{field}` = {value} (must be finite and >= 0)")]
    InvalidPower {
        /// `optimised_power_w` or `held_power_w`.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// The measured direction given is not finite.
    #[error("adaptive feedforward: measured_direction_deg = {0} is not finite")]
    Direction(f64),
    /// Time is not finite or does not advance.
    #[error(
        "adaptive feedforward time_s = {time_s} does not advance past the previous update's {previous_s}"
    )]
    Time {
        /// The time given.
        time_s: f64,
        /// The previous call's time (NaN before the first).
        previous_s: f64,
    },
}
