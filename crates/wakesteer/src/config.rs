//! The study configuration (`configs/3x3.toml`) and the design configuration
//! (`configs/design.toml`).
//!
//! A study file is a floris-core case file (`name`, `[farm]`, `[flow]`, `[model]`, parsed by
//! floris-core's own reader, docs/case-format.md) plus the sections below. Every value has a
//! default (written next to each field); unknown keys and bad values are errors naming the key
//! path.

use std::path::{Path, PathBuf};

use floris_core::count::{self, CountError};
use serde::{Deserialize, Serialize};

use crate::error::{Result, StudyError, finite, non_negative, positive};
pub use crate::scenario::SweepSection;

/// Synthetic inflow turbulence (`[turbulence]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TurbulenceSection {
    /// Turbulent inflow on (default true); σ_u = TI · U from `[flow]`.
    pub enabled: bool,
    /// Integral length scale of u' (m; default 147, IEC 61400-1 above 60 m).
    pub length_scale_m: f64,
    /// Grid spacing of the field (m; default 10, the paper's outer cell size).
    pub grid_spacing_m: f64,
    /// σ_v / σ_u (default 0.8).
    pub lateral_std_ratio: f64,
    /// What moves the wakes (default "wake_scale"): "wake_scale" = the meandering frame (the
    /// chains follow the turbulence low-passed by the wake's cross-section, the instantaneous
    /// wake is narrowed so its time mean is the steady model); "point" = the plant before
    /// issue 11 (point turbulence, steady wake: spreading counted twice).
    pub meander: wake_dyn_sim::Meander,
    /// The wake-scale filter's standard deviation (m); omitted = the steady wake's σ_y at 5 D
    /// (docs/wake-dyn-sim.md).
    pub meander_filter_sigma_m: Option<f64>,
    /// Run the seed's turbulence with every fluctuation negated (default false; wake-dyn-sim's
    /// `antithetic_turbulence`): the antithetic partner of the run as drawn, whose slow
    /// lateral offset has the other sign. The sweep sets it per run.
    pub antithetic: bool,
}

impl Default for TurbulenceSection {
    fn default() -> Self {
        let d = wake_dyn_sim::TurbulenceConfig::default();
        Self {
            enabled: true,
            length_scale_m: d.length_scale_m,
            grid_spacing_m: d.grid_spacing_m,
            lateral_std_ratio: d.lateral_std_ratio,
            meander: d.meander,
            meander_filter_sigma_m: d.meander_filter_sigma_m,
            antithetic: false,
        }
    }
}

impl TurbulenceSection {
    /// The simulator's turbulence settings (whether or not `enabled`).
    pub fn sim_config(&self) -> wake_dyn_sim::TurbulenceConfig {
        wake_dyn_sim::TurbulenceConfig {
            length_scale_m: self.length_scale_m,
            grid_spacing_m: self.grid_spacing_m,
            lateral_std_ratio: self.lateral_std_ratio,
            meander: self.meander,
            meander_filter_sigma_m: self.meander_filter_sigma_m,
        }
    }
}

/// The plant's own departures from the model (`[plant]`), for studies of model mismatch.
/// They change the simulator only, never the feedforward's model; the oracle
/// ([`crate::oracle`]) is the one controller that knows them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSection {
    /// Scales the plant's wake deflection (default 1; ≥ 0): wake-dyn-sim's
    /// `deflection_scale`, floris-core's `[model] deflection_gain`.
    pub deflection_scale: f64,
    /// Scales the plant's wake expansion rates `ka`, `kb` (default 1; > 0): wake-dyn-sim's
    /// `expansion_scale`, floris-core's `[model] expansion_scale`.
    pub expansion_scale: f64,
    /// Every vane's bias (deg; default 0; > 0 = measured clockwise of the true direction):
    /// wake-dyn-sim's `vane_bias_deg`.
    pub vane_bias_deg: f64,
}

impl Default for PlantSection {
    fn default() -> Self {
        Self {
            deflection_scale: 1.0,
            expansion_scale: 1.0,
            vane_bias_deg: 0.0,
        }
    }
}

/// The paper's disturbance (`[disturbance]`): a cross-wind entering at the inflow boundary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DisturbanceSection {
    /// When the cross-wind enters at the inflow boundary (s; default 1000, the paper's).
    pub start_time_s: f64,
    /// Its size (m/s; default 1.0). Its sign is not in the paper: both are run.
    pub cross_wind_mps: f64,
    /// Rise time at a point (s; default 0, a step).
    pub rise_time_s: f64,
    /// The sign reported as the default in summaries: +1 is toward +y' (left looking
    /// downwind; north at 270°), −1 the other way (default +1).
    pub default_sign: CrossWindSign,
    /// A drift of the inflow direction entering at the inflow boundary and travelling with the
    /// flow (default none): `{ kind = "ou", std_deg, time_scale_s }` (Ornstein–Uhlenbeck,
    /// seeded by `seed`) or `{ kind = "ramp", start_time_s, ramp_deg, ramp_s }`
    /// (wake-dyn-sim's `DirectionDrift`; δ > 0 turns the direction clockwise).
    pub direction_drift: Option<wake_dyn_sim::DirectionDrift>,
}

