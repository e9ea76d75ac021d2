//! # farm-controller
//!
//! The control task of Raach et al., "Feedforward-Feedback wake redirection for wind farm
//! control": for every turbine, yaw = feedforward(atmospheric conditions) + feedback(desired −
//! estimated wake centre). It knows no physics and depends on no other project crate, so it can
//! sit behind any simulator or a SCADA link.
//!
//! - [`table`]: the feedforward lookup table (docs/yaw-table-format.md), interpolated over wind
//!   direction (wrapping at 360°/0°), speed and TI, edges held.
//! - [`pi`]: one discrete PI (Tustin or backward Euler) with back-calculation anti-windup.
//! - [`limits`]: yaw bounds and rate.
//! - [`conditions`]: low-pass and hysteresis on the measured conditions.
//! - [`config`]: the TOML configuration.
//! - [`controller`]: [`FarmController::step`], modes, per-turbine enable, dropouts, and missing
//!   measurements: a NaN wind of one turbine degrades that turbine ([`MeasurementStatus`]), not
//!   the step; an infinite or negative one is a [`MeasurementError`].
//! - [`adapt`]: the model-adaptive feedforward: an online estimate of the direction offset and
//!   the deflection gain from the lidar's wake centres, and the re-optimisation around it.
//!
//! Signs follow docs/conventions.md: FLORIS yaw (`yaw = wind direction − nacelle direction`), and
//! the feedback `yaw_fb = −K(s)·(desired − estimated)` for the plant's negative gain.
//!
//! ```
//! use farm_controller::{ControllerConfig, FarmController, Measurements, TurbineMeasurement};
//!
//! let config = ControllerConfig::from_toml_str(r#"
//!     ts_s = 1.0
//!     mode = "feedforward_feedback"
//!     turbine_names = ["T1"]
//!     [feedforward]
//!     source = "fixed"
//!     yaw_deg = [25.0]
//!     wake_centre_m = [-40.0]
//!     [feedback]
//!     kp_deg_per_m = 3.94e-4
//!     ki_deg_per_m_s = 0.0014
//!     [actuator]
//!     yaw_min_deg = -40.0
//!     yaw_max_deg = 40.0
//!     rate_deg_s = 0.5
//! "#)?;
//! let mut controller = FarmController::new(&config)?;
//! let measured = Measurements {
//!     turbines: vec![TurbineMeasurement {
//!         wind_direction_deg: 270.0,
//!         wind_speed_mps: 8.0,
//!         turbulence_intensity: 0.06,
//!         nacelle_direction_deg: 270.0,
//!         wake_centre_m: Some(-10.0),
//!     }],
//! };
//! let commands = controller.step(0.0, &measured)?;
//! // The nacelle starts turning toward 270 − 25 = 245°, at most 0.5° per 1 s step.
//! assert!((commands.turbines[0].nacelle_direction_deg - 269.5).abs() < 1e-12);
//! assert!((commands.turbines[0].yaw_deg - 0.5).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]
// Exact float comparisons in library code must say why (an `#[allow]` with its reason); tests may compare
// deterministic results exactly.
#![cfg_attr(not(test), warn(clippy::float_cmp))]

pub mod adapt;
pub mod angle;
pub mod conditions;
pub mod config;
pub mod controller;
pub mod error;
pub mod limits;
pub mod pi;
pub mod table;

pub use adapt::{
    AdaptiveConfig, AdaptiveFeedforward, DeflectionModel, EstimatorConfig, OffsetGainEstimator,
    SetpointOptimizer, WakeObservation,
};
pub use conditions::{ConditionFilterConfig, DirectionSource, SchedulingSupport};
pub use config::{
    Baseline, ControllerConfig, FeedbackConfig, FeedforwardConfig, Mode, TableSource,
};
pub use controller::{
    FarmController, FeedbackStatus, MeasurementStatus, Measurements, MissingFields,
    TurbineMeasurement, YawCommand, YawCommands,
};
pub use error::{ConfigError, MeasurementError, TableError};
pub use limits::ActuatorLimits;
pub use pi::{AntiWindup, DiscretePi, Discretisation, PiGains};
pub use table::{BranchState, Conditions, TiInterpolation, YawTable, YawTableFile};
