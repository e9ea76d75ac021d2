//! # wake-dyn-sim
//!
//! A dynamic wake simulator built on observation points.
