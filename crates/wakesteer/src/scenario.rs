//! The sweep's vocabulary and settings (`[sweep]` of a study file): its scenario families, its
//! controllers, and the parameters each family runs (docs/validation.md, "The sweep").
//!
//! A family's variants are departures from the study, one at a time; the study itself (no
//! disturbance, the plant equal to the model) is the first `crosswind` variant, the neutral
//! point of every family.

use serde::{Deserialize, Serialize};
use wake_dyn_sim::DirectionDrift;

use crate::config::YawReference;
use crate::error::{Result, StudyError, finite, non_negative, positive};

/// A scenario family of the sweep (`[sweep] scenarios`, `--scenarios`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scenario {
    /// A cross-wind entering at the inflow boundary (`cross_winds_mps`; 0 = none).
    Crosswind,
    /// The plant's wake deflection scaled (`deflection_scales`, `[plant] deflection_scale`).
    Mismatch,
    /// Every vane biased (`vane_biases_deg`, `[plant] vane_bias_deg`).
    VaneBias,
    /// The inflow direction drifting, travelling from the inflow boundary (`drifts`,
    /// `[disturbance] direction_drift`).
    DirectionDrift,
    /// The plant's wake expansion rates scaled (`expansion_scales`, `[plant]
    /// expansion_scale`): wakes that recover faster or slower than the model's.
    RecoveryMismatch,
    /// Whole lidar scans lost (`dropout_probabilities`, `[lidar] scan_dropout_probability`).
    LidarDropout,
    /// Other wind speeds and turbulence intensities (`conditions`), no disturbance.
    Conditions,
}

impl Scenario {
    /// Every family, in table order.
    pub const ALL: [Self; 7] = [
        Self::Crosswind,
        Self::Mismatch,
        Self::VaneBias,
        Self::DirectionDrift,
        Self::RecoveryMismatch,
        Self::LidarDropout,
        Self::Conditions,
    ];

    /// The name in rows, files and on the command line (serde's name of the variant).
    pub const fn key(self) -> &'static str {
        match self {
            Self::Crosswind => "crosswind",
            Self::Mismatch => "mismatch",
            Self::VaneBias => "vane_bias",
            Self::DirectionDrift => "direction_drift",
            Self::RecoveryMismatch => "recovery_mismatch",
            Self::LidarDropout => "lidar_dropout",
            Self::Conditions => "conditions",
        }
    }

    /// The family named `name`, or an error naming it and the known ones.
    pub fn from_key(name: &str) -> Result<Self> {
        from_key("scenario", name, &Self::ALL, Self::key)
    }

    /// What the family's nacelles are steered against (`[controller] yaw_reference`). The
    /// paper's ground-fixed nacelles everywhere except where the disturbance *is* the
    /// direction a turbine measures: a biased vane only reaches BL and FF if their nacelles
    /// follow their vanes, as on a turbine; and under a drift of several degrees held nacelles
    /// would lose power to misalignment that every direction-following controller "gains"
    /// back, which is not wake steering.
    pub const fn yaw_reference(self) -> YawReference {
        match self {
            Self::VaneBias | Self::DirectionDrift => YawReference::Vane,
            _ => YawReference::Ground,
        }
    }
}

/// A controller of the sweep (`[sweep] controllers`, `--controllers`): a study case, and for
/// FF+FB the frame it holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepController {
    /// The baseline every gain is paired against: yaw 0 to the measured direction.
    Bl,
    /// The fixed feedforward.
    Ff,
    /// FF plus the feedback holding wake positions in the reference frame (the paper's
    /// reading).
    FfFb,
    /// FF plus the feedback holding deflections in the flow frame.
    FfFbFlow,
    /// The scheduled feedforward.
    Ffs,
    /// FFS plus the feedback (the study's frame).
    FfsFb,
    /// The model-adaptive feedforward: the model calibrated online on the lidars' estimates
    /// and re-optimised ([`crate::adaptive`]).
    Ffa,
    /// `ffa` plus the feedback holding the adapted model's wake centres (the study's frame).
    FfaFb,
    /// The oracle reference: FF's optimiser on the plant's true model, looked up at the true
    /// inflow direction ([`crate::oracle`]).
    Oracle,
}

impl SweepController {
    /// Every controller, in table order; the first is the baseline.
    pub const ALL: [Self; 9] = [
        Self::Bl,
        Self::Ff,
        Self::FfFb,
        Self::FfFbFlow,
        Self::Ffs,
        Self::FfsFb,
        Self::Ffa,
        Self::FfaFb,
        Self::Oracle,
    ];

    /// The default set (`[sweep] controllers` left out): every controller but `ffa_fb`, which
    /// the sweep measured to add energy in no row (docs/validation.md, FFA+FB).
    pub fn defaults() -> Vec<Self> {
        Self::ALL
            .into_iter()
            .filter(|&c| c != Self::FfaFb)
            .collect()
    }

