//! What a [`crate::Simulation`] is built from: [`SimConfig`] (farm, wake model, inflow, plant,
//! sensors) and [`LidarConfig`], and their validation.

use floris_core::wake::gch::GchTerms;
use floris_core::wake::velocity::VelocityModel;
use floris_core::{Farm, FarmModel, FlorisError, FlowConditions, WakeModel};
use lidar_fit::{NoiseModel, ScanPattern};

use crate::actuator::YawActuatorConfig;
use crate::drift::DirectionDrift;
use crate::error::{SimError, finite, non_negative, positive};
use crate::inflow::{Domain, InflowEvent, MeanWindSeries};
use crate::meander::sigma_y_m;
use crate::rotor::MAX_ROTOR_GRID_POINTS;
use crate::turbulence::TurbulenceConfig;

/// Default half-width of the steered lidar scan line ([`LidarConfig::steered_half_width_d`]),
/// in rotor diameters.
pub const STEERED_SCAN_HALF_WIDTH_D: f64 = 2.0;
/// Default number of focus points on the steered lidar scan line
/// ([`LidarConfig::steered_points`]; D/12 apart at the default width).
pub const STEERED_SCAN_POINTS: usize = 49;

/// A simulated nacelle lidar on every turbine.
#[derive(Debug, Clone, PartialEq)]
pub struct LidarConfig {
    /// Scan pattern in the lidar frame, fixed to the nacelle. `None` (the default) steers the
    /// beams instead, as a scanning lidar does: `steered_points` focus points on a line
    /// across the *mean wind*, ±`steered_half_width_d` D about the wind-frame axis
    /// through the hub, at the true wake centre's distance (`wake_centre_distance_d`, 3 D) downstream
    /// in the wind frame, at hub height. At 30° yaw a nacelle-fixed line (lidar-fit's
    /// `ScanPattern::default_for_rotor`, ±1.5 D at 3 D along the rotor axis) samples the wake at
    /// 2.6 D downstream and barely covers it under a cross-wind; the steered line measures where
    /// the truth is defined. See docs/wake-dyn-sim.md.
    pub pattern: Option<ScanPattern>,
    /// Half-width of the steered line (`pattern: None`), in rotor diameters (default
    /// [`STEERED_SCAN_HALF_WIDTH_D`]); unused with a fixed `pattern`.
    pub steered_half_width_d: f64,
    /// Focus points on the steered line, at least 2 (default [`STEERED_SCAN_POINTS`]); unused
    /// with a fixed `pattern`.
    pub steered_points: usize,
    /// Time between scans (s).
    pub scan_period_s: f64,
    /// Noise and dropouts of single measurements (lidar-fit's model: each focus point lost
    /// or noisy on its own).
    pub noise: NoiseModel,
    /// Probability that a whole scan is lost (every speed NaN; the scan is still `fresh`),
    /// drawn per scan from each lidar's own stream, in [0, 1] (default 0). A scan kept is the
    /// same bits whatever this probability.
    pub scan_dropout_probability: f64,
}

impl Default for LidarConfig {
    fn default() -> Self {
        Self {
            pattern: None,
            steered_half_width_d: STEERED_SCAN_HALF_WIDTH_D,
            steered_points: STEERED_SCAN_POINTS,
            scan_period_s: 1.0,
            noise: NoiseModel::NONE,
            scan_dropout_probability: 0.0,
        }
    }
}

impl LidarConfig {
    /// Checks the scan settings (the pattern and the noise model are checked by lidar-fit
    /// when the lidars are built and the noise applied).
    fn validate(&self) -> Result<(), SimError> {
        positive("lidar.scan_period_s", self.scan_period_s)?;
        positive("lidar.steered_half_width_d", self.steered_half_width_d)?;
        if self.steered_points < 2 {
            return Err(SimError::OutOfRange {
                field: "lidar.steered_points".into(),
                value: self.steered_points as f64,
                expected: ">= 2",
            });
        }
        let p = finite(
            "lidar.scan_dropout_probability",
            self.scan_dropout_probability,
        )?;
        if !(0.0..=1.0).contains(&p) {
            return Err(SimError::OutOfRange {
                field: "lidar.scan_dropout_probability".into(),
                value: p,
                expected: "in [0, 1]",
            });
        }
        Ok(())
    }
}

