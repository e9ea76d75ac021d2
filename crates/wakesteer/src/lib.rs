//! # wakesteer
//!
//! The orchestrator of the feedforward–feedback wake-steering study of Raach et al.: it wires
//! floris-core (feedforward yaw and tables), wake-dyn-sim (the dynamic farm), lidar-fit (wake
//! centres from the nacelle lidars), hinf-tune (plant identification and H∞ PI tuning) and
//! farm-controller (the control step) into the tasks behind `cargo xtask design`,
//! `cargo xtask sim-3x3` and `cargo xtask sweep`. It is a library without a command line, a
//! progress bar or a socket: the `wakesteer` CLI (crate `wakesteer-cli`) renders its
//! [`study::Progress`] callbacks, and `wakesteer serve`'s ZeroMQ server is rosco-link's.
//!
//! - [`config`]: the study file (`configs/3x3.toml`, a superset of floris-core's case file)
//!   and the design file (`configs/design.toml`).
//! - [`feedforward`]: the brute-force optimum and the yaw table.
//! - [`estimator`]: the simulator's lidar scans → wake centres, through lidar-fit's estimator
//!   (`lidar_fit::estimate`), and that estimator's settings from `[lidar]`.
//! - [`controller`]: the control cases ([`controller::Case`]) and the one builder of their
//!   farm-controller configuration, shared by the study, the sweep and `wakesteer serve`;
//!   [`oracle`]: the oracle reference's table on the plant's true model; [`adaptive`]: the
//!   model-adaptive feedforward on floris-core.
//! - [`closed_loop`]: one run of one case; [`figures`]: its tracking in both frames, yaw
//!   travel and time at the yaw bounds; [`faults`]: injected faults and the
//!   loop's sensor supervision; [`soak`]: the closed-loop fault soak.
//! - [`study`]: the whole study, energies and the summary; [`design`]: identification and
//!   synthesis; [`gains`]: the gains file's schema and its one reader; [`sweep`]: when FF and
//!   FB pay, in the scenario families of [`scenario`]; [`tasks`]: the tasks with their files
//!   and reports; [`report`]: CSV/PNG;
//!   [`limits`]: the study's counts, checked before anything is allocated.
//!
//! ```
//! use wakesteer::config::StudyConfig;
//!
//! let study = StudyConfig::from_toml_str(r#"
//!     seed = 7
//!     [farm]
//!     grid = { rows = 1, columns = 2, spacing_x_d = 5.0, spacing_y_d = 5.0 }
//!     [simulation]
//!     end_time_s = 900.0
//! "#, std::path::Path::new("."))?;
//! assert_eq!(study.case.farm.len(), 2);
//! assert_eq!(study.disturbance.start_time_s, 1000.0); // the paper's default
//!
//! // Unknown keys are errors with their key path.
//! let err = StudyConfig::from_toml_str("[lidar]\nscan_perod_s = 1.0", std::path::Path::new("."))
//!     .unwrap_err();
//! assert!(err.to_string().contains("lidar"));
//! # Ok::<(), wakesteer::StudyError>(())
//! ```
#![warn(missing_docs)]
// Exact float comparisons in library code must say why (an `#[allow]` with its reason); tests may compare
// deterministic results exactly.
#![cfg_attr(not(test), warn(clippy::float_cmp))]

pub mod adaptive;
pub mod closed_loop;
pub mod config;
pub mod controller;
pub mod design;
pub mod error;
pub mod estimator;
pub mod faults;
pub mod feedforward;
pub mod figures;
pub mod gains;
pub mod limits;
pub mod oracle;
pub mod report;
pub mod scenario;
pub mod soak;
pub mod study;
pub mod sweep;
pub mod tasks;

pub use error::{Result, StudyError};