    /// The name in rows, files and on the command line (serde's name of the variant).
    pub const fn key(self) -> &'static str {
        match self {
            Self::Bl => "bl",
            Self::Ff => "ff",
            Self::FfFb => "ff_fb",
            Self::FfFbFlow => "ff_fb_flow",
            Self::Ffs => "ffs",
            Self::FfsFb => "ffs_fb",
            Self::Ffa => "ffa",
            Self::FfaFb => "ffa_fb",
            Self::Oracle => "oracle",
        }
    }

    /// The controller named `name`, or an error naming it and the known ones.
    pub fn from_key(name: &str) -> Result<Self> {
        from_key("controller", name, &Self::ALL, Self::key)
    }
}

fn from_key<T: Copy>(
    what: &'static str,
    name: &str,
    all: &[T],
    key: fn(T) -> &'static str,
) -> Result<T> {
    all.iter()
        .copied()
        .find(|&v| key(v) == name)
        .ok_or_else(|| StudyError::UnknownName {
            what,
            name: name.into(),
            expected: all.iter().map(|&v| key(v)).collect::<Vec<_>>().join(", "),
        })
}

/// One inflow condition of the `conditions` family: what differs from the study's `[flow]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConditionSpec {
    /// Mean wind speed at the reference height (m/s; omitted = the study's).
    #[serde(default)]
    pub wind_speed_mps: Option<f64>,
    /// Ambient turbulence intensity (fraction; omitted = the study's).
    #[serde(default)]
    pub turbulence_intensity: Option<f64>,
}

/// The sweep's settings (`[sweep]` of a study file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SweepSection {
    /// The families run (default all, in [`Scenario::ALL`]'s order).
    pub scenarios: Vec<Scenario>,
    /// The controllers run in every family (default [`SweepController::defaults`]: all but
    /// `ffa_fb`, which adds energy in no row and runs on request; the baseline `bl` is always
    /// run, every gain is paired against it).
    pub controllers: Vec<SweepController>,
    /// Runs per row (default 8): the study's seed, +1, …, each run once as drawn and once
    /// with its turbulence negated when `antithetic` (then an even number, at least 4).
    pub seeds: u64,
    /// Run the seeds as antithetic pairs (default true; `[turbulence] antithetic`): the
    /// standard error is then the one of the pair means.
    pub antithetic: bool,
    /// `crosswind`: cross-winds (m/s; 0 = no disturbance); default 0, ±0.25, ±0.5, ±1.
    pub cross_winds_mps: Vec<f64>,
    /// `mismatch`: plant deflection scales (default 0.7, 1.3).
    pub deflection_scales: Vec<f64>,
    /// `vane_bias`: every vane's bias (deg, > 0 = measured clockwise of the true; default
    /// −6, −3, 3, 6).
    pub vane_biases_deg: Vec<f64>,
    /// `direction_drift`: drifts of the inflow direction (default an Ornstein–Uhlenbeck
    /// process, std 4°, time scale 600 s, and a 10° ramp over 1800 s from 1000 s, when the
    /// study's cross-wind enters).
    pub drifts: Vec<DirectionDrift>,
    /// `recovery_mismatch`: plant expansion-rate scales (default 0.8, 1.2).
    pub expansion_scales: Vec<f64>,
    /// `lidar_dropout`: probabilities that a scan is lost (default 0.2, 0.5).
    pub dropout_probabilities: Vec<f64>,
    /// `conditions`: inflow conditions (default 6 and 10 m/s, and TI 0.10).
    pub conditions: Vec<ConditionSpec>,
}

impl Default for SweepSection {
    fn default() -> Self {
        Self {
            scenarios: Scenario::ALL.to_vec(),
            controllers: SweepController::defaults(),
            seeds: 8,
            antithetic: true,
            cross_winds_mps: vec![0.0, 0.25, -0.25, 0.5, -0.5, 1.0, -1.0],
            deflection_scales: vec![0.7, 1.3],
            vane_biases_deg: vec![-6.0, -3.0, 3.0, 6.0],
            drifts: vec![
                DirectionDrift::OrnsteinUhlenbeck {
                    std_deg: 4.0,
                    time_scale_s: 600.0,
                },
                DirectionDrift::Ramp {
                    start_time_s: 1000.0,
                    ramp_deg: 10.0,
                    ramp_s: 1800.0,
                },
            ],
            expansion_scales: vec![0.8, 1.2],
            dropout_probabilities: vec![0.2, 0.5],
            conditions: vec![
                ConditionSpec {
                    wind_speed_mps: Some(6.0),
                    turbulence_intensity: None,
                },
                ConditionSpec {
                    wind_speed_mps: Some(10.0),
                    turbulence_intensity: None,
                },
                ConditionSpec {
                    wind_speed_mps: None,
                    turbulence_intensity: Some(0.10),
                },
            ],
        }
    }
}

