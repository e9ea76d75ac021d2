//! The controllers: one [`Case`] per control law, used by the study, the sweep and
//! `wakesteer serve`, and the one builder of its farm-controller configuration
//! ([`controller_config`], [`farm_controller()`]).
//!
//! A case is a variant of [`Case`] and an arm of [`Case::spec`] (its names, where its
//! feedforward yaw comes from, whether it has the wake-position feedback); a new source of
//! feedforward yaw is a variant of [`FeedforwardSource`] and an arm of the builder's match on
//! it. What differs between the simulator and a ROSCO farm ([`Host`]) is what a turbine that
//! is not steered does and what the fixed feedforward's yaw is measured from; everything else
//! (sample time, bounds, rate, the direction filter, the feedback's timeouts) is the study's,
//! the same in both.

use farm_controller::{
    ActuatorLimits, Baseline, ConditionFilterConfig, ControllerConfig, FarmController,
    FeedbackConfig, FeedforwardConfig, Mode, PiGains, YawTable,
};

use crate::config::{StudyConfig, YawReference};
use crate::error::{Result, StudyError};

/// The control cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Case {
    /// Baseline: no wake steering.
    Bl,
    /// The fixed feedforward yaw (the paper's FF).
    Ff,
    /// Fixed feedforward plus the wake-position feedback (the paper's FF+FB).
    FfFb,
    /// Feedforward scheduled from the yaw table on the measured wind direction.
    Ffs,
    /// Scheduled feedforward plus feedback.
    FfsFb,
    /// The model-adaptive feedforward (issue 24 item 4, [`crate::adaptive`]): the lidars'
    /// estimates calibrate the model's direction offset and deflection gain online, and the
    /// set-points are re-optimised on it every `[feedforward.adaptive] update_period_s`.
    Ffa,
    /// The model-adaptive feedforward plus the wake-position feedback (issue 24 item 4's
    /// `ffa_fb`): the PI holds the adapted model's wake centres of the adapted yaws
    /// ([`crate::adaptive::AdaptiveLoop::setpoint_in_m`], in the study's `[lidar] frame`),
    /// and the estimator is fed the yaw the nacelles really have (feedforward + correction).
    FfaFb,
    /// The oracle reference (issue 24 item 1, [`crate::oracle`]): FF's optimiser on the
    /// plant's true parameters, tabulated over direction and looked up at the true inflow
    /// direction at every update. Simulator only.
    Oracle,
}

/// Where a case's feedforward yaw comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedforwardSource {
    /// None: the turbines are not steered ([`Host`] says what they do instead).
    None,
    /// The fixed optimum: one yaw and one wake-centre set-point per turbine
    /// ([`Inputs::fixed`]).
    Fixed,
    /// The yaw table ([`Inputs::table`]), scheduled on the front row's filtered measured
    /// direction.
    Table,
    /// The model-adaptive feedforward: a fixed feedforward the closed loop replaces at every
    /// re-optimisation ([`farm_controller::FarmController::set_fixed_feedforward`]), its yaws
    /// against each turbine's filtered measured direction.
    Adaptive,
    /// The oracle's table ([`Inputs::oracle_table`]), scheduled on the true inflow direction
    /// the loop hands in as the measured one: no filter, no hysteresis, at a branch switch the
    /// nearer node's set-points ([`crate::oracle`]).
    Oracle,
}

/// What a case is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CaseSpec {
    /// The key in JSON, CSV and on the command line (`bl`, `ff`, `ff_fb`, `ffs`, `ffs_fb`,
    /// `ffa`, `ffa_fb`, `oracle`).
    pub key: &'static str,
    /// The paper's label (`BL`, `FF`, `FF+FB`, …).
    pub label: &'static str,
    /// Where its feedforward yaw comes from.
    pub feedforward: FeedforwardSource,
    /// Whether it adds the wake-position feedback to the feedforward.
    pub feedback: bool,
}

impl Case {
    /// All cases, in table order.
    pub const ALL: [Case; 8] = [
        Case::Bl,
        Case::Ff,
        Case::FfFb,
        Case::Ffs,
        Case::FfsFb,
        Case::Ffa,
        Case::FfaFb,
        Case::Oracle,
    ];

