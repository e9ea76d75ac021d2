//! # rosco-link
//!
//! farm-controller behind ROSCO's ZeroMQ wind-farm-control interface (ROSCO 2.10,
//! `ZMQ_Mode = 1`): every turbine's DISCON sends its measurements every `ZMQ_UpdatePeriod`
//! and applies the reply's `ZMQ_YawOffset` as the misalignment its yaw controller
//! (`Y_ControlMode = 1`) holds. docs/rosco.md says how to point an OpenFAST or FAST.Farm case
//! at it (`wakesteer serve`); docs/conventions.md gives the signs.
//!
//! - [`wire`]: the 17-value request and 8-value reply, parsed without panicking on any bytes.
//! - [`convention`]: `NacHeading + NacVane` → wind direction, farm-controller's yaw →
//!   `ZMQ_YawOffset`.
//! - [`estimate`]: wake-centre estimates from the second socket.
//! - [`scan`]: raw lidar scans from the third, and lidar-fit's estimator run on them (the
//!   study's), so a farm's lidars drive the feedback through the same code the study tests.
//! - [`link`]: the I/O-free server (ID mapping, one-step lag, stale estimates, safe replies).
//! - [`clock`]: which request, estimate and scan times the link believes.
//! - [`serve`]: the ZeroMQ loop (REP + PULL).
//! - [`client`]: one exchange as ROSCO's `zmq_client.c` makes it (tests, demos).
#![warn(missing_docs)]
// Exact float comparisons in library code must say why (an `#[allow]` with its reason); tests may compare
// deterministic results exactly.
#![cfg_attr(not(test), warn(clippy::float_cmp))]

pub mod client;
pub mod clock;
pub mod convention;
pub mod estimate;
pub mod link;
pub mod scan;
pub mod serve;
pub mod wire;

pub use clock::{MAX_STEP_PERIODS, TimeRefusal};
pub use convention::HeadingConvention;
pub use estimate::Estimate;
pub use link::{Exchange, Link, LinkConfig, LinkError};
pub use scan::{ScanMessage, ScanOutcome};
pub use serve::{Event, ServeError, ServeOptions, Server, StopReason};
pub use wire::{CLIENT_BUFFER_BYTES, Reply, ReplyBytes, Request, WireError};
