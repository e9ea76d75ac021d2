//! Helpers shared by the integration tests and examples.

pub mod optimizer;
pub mod synthetic;
