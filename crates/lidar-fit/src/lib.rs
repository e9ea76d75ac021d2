//! # lidar-fit
//!
//! Nacelle lidar geometry, the line-of-sight measurement model, and Gaussian wake-centre fitting
//! (Raach et al., "Feedforward-Feedback wake redirection for wind farm control", section
//! "Wake position estimation", Eqs. 1–10). This crate depends on no other wakesteer crate, so
//! it can be used on real lidar data as well as inside the simulator. The long form of these
//! docs, with the paper's ambiguities and the measured figures, is `docs/lidar-fit.md`.
//!
//! - [`Lidar`]: a lidar on the nacelle with its [`ScanPattern`] and [`ProbeVolume`] (point,
//!   pulsed range weighting, continuous-wave Lorentzian); [`Lidar::measure`] evaluates the
//!   measurement equation (paper Eq. 8) `v_los = (x u + y v + z w)/f` on a wind field closure.
//!   [`NoiseModel`] adds noise and dropouts for simulation.
//! - [`Fitter`]: fits `u(y') = U∞ − Σ_j A_j exp(−(y' − μ_j)²/(2σ_j²))`, `v = w = 0`, N = 1 or 2,
//!   in the wind frame, to the LOS speeds through the measurement equation (Eq. 10), with
//!   bounds, robust [`Loss`]es, multi-start and warm start, and reports a [`WakeFit`]: the
//!   components, the wake centre (Eq. 3 without its 1/N factor, or per [`CentreRule`]),
//!   residual RMS, R² and standard errors — or a typed [`FitError`] outcome.
//! - [`estimate`]: the wake-centre estimator of one lidar over a sequence of scans
//!   ([`CentreEstimator`]): each scan fitted against the measured flow direction, the wake told
//!   from turbulence, carried into the set-point's [`Frame`], picked by the [`CentreRule`] and
//!   averaged. It takes focus points, line-of-sight speeds, the nacelle's and the flow's
//!   directions ([`Scan`]), so a real lidar's data and the simulator's go through the same
//!   code.
//! - [`profile`]: the scan file of one scan (CSV, a profile or focus points with LOS speeds)
//!   that `wakesteer lidar-fit` fits ([`ScanFile`]).
//!
//! Frames follow docs/conventions.md: ground (x east, y north, z up); lidar (x along the rotor
//! axis downwind, y left, z up); the fit's wind frame relative to the lidar (x' downwind, y'
//! left). The wind angle the fitter takes is `−yaw` ([`wind_angle_in_lidar_frame_deg`]).
//!
//! Resolved ambiguities of the paper: Eq. 1's `(2.p3).^2` is read as `2σ²` (it reproduces the
//! paper's plotted fit); Eq. 3's 1/N factor is dropped (it would halve every centre); the
//! pattern is written as deficits below U∞ (the printed `u = Σ Λ_j` cannot describe a wake).
//!
//! ```
//! use lidar_fit::{FitConfig, Fitter, Lidar, ScanPattern, wind_angle_in_lidar_frame_deg};
//! use nalgebra::{Point3, Vector3};
//!
//! // DTU 10 MW (D = 178.3 m): 41 points across ±1.5 D at 3 D downstream.
//! let pattern = ScanPattern::default_for_rotor(178.3)?;
//! // Wind from 270°, nacelle at 262°: yaw +8°, the lidar looks 8° left of the wind.
//! let lidar = Lidar::new(Point3::new(0.0, 0.0, 119.0), 262.0, &pattern)?;
//! let wake = |y: f64| 8.0 - 3.0 * (-0.5 * ((y + 40.0) / 50.0f64).powi(2)).exp();
//! let mut vlos = vec![0.0; lidar.len()];
//! lidar.measure(|p| Vector3::new(wake(p.y), 0.0, 0.0), &mut vlos)?;
//!
//! let mut fitter = Fitter::new(FitConfig { gaussians: 1, ..FitConfig::for_rotor(178.3) })?;
//! let angle_deg = wind_angle_in_lidar_frame_deg(270.0, 262.0);
//! let fit = fitter.fit_los(lidar.focus_points_lidar_m(), &vlos, angle_deg)?;
//! // The wake centre in the wind frame relative to the lidar: y' = −40 m.
//! assert!((fit.wake_centre_m + 40.0).abs() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]
// Exact float comparisons in library code must say why (an `#[allow]` with its reason); tests may compare
// deterministic results exactly.
#![cfg_attr(not(test), warn(clippy::float_cmp))]

mod centre;
mod error;
pub mod estimate;
mod fit;
mod lidar;
mod noise;
mod pattern;
mod probe;
pub mod profile;
mod wake_model;

/// The nalgebra this crate's API uses (`Point3`, `Vector3`), re-exported so callers match it.
pub use nalgebra;

pub use centre::CentreRule;
pub use error::{FitError, LidarError};
pub use estimate::{CentreEstimator, EstimatorConfig, Frame, Reference, Scan};
pub use fit::{FitConfig, Fitter, FreeStream, Loss, StdErrors, Superposition, WakeFit};
pub use lidar::{
    DEFAULT_QUADRATURE_NODES, Lidar, lidar_to_ground_rotation, wind_angle_in_lidar_frame_deg,
};
pub use noise::{CnrModel, NoiseModel};
pub use pattern::{SCAN_DISTANCE_D, ScanPattern};
pub use probe::ProbeVolume;
pub use profile::{ScanFile, ScanFileError};
pub use wake_model::{Gaussian, MAX_GAUSSIANS, WakeProfile};
