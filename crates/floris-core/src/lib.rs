//! # floris-core
//!
//! A steady Gaussian wake model that reproduces FLORIS v4's classic `gauss` configuration
//! numerically, plus flow sampling, yaw optimisation and lookup-table generation.
