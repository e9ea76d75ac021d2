//! # hinf-tune
//!
//! LTI models, frequency responses, H∞ norms, margins, identification and fixed-structure
//! mixed-sensitivity controller synthesis.