/// Everything a [`Simulation`](crate::Simulation) needs. Start from [`SimConfig::new`] and change fields.
#[derive(Debug, Clone)]
pub struct SimConfig {
    /// Layout and turbines (floris-core).
    pub farm: Farm,
    /// Wake equations (floris-core; FLORIS's classic Gauss by default). The velocity deficit
    /// must be `gauss` ([`SimConfig::check_wake_model`]).
    pub wake: WakeModel,
    /// The Gauss-Curl Hybrid terms (floris-core's `gch`; all off by default, the classic
    /// model): secondary steering, yaw-added recovery and transverse velocities, from the
    /// vortices the OPs carry (docs/wake-dyn-sim.md).
    pub gch: GchTerms,
    /// n of the n×n rotor points (FLORIS's `turbine_grid_points`).
    pub rotor_grid_points: usize,
    /// Mean wind speed at the reference height and direction over time.
    pub mean_wind: MeanWindSeries,
    /// Ambient turbulence intensity (fraction); sets the wake expansion and, when
    /// `turbulence` is on, σ_u = TI · U.
    pub turbulence_intensity: f64,
    /// Power-law shear exponent.
    pub wind_shear: f64,
    /// Air density (kg/m³).
    pub air_density_kg_m3: f64,
    /// Reference height of the mean speed (m); `None` = the farm's mean hub height (FLORIS).
    pub reference_wind_height_m: Option<f64>,
    /// Events entering at the inflow boundary (e.g. the paper's cross-wind).
    pub events: Vec<InflowEvent>,
    /// Synthetic turbulence; `None` for laminar inflow.
    pub turbulence: Option<TurbulenceConfig>,
    /// Yaw drives.
    pub actuator: YawActuatorConfig,
    /// Nacelle lidars; `None` for none.
    pub lidar: Option<LidarConfig>,
    /// Domain; `None` = the layout's bounding box grown by 8 rotor diameters.
    pub domain: Option<Domain>,
    /// Initial yaw of every turbine against the mean wind at t = 0 (deg); `None` = all 0.
    pub initial_yaw_deg: Option<Vec<f64>>,
    /// Downstream distance of the reported wake centre, in rotor diameters (paper: 3).
    pub wake_centre_distance_d: f64,
    /// Scales the wakes' yaw deflection (default 1): a plant whose deflection differs from the
    /// model's, for studies of model mismatch. The truth (`wake_centre_m`) includes it.
    pub deflection_scale: f64,
    /// Scales the wakes' expansion rates (default 1): the Gauss velocity deficit's and the
    /// Gauss deflection's `ka` and `kb` (k = ka·TI + kb), so that the plant's wakes widen
    /// and recover faster (> 1) or slower (< 1) than the model's, for studies of model
    /// mismatch. Must be > 0. The wake equations stay floris-core's, with these parameters.
    pub expansion_scale: f64,
    /// The bias of every turbine's wind vane (deg, default 0; > 0: the measured direction
    /// clockwise of the true): the measured local wind direction and the measured yaw
    /// misalignment (the relative wind) are offset by it, and each lidar's steered scan is
    /// aimed across the mean direction the turbine measures. |bias| < 180.
    pub vane_bias_deg: f64,
    /// The inflow direction drifting at the inflow boundary and travelling downstream with
    /// the mean wind (default none).
    pub direction_drift: Option<DirectionDrift>,
    /// Runs the turbulence of the seed with every fluctuation negated (u' → −u', v' → −v',
    /// their wake-scale part likewise; the meander profile σ_m stays that of the field as
    /// drawn): the antithetic partner of the run with the same seed, whose slow lateral
    /// offset has the other sign (default false).
    pub antithetic_turbulence: bool,
}

/// The values [`SimConfig::validate`] resolves from the defaults it was given.
#[derive(Debug, Clone)]
pub(crate) struct Resolved {
    /// Reference height of the mean speed (m).
    pub reference_height_m: f64,
    /// The domain, with every turbine inside.
    pub domain: Domain,
    /// Initial yaw of every turbine (deg).
    pub initial_yaw_deg: Vec<f64>,
}