/// The sign of the cross-wind: +1 toward +y' (left looking downwind; north at 270°), −1 the
/// other way. Written `1.0` / `-1.0` (or `1` / `-1`) in a study file and in JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CrossWindSign {
    /// +1: toward +y'.
    Plus,
    /// −1: toward −y'.
    Minus,
}

impl CrossWindSign {
    /// Both signs, as the study runs them.
    pub const BOTH: [Self; 2] = [Self::Plus, Self::Minus];

    /// +1.0 or −1.0.
    pub fn factor(self) -> f64 {
        match self {
            Self::Plus => 1.0,
            Self::Minus => -1.0,
        }
    }

    /// `"+1"` / `"-1"`: the key of the summaries' `by_sign` and the tables' label.
    pub fn key(self) -> &'static str {
        match self {
            Self::Plus => "+1",
            Self::Minus => "-1",
        }
    }

    /// `"plus"` / `"minus"`: the tag of the study's output file names.
    pub fn tag(self) -> &'static str {
        match self {
            Self::Plus => "plus",
            Self::Minus => "minus",
        }
    }
}

impl Serialize for CrossWindSign {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_f64(self.factor())
    }
}

impl<'de> Deserialize<'de> for CrossWindSign {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        // The sign is written as exactly +1 or -1; anything else is refused below.
        #[allow(clippy::float_cmp, reason = "the file's sign is exactly +1 or -1")]
        let (plus, minus) = (v == 1.0, v == -1.0);
        if plus {
            Ok(Self::Plus)
        } else if minus {
            Ok(Self::Minus)
        } else {
            Err(serde::de::Error::custom(format!(
                "the cross-wind sign is +1 or -1, got {v}"
            )))
        }
    }
}

impl Default for DisturbanceSection {
    fn default() -> Self {
        Self {
            start_time_s: 1000.0,
            cross_wind_mps: 1.0,
            rise_time_s: 0.0,
            default_sign: CrossWindSign::Plus,
            direction_drift: None,
        }
    }
}

/// Where the lidar's scan line lies (`[lidar] scan`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ScanChoice {
    /// Beams steered onto a line across the mean wind, 3 D downstream in the wind frame, where
    /// the simulator's true wake centre is defined (default): the fit then measures the
    /// quantity the set-point and the truth are about, at any yaw (wake-dyn-sim's steered scan).
    #[default]
    Steered,
    /// A line fixed to the nacelle, 3 D along the rotor axis: at 27° yaw it crosses the wake
    /// obliquely at ≈2.7 D downstream, 7–13 m off the 3 D centre (docs/validation.md).
    Nacelle,
}

/// Nacelle lidars and the wake fit (`[lidar]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LidarSection {
    /// Time between scans (s; default 1).
    pub scan_period_s: f64,
    /// Where the scan line lies: `steered` (default) or `nacelle`.
    pub scan: ScanChoice,
    /// Half-width of the scan line in rotor diameters (default 2, wake-dyn-sim's steered
    /// default). A `nacelle` line needs ±3 D: at 27° yaw its centre is 3 D·sin 27° = 1.4 D
    /// beside the wake.
    pub half_width_d: f64,
    /// Focus points of the line (default 49, D/12 apart at ±2 D).
    pub points: usize,
    /// Gaussian noise on every line-of-sight speed (m/s; default 0, the paper's perfect lidar).
    pub noise_sigma_mps: f64,
    /// Probability of a dropout per measurement (default 0).
    pub dropout_probability: f64,
    /// Probability that a whole scan is lost (default 0; every speed missing, the estimator
    /// counts a dropout and the controller holds).
    pub scan_dropout_probability: f64,
    /// Gaussian components of the fit, 1 or 2 (default 2, the paper's).
    pub gaussians: usize,
    /// The frame of the estimate and set-point, what the feedback holds: `flow` (default: the
    /// wake's deflection from the hub's low-passed flow axis) or `reference` (its position in
    /// the frame of the feedforward's reference direction; [`lidar_fit::Frame`]).
    pub frame: lidar_fit::Frame,
    /// Time constant of the low-pass on the measured local flow direction that defines the
    /// `flow` frame's axis (s; default 120, as the controller's direction filter); 0 takes
    /// each scan's direction as it is.
    pub flow_time_constant_s: f64,
    /// Which component is the wake ([`lidar_fit::CentreRule`]): `tracking` (default: the
    /// smallest error against the truth in turbulence, 7.6 m RMS vs 18.9 m for
    /// `nearest_setpoint` after the cross-wind, docs/validation.md), `nearest_setpoint`,
    /// `largest_amplitude` or `weighted_mean` (the paper's Eq. 3);
    /// `cargo run -p wakesteer --release --example wake_estimate_rules` compares them against
    /// the simulator's truth.
    pub centre_rule: lidar_fit::CentreRule,
    /// A fitted component counts as a wake only if its amplitude is at least this fraction of
    /// the fitted ambient speed U∞ (default 0.25, ≈ 4 σ_u at 6 % turbulence; its centre ± its
    /// width must also lie within the scan). Before a wake reaches the scan the fit still
    /// returns "deficits" made of turbulence, 0.09–0.40 U∞ deep (median 0.15) and mostly broad
    /// trends near the scan's ends; a real wake at 3 D is 0.22–0.93 U∞ deep (5th percentile
    /// 0.37; docs/validation.md). A scan with no such component gives no estimate (a
    /// dropout), never a position.
    pub min_deficit_fraction: f64,
    /// Wake centres are averaged over this window before feedback (s; default 30): the scans
    /// see the turbulence of a single second, the plant is hundreds of seconds slow.
    pub averaging_s: f64,
    /// Give each scan's fit the model's prediction of the *other* turbines' wakes as its
    /// background (lidar-fit's `fit_los_with_background`; default false). It removes row 2's
    /// estimate bias with the vanes right (−1.7…−2.6 m → −0.3…−1.3 m, docs/validation.md "The
    /// upstream wake in the scan"). The prediction is made at the controller's reference
    /// direction less the adaptive feedforward's offset in use; FF and FFS have no offset
    /// estimate, so under a vane bias it puts the upstream wakes where the biased vane says,
    /// and even under FFA it pulls the offset estimate 0.3° short (laminar, +6°: 5.70 ± 0.13°;
    /// 6.01 off). Off by default until that pull is understood and the sweep is measured with it.
    pub upstream_background: bool,
}

