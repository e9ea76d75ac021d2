//! The model-adaptive feedforward (issue 24, item 4), physics-free: the lidar's wake-centre
//! estimates calibrate the wake model online, and the set-points are re-optimised on it.
//!
//! - [`estimator`]: [`OffsetGainEstimator`], the online estimate of the offset between the
//!   measured and the true wind direction and of the deflection gain, shared by the farm's
//!   turbines; the wake model's prediction enters as data ([`DeflectionModel`]).
//! - [`feedforward`]: [`AdaptiveFeedforward`], every update period a re-optimisation through
//!   the caller's [`SetpointOptimizer`], with a power hysteresis and a fallback to the model's
//!   values when the estimate diverges ([`AdaptiveEvent`]).
//!
//! The geometry, the identifiability conditions and the measured forgetting-time trade-off
//! are in docs/farm-controller.md ("Model-adaptive feedforward").

pub mod error;
pub mod estimator;
pub mod feedforward;

pub use error::{AdaptiveError, EstimatorError};
pub use estimator::{
    Deflection, DeflectionModel, Estimate, EstimatorConfig, Identifiability, OffsetGainEstimator,
    TRADE_OFF_CORRELATION, WakeObservation, observed_wake_centre_m,
};
pub use feedforward::{
    AdaptiveConfig, AdaptiveEvent, AdaptiveFeedforward, AdaptiveUpdate, Divergence, EstimatesUsed,
    SetpointOptimizer,
};
