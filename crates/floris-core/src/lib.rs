//! # floris-core
//!
//! The steady wake model of FLORIS v4.7: every one of its wake models, each on the solver
//! FLORIS runs it on, to 1e-6 of FLORIS (classic Gauss and GCH to ~1e-13 in turbine power; the
//! reference tests under `tests/`), with yaw optimisation, yaw tables and the case inputs built
//! on it. What is not implemented (two operation models, wind veer outside the empirical Gauss
//! family, …) is an error naming the option (docs/case-format.md).
//!
//! - [`wake`]: the single-wake physics, one submodule per model kind and one module per model —
//!   velocity deficits `gauss`, `jensen`, `turboparkgauss`, `empirical_gauss`, `cc`,
//!   `turbopark`, `none`; deflections `gauss`, `jimenez`, `empirical_gauss`, `none`; added
//!   turbulence `crespo_hernandez`, `wake_induced_mixing`, `none`; combinations `sosfs`, `fls`,
//!   `max`; and the Gauss-Curl Hybrid terms ([`wake::gch`], [`FarmModel::gch`]). The dynamic
//!   simulator (`wake-dyn-sim`) calls the same functions.
//! - [`solver`]: [`FarmEvaluator`] on the solver FLORIS runs the model on (`sequential`,
//!   `empirical_gauss`, `cc`, `turbopark`): conditions set once, set-points (yaw, and power
//!   set-points and active wake control for the operation models that take them) evaluated
//!   allocation-free, optionally restarting from the saved state of the unchanged upstream
//!   turbines or re-solving only the turbines a changed yaw reaches; flow sampling at points, on planes and wake centres as FLORIS's flow-field
//!   solvers give them; the one-shot [`evaluate`] and parallel [`evaluate_many`].
//! - [`turbine`]: FLORIS v4 turbine files (power/thrust tables, multi-dimensional tables,
//!   floating tilt) and the operation models (`cosine-loss`, `simple`, `simple-derating`,
//!   `mixed`, `awc`, `peak-shaving`); [`library`]: the built-in turbines by `turbine_type` name.
//! - [`flow`]: the inflow condition and heterogeneous inflow maps; [`farm`]: layout and turbine
//!   types; [`grid`]: FLORIS's rotor points (`turbine_grid`, `turbine_cubature_grid`).
//! - [`optimize`]: yaw optimisation (brute force with tied rows, Serial-Refine); [`table`]: yaw
//!   tables over direction, speed and TI in the file format `farm-controller` reads.
//! - [`input`]: a case from the wakesteer TOML format or a FLORIS v4 input YAML file;
//!   [`count`]: sizes derived from input, checked before allocation; [`error`]: the one error
//!   type, naming the field and the value.
//!
//! Frames, signs and units follow `docs/conventions.md` (FLORIS's yaw sign; SI; degrees only
//! at the boundary).
//!
//! ```
//! use floris_core::{Farm, FarmEvaluator, FarmModel, FarmResult, FlowConditions, library};
//!
//! let turbine = library::turbine("nrel_5MW")?;
//! let farm = Farm::new(vec![0.0, 630.0], vec![0.0, 0.0], turbine)?;
//! let mut ev = FarmEvaluator::new(&farm, &FarmModel::default())?;
//! ev.set_conditions(&FlowConditions { wind_speed_mps: 8.0, ..Default::default() })?;
//! let mut result = FarmResult::default();
//! ev.evaluate(&[20.0, 0.0], &mut result)?;
//! // The downstream turbine is waked, so it makes less power than the front one.
//! assert!(result.turbines[1].power_w < result.turbines[0].power_w);
//! # Ok::<(), floris_core::FlorisError>(())
//! ```
#![warn(missing_docs)]
// Exact float comparisons in library code must say why (an `#[allow]` with its reason); tests may compare
// deterministic results exactly.
#![cfg_attr(not(test), warn(clippy::float_cmp))]

pub mod count;
pub mod error;
pub mod farm;
pub mod flow;
pub mod grid;
pub mod input;
pub mod library;
pub mod optimize;
pub mod solver;
pub mod table;
pub mod turbine;
pub mod wake;

pub use error::{FlorisError, Result};
pub use farm::Farm;
pub use flow::FlowConditions;
pub use solver::{
    FarmEvaluator, FarmModel, FarmResult, FlowPlane, HorizontalPlane, PlaneBounds, PlaneNormal,
    PointQuantity, TurbineResult, evaluate, evaluate_many, farm_power_many,
};
pub use turbine::Turbine;
pub use wake::{WakeModel, WakeSource};