impl Default for LidarSection {
    fn default() -> Self {
        Self {
            scan_period_s: 1.0,
            scan: ScanChoice::default(),
            half_width_d: wake_dyn_sim::STEERED_SCAN_HALF_WIDTH_D,
            points: wake_dyn_sim::STEERED_SCAN_POINTS,
            noise_sigma_mps: 0.0,
            dropout_probability: 0.0,
            scan_dropout_probability: 0.0,
            gaussians: 2,
            frame: lidar_fit::Frame::Flow,
            flow_time_constant_s: 120.0,
            centre_rule: lidar_fit::CentreRule::Tracking,
            min_deficit_fraction: 0.25,
            averaging_s: 30.0,
            upstream_background: false,
        }
    }
}

/// Which turbines get the wake-position feedback (`[controller] feedback_turbines`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FeedbackTurbines {
    /// Every turbine, the paper's "at each wind turbine".
    All,
    /// Only turbines whose wake reaches a downstream rotor of the farm
    /// ([`crate::feedforward::waking_turbines`], floris-core's reach rules) (default): holding
    /// the wake of a turbine that wakes nobody only costs that turbine's power.
    #[default]
    Waking,
}

/// What the study's nacelles are steered against (`[controller] yaw_reference`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum YawReference {
    /// The paper's (default): a turbine that is not steered holds its nacelle in the ground
    /// frame ("no yaw actuation"), and the fixed feedforward's yaw is against the study's mean
    /// wind direction. Neither sees a vane.
    #[default]
    Ground,
    /// As on a turbine (what `wakesteer serve` always does): a turbine that is not steered is
    /// aligned with its own low-passed vane direction, and the fixed feedforward's yaw is
    /// relative to it, so a biased vane or a drifting direction reaches BL and FF too.
    Vane,
}

impl YawReference {
    /// The name in study files and the sweep's rows.
    pub const fn key(self) -> &'static str {
        match self {
            Self::Ground => "ground",
            Self::Vane => "vane",
        }
    }
}

/// The farm controller (`[controller]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSection {
    /// Sample time (s; default 1).
    pub ts_s: f64,
    /// Yaw bounds (deg, FLORIS sign; default −40, 40, the paper's search range).
    pub yaw_min_deg: f64,
    /// See `yaw_min_deg`.
    pub yaw_max_deg: f64,
    /// Yaw rate limit (deg/s; default 0.3), used by the controller and the yaw drive.
    pub rate_deg_s: f64,
    /// The gains file written by `cargo xtask design` (default `out/design/gains.json`,
    /// relative to the working directory).
    pub gains_file: PathBuf,
    /// Low-pass time constant on the measured wind direction for the scheduled feedforward
    /// (s; default 120).
    pub direction_time_constant_s: f64,
    /// Hysteresis on the scheduling direction (deg; default 1, the table's step).
    pub hysteresis_deg: f64,
    /// Hysteresis on the table's branch (deg, ≥ 0; farm-controller's
    /// `conditions.branch_hysteresis_deg`): the scheduled feedforward changes between the
    /// mirror-image branches near 270° only once the scheduling direction is this far past
    /// where they swap (default 1; omitted in a file = the default; docs/farm-controller.md).
    pub branch_hysteresis_deg: Option<f64>,
    /// Which turbines get the feedback: `waking` (default) or `all`.
    pub feedback_turbines: FeedbackTurbines,
    /// A turbine whose low-passed vane direction is further than this (deg) from the median
    /// of the turbines' is rejected as a wrong vane: it takes the farm's direction
    /// (farm-controller's `conditions.direction_outlier_deg`, docs/farm-controller.md).
    /// Default off: a farm median cannot tell a biased vane from a direction change that is
    /// still travelling through the farm (the paper's cross-wind turns the front column 7°
    /// while the back column reads the old direction for minutes, and a 3° check rejected
    /// the vanes that were right). The fault soak, which has no such front, turns it on.
    pub direction_outlier_deg: Option<f64>,
    /// What the nacelles are steered against in the study's simulator: `ground` (default, the
    /// paper's) or `vane` (as on a turbine; the sweep's `vane_bias` and `direction_drift`
    /// families; configs/3x3.toml says what each does).
    pub yaw_reference: YawReference,
}