    /// What the case is: its names and its control law.
    pub const fn spec(self) -> CaseSpec {
        use FeedforwardSource as Ff;
        let (key, label, feedforward, feedback) = match self {
            Case::Bl => ("bl", "BL", Ff::None, false),
            Case::Ff => ("ff", "FF", Ff::Fixed, false),
            Case::FfFb => ("ff_fb", "FF+FB", Ff::Fixed, true),
            Case::Ffs => ("ffs", "FFS", Ff::Table, false),
            Case::FfsFb => ("ffs_fb", "FFS+FB", Ff::Table, true),
            Case::Ffa => ("ffa", "FFA", Ff::Adaptive, false),
            Case::FfaFb => ("ffa_fb", "FFA+FB", Ff::Adaptive, true),
            Case::Oracle => ("oracle", "oracle", Ff::Oracle, false),
        };
        CaseSpec {
            key,
            label,
            feedforward,
            feedback,
        }
    }

    /// The key used in JSON, CSV and on the command line.
    pub fn key(self) -> &'static str {
        self.spec().key
    }

    /// The paper's label.
    pub fn label(self) -> &'static str {
        self.spec().label
    }

    /// Whether the feedforward is scheduled from the yaw table.
    pub fn scheduled(self) -> bool {
        self.spec().feedforward == FeedforwardSource::Table
    }

    /// Whether the case has the wake-position feedback.
    pub fn feedback(self) -> bool {
        self.spec().feedback
    }

    /// Whether the case holds wake-centre set-points (in its estimates' frames) that tracking
    /// figures can be taken against: the fixed and scheduled feedforwards, with or without the
    /// feedback, and the model-adaptive one with the feedback (the adapted set-points its PI
    /// holds; without the feedback it holds none and moves its yaws with its estimates).
    pub fn has_setpoints(self) -> bool {
        let spec = self.spec();
        match spec.feedforward {
            FeedforwardSource::Fixed | FeedforwardSource::Table => true,
            FeedforwardSource::Adaptive => spec.feedback,
            FeedforwardSource::None | FeedforwardSource::Oracle => false,
        }
    }

    /// Whether the case's feedforward is the model-adaptive one ([`crate::adaptive`]), which
    /// the loop re-optimises and hands in ([`FeedforwardSource::Adaptive`]).
    pub fn adapts(self) -> bool {
        self.spec().feedforward == FeedforwardSource::Adaptive
    }

    /// The farm controller's mode at start.
    pub fn mode(self) -> Mode {
        let spec = self.spec();
        if spec.feedback {
            Mode::FeedforwardFeedback
        } else if spec.feedforward == FeedforwardSource::None {
            Mode::Baseline
        } else {
            Mode::Feedforward
        }
    }

    /// The case whose key is `key` (`-` read as `_`, so `ff-fb` is `ff_fb`); an unknown key is
    /// an error naming it and every key.
    pub fn from_key(key: &str) -> Result<Case> {
        let wanted = key.replace('-', "_");
        Case::ALL
            .into_iter()
            .find(|c| c.key() == wanted)
            .ok_or_else(|| StudyError::UnknownName {
                what: "controller",
                name: key.to_string(),
                expected: Case::ALL.map(Case::key).join(", "),
            })
    }
}

impl serde::Serialize for Case {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.key())
    }
}

/// Where the controller runs, which sets what a turbine that is not steered does and what the
/// fixed feedforward's yaw is measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Host {
    /// The study's simulator, as `[controller] yaw_reference` says: by default (`ground`) a
    /// turbine that is not steered holds its nacelle where it is (the paper's "no yaw
    /// actuation", [`Baseline::Held`]), and the fixed feedforward's yaw is against the study's
    /// mean wind direction (the paper's FF: nacelles fixed in the ground frame); with `vane`,
    /// as [`Host::Rosco`].
    Simulator,
    /// ROSCO turbines (`wakesteer serve`): a turbine that is not steered is aligned by ROSCO's
    /// own yaw control ([`Baseline::Greedy`]), and the fixed feedforward's yaw is relative to
    /// each turbine's filtered measured direction (ROSCO holds an offset to its wind).
    Rosco,
}

