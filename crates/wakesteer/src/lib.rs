//! # wakesteer
//!
//! The orchestrator: config schema, pipeline steps and reports behind the `wakesteer` CLI.

pub mod cli;