impl Default for ControllerSection {
    fn default() -> Self {
        Self {
            ts_s: 1.0,
            yaw_min_deg: -40.0,
            yaw_max_deg: 40.0,
            rate_deg_s: 0.3,
            gains_file: PathBuf::from("out/design/gains.json"),
            direction_time_constant_s: 120.0,
            hysteresis_deg: 1.0,
            branch_hysteresis_deg: Some(1.0),
            feedback_turbines: FeedbackTurbines::default(),
            direction_outlier_deg: None,
            yaw_reference: YawReference::Ground,
        }
    }
}

/// The feedforward optimisation (`[feedforward]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FeedforwardSection {
    /// Brute-force grid step (deg; default 1, the paper's).
    pub step_deg: f64,
    /// Yaw bounds of the search (deg; default −40, 40).
    pub bounds_deg: [f64; 2],
    /// Wind directions of the scheduled (FFS) table: first, last, step (deg; default
    /// 255, 285, 1). Optimised by Serial-Refine, each turbine free, branch-consistent and
    /// robust ([`crate::feedforward::table`]).
    pub table_directions_deg: [f64; 3],
    /// σ (deg, ≥ 0) of the wind-direction uncertainty whose expected farm power the FFS table
    /// maximises (FLORIS's `UncertainFlorisModel`; 0 = the nominal power). The default 0.55 is
    /// the measured scatter of the filtered front-row direction FFS schedules on about the true
    /// inflow direction: its RMS over seeds 1–8 of the 3×3 study, 0.555° (per seed 0.547 ±
    /// 0.098°; `cargo run -p wakesteer --release --example direction_scatter -- 8`).
    pub direction_std_deg: f64,
    /// The FFS table's branch consistency (%, ≥ 0; default 0.1): at each direction the
    /// set-point nearest the neighbouring node's among those within this of the node's best.
    pub continuity_tolerance_pct: f64,
    /// Wind directions of the oracle's table: first, last, step (deg; default 250, 290, 0.25:
    /// the directions the scenarios reach, at ≤ 0.25°; [`crate::oracle`]).
    pub oracle_directions_deg: [f64; 3],
    /// The model-adaptive feedforward (`ffa`, farm-controller's `AdaptiveConfig`: update
    /// period, power hysteresis, divergence limits and `[feedforward.adaptive.estimator]`).
    pub adaptive: farm_controller::AdaptiveConfig,
}

impl Default for FeedforwardSection {
    fn default() -> Self {
        Self {
            step_deg: 1.0,
            bounds_deg: [-40.0, 40.0],
            table_directions_deg: [255.0, 285.0, 1.0],
            direction_std_deg: 0.55,
            continuity_tolerance_pct: 0.1,
            oracle_directions_deg: [250.0, 290.0, 0.25],
            adaptive: farm_controller::AdaptiveConfig::default(),
        }
    }
}

/// Durations (`[simulation]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationSection {
    /// Time step (s; default 1).
    pub dt_s: f64,
    /// Excluded from the energy: wakes develop through the whole farm and the yaw drives reach
    /// the feedforward yaw (s; default 600: 14 D of farm plus 8 D of domain at 8 m/s is
    /// ~400 s, the 27° yaw ramp 90 s).
    pub spin_up_s: f64,
    /// End of the run (s; default 4000: 3000 s counted after the disturbance).
    pub end_time_s: f64,
    /// The desired wake positions are the mean lidar estimates of the open-loop feedforward run
    /// (no disturbance) over [spin_up_s, spin_up_s + setpoint_window_s] (default 400 s).
    pub setpoint_window_s: f64,
    /// The wake error is the RMS of estimate − setpoint over the last this many seconds
    /// (default 1000, the issue's).
    pub error_window_s: f64,
    /// n of the n×n rotor points (default 3).
    pub rotor_grid_points: usize,
}

impl Default for SimulationSection {
    fn default() -> Self {
        Self {
            dt_s: 1.0,
            spin_up_s: 600.0,
            end_time_s: 4000.0,
            setpoint_window_s: 400.0,
            error_window_s: 1000.0,
            rotor_grid_points: 3,
        }
    }
}

/// The study's own top-level keys: the fields of `StudyFile` (floris-core owns
/// [`floris_core::input::CASE_KEYS`]).
pub const STUDY_KEYS: [&str; 10] = [
    "seed",
    "turbulence",
    "plant",
    "sweep",
    "disturbance",
    "lidar",
    "controller",
    "feedforward",
    "simulation",
    "faults",
];