impl SimConfig {
    /// A laminar, lidar-less simulation of `farm` in the constant inflow `flow`
    /// (floris-core's conditions), with FLORIS's wake model and a 3×3 rotor grid.
    pub fn new(farm: Farm, flow: &FlowConditions) -> Result<Self, SimError> {
        Ok(Self {
            farm,
            wake: WakeModel::default(),
            gch: GchTerms::CLASSIC,
            rotor_grid_points: 3,
            mean_wind: MeanWindSeries::constant(flow.wind_speed_mps, flow.wind_direction_deg)?,
            turbulence_intensity: flow.turbulence_intensity,
            wind_shear: flow.wind_shear,
            air_density_kg_m3: flow.air_density_kg_m3,
            reference_wind_height_m: flow.reference_wind_height_m,
            events: Vec::new(),
            turbulence: None,
            actuator: YawActuatorConfig::default(),
            lidar: None,
            domain: None,
            initial_yaw_deg: None,
            wake_centre_distance_d: floris_core::optimize::WAKE_CENTRE_DISTANCE_D,
            deflection_scale: 1.0,
            expansion_scale: 1.0,
            vane_bias_deg: 0.0,
            direction_drift: None,
            antithetic_turbulence: false,
        })
    }

    /// Checks that the simulator can run the wake model: floris-core's checks of the model
    /// and its GCH terms, and a `gauss` velocity deficit. The simulator evaluates a wake
    /// pointwise from the state interpolated along its chain: TurbOPark's wake integral
    /// (`turbopark`), `cc`'s cumulative sum over the rotors upstream and `empirical_gauss`'s
    /// own solver have no such form; top-hat `jensen` has, but the meandering frame narrows a
    /// Gaussian cross-section and a top hat has no width to narrow; `turboparkgauss` ignores
    /// the deflection (docs/wake-dyn-sim.md). [`Simulation::new`](crate::Simulation::new) calls it.
    pub fn check_wake_model(&self) -> Result<(), SimError> {
        FarmModel {
            wake: self.wake,
            gch: self.gch,
            ..FarmModel::default()
        }
        .validate()?;
        let velocity = &self.wake.velocity;
        if !matches!(velocity, VelocityModel::Gauss(_)) {
            return Err(FlorisError::Unsupported {
                option: "wake.model_strings.velocity_model".into(),
                value: velocity.name().into(),
                hint: "the dynamic simulator (wake-dyn-sim) runs the Gaussian deficit `gauss` only (classic or with the GCH terms): TurbOPark's wake integral, `cc`'s cumulative sum and `empirical_gauss`'s own solver have no observation-point form, top-hat `jensen` has no Gaussian width for the meandering frame, and `turboparkgauss` ignores deflection — use them for eval/optimize/table",
            }
            .into());
        }
        Ok(())
    }

    /// The plant's wake equations: [`Self::wake`] with the expansion rates `ka`, `kb` of the
    /// Gauss velocity deficit and the Gauss deflection scaled by [`Self::expansion_scale`]
    /// (floris-core's `WakeModel::with_expansion_scale`, what its `FarmModel::expansion_scale`
    /// means; × 1, the default, is the model's parameters bit for bit). Other deflection
    /// models keep their parameters.
    pub fn plant_wake(&self) -> WakeModel {
        self.wake.with_expansion_scale(self.expansion_scale)
    }