impl SweepSection {
    /// Checks the values (key paths in the errors).
    pub fn validate(&self) -> Result<()> {
        let (least, why) = if self.antithetic {
            (
                4,
                "an even number, at least 4 (two antithetic pairs for a standard error)",
            )
        } else {
            (2, "at least 2 (a mean and a standard error over seeds)")
        };
        if self.seeds < least || (self.antithetic && self.seeds % 2 == 1) {
            return Err(StudyError::InvalidValue {
                field: "sweep.seeds".into(),
                value: self.seeds as f64,
                expected: why,
            });
        }
        for (i, v) in self.cross_winds_mps.iter().enumerate() {
            finite(&format!("sweep.cross_winds_mps[{i}]"), *v)?;
        }
        for (i, v) in self.deflection_scales.iter().enumerate() {
            non_negative(&format!("sweep.deflection_scales[{i}]"), *v)?;
        }
        for (i, v) in self.vane_biases_deg.iter().enumerate() {
            vane_bias(&format!("sweep.vane_biases_deg[{i}]"), *v)?;
        }
        for (i, d) in self.drifts.iter().enumerate() {
            drift(&format!("sweep.drifts[{i}]"), d)?;
        }
        for (i, v) in self.expansion_scales.iter().enumerate() {
            positive(&format!("sweep.expansion_scales[{i}]"), *v)?;
        }
        for (i, v) in self.dropout_probabilities.iter().enumerate() {
            probability(&format!("sweep.dropout_probabilities[{i}]"), *v)?;
        }
        for (i, c) in self.conditions.iter().enumerate() {
            if let Some(v) = c.wind_speed_mps {
                positive(&format!("sweep.conditions[{i}].wind_speed_mps"), v)?;
            }
            if let Some(v) = c.turbulence_intensity {
                non_negative(&format!("sweep.conditions[{i}].turbulence_intensity"), v)?;
            }
        }
        Ok(())
    }
}

/// A vane bias (deg): finite and inside (−180, 180).
pub(crate) fn vane_bias(field: &str, value: f64) -> Result<f64> {
    finite(field, value)?;
    if value.abs() >= 180.0 {
        return Err(StudyError::InvalidValue {
            field: field.into(),
            value,
            expected: "inside (-180, 180)",
        });
    }
    Ok(value)
}

/// A probability: in [0, 1].
pub(crate) fn probability(field: &str, value: f64) -> Result<f64> {
    if !(0.0..=1.0).contains(&value) {
        return Err(StudyError::InvalidValue {
            field: field.into(),
            value,
            expected: "in [0, 1]",
        });
    }
    Ok(value)
}

/// A direction drift: its parameters under `field` (the simulator's own rules: the OU's std
/// ≥ 0 and time scale > 0, the ramp's times and size finite, its duration ≥ 0).
pub(crate) fn drift(field: &str, d: &DirectionDrift) -> Result<()> {
    match *d {
        DirectionDrift::OrnsteinUhlenbeck {
            std_deg,
            time_scale_s,
        } => {
            non_negative(&format!("{field}.std_deg"), std_deg)?;
            positive(&format!("{field}.time_scale_s"), time_scale_s)?;
        }
        DirectionDrift::Ramp {
            start_time_s,
            ramp_deg,
            ramp_s,
        } => {
            finite(&format!("{field}.start_time_s"), start_time_s)?;
            finite(&format!("{field}.ramp_deg"), ramp_deg)?;
            non_negative(&format!("{field}.ramp_s"), ramp_s)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names in rows and on the command line are serde's names of the variants, so a
    /// study file and `--scenarios` accept the same words.
    #[test]
    fn keys_are_the_serde_names() {
        for s in Scenario::ALL {
            assert_eq!(serde_json::to_value(s).unwrap(), s.key());
            assert_eq!(Scenario::from_key(s.key()).unwrap(), s);
        }
        for c in SweepController::ALL {
            assert_eq!(serde_json::to_value(c).unwrap(), c.key());
            assert_eq!(SweepController::from_key(c.key()).unwrap(), c);
        }
        let e = Scenario::from_key("gusts").unwrap_err().to_string();
        assert!(e.contains("gusts") && e.contains("vane_bias"), "{e}");
        assert_eq!(
            SweepController::from_key("ffa_fb").unwrap(),
            SweepController::FfaFb
        );
        let e = SweepController::from_key("ffa+fb").unwrap_err().to_string();
        assert!(e.contains("`ffa+fb`") && e.contains("ffa_fb"), "{e}");
    }

    #[test]
    fn defaults_validate() {
        SweepSection::default().validate().unwrap();
    }
}