/// The fixed feedforward: per turbine, a yaw and the wake centre it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedFeedforward {
    /// Feedforward yaw per turbine (deg, FLORIS sign).
    pub yaw_deg: Vec<f64>,
    /// Desired wake centre per turbine (m, y' at the estimator's distance): the feedback's
    /// set-point.
    pub wake_centre_m: Vec<f64>,
}

impl FixedFeedforward {
    /// The model's optimum: its yaw and the wake centres the model predicts for it.
    pub fn of_optimum(optimum: &floris_core::optimize::Optimum) -> Self {
        Self {
            yaw_deg: optimum.yaw_deg.clone(),
            wake_centre_m: optimum.wake_centre_m.clone(),
        }
    }
}

/// What a case's controller is built from besides the study. The caller computes what the
/// case needs ([`Case::spec`]); what it does not need may be left out.
#[derive(Debug, Clone, Copy, Default)]
pub struct Inputs<'a> {
    /// The fixed feedforward ([`FeedforwardSource::Fixed`]).
    pub fixed: Option<&'a FixedFeedforward>,
    /// The yaw table ([`FeedforwardSource::Table`]).
    pub table: Option<&'a YawTable>,
    /// PI gains (deg/m, deg/(m s)); needed by the cases with feedback. Given to a case without
    /// it, the controller holds them for a later switch of mode.
    pub gains: Option<PiGains>,
    /// The oracle's table ([`FeedforwardSource::Oracle`]).
    pub oracle_table: Option<&'a YawTable>,
}

/// How long the controller holds a feedback correction without a wake estimate (s), the
/// farm-controller default.
pub const DROPOUT_TIMEOUT_S: f64 = 60.0;
/// The time constant of its decay to the feedforward after that (s).
pub const DECAY_TIME_S: f64 = 120.0;

/// Turbine names T1…Tn, as floris-core's tables name them.
pub fn turbine_names(n: usize) -> Vec<String> {
    (1..=n).map(|k| format!("T{k}")).collect()
}

/// The front-row turbines (they see the free stream), whose measured direction schedules the
/// table.
pub fn front_row(study: &StudyConfig) -> Vec<String> {
    let n = study.case.farm.len();
    let names = turbine_names(n);
    match &study.case.rows {
        Some(rows) => (0..n)
            .filter(|&k| rows[k] == 0)
            .map(|k| names[k].clone())
            .collect(),
        None => names,
    }
}

fn missing(case: Case, input: &'static str) -> StudyError {
    StudyError::MissingInput {
        case: case.key(),
        input,
    }
}

