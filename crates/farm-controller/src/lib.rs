//! # farm-controller
//!
//! Feedforward yaw lookup plus per-turbine PI wake-position feedback.
