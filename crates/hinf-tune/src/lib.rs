//! # hinf-tune
//!
//! LTI models, frequency responses, H∞ norms, margins, identification and fixed-structure
//! mixed-sensitivity controller synthesis — MATLAB's `hinfstruct` for SISO loops, in Rust.
//! In wakesteer it tunes each turbine's wake-position PI (paper Eqs. 11–16); it depends on no
//! other project crate.
//!
//! - [`Tf`]: num/den·e^{−s·delay_s} (descending powers), Padé, series, sensitivities, poles,
//!   zeros, step responses; [`StateSpace`] realisations; [`Frd`] / [`BodeData`] frequency data.
//! - [`files`]: the transfer-function and weights TOML files ([`Tf::from_toml_file`],
//!   [`Weights::from_toml_file`]); [`Frd::from_csv`] reads frequency-response data.
//! - [`hinf_norm`]: Bruinsma–Steinbuch Hamiltonian iteration (balanced, faer eigenvalues);
//!   [`norm::grid_peak`] for FRD and delay systems.
//! - [`margins()`], [`stable_by_poles`], [`stable_by_nyquist`].
//! - [`fit_rational`] (Sanathanan–Koerner + Levenberg–Marquardt on the published points),
//!   [`fit_step`] (FOPDT / SOPDT / equal lags with delay).
//! - [`Problem::synthesize`]: min κ = ‖[W_S S; W_T T; W_U U]‖∞ over a structure linear in its
//!   parameters (PI, PID, any), convex–concave SOCP iterations solved by clarabel;
//!   [`Problem::new_multi`]: one controller for a set of plants (κ the largest over them,
//!   every loop stable; κ and margins per plant in [`Design`]).
//! - [`plot`] (feature `plot`, on by default): Bode plots (PNG/SVG) of any curves, and [`plot::mixed_sensitivity`]: |S|, |T|, |U|
//!   with the inverse weights, like the paper's figures.
//!
//! **Features.** `plot` (plotters, with TrueType fonts through the freetype/fontconfig C
//! libraries) and `parallel` (rayon, for [`Problem::landscape`]) are on by default;
//! `hinf-tune = { default-features = false }` builds with no C dependency.
//!
//! **Loop sign.** The loop is always closed as negative feedback, 1 + L. [`ControlLaw`] says
//! how the controller output enters: `Direct` (u = K e, L = G K) or `Reversed` (u = −K e,
//! L = −G K). The wake-position plant has G(0) < 0, so wakesteer designs with `Reversed`
//! (docs/conventions.md: `yaw_fb = −K e`).
//!
//! ```
//! use hinf_tune::{ControlLaw, Criterion, Options, Plant, Problem, Structure, Tf, Weights};
//!
//! // A negative-gain lag with delay, like the yaw → wake-position plant.
//! let g = Tf::new(&[-1.4], &[30.0, 1.0], 5.0)?;
//! let weights = Weights {
//!     ws: Some(Tf::rational(&[0.5, 0.02], &[1.0, 2e-9])?), // |S| small at low frequency
//!     wu: Some(Tf::rational(&[2.0, 0.2], &[1.0, 1.0])?),   // limits controller action
//!     ..Weights::default()
//! };
//! let grid = Problem::grid(1e-4, 10.0, 200);
//! let p = Problem::new(Plant::Tf(g), ControlLaw::Reversed, weights, Structure::pi(),
//!                      Criterion::Stacked, grid)?;
//! let d = p.synthesize(&Options::default())?;
//! assert!(p.is_stable(&d.params)?);
//! assert!(d.kappa.is_finite() && d.margins.phase_margin_deg > 0.0);
//! println!("Kp = {:.4}, Ki = {:.4}, κ = {:.4}", d.params[0], d.params[1], d.kappa);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]
// Exact float comparisons in library code must say why (an `#[allow]` with its reason); tests may compare
// deterministic results exactly.
#![cfg_attr(not(test), warn(clippy::float_cmp))]

mod balance;
pub mod error;
pub mod norm;
pub mod poly;
pub mod ss;
pub mod tf;

pub use error::{IdentError, ModelError, NormError, PlotError, SynthError};
pub use norm::{HinfNorm, hinf_norm, hinf_norm_column, hinf_norm_tf};
pub use ss::StateSpace;
pub use tf::{FrequencyResponse, Tf};
pub mod files;
pub mod fit;
pub mod frd;
mod lm;
pub use fit::{RationalFit, fit_rational};
pub use frd::{BodeData, Frd};
pub mod margins;
pub use margins::{Margins, margins, stable_by_nyquist, stable_by_nyquist_tf, stable_by_poles};
pub mod synth;
pub use synth::{ControlLaw, Criterion, Design, Options, Plant, Problem, Structure, Weights};
pub mod ident;
pub use ident::{StepFit, StepModel, fit_step};
#[cfg(feature = "plot")]
pub mod plot;
#[cfg(feature = "plot")]
pub use plot::{Curve, FrequencyUnit, Panel};

/// The complex number type of every frequency response (faer's), so callers need not depend
/// on faer themselves.
pub use faer::c64;
