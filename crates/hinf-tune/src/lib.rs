//! # hinf-tune
//!
//! LTI models, frequency responses, H∞ norms, margins, identification and fixed-structure
//! mixed-sensitivity controller synthesis.
#![warn(missing_docs)]

pub mod error;
pub mod norm;
pub mod poly;
pub mod ss;
pub mod tf;

pub use error::{IdentError, ModelError, NormError, SynthError};
pub use norm::{HinfNorm, hinf_norm, hinf_norm_column, hinf_norm_tf};
pub use ss::StateSpace;
pub use tf::{FrequencyResponse, Tf};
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
