//! Wake-superposition models (`model_strings.combination_model`).

pub mod fls;
pub mod max;
pub mod sosfs;

/// A superposition rule for velocity deficits (m/s).
pub trait Combination {
    /// Adds `deficit_mps` to the running total `total_mps`.
    fn combine(&self, total_mps: f64, deficit_mps: f64) -> f64;
}

/// The superposition models, keyed by FLORIS's model string.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum CombinationModel {
    /// `sosfs`: sum of squares of free-stream-scaled deficits.
    #[default]
    Sosfs,
    /// `fls`: freestream linear superposition.
    Fls,
    /// `max`: the largest deficit.
    Max,
}

impl CombinationModel {
    /// FLORIS's model string.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Sosfs => "sosfs",
            Self::Fls => "fls",
            Self::Max => "max",
        }
    }
}

impl Combination for CombinationModel {
    #[inline]
    fn combine(&self, total_mps: f64, deficit_mps: f64) -> f64 {
        match self {
            Self::Sosfs => sosfs::Sosfs.combine(total_mps, deficit_mps),
            Self::Fls => fls::Fls.combine(total_mps, deficit_mps),
            Self::Max => max::Max.combine(total_mps, deficit_mps),
        }
    }
}