/// The farm-controller configuration of `case` for `study` on `host`. A table-scheduled case
/// reads its table from memory ([`farm_controller::TableSource::InMemory`]): build the
/// controller with [`farm_controller()`], or hand the table on beside the configuration.
pub fn controller_config(
    study: &StudyConfig,
    case: Case,
    host: Host,
    inputs: Inputs<'_>,
) -> Result<ControllerConfig> {
    let spec = case.spec();
    let vane_referenced = match host {
        Host::Simulator => study.controller.yaw_reference == YawReference::Vane,
        Host::Rosco => true,
    };
    let feedforward = match spec.feedforward {
        FeedforwardSource::None => None,
        FeedforwardSource::Fixed => {
            let fixed = inputs
                .fixed
                .ok_or_else(|| missing(case, "a fixed feedforward"))?;
            Some(FeedforwardConfig::Fixed {
                yaw_deg: fixed.yaw_deg.clone(),
                wake_centre_m: fixed.wake_centre_m.clone(),
                wind_direction_deg: (!vane_referenced).then(|| study.flow().wind_direction_deg),
            })
        }
        FeedforwardSource::Table => {
            inputs.table.ok_or_else(|| missing(case, "a yaw table"))?;
            Some(FeedforwardConfig::Table {
                table: farm_controller::TableSource::InMemory,
                ti_interpolation: Default::default(),
            })
        }
        // Zero until the first re-optimisation, which the loop makes before the first step.
        FeedforwardSource::Adaptive => {
            let n = study.case.farm.len();
            Some(FeedforwardConfig::Fixed {
                yaw_deg: vec![0.0; n],
                wake_centre_m: vec![0.0; n],
                wind_direction_deg: None,
            })
        }
        FeedforwardSource::Oracle => {
            if host == Host::Rosco {
                return Err(StudyError::Unsupported {
                    what: "controller `oracle`",
                    reason: "it looks up the true inflow direction, which only the simulator knows",
                });
            }
            inputs
                .oracle_table
                .ok_or_else(|| missing(case, "the oracle's table"))?;
            Some(FeedforwardConfig::Table {
                table: farm_controller::TableSource::InMemory,
                ti_interpolation: Default::default(),
            })
        }
    };
    if spec.feedback && inputs.gains.is_none() {
        return Err(missing(case, "PI gains"));
    }
    let c = &study.controller;
    Ok(ControllerConfig {
        ts_s: c.ts_s,
        mode: case.mode(),
        turbine_names: turbine_names(study.case.farm.len()),
        baseline: if vane_referenced {
            Baseline::Greedy
        } else {
            Baseline::Held
        },
        disabled_turbines: Vec::new(),
        feedforward,
        feedback: inputs.gains.map(|g| FeedbackConfig {
            kp_deg_per_m: g.kp_deg_per_m,
            ki_deg_per_m_s: g.ki_deg_per_m_s,
            discretisation: Default::default(),
            anti_windup: Default::default(),
            dropout_timeout_s: DROPOUT_TIMEOUT_S,
            decay_time_s: DECAY_TIME_S,
        }),
        actuator: ActuatorLimits {
            yaw_min_deg: c.yaw_min_deg,
            yaw_max_deg: c.yaw_max_deg,
            rate_deg_s: c.rate_deg_s,
        },
        conditions: match spec.feedforward {
            // The true direction is handed in as measured: nothing to filter or hold; at a
            // branch switch the nearer node's set-points (a hysteresis of 0).
            FeedforwardSource::Oracle => ConditionFilterConfig {
                reference_turbines: Some(front_row(study)),
                branch_hysteresis_deg: Some(0.0),
                ..Default::default()
            },
            _ => ConditionFilterConfig {
                time_constant_s: c.direction_time_constant_s,
                hysteresis_deg: c.hysteresis_deg,
                branch_hysteresis_deg: c.branch_hysteresis_deg,
                reference_turbines: Some(front_row(study)),
                direction_outlier_deg: c.direction_outlier_deg,
                ..Default::default()
            },
        },
        base_dir: None,
    })
}