/// The study's own sections of a study file (floris-core's case keys are split off first).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    #[serde(default = "default_seed")]
    seed: u64,
    #[serde(default)]
    turbulence: TurbulenceSection,
    #[serde(default)]
    plant: PlantSection,
    #[serde(default)]
    sweep: SweepSection,
    #[serde(default)]
    disturbance: DisturbanceSection,
    #[serde(default)]
    lidar: LidarSection,
    #[serde(default)]
    controller: ControllerSection,
    #[serde(default)]
    feedforward: FeedforwardSection,
    #[serde(default)]
    simulation: SimulationSection,
    #[serde(default)]
    faults: Vec<crate::faults::FaultSpec>,
}

fn default_seed() -> u64 {
    1
}

/// The parsed study: floris-core's case and the study sections.
#[derive(Debug, Clone)]
pub struct StudyConfig {
    /// Farm, wake model and the inflow condition (floris-core); its first condition is the
    /// study's.
    pub case: floris_core::input::Case,
    /// Seed of every random stream (default 1).
    pub seed: u64,
    /// `[turbulence]`.
    pub turbulence: TurbulenceSection,
    /// `[plant]`.
    pub plant: PlantSection,
    /// `[sweep]` (`wakesteer sweep` only).
    pub sweep: SweepSection,
    /// `[disturbance]`.
    pub disturbance: DisturbanceSection,
    /// `[lidar]`.
    pub lidar: LidarSection,
    /// `[controller]`.
    pub controller: ControllerSection,
    /// `[feedforward]`.
    pub feedforward: FeedforwardSection,
    /// `[simulation]`.
    pub simulation: SimulationSection,
    /// `[[faults]]`: faults injected into the closed-loop runs (none by default;
    /// [`crate::faults`]).
    pub faults: Vec<crate::faults::FaultSpec>,
}

/// Deserialises `value` as `T`, reporting the key path of any error.
fn typed<T: serde::de::DeserializeOwned>(what: &str, value: toml::Value) -> Result<T> {
    serde_path_to_error::deserialize(value).map_err(|e| StudyError::Parse {
        what: what.into(),
        path: e.path().to_string(),
        // The message alone: the key path is given above, and toml's own rendering adds it
        // on a second line.
        message: e.inner().message().to_string(),
    })
}

fn parse_table(what: &str, text: &str) -> Result<toml::Table> {
    text.parse::<toml::Table>().map_err(|e| StudyError::Parse {
        what: what.into(),
        path: ".".into(),
        message: e.to_string(),
    })
}

fn read_file(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|error| StudyError::Io {
        path: path.to_path_buf(),
        error,
    })
}

/// Splits a study document into floris-core's case (the entries under
/// [`floris_core::input::CASE_KEYS`], parsed by floris-core) and the study's own sections, parsed
/// here; a top-level key that is neither (a typo like `[flwo]`) is an error naming it.
fn split_study(text: &str, dir: &Path) -> Result<(floris_core::input::Case, StudyFile)> {
    let (case_table, study_table): (toml::Table, toml::Table) = parse_table("study", text)?
        .into_iter()
        .partition(|(k, _)| floris_core::input::CASE_KEYS.contains(&k.as_str()));
    // Every top-level key is the case's or the study's; anything else (a typo like `[flwo]`)
    // is named with both lists, before serde looks inside the sections.
    if let Some(key) = study_table
        .keys()
        .find(|k| !STUDY_KEYS.contains(&k.as_str()))
    {
        return Err(StudyError::Parse {
            what: "study".into(),
            path: key.clone(),
            message: format!(
                "unknown top-level key; a study key is one of {}, a case key one of {}",
                STUDY_KEYS.join(", "),
                floris_core::input::CASE_KEYS.join(", ")
            ),
        });
    }
    let file: StudyFile = typed("study", toml::Value::Table(study_table))?;
    let case = floris_core::input::from_toml_table(&case_table, dir)?;
    Ok((case, file))
}

/// Reads the floris-core case of a case or study file: a `.toml` file may hold study sections
/// beside the case (they are checked, not used); `.yaml`/`.yml` is a FLORIS v4 input file.
pub fn load_case(path: impl AsRef<Path>) -> Result<floris_core::input::Case> {
    let path = path.as_ref();
    if path.extension().and_then(|e| e.to_str()) != Some("toml") {
        return Ok(floris_core::input::load(path)?);
    }
    let text = read_file(path)?;
    let (case, _) = split_study(&text, path.parent().unwrap_or(Path::new(".")))?;
    Ok(case)
}

impl LidarSection {
    /// Lidar scans in the estimator's averaging window (`averaging_s / scan_period_s`, rounded,
    /// at least 1).
    pub fn averaging_scans(&self) -> Result<usize, CountError> {
        count::steps_in(
            "lidar.averaging_s / lidar.scan_period_s",
            self.averaging_s,
            self.scan_period_s,
            crate::limits::MAX_AVERAGING_SCANS,
        )
    }
}

impl StudyConfig {
    /// Simulator steps of the study's runs (`[simulation] end_time_s / dt_s`).
    pub fn steps(&self) -> Result<usize, CountError> {
        let s = &self.simulation;
        crate::limits::sim_steps("simulation.dt_s", s.end_time_s, s.dt_s)
    }

