//! # wake-dyn-sim
//!
//! A dynamic wake simulator built on observation points.
#![warn(missing_docs)]

pub mod actuator;
pub mod chain;
pub mod error;
mod field;
pub mod inflow;
mod sim;
pub mod turbulence;

pub use actuator::{YawActuator, YawActuatorConfig};
pub use error::SimError;
pub use field::FlowSnapshot;
pub use inflow::{Domain, InflowEvent, MeanWind, MeanWindSeries};
pub use sim::{LidarConfig, LidarScan, Measurements, SimConfig, Simulation, TurbineMeasurement};
pub use turbulence::{TurbulenceConfig, TurbulenceField};