/// The farm controller of `case` ([`controller_config`], with its table).
pub fn farm_controller(
    study: &StudyConfig,
    case: Case,
    host: Host,
    inputs: Inputs<'_>,
) -> Result<FarmController> {
    let config = controller_config(study, case, host, inputs)?;
    let table = match case.spec().feedforward {
        FeedforwardSource::Table => inputs.table,
        FeedforwardSource::Oracle => inputs.oracle_table,
        _ => None,
    };
    match table {
        Some(table) => Ok(FarmController::with_table(&config, table.clone())?),
        None => Ok(FarmController::new(&config)?),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_case_reads_back_from_its_key_and_unknown_names_list_the_keys() {
        for case in Case::ALL {
            assert_eq!(Case::from_key(case.key()).unwrap(), case);
            assert_eq!(Case::from_key(&case.key().replace('_', "-")).unwrap(), case);
        }
        let e = Case::from_key("baseline").unwrap_err().to_string();
        assert!(e.contains("`baseline`") && e.contains("ffs_fb"), "{e}");
    }

    #[test]
    fn the_mode_follows_the_law() {
        assert_eq!(Case::Bl.mode(), Mode::Baseline);
        assert_eq!(Case::Ff.mode(), Mode::Feedforward);
        assert_eq!(Case::Ffs.mode(), Mode::Feedforward);
        assert_eq!(Case::FfFb.mode(), Mode::FeedforwardFeedback);
        assert_eq!(Case::FfsFb.mode(), Mode::FeedforwardFeedback);
        assert_eq!(Case::Ffa.mode(), Mode::Feedforward);
        assert_eq!(Case::FfaFb.mode(), Mode::FeedforwardFeedback);
        assert_eq!(Case::Oracle.mode(), Mode::Feedforward);
        assert!(Case::Ffs.has_setpoints() && !Case::Ffa.has_setpoints());
        // FFA+FB: the adaptive feedforward with the PI, holding the adapted set-points.
        let spec = Case::FfaFb.spec();
        assert_eq!((spec.key, spec.label), ("ffa_fb", "FFA+FB"));
        assert_eq!(spec.feedforward, FeedforwardSource::Adaptive);
        assert!(Case::FfaFb.feedback() && Case::FfaFb.has_setpoints());
        assert!(Case::FfaFb.adapts() && Case::Ffa.adapts() && !Case::Ff.adapts());
        assert!(!Case::FfaFb.scheduled());
        assert!(!Case::Oracle.has_setpoints() && !Case::Bl.has_setpoints());
    }

    #[test]
    fn a_case_without_what_it_needs_is_refused_by_name() {
        let study = StudyConfig::from_toml_str(
            "[farm]\ngrid = { rows = 1, columns = 2, spacing_x_d = 7.0, spacing_y_d = 5.0 }\n",
            std::path::Path::new("."),
        )
        .unwrap();
        let fixed = FixedFeedforward {
            yaw_deg: vec![20.0, 0.0],
            wake_centre_m: vec![-30.0, 0.0],
        };
        let gains = PiGains {
            kp_deg_per_m: 0.1,
            ki_deg_per_m_s: 0.001,
        };
        let build = |case, inputs| controller_config(&study, case, Host::Simulator, inputs);
        assert!(build(Case::Bl, Inputs::default()).is_ok());
        let e = build(Case::Ff, Inputs::default()).unwrap_err().to_string();
        assert!(e.contains("`ff`") && e.contains("fixed feedforward"), "{e}");
        let e = build(Case::Ffs, Inputs::default()).unwrap_err().to_string();
        assert!(e.contains("`ffs`") && e.contains("yaw table"), "{e}");
        let e = build(Case::Oracle, Inputs::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`oracle`") && e.contains("oracle's table"),
            "{e}"
        );
        let e = controller_config(&study, Case::Oracle, Host::Rosco, Inputs::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("oracle") && e.contains("true inflow direction"),
            "{e}"
        );
        // The adaptive feedforward starts at zero yaw against each turbine's own direction.
        let ffa = build(Case::Ffa, Inputs::default()).unwrap();
        assert!(matches!(
            ffa.feedforward,
            Some(FeedforwardConfig::Fixed {
                wind_direction_deg: None,
                ..
            })
        ));
        let e = build(Case::FfaFb, Inputs::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("`ffa_fb`") && e.contains("PI gains"), "{e}");
        let e = build(
            Case::FfFb,
            Inputs {
                fixed: Some(&fixed),
                ..Inputs::default()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("`ff_fb`") && e.contains("PI gains"), "{e}");
        // The host sets what a turbine that is not steered does and the fixed yaw's reference.
        let inputs = Inputs {
            fixed: Some(&fixed),
            gains: Some(gains),
            ..Inputs::default()
        };
        let sim = build(Case::FfFb, inputs).unwrap();
        let rosco = controller_config(&study, Case::FfFb, Host::Rosco, inputs).unwrap();
        assert_eq!(sim.baseline, Baseline::Held);
        assert_eq!(rosco.baseline, Baseline::Greedy);
        let reference = |c: &ControllerConfig| match &c.feedforward {
            Some(FeedforwardConfig::Fixed {
                wind_direction_deg, ..
            }) => *wind_direction_deg,
            other => panic!("{other:?}"),
        };
        assert_eq!(reference(&sim), Some(270.0));
        assert_eq!(reference(&rosco), None);
        // `[controller] yaw_reference = "vane"` makes the simulator's turbines as ROSCO's.
        let mut vane_study = study.clone();
        vane_study.controller.yaw_reference = YawReference::Vane;
        let vane = controller_config(&vane_study, Case::FfFb, Host::Simulator, inputs).unwrap();
        assert_eq!(vane.baseline, Baseline::Greedy);
        assert_eq!(reference(&vane), None);
        assert_eq!(
            sim.feedback.as_ref().map(|f| f.dropout_timeout_s),
            Some(DROPOUT_TIMEOUT_S)
        );
    }
}
