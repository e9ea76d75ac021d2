//! # wake-dyn-sim
//!
//! A dynamic wind-farm wake simulator that stands in for the paper's LES (SOWFA) in closed
//! loop: fast enough to run the 3×3 case for an hour in about a second, with the physics the
//! controller exists to handle — wakes that take time to travel, that turn and drift with the
//! wind, that meander in turbulence, and a nacelle lidar that sees all of that.
//!
//! - **Observation points** ([`chain`]; FLORIDyn's idea, Gebraad & van Wingerden 2014,
//!   Becker et al. 2022): each turbine emits one OP per step at its rotor with its state (yaw
//!   against the local flow, Ct, axial induction, TI); OPs drift with the ambient wind. The
//!   wake at a point is `floris-core`'s Gaussian deficit and deflection, evaluated with the
//!   state interpolated between the OPs either side of the point's downstream distance, about
//!   the chain's centreline; `sosfs` superposition and Crespo–Hernández added TI with FLORIS's
//!   rules. In steady laminar inflow this is FLORIS exactly (tests: < 1e-13). With FLORIS's
//!   Gauss-Curl Hybrid terms on ([`SimConfig::gch`]), the OPs' vortices (`floris-core`'s
//!   `wake::gch`) give each rotor its wake-added yaw and yaw-added mixing, which its new OPs
//!   carry.
//! - **Inflow** ([`inflow`]): mean speed/direction series (constant, step, ramp, CSV), and
//!   events and a direction drift ([`DirectionDrift`]: Ornstein–Uhlenbeck or ramp) that
//!   travel from the inflow boundary (the paper's 1 m/s cross-wind is an event).
//! - **Turbulence** ([`turbulence`]): a seeded frozen periodic 2D von Kármán field of u', v'
//!   advected with the mean wind; its v' makes the wakes meander.
//! - **Turbines**: rate-limited yaw drives turning toward nacelle headings ([`actuator`]: a
//!   controller's headings, or yaws held against the mean direction); power and thrust from the
//!   tables through `floris-core`'s operation model on FLORIS's rotor grid.
//! - **Sensors**: per-turbine power, yaw, rotor speed, vane readings (with a bias if set), the
//!   true inflow direction and wake centre, and a `lidar-fit` nacelle lidar per turbine
//!   (scan pattern, rate, noise, dropouts of points and of whole scans).
//! - **A plant unlike the model**: its wakes' deflection and expansion scaled
//!   ([`SimConfig::deflection_scale`], [`SimConfig::expansion_scale`]); the antithetic
//!   turbulence of a seed ([`SimConfig::antithetic_turbulence`]).
//!
//! Frames and signs follow `docs/conventions.md` (FLORIS's yaw sign). Given a seed, every run
//! is bit-reproducible. See `docs/wake-dyn-sim.md` for the model and its validation.
//!
//! ```
//! use floris_core::{Farm, FlowConditions, library};
//! use wake_dyn_sim::{InflowEvent, SimConfig, Simulation};
//!
//! let turbine = library::turbine("nrel_5MW")?;
//! let farm = Farm::new(vec![0.0, 882.0], vec![0.0, 0.0], turbine)?;
//! let mut config = SimConfig::new(farm, &FlowConditions::default())?;
//! config.events = vec![InflowEvent::cross_wind(300.0, 1.0)];
//! let mut sim = Simulation::new(config, 42)?;
//! for _ in 0..200 {
//!     sim.step(1.0, &[20.0, 0.0])?;
//! }
//! let m = sim.measurements();
//! // After 200 s the upstream turbine's wake has reached the second one (882 m at 8 m/s).
//! assert!(m.turbines[1].power_w < m.turbines[0].power_w);
//! // Yawing 20° at 0.3 °/s takes about 67 s: the upstream turbine is there.
//! assert!((m.turbines[0].yaw_deg - 20.0).abs() < 1e-9);
//! # Ok::<(), wake_dyn_sim::SimError>(())
//! ```
#![warn(missing_docs)]
// Exact float comparisons in library code must say why (an `#[allow]` with its reason); tests may compare
// deterministic results exactly.
#![cfg_attr(not(test), warn(clippy::float_cmp))]

pub mod actuator;
pub mod chain;
mod config;
pub mod diagnostics;
mod drift;
pub mod error;
mod faults;
mod field;
pub mod inflow;
mod lidar_bank;
pub mod meander;
mod measurements;
mod rotor;
mod sim;
pub mod turbulence;

pub use actuator::{YawActuator, YawActuatorConfig};
pub use config::{LidarConfig, STEERED_SCAN_HALF_WIDTH_D, STEERED_SCAN_POINTS, SimConfig};
pub use drift::DirectionDrift;
pub use error::SimError;
pub use field::FlowSnapshot;
pub use inflow::{Domain, InflowEvent, MeanWind, MeanWindSeries};
pub use meander::MeanderProfile;
pub use measurements::{LidarScan, Measurements, TurbineMeasurement};
pub use sim::Simulation;
pub use turbulence::{Meander, TurbulenceConfig, TurbulenceField};
