//! # lidar-fit
//!
//! Nacelle lidar geometry, the line-of-sight measurement model, and Gaussian wake-centre fitting.