    /// Simulator steps per controller sample: `[controller] ts_s` must be a whole multiple of
    /// `[simulation] dt_s` within [`count::MULTIPLE_TOLERANCE`] (a silent rounding would run the
    /// PI at one period while it integrates over another).
    pub fn controller_every(&self) -> Result<usize, CountError> {
        count::whole_multiple(
            "controller.ts_s",
            self.controller.ts_s,
            "simulation.dt_s",
            self.simulation.dt_s,
        )
    }

    /// The feedforward table's direction count (`[feedforward] table_directions_deg`).
    pub fn table_directions(&self) -> Result<usize, CountError> {
        let [first, last, step] = self.feedforward.table_directions_deg;
        count::grid_points(
            "feedforward.table_directions_deg",
            first,
            last,
            step,
            crate::limits::MAX_TABLE_CONDITIONS,
        )
    }

    /// The oracle table's direction count (`[feedforward] oracle_directions_deg`).
    pub fn oracle_directions(&self) -> Result<usize, CountError> {
        let [first, last, step] = self.feedforward.oracle_directions_deg;
        count::grid_points(
            "feedforward.oracle_directions_deg",
            first,
            last,
            step,
            crate::limits::MAX_TABLE_CONDITIONS,
        )
    }

    /// Every count of the study, checked (by [`StudyConfig::validate`]).
    fn check_counts(&self) -> Result<(), CountError> {
        self.steps()?;
        self.controller_every()?;
        self.table_directions()?;
        self.oracle_directions()?;
        self.lidar.averaging_scans()?;
        Ok(())
    }

    /// The study around a case that has no study sections (a FLORIS input file): every
    /// section at its default, the simulator's rotor grid the case's own.
    pub fn for_case(case: floris_core::input::Case) -> Result<Self> {
        let file: StudyFile = typed("study", toml::Value::Table(toml::Table::new()))?;
        let mut study = Self::from_parts(case, file);
        study.simulation.rotor_grid_points = study.case.model.turbine_grid_points;
        study.validate()?;
        Ok(study)
    }