    /// Checks every setting (the turbulence's when the field is generated, the lidar pattern
    /// and noise when the lidars are built), and resolves the defaults left as `None`.
    pub(crate) fn validate(&self) -> Result<Resolved, SimError> {
        let n = self.farm.len();
        non_negative("turbulence_intensity", self.turbulence_intensity)?;
        finite("wind_shear", self.wind_shear)?;
        positive("air_density_kg_m3", self.air_density_kg_m3)?;
        positive("wake_centre_distance_d", self.wake_centre_distance_d)?;
        non_negative("deflection_scale", self.deflection_scale)?;
        positive("expansion_scale", self.expansion_scale)?;
        finite("vane_bias_deg", self.vane_bias_deg)?;
        if self.vane_bias_deg.abs() >= 180.0 {
            return Err(SimError::OutOfRange {
                field: "vane_bias_deg".into(),
                value: self.vane_bias_deg,
                expected: "inside (-180, 180)",
            });
        }
        if let Some(d) = &self.direction_drift {
            d.validate()?;
        }
        self.check_wake_model()?;
        self.actuator.validate()?;
        if self.rotor_grid_points == 0 || self.rotor_grid_points > MAX_ROTOR_GRID_POINTS {
            return Err(SimError::OutOfRange {
                field: "rotor_grid_points".into(),
                value: self.rotor_grid_points as f64,
                expected: "in 1..=16",
            });
        }
        let reference_height_m = match self.reference_wind_height_m {
            Some(h) => positive("reference_wind_height_m", h)?,
            None => self.farm.mean_hub_height_m(),
        };
        let domain = self.domain_or_default();
        domain.validate()?;
        for k in 0..n {
            let (x, y) = (self.farm.layout_x_m()[k], self.farm.layout_y_m()[k]);
            if !domain.contains([x, y]) {
                return Err(SimError::TurbineOutsideDomain {
                    index: k,
                    x_m: x,
                    y_m: y,
                    x_min_m: domain.x_min_m,
                    x_max_m: domain.x_max_m,
                    y_min_m: domain.y_min_m,
                    y_max_m: domain.y_max_m,
                });
            }
        }
        let initial_yaw_deg = self.initial_yaw_deg.clone().unwrap_or_else(|| vec![0.0; n]);
        check_angle_list("initial_yaw_deg", &initial_yaw_deg, n)?;
        for (i, e) in self.events.iter().enumerate() {
            e.validate(i)?;
        }
        if let Some(l) = &self.lidar {
            l.validate()?;
        }
        Ok(Resolved {
            reference_height_m,
            domain,
            initial_yaw_deg,
        })
    }

    /// The domain given, or the layout's bounding box grown by 8 of its largest rotor
    /// diameters.
    fn domain_or_default(&self) -> Domain {
        let farm = &self.farm;
        let d_max = (0..farm.len())
            .map(|k| farm.turbine(k).rotor_diameter_m)
            .fold(0.0, f64::max);
        self.domain
            .unwrap_or_else(|| Domain::around(farm.layout_x_m(), farm.layout_y_m(), 8.0 * d_max))
    }

    /// The default wake-scale filter: the steady wake's own lateral width σ_y (the plant's,
    /// [`Self::plant_wake`]), 5 D behind the first turbine, unyawed, at the hub speed `hub_speed_mps` — the wake's centroid moves
    /// with v' averaged over its cross-section. 5 D: midway between the 3 D where the wake
    /// centre is measured and the 7 D where it meets the next rotor. An isotropic Gaussian of
    /// this σ also low-passes along the wind at a wavelength of ≈ 3 D, the order of DWM's
    /// U/(2D) cut-off.
    pub(crate) fn default_meander_filter_m(&self, hub_speed_mps: f64) -> Result<f64, SimError> {
        use floris_core::wake::velocity::VelocityDeficit;
        let t = self.farm.turbine(0);
        let op = t.operating_point(hub_speed_mps, 0.0, self.air_density_kg_m3);
        let source = floris_core::WakeSource {
            rotor_diameter_m: t.rotor_diameter_m,
            thrust_coefficient: op.thrust_coefficient,
            axial_induction: op.axial_induction,
            yaw_rad: 0.0,
            turbulence_intensity: self.turbulence_intensity,
            ambient_turbulence_intensity: self.turbulence_intensity,
            hub_height_m: t.hub_height_m,
            tilt_rad: 0.0,
            wake_induced_mixing: 0.0,
        };
        let v = &self.plant_wake().velocity;
        v.slice(&v.prepare(&source), 5.0 * t.rotor_diameter_m)
            .as_ref()
            .and_then(sigma_y_m)
            .ok_or(SimError::OutOfRange {
                field: "turbulence.meander_filter_sigma_m".into(),
                value: f64::NAN,
                expected: "given: the wake model has no lateral Gaussian width to derive it from",
            })
    }
}

/// Checks a list of angles (yaws or headings): one per turbine, each finite.
pub(crate) fn check_angle_list(field: &str, angle_deg: &[f64], n: usize) -> Result<(), SimError> {
    if angle_deg.len() != n {
        return Err(SimError::LengthMismatch {
            field: field.into(),
            got: angle_deg.len(),
            expected: n,
        });
    }
    for (k, &y) in angle_deg.iter().enumerate() {
        finite(format!("{field}[{k}]"), y)?;
    }
    Ok(())
}
