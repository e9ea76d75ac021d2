//! # lidar-fit
//!
//! Nacelle lidar geometry, the line-of-sight measurement model, and Gaussian wake-centre fitting
//! (Raach et al., "Feedforward-Feedback wake redirection for wind farm control", section
//! "Wake position estimation", Eqs. 1–10). This crate depends on no other wakesteer crate, so
//! it can be used on real lidar data as well as inside the simulator.
//!
//! - [`Lidar`]: a lidar on the nacelle, its [`ScanPattern`] and [`ProbeVolume`], and the
//!   measurement equation `v_los = (x u + y v + z w)/f` ([`Lidar::measure`]).
//! - [`NoiseModel`]: noise and dropouts for simulated scans.
//!
//! ```
//! use lidar_fit::{Lidar, ScanPattern};
//! use nalgebra::{Point3, Vector3};
//!
//! // DTU 10 MW: D = 178.3 m; 41 points across ±1.5 D at 3 D downstream.
//! let pattern = ScanPattern::default_for_rotor(178.3)?;
//! let lidar = Lidar::new(Point3::new(0.0, 0.0, 119.0), 270.0, &pattern)?;
//! let mut vlos = vec![0.0; lidar.len()];
//! lidar.measure(|_p| Vector3::new(8.0, 0.0, 0.0), &mut vlos)?;
//! // The central beam looks straight downwind and sees the full 8 m/s.
//! assert!((vlos[20] - 8.0).abs() < 1e-12);
//! # Ok::<(), lidar_fit::LidarError>(())
//! ```
#![warn(missing_docs)]

mod error;
mod fit;
mod lidar;
mod noise;
mod pattern;
mod probe;
mod wake_model;

pub use error::{FitError, LidarError};
pub use fit::{CentreRule, FitConfig, Fitter, FreeStream, Loss, StdErrors, WakeFit};
pub use lidar::{
    DEFAULT_QUADRATURE_NODES, Lidar, lidar_to_ground_rotation, wind_angle_in_lidar_frame_deg,
};
pub use noise::{CnrModel, NoiseModel};
pub use pattern::ScanPattern;
pub use probe::ProbeVolume;
pub use wake_model::{Gaussian, MAX_GAUSSIANS, WakeProfile};