    /// Reads a case or study file as the simulator's commands see it: a `.toml` study (study
    /// sections beside the case, each at its default when left out), or a FLORIS v4
    /// `.yaml`/`.yml` input file around which [`StudyConfig::for_case`] puts the defaults.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        if path.extension().and_then(|e| e.to_str()) == Some("toml") {
            Self::from_path(path)
        } else {
            Self::for_case(floris_core::input::load(path)?)
        }
    }

    fn from_parts(case: floris_core::input::Case, file: StudyFile) -> Self {
        Self {
            case,
            seed: file.seed,
            turbulence: file.turbulence,
            plant: file.plant,
            sweep: file.sweep,
            disturbance: file.disturbance,
            lidar: file.lidar,
            controller: file.controller,
            feedforward: file.feedforward,
            simulation: file.simulation,
            faults: file.faults,
        }
    }

    /// Reads a study file; relative turbine files resolve against its directory.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = read_file(path)?;
        Self::from_toml_str(&text, path.parent().unwrap_or(Path::new(".")))
    }

    /// Parses a study document; `dir` resolves relative turbine files.
    pub fn from_toml_str(text: &str, dir: &Path) -> Result<Self> {
        let (case, file) = split_study(text, dir)?;
        let study = Self::from_parts(case, file);
        study.validate()?;
        Ok(study)
    }

    /// The study's inflow condition (the case's first).
    pub fn flow(&self) -> &floris_core::FlowConditions {
        &self.case.conditions[0]
    }

    /// Checks every value the study sections hold.
    pub fn validate(&self) -> Result<()> {
        let t = &self.turbulence;
        positive("turbulence.length_scale_m", t.length_scale_m)?;
        positive("turbulence.grid_spacing_m", t.grid_spacing_m)?;
        positive("turbulence.lateral_std_ratio", t.lateral_std_ratio)?;
        if let Some(s) = t.meander_filter_sigma_m {
            positive("turbulence.meander_filter_sigma_m", s)?;
        }
        non_negative("plant.deflection_scale", self.plant.deflection_scale)?;
        positive("plant.expansion_scale", self.plant.expansion_scale)?;
        let bias = finite("plant.vane_bias_deg", self.plant.vane_bias_deg)?;
        if bias.abs() >= 180.0 {
            return Err(StudyError::InvalidValue {
                field: "plant.vane_bias_deg".into(),
                value: bias,
                expected: "within (-180, 180)",
            });
        }
        if let Some(v) = self.controller.direction_outlier_deg {
            positive("controller.direction_outlier_deg", v)?;
        }
        let n = self.case.farm.len();
        for (i, f) in self.faults.iter().enumerate() {
            f.validate(&format!("faults[{i}]"), n)?;
        }
        self.sweep.validate()?;
        let d = &self.disturbance;
        non_negative("disturbance.start_time_s", d.start_time_s)?;
        finite("disturbance.cross_wind_mps", d.cross_wind_mps)?;
        non_negative("disturbance.rise_time_s", d.rise_time_s)?;
        if let Some(drift) = &d.direction_drift {
            crate::scenario::drift("disturbance.direction_drift", drift)?;
        }
        let l = &self.lidar;
        positive("lidar.scan_period_s", l.scan_period_s)?;
        positive("lidar.half_width_d", l.half_width_d)?;
        if l.points < 8 {
            return Err(StudyError::InvalidValue {
                field: "lidar.points".into(),
                value: l.points as f64,
                expected: ">= 8",
            });
        }
        non_negative("lidar.noise_sigma_mps", l.noise_sigma_mps)?;
        if !(0.0..1.0).contains(&l.dropout_probability) {
            return Err(StudyError::InvalidValue {
                field: "lidar.dropout_probability".into(),
                value: l.dropout_probability,
                expected: "in [0, 1)",
            });
        }
        crate::scenario::probability("lidar.scan_dropout_probability", l.scan_dropout_probability)?;
        if !(1..=2).contains(&l.gaussians) {
            return Err(StudyError::InvalidValue {
                field: "lidar.gaussians".into(),
                value: l.gaussians as f64,
                expected: "1 or 2",
            });
        }
        if !(l.min_deficit_fraction > 0.0 && l.min_deficit_fraction < 1.0) {
            return Err(StudyError::InvalidValue {
                field: "lidar.min_deficit_fraction".into(),
                value: l.min_deficit_fraction,
                expected: "in (0, 1)",
            });
        }
        non_negative("lidar.averaging_s", l.averaging_s)?;
        non_negative("lidar.flow_time_constant_s", l.flow_time_constant_s)?;
        let c = &self.controller;
        positive("controller.ts_s", c.ts_s)?;
        finite("controller.yaw_min_deg", c.yaw_min_deg)?;
        finite("controller.yaw_max_deg", c.yaw_max_deg)?;
        if c.yaw_max_deg <= c.yaw_min_deg {
            return Err(StudyError::InvalidValue {
                field: "controller.yaw_max_deg".into(),
                value: c.yaw_max_deg,
                expected: "> controller.yaw_min_deg",
            });
        }
        positive("controller.rate_deg_s", c.rate_deg_s)?;
        non_negative(
            "controller.direction_time_constant_s",
            c.direction_time_constant_s,
        )?;
        non_negative("controller.hysteresis_deg", c.hysteresis_deg)?;
        if let Some(h) = c.branch_hysteresis_deg {
            non_negative("controller.branch_hysteresis_deg", h)?;
        }
        let f = &self.feedforward;
        positive("feedforward.step_deg", f.step_deg)?;
        finite("feedforward.bounds_deg[0]", f.bounds_deg[0])?;
        finite("feedforward.bounds_deg[1]", f.bounds_deg[1])?;
        direction_range("feedforward.table_directions_deg", f.table_directions_deg)?;
        direction_range("feedforward.oracle_directions_deg", f.oracle_directions_deg)?;
        non_negative("feedforward.direction_std_deg", f.direction_std_deg)?;
        non_negative(
            "feedforward.continuity_tolerance_pct",
            f.continuity_tolerance_pct,
        )?;
        f.adaptive.validate().map_err(|e| match e {
            farm_controller::ConfigError::InvalidValue {
                field,
                value,
                reason,
            } => StudyError::InvalidValue {
                field: format!("feedforward.adaptive.{field}"),
                value,
                expected: reason,
            },
            other => StudyError::Controller(other),
        })?;
        let s = &self.simulation;
        positive("simulation.dt_s", s.dt_s)?;
        non_negative("simulation.spin_up_s", s.spin_up_s)?;
        positive("simulation.end_time_s", s.end_time_s)?;
        if s.end_time_s <= s.spin_up_s + s.dt_s {
            return Err(StudyError::InvalidValue {
                field: "simulation.end_time_s".into(),
                value: s.end_time_s,
                expected: "> simulation.spin_up_s + dt_s",
            });
        }
        positive("simulation.setpoint_window_s", s.setpoint_window_s)?;
        positive("simulation.error_window_s", s.error_window_s)?;
        if !(1..=16).contains(&s.rotor_grid_points) {
            return Err(StudyError::InvalidValue {
                field: "simulation.rotor_grid_points".into(),
                value: s.rotor_grid_points as f64,
                expected: "1..=16",
            });
        }
        self.check_counts()?;
        Ok(())
    }
}

/// Checks a `[first, last, step]` range of directions named `field`.
fn direction_range(field: &str, [first, last, step]: [f64; 3]) -> Result<()> {
    finite(&format!("{field}[0]"), first)?;
    finite(&format!("{field}[1]"), last)?;
    positive(&format!("{field}[2]"), step)?;
    if last < first {
        return Err(StudyError::InvalidValue {
            field: format!("{field}[1]"),
            value: last,
            expected: ">= the first direction",
        });
    }
    Ok(())
}

