//! # floris-core
//!
//! A steady Gaussian wake model that reproduces FLORIS v4.7's Gaussian configuration
//! (`gauss` velocity, `gauss` deflection, `crespo_hernandez` turbulence, `sosfs` superposition,
//! `turbine_grid` solver, `cosine-loss` turbines), classic or with the Gauss-Curl Hybrid terms
//! ([`wake::gch`], [`FarmModel::gch`]), to 1e-6, plus flow sampling and wake centres.
//!
//! - [`turbine`]: FLORIS v4 turbine files and the cosine-loss operation model;
//!   [`library`]: the built-in turbines by `turbine_type` name.
//! - [`flow`]: the inflow condition; [`farm`]: layout and turbines; [`grid`]: FLORIS's n×n
//!   rotor points.
//! - [`wake`]: the single-wake scalar functions, one submodule per model kind — the physics,
//!   shared with the dynamic simulator.
//! - [`solver`]: [`FarmEvaluator`], which separates conditions (set once) from yaw set-points
//!   (evaluated allocation-free, optionally restarting from the saved state of the unchanged
//!   upstream turbines), the one-shot [`evaluate`], and parallel [`evaluate_many`].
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
