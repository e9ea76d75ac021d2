//! # wake-dyn-sim
//!
//! A dynamic wake simulator built on observation points.
#![warn(missing_docs)]

pub mod actuator;
pub mod error;
pub mod inflow;
pub mod turbulence;

pub use error::SimError;