/// The H∞ design settings (`configs/design.toml`): the paper's weights and the experiments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DesignConfig {
    /// W_S = (s/M + ω_B)/(s + ω_B A): ω_B (rad/s; default 0.02, the paper's).
    pub omega_b_rad_s: f64,
    /// A (default 1e-7).
    pub a: f64,
    /// M (default 2).
    pub m: f64,
    /// W_U = R²(s² + ½√2 ω_d s + ω_d²)/(10(s² + 25√2 ω_d s + (R ω_d)²)): ω_d (rad/s; default 0.005).
    pub omega_d_rad_s: f64,
    /// R (default 20).
    pub r: f64,
    /// Design grid: lowest, highest frequency (rad/s; default 1e-5, 1e2) and points (200).
    pub grid_rad_s: [f64; 2],
    /// Points of the design grid (default 200).
    pub grid_points: usize,
    /// Identification experiments: yaw step size around the feedforward yaw (deg; default −5:
    /// toward less yaw, which stays inside the bounds for every row).
    pub step_deg: f64,
    /// Time from the start of a run to the step (s; default 600, the spin-up).
    pub step_time_s: f64,
    /// Time the step is held before stepping back, and held after (s; default 600).
    pub hold_s: f64,
    /// Seeds of the experiments (default 1, 2, 3, 4).
    pub seeds: Vec<u64>,
    /// The stepped turbines, 0-based (default 0 and 3: a first-row and a second-row turbine,
    /// the paper's turbines 1 and 4).
    pub turbines: Vec<usize>,
    /// Identified model structure: `fopdt` (default) or `sopdt`.
    pub model: IdentModel,
    /// The plant(s) the PI is designed on: `per_turbine` (default: one PI for every stepped
    /// turbine's model at once, multi-model H∞) or `pooled` (the fit to the mean response).
    pub plants: Plants,
}

/// The identified model structure (`model` in the design file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IdentModel {
    /// First order plus dead time.
    Fopdt,
    /// Second order plus dead time.
    Sopdt,
}

/// The plant(s) the PI is designed on (`plants` in the design file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Plants {
    /// Every stepped turbine's model at once (multi-model H∞).
    PerTurbine,
    /// The fit to the pooled mean response.
    Pooled,
}

impl Default for DesignConfig {
    fn default() -> Self {
        Self {
            omega_b_rad_s: 0.02,
            a: 1e-7,
            m: 2.0,
            omega_d_rad_s: 0.005,
            r: 20.0,
            grid_rad_s: [1e-5, 1e2],
            grid_points: 200,
            step_deg: -10.0,
            step_time_s: 600.0,
            hold_s: 600.0,
            seeds: (1..=16).collect(),
            turbines: vec![0, 3],
            model: IdentModel::Fopdt,
            plants: Plants::PerTurbine,
        }
    }
}

impl DesignConfig {
    /// Reads `configs/design.toml`.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = read_file(path)?;
        Self::from_toml_str(&text)
    }

    /// Parses a design document.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let c: Self = typed("design", toml::Value::Table(parse_table("design", text)?))?;
        c.validate()?;
        Ok(c)
    }

    /// Checks every value.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("omega_b_rad_s", self.omega_b_rad_s),
            ("a", self.a),
            ("m", self.m),
            ("omega_d_rad_s", self.omega_d_rad_s),
            ("r", self.r),
            ("grid_rad_s[0]", self.grid_rad_s[0]),
            ("grid_rad_s[1]", self.grid_rad_s[1]),
            ("hold_s", self.hold_s),
            ("step_time_s", self.step_time_s),
        ] {
            positive(field, v)?;
        }
        if self.grid_rad_s[1] <= self.grid_rad_s[0] {
            return Err(StudyError::InvalidValue {
                field: "grid_rad_s[1]".into(),
                value: self.grid_rad_s[1],
                expected: "> grid_rad_s[0]",
            });
        }
        if self.grid_points < 10 {
            return Err(StudyError::InvalidValue {
                field: "grid_points".into(),
                value: self.grid_points as f64,
                expected: ">= 10",
            });
        }
        if !(self.step_deg.is_finite() && self.step_deg != 0.0) {
            return Err(StudyError::InvalidValue {
                field: "step_deg".into(),
                value: self.step_deg,
                expected: "finite and non-zero",
            });
        }
        if self.seeds.is_empty() {
            return Err(StudyError::InvalidValue {
                field: "seeds".into(),
                value: 0.0,
                expected: "at least one seed",
            });
        }
        if self.turbines.is_empty() {
            return Err(StudyError::InvalidValue {
                field: "turbines".into(),
                value: 0.0,
                expected: "at least one turbine",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every name in [`STUDY_KEYS`] is a section `StudyFile` reads (an entry for a field that
    /// does not exist would be refused by serde), and nothing else passes the key check.
    #[test]
    fn study_keys_are_the_study_file_sections() {
        let mut table = toml::Table::new();
        for key in STUDY_KEYS {
            let value = match key {
                "seed" => toml::Value::Integer(3),
                "faults" => toml::Value::Array(Vec::new()),
                _ => toml::Value::Table(toml::Table::new()),
            };
            table.insert(key.into(), value);
        }
        let file: StudyFile = typed("study", toml::Value::Table(table)).unwrap();
        assert_eq!(file.seed, 3);
        let case = "[farm]\nturbine_type = \"dtu_10MW\"\nlayout_x_m = [0.0]\nlayout_y_m = [0.0]\n";
        let e = StudyConfig::from_toml_str(&format!("{case}[sweeep]\n"), Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("sweeep") && e.contains("simulation") && e.contains("flow"),
            "{e}"
        );
    }
}
