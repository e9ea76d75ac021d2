//! The simulation: configuration, the step loop and the measurements a controller sees.

use floris_core::count;
use floris_core::grid::rotor_point_offset_m;
use floris_core::wake::combination::Combination;
use floris_core::wake::gch::{self, GchTerms};
use floris_core::wake::turbulence::{self, AddedTurbulence};
use floris_core::wake::velocity::VelocityModel;
use floris_core::{Farm, FarmModel, FlorisError, FlowConditions, WakeModel};
use lidar_fit::{Lidar, NoiseModel, ScanPattern, wind_angle_in_lidar_frame_deg};
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::actuator::{YawActuator, YawActuatorConfig, wrap_pi};
use crate::chain::{Chain, ChainPosition, ObservationPoint, OpState};
use crate::error::{SimError, finite, non_negative, positive};
use crate::field::{FlowSnapshot, MeanNow, Shedder, WindField};
use crate::inflow::{Domain, InflowEvent, MeanWind, MeanWindSeries, TravellingEvent, dot};
use crate::meander::{MeanderProfile, sigma_y_m};
use crate::turbulence::{Meander, TurbulenceConfig, TurbulenceField};

/// Largest n of the n×n rotor grid: floris-core's.
const MAX_ROTOR_GRID_POINTS: usize = floris_core::grid::MAX_TURBINE_GRID_POINTS;

/// Default half-width of the steered lidar scan line ([`LidarConfig::steered_half_width_d`]),
/// in rotor diameters.
pub const STEERED_SCAN_HALF_WIDTH_D: f64 = 2.0;
/// Default number of focus points on the steered lidar scan line
/// ([`LidarConfig::steered_points`]; D/12 apart at the default width).
pub const STEERED_SCAN_POINTS: usize = 49;

/// Most points of one [`Simulation::snapshot`] (10⁸: 1.6 GB of wind vectors).
pub const MAX_SNAPSHOT_POINTS: usize = 100_000_000;
/// Most OPs reserved per chain up front (a chain may grow past it).
const MAX_RESERVED_OPS: usize = 100_000;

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
    /// Noise and dropouts.
    pub noise: NoiseModel,
}

impl Default for LidarConfig {
    fn default() -> Self {
        Self {
            pattern: None,
            steered_half_width_d: STEERED_SCAN_HALF_WIDTH_D,
            steered_points: STEERED_SCAN_POINTS,
            scan_period_s: 1.0,
            noise: NoiseModel::NONE,
        }
    }
}

/// Everything a [`Simulation`] needs. Start from [`SimConfig::new`] and change fields.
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
        })
    }

    /// Checks that the simulator can run the wake model: floris-core's checks of the model
    /// and its GCH terms, and a `gauss` velocity deficit. The simulator evaluates a wake
    /// pointwise from the state interpolated along its chain: TurbOPark's wake integral
    /// (`turbopark`), `cc`'s cumulative sum over the rotors upstream and `empirical_gauss`'s
    /// own solver have no such form; top-hat `jensen` has, but the meandering frame narrows a
    /// Gaussian cross-section and a top hat has no width to narrow; `turboparkgauss` ignores
    /// the deflection (docs/wake-dyn-sim.md). [`Simulation::new`] calls it.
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
}

/// What one turbine reports after a step.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct TurbineMeasurement {
    /// Electrical power (W).
    pub power_w: f64,
    /// Yaw misalignment against the local flow at the rotor, FLORIS sign (deg).
    pub yaw_deg: f64,
    /// Meteorological direction the nacelle faces (deg).
    pub nacelle_direction_deg: f64,
    /// Meteorological direction of the rotor-averaged local flow (deg).
    pub local_wind_direction_deg: f64,
    /// Cubic mean of the rotor-point speeds (m/s).
    pub rotor_average_velocity_mps: f64,
    /// The speed fed to the power table (m/s).
    pub rotor_effective_velocity_mps: f64,
    /// Ct·cos γ.
    pub thrust_coefficient: f64,
    /// Axial induction.
    pub axial_induction: f64,
    /// Turbulence intensity at the rotor (ambient with wake-added, with GCH's yaw-added
    /// mixing: FLORIS's `get_turbine_TIs`).
    pub turbulence_intensity: f64,
    /// Truth: the wake centre's lateral offset y' (turbine frame of the current mean wind)
    /// at the configured distance downstream (m); NaN until the wake has reached it.
    pub wake_centre_m: f64,
}

/// One lidar's latest scan.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LidarScan {
    /// When it was taken (s).
    pub time_s: f64,
    /// Whether it was taken in the step just done.
    pub fresh: bool,
    /// Line-of-sight speeds, one per focus point; NaN for a dropout (m/s).
    pub vlos_mps: Vec<f64>,
}

/// Everything a controller sees after a step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Measurements {
    /// Simulation time (s).
    pub time_s: f64,
    /// One per turbine, layout order.
    pub turbines: Vec<TurbineMeasurement>,
    /// Sum of the turbine powers (W).
    pub farm_power_w: f64,
    /// One per turbine when lidars are configured, else empty.
    pub lidars: Vec<LidarScan>,
}

/// Per-turbine geometry fixed at construction.
#[derive(Debug, Clone)]
struct Rotor {
    position_m: [f64; 2],
    hub_height_m: f64,
    diameter_m: f64,
    /// Rotor points: (lateral offset along y', height) (m), and their shear factors.
    points: Vec<(f64, f64, f64)>,
    /// n of the n×n grid: `points[iy * n + iz]`, iy across, iz up.
    grid_points: usize,
    /// The heights of a column of the grid (the same for each), `iz` up (m).
    column_z_m: Vec<f64>,
    /// Per height of a column: the free stream's shear du/dz per unit of the mean speed at
    /// the reference height, `α·(1/z_ref)^α·z^(α−1)` (1/m; GCH's decay).
    column_shear_gradient_per_m: Vec<f64>,
    hub_shear_factor: f64,
}

/// Per-step scratch, allocated once.
#[derive(Debug, Clone, Default)]
struct Scratch {
    speeds_mps: Vec<f64>,
    /// Per upstream chain: rotor points inside its wake (FLORIS's overlap count).
    overlap: Vec<usize>,
    /// Per upstream chain: summed downstream distance of the located rotor points, and count.
    distance_sum_m: Vec<f64>,
    located: Vec<usize>,
    /// Per upstream chain × rotor point: lateral offset from the chain (m), NaN if not located.
    lateral_m: Vec<f64>,
    /// The state of the added-turbulence source per chain (at the rotor's distance).
    state: Vec<OpState>,
    /// GCH: the sums over the rotor's points of the transverse velocities (Σ v, Σ max(w, 0))
    /// the other turbines' vortices induce there (m/s).
    transverse_sum_mps: (f64, f64),
    point_ti: Vec<f64>,
    /// Per lidar: the chains that may reach its scan (indices).
    candidates: Vec<Vec<usize>>,
}

/// The dynamic wake simulation. See the crate documentation.
#[derive(Debug, Clone)]
pub struct Simulation {
    farm: Farm,
    air_density_kg_m3: f64,
    field: WindField,
    domain: Domain,
    rotors: Vec<Rotor>,
    actuator: YawActuatorConfig,
    pub(crate) actuators: Vec<YawActuator>,
    pub(crate) faults: crate::faults::PlantFaults,
    states: Vec<OpState>,
    /// The mean of the shear factor over every rotor point of the farm: FLORIS's `U∞` is the
    /// mean wind speed times it.
    mean_shear_factor: f64,
    wake_centre_distance_m: Vec<f64>,
    lidars: Vec<Lidar>,
    lidar_rngs: Vec<ChaCha8Rng>,
    lidar_config: Option<LidarConfig>,
    /// The wind angle (lidar frame, deg) each steered lidar's focus points were last set for.
    lidar_steer_deg: Vec<f64>,
    /// Per lidar: whether it scans ([`Self::set_lidar_scanning`]).
    lidar_scanning: Vec<bool>,
    next_scan_s: f64,
    measurements: Measurements,
    scratch: Scratch,
}

impl Simulation {
    /// Builds the simulation at t = 0 (wakes start to grow from the rotors). Every random
    /// stream (turbulence, lidar noise) derives from `seed`.
    pub fn new(config: SimConfig, seed: u64) -> Result<Self, SimError> {
        let c = config;
        let n = c.farm.len();
        non_negative("turbulence_intensity", c.turbulence_intensity)?;
        finite("wind_shear", c.wind_shear)?;
        positive("air_density_kg_m3", c.air_density_kg_m3)?;
        positive("wake_centre_distance_d", c.wake_centre_distance_d)?;
        non_negative("deflection_scale", c.deflection_scale)?;
        c.check_wake_model()?;
        c.actuator.validate()?;
        if c.rotor_grid_points == 0 || c.rotor_grid_points > MAX_ROTOR_GRID_POINTS {
            return Err(SimError::OutOfRange {
                field: "rotor_grid_points".into(),
                value: c.rotor_grid_points as f64,
                expected: "in 1..=16",
            });
        }
        let reference_height_m = match c.reference_wind_height_m {
            Some(h) => positive("reference_wind_height_m", h)?,
            None => c.farm.mean_hub_height_m(),
        };
        let d_max = (0..n)
            .map(|k| c.farm.turbine(k).rotor_diameter_m)
            .fold(0.0, f64::max);
        let domain = c.domain.unwrap_or_else(|| {
            Domain::around(c.farm.layout_x_m(), c.farm.layout_y_m(), 8.0 * d_max)
        });
        domain.validate()?;
        for k in 0..n {
            let (x, y) = (c.farm.layout_x_m()[k], c.farm.layout_y_m()[k]);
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
        let initial_yaw_deg = c.initial_yaw_deg.clone().unwrap_or_else(|| vec![0.0; n]);
        check_yaw_list("initial_yaw_deg", &initial_yaw_deg, n)?;
        for (i, e) in c.events.iter().enumerate() {
            e.validate(i)?;
        }

        let mean0 = c.mean_wind.at(0.0);
        let shear = |z: f64| (z / reference_height_m).powf(c.wind_shear);
        let span = (domain.x_max_m - domain.x_min_m).hypot(domain.y_max_m - domain.y_min_m);
        let (turbulence, meander) = match (&c.turbulence, c.turbulence_intensity > 0.0) {
            (Some(t), true) => {
                t.validate()?;
                let wake_scale = t.meander == Meander::WakeScale;
                let filter = match (wake_scale, t.meander_filter_sigma_m) {
                    (false, _) => None,
                    (true, Some(s)) => Some(s),
                    (true, None) => Some(default_meander_filter_m(
                        &c,
                        mean0.speed_mps * shear(c.farm.turbine(0).hub_height_m),
                    )?),
                };
                let field = TurbulenceField::generate_with_meander(
                    t,
                    c.turbulence_intensity * mean0.speed_mps,
                    [
                        domain.x_max_m - domain.x_min_m,
                        domain.y_max_m - domain.y_min_m,
                    ],
                    seed,
                    filter,
                )?;
                let profile = wake_scale.then(|| {
                    MeanderProfile::derive(
                        &field,
                        mean0.speed_mps * shear(c.farm.turbine(0).hub_height_m),
                        mean0.speed_mps,
                        span,
                        1.0,
                    )
                });
                (Some(field), profile)
            }
            _ => (None, None),
        };
        let events = c
            .events
            .iter()
            .map(|&e| TravellingEvent::new(e, &c.mean_wind, &domain))
            .collect();

        let ng = c.rotor_grid_points;
        let rotors: Vec<Rotor> = (0..n)
            .map(|k| {
                let t = c.farm.turbine(k);
                // FLORIS's turbine grid: n×n points over ±D/4 in y' and z about the hub.
                let offset = |i: usize| rotor_point_offset_m(t.rotor_diameter_m, ng, i);
                let points = (0..ng)
                    .flat_map(|iy| (0..ng).map(move |iz| (iy, iz)))
                    .map(|(iy, iz)| {
                        let z = t.hub_height_m + offset(iz);
                        (offset(iy), z, shear(z))
                    })
                    .collect();
                let column_z_m: Vec<f64> = (0..ng).map(|iz| t.hub_height_m + offset(iz)).collect();
                // floris-core's du/dz of a unit reference speed.
                let unit_wind = FlowConditions {
                    wind_speed_mps: 1.0,
                    wind_shear: c.wind_shear,
                    ..FlowConditions::default()
                };
                let column_shear_gradient_per_m = column_z_m
                    .iter()
                    .map(|&z| unit_wind.shear_at_height_per_s(z, reference_height_m))
                    .collect();
                Rotor {
                    position_m: [c.farm.layout_x_m()[k], c.farm.layout_y_m()[k]],
                    hub_height_m: t.hub_height_m,
                    diameter_m: t.rotor_diameter_m,
                    points,
                    grid_points: ng,
                    column_z_m,
                    column_shear_gradient_per_m,
                    hub_shear_factor: shear(t.hub_height_m),
                }
            })
            .collect();
        let shedders = rotors
            .iter()
            .enumerate()
            .map(|(k, r)| Shedder {
                rotor_diameter_m: r.diameter_m,
                hub_height_m: r.hub_height_m,
                tsr: c.farm.turbine(k).tsr,
            })
            .collect();
        let point_count: usize = rotors.iter().map(|r| r.points.len()).sum();
        let mean_shear_factor = rotors
            .iter()
            .flat_map(|r| r.points.iter().map(|&(_, _, shear)| shear))
            .sum::<f64>()
            / point_count as f64;
        // Enough OPs to cross the domain at a third of the mean speed with 1 s steps: a
        // reservation only (a chain grows past it), bounded so a near-calm start cannot ask
        // for terabytes.
        let capacity = ((3.0 * span / mean0.speed_mps).ceil() as usize + 2).min(MAX_RESERVED_OPS);

        let field = WindField {
            wake: c.wake,
            gch: c.gch,
            ambient_ti: c.turbulence_intensity,
            wind_shear: c.wind_shear,
            reference_height_m,
            series: c.mean_wind.clone(),
            events,
            turbulence,
            meander,
            deflection_scale: c.deflection_scale,
            turbulence_offset_m: [0.0, 0.0],
            turbulence_axes: {
                let m = MeanNow::new(mean0);
                [m.unit, m.normal]
            },
            time_s: 0.0,
            mean: MeanNow::new(mean0),
            shedders,
            chains: (0..n).map(|_| Chain::with_capacity(capacity)).collect(),
            prune: true,
            // OPs leave at the domain's edge: a path four times its diagonal is far beyond
            // any chain's (past it nothing is skipped).
            deflection_bound_distance_m: 4.0 * span,
        };
        let actuators = initial_yaw_deg
            .iter()
            .map(|&y| YawActuator::new(mean0.direction_deg - c.actuator.saturate_deg(y)))
            .collect();

        let (lidars, lidar_rngs) = match &c.lidar {
            Some(l) => {
                positive("lidar.scan_period_s", l.scan_period_s)?;
                positive("lidar.steered_half_width_d", l.steered_half_width_d)?;
                if l.steered_points < 2 {
                    return Err(SimError::OutOfRange {
                        field: "lidar.steered_points".into(),
                        value: l.steered_points as f64,
                        expected: ">= 2",
                    });
                }
                let mut lidars = Vec::with_capacity(n);
                let mut rngs = Vec::with_capacity(n);
                for (k, rotor) in rotors.iter().enumerate() {
                    let pattern = match &l.pattern {
                        Some(p) => p.clone(),
                        // Steered at the first scan; the nacelle faces the wind until then.
                        None => steered_pattern(
                            l,
                            c.wake_centre_distance_d * rotor.diameter_m,
                            rotor.diameter_m,
                            0.0,
                        ),
                    };
                    let position =
                        Point3::new(rotor.position_m[0], rotor.position_m[1], rotor.hub_height_m);
                    lidars.push(Lidar::new(position, 0.0, &pattern)?);
                    // One independent ChaCha8 stream per lidar; stream 0 is the turbulence's.
                    let mut rng = ChaCha8Rng::seed_from_u64(seed);
                    rng.set_stream(k as u64 + 1);
                    rngs.push(rng);
                }
                (lidars, rngs)
            }
            None => (Vec::new(), Vec::new()),
        };

        let np = ng * ng;
        let mut sim = Self {
            wake_centre_distance_m: rotors
                .iter()
                .map(|r| c.wake_centre_distance_d * r.diameter_m)
                .collect(),
            farm: c.farm,
            air_density_kg_m3: c.air_density_kg_m3,
            field,
            domain,
            rotors,
            actuator: c.actuator,
            actuators,
            faults: crate::faults::PlantFaults::new(n),
            states: vec![OpState::classic(0.0, 0.0, 0.0, c.turbulence_intensity); n],
            mean_shear_factor,
            lidars,
            lidar_rngs,
            lidar_steer_deg: vec![f64::NAN; n],
            lidar_scanning: vec![true; n],
            lidar_config: c.lidar,
            next_scan_s: 0.0,
            measurements: Measurements {
                time_s: 0.0,
                turbines: vec![TurbineMeasurement::default(); n],
                farm_power_w: 0.0,
                lidars: Vec::new(),
            },
            scratch: Scratch {
                speeds_mps: vec![0.0; np],
                overlap: vec![0; n],
                distance_sum_m: vec![0.0; n],
                located: vec![0; n],
                lateral_m: vec![f64::NAN; n * np],
                state: vec![OpState::classic(0.0, 0.0, 0.0, 0.0); n],
                transverse_sum_mps: (0.0, 0.0),
                point_ti: vec![0.0; np],
                candidates: vec![Vec::with_capacity(n); n],
            },
        };
        sim.measurements.lidars = sim
            .lidars
            .iter()
            .map(|l| LidarScan {
                time_s: 0.0,
                fresh: false,
                vlos_mps: vec![f64::NAN; l.len()],
            })
            .collect();
        sim.update_turbines_and_emit()?;
        Ok(sim)
    }

    /// Advances the simulation by `dt_s` with the yaw commands `yaw_commands_deg` (one per
    /// turbine, FLORIS sign, against the current mean wind direction; saturated to the
    /// actuator bounds and followed at its rate limit), and returns what the sensors saw.
    ///
    /// Bad arguments are rejected before anything changes. A yaw misalignment of 90° or more
    /// (the wind turned faster than the drive follows) is an error raised mid-step: the
    /// simulation should not be stepped further after it.
    pub fn step(&mut self, dt_s: f64, yaw_commands_deg: &[f64]) -> Result<&Measurements, SimError> {
        positive("dt_s", dt_s)?;
        check_yaw_list("yaw_commands_deg", yaw_commands_deg, self.farm.len())?;

        // Actuators follow the commands against the mean direction at the start of the step.
        let max_step_rad = self.actuator.rate_limit_deg_s.to_radians() * dt_s;
        let mean_dir = self.field.mean.direction_rad;
        for (a, &cmd) in self.actuators.iter_mut().zip(yaw_commands_deg) {
            a.advance(
                mean_dir - self.actuator.saturate_deg(cmd).to_radians(),
                max_step_rad,
            );
        }

        // OPs drift with the ambient wind at their position and hub height.
        // (The ambient wind does not depend on the chains, so they can move out meanwhile.)
        let mut chains = std::mem::take(&mut self.field.chains);
        let field = &self.field;
        for (chain, rotor) in chains.iter_mut().zip(&self.rotors) {
            chain.advect(dt_s, &self.domain, |p| {
                field.advection_mps(p, rotor.hub_shear_factor)
            });
        }
        self.field.chains = chains;
        let m = self.field.mean;
        self.field.turbulence_offset_m[0] += m.speed_mps * m.unit[0] * dt_s;
        self.field.turbulence_offset_m[1] += m.speed_mps * m.unit[1] * dt_s;
        self.field.time_s += dt_s;
        self.field.refresh_mean();

        self.update_turbines_and_emit()?;
        Ok(&self.measurements)
    }

    /// The latest measurements.
    pub fn measurements(&self) -> &Measurements {
        &self.measurements
    }

    /// Simulation time (s).
    pub fn time_s(&self) -> f64 {
        self.field.time_s
    }

    /// The farm simulated.
    pub fn farm(&self) -> &Farm {
        &self.farm
    }

    /// The domain simulated.
    pub fn domain(&self) -> Domain {
        self.domain
    }

    /// Turbine `k`'s lidar (its pose follows the nacelle), if lidars are configured.
    pub fn lidar(&self, k: usize) -> Option<&Lidar> {
        self.lidars.get(k)
    }

    /// Whether turbine `k`'s lidar scans (all do from construction). A caller that reads only
    /// some lidars switches the others off: their scans are half of a 3×3 step's cost. An
    /// idle lidar's scan is never fresh and its noise stream does not advance, so the scans
    /// of the others, and the plant, are the same bits as with every lidar on.
    pub fn set_lidar_scanning(&mut self, k: usize, scanning: bool) -> Result<(), SimError> {
        if k >= self.lidars.len() {
            return Err(SimError::OutOfRange {
                field: "set_lidar_scanning: turbine".into(),
                value: k as f64,
                expected: "the index of a turbine with a lidar (lidars configured)",
            });
        }
        self.lidar_scanning[k] = scanning;
        Ok(())
    }

    /// Turbine `k`'s OP chain, newest first.
    pub fn chain(&self, k: usize) -> Option<&Chain> {
        self.field.chains.get(k)
    }

    /// σ_m(x), the meander the meandering frame subtracts from the steady wake (`None`
    /// unless `[turbulence] meander = "wake_scale"` with turbulence on).
    pub fn meander_profile(&self) -> Option<&MeanderProfile> {
        self.field.meander.as_ref()
    }

    /// The mean wind now (speed at the reference height, meteorological direction).
    pub fn mean_wind_now(&self) -> MeanWind {
        self.field.series.at(self.field.time_s)
    }

    /// Turbine `k`'s rotor points now (FLORIS's grid across the current mean wind): ground
    /// position and height (m). Empty for a turbine index outside the farm.
    pub fn rotor_points_m(&self, k: usize) -> impl Iterator<Item = [f64; 3]> + '_ {
        let normal = self.field.mean.normal;
        self.rotors.get(k).into_iter().flat_map(move |r| {
            r.points.iter().map(move |&(lateral, z, _)| {
                [
                    r.position_m[0] + lateral * normal[0],
                    r.position_m[1] + lateral * normal[1],
                    z,
                ]
            })
        })
    }

    /// Air density (kg/m³).
    pub fn air_density_kg_m3(&self) -> f64 {
        self.air_density_kg_m3
    }

    /// The wind at rotor point `p` of turbine `k` (from [`Self::rotor_points_m`]) as that rotor
    /// sees it: ambient, slowed by every *other* turbine's wake (m/s, ground frame). Beside it
    /// the wake-free ambient wind there.
    pub fn rotor_point_wind_mps(&self, k: usize, p: [f64; 3]) -> ([f64; 2], [f64; 2]) {
        let f = &self.field;
        let a = f.ambient_mps([p[0], p[1]], f.shear_factor(p[2]));
        let speed = a[0].hypot(a[1]);
        let mut total = 0.0;
        for j in (0..f.chains.len()).filter(|&j| j != k) {
            if let Some(at) = f.locate_for_wind(j, [p[0], p[1]]) {
                let fraction = f.located_wake(j, &at).map_or(0.0, |w| f.fraction(&w, p[2]));
                total = f.wake.combination.combine(total, fraction * speed);
            }
        }
        let scale = if speed > 0.0 {
            (speed - total) / speed
        } else {
            1.0
        };
        ([a[0] * scale, a[1] * scale], a)
    }

    /// The wind vector at a point now (ground frame, m/s; no vertical component).
    pub fn wind_at_mps(&self, x_m: f64, y_m: f64, z_m: f64) -> [f64; 3] {
        let [u, v] = self.field.wind_mps([x_m, y_m], z_m);
        [u, v, 0.0]
    }

    /// The ambient (wake-free) wind vector at a point now: mean with shear, events and the
    /// point turbulence (ground frame, m/s; no vertical component).
    pub fn ambient_wind_at_mps(&self, x_m: f64, y_m: f64, z_m: f64) -> [f64; 3] {
        let [u, v] = self
            .field
            .ambient_mps([x_m, y_m], self.field.shear_factor(z_m));
        [u, v, 0.0]
    }

    /// The flow now on a horizontal plane at `z_m`: a grid of `nx × ny` points over
    /// `x_range_m` × `y_range_m` (ground frame).
    pub fn snapshot(
        &self,
        x_range_m: (f64, f64),
        y_range_m: (f64, f64),
        nx: usize,
        ny: usize,
        z_m: f64,
    ) -> Result<FlowSnapshot, SimError> {
        for (field, v) in [
            ("snapshot.x_min_m", x_range_m.0),
            ("snapshot.x_max_m", x_range_m.1),
            ("snapshot.y_min_m", y_range_m.0),
            ("snapshot.y_max_m", y_range_m.1),
        ] {
            finite(field, v)?;
        }
        positive("snapshot.z_m", z_m)?;
        for (field, count) in [("snapshot.nx", nx), ("snapshot.ny", ny)] {
            if count < 2 {
                return Err(SimError::OutOfRange {
                    field: field.into(),
                    value: count as f64,
                    expected: "at least 2",
                });
            }
        }
        let grid = |(lo, hi): (f64, f64), n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
                .collect()
        };
        count::product(
            "snapshot.nx × snapshot.ny",
            nx,
            ny,
            "points",
            MAX_SNAPSHOT_POINTS,
        )?;
        let (xs, ys) = (grid(x_range_m, nx), grid(y_range_m, ny));
        let (mut u, mut v) = (Vec::with_capacity(nx * ny), Vec::with_capacity(nx * ny));
        for &y in &ys {
            for &x in &xs {
                let w = self.field.wind_mps([x, y], z_m);
                u.push(w[0]);
                v.push(w[1]);
            }
        }
        Ok(FlowSnapshot {
            time_s: self.field.time_s,
            x_m: xs,
            y_m: ys,
            z_m,
            u_mps: u,
            v_mps: v,
        })
    }

    /// Rotor speeds, operating points and wake centres of every turbine at the current time,
    /// then one new OP per turbine and, when due, a lidar scan each.
    fn update_turbines_and_emit(&mut self) -> Result<(), SimError> {
        let n = self.rotors.len();
        let mean = self.field.mean;
        let mut farm_power_w = 0.0;
        for k in 0..n {
            let (state, meas) = self.rotor_state(k, &mean);
            // The operation model (cos γ powers) has no meaning at or beyond 90°: the wind has
            // turned faster than the yaw drive can follow. Say so instead of returning NaN.
            if meas.yaw_deg.abs() >= 90.0 {
                return Err(SimError::OutOfRange {
                    field: format!(
                        "turbines[{k}] yaw misalignment (deg) at t = {} s",
                        self.field.time_s
                    ),
                    value: meas.yaw_deg,
                    expected: "inside (-90, 90): the wind turned faster than the yaw drive follows",
                });
            }
            self.states[k] = state;
            farm_power_w += meas.power_w;
            self.measurements.turbines[k] = meas;
        }
        for k in 0..n {
            let rotor = &self.rotors[k];
            let flow = self
                .field
                .advection_mps(rotor.position_m, rotor.hub_shear_factor);
            let speed = flow[0].hypot(flow[1]);
            let direction = if speed > 0.0 {
                [flow[0] / speed, flow[1] / speed]
            } else {
                mean.unit
            };
            let bound = self.field.op_deflection_bound_m(k, &self.states[k]);
            let reach = self.field.op_reach(k, &self.states[k]);
            self.field.chains[k].emit(
                ObservationPoint {
                    position_m: rotor.position_m,
                    direction,
                    distance_m: 0.0,
                    state: self.states[k],
                },
                bound,
                reach,
            );
        }
        for k in 0..n {
            self.measurements.turbines[k].wake_centre_m = self.wake_centre_m(k, &mean);
        }
        self.measurements.time_s = self.field.time_s;
        self.measurements.farm_power_w = farm_power_w;
        self.scan_lidars()
    }

    /// Turbine `k`'s state from its rotor points: FLORIS's rotor averaging, operation model
    /// and wake-added turbulence rules, with the wakes read off the other turbines' chains.
    fn rotor_state(&mut self, k: usize, mean: &MeanNow) -> (OpState, TurbineMeasurement) {
        let field = &self.field;
        let rotors = &self.rotors;
        let rotor = &rotors[k];
        let s = &mut self.scratch;
        let n = self.rotors.len();
        let np = rotor.points.len();
        s.overlap.fill(0);
        s.distance_sum_m.fill(0.0);
        s.located.fill(0);
        s.lateral_m.fill(f64::NAN);
        let mut flow_sum = [0.0, 0.0];
        // The rotor points are a lateral × vertical grid (point p = iy·ng + iz): the points of
        // one column share their ground position, so each chain is located and its wake
        // (cross-section and deflection) evaluated once per column, then taken at each height.
        let ng = rotor.grid_points;
        let mut speed = [0.0; MAX_ROTOR_GRID_POINTS];
        let mut total = [0.0; MAX_ROTOR_GRID_POINTS];
        // GCH: the free stream's shear at a column's heights, for the vortices' decay.
        let transverse = field.gch.transverse_velocities;
        let mut dudz_per_s = [0.0; MAX_ROTOR_GRID_POINTS];
        if transverse {
            for (d, &g) in dudz_per_s
                .iter_mut()
                .zip(&rotor.column_shear_gradient_per_m)
            {
                *d = mean.speed_mps * g;
            }
        }
        s.transverse_sum_mps = (0.0, 0.0);
        for iy in 0..ng {
            let column = &rotor.points[iy * ng..(iy + 1) * ng];
            let lateral = column[0].0;
            let pt = [
                rotor.position_m[0] + lateral * mean.normal[0],
                rotor.position_m[1] + lateral * mean.normal[1],
            ];
            for (iz, &(_, _, shear)) in column.iter().enumerate() {
                let a = field.ambient_mps(pt, shear);
                flow_sum = [flow_sum[0] + a[0], flow_sum[1] + a[1]];
                speed[iz] = (a[0] * a[0] + a[1] * a[1]).sqrt();
                total[iz] = 0.0;
            }
            for j in (0..n).filter(|&j| j != k) {
                // Chain j's vortices at this column, added to the rotor's sums.
                let mut add_transverse = |at: &ChainPosition| {
                    let (v, w) = field.transverse_sums(
                        j,
                        &at.state,
                        at.distance_m,
                        at.lateral_m,
                        &rotor.column_z_m,
                        &dudz_per_s[..ng],
                    );
                    s.transverse_sum_mps.0 += v;
                    s.transverse_sum_mps.1 += w;
                };
                let Some(at) = field.chains[j].locate(pt) else {
                    // GCH's vortices reach from the rotor's plane on, before the chain
                    // starts. Rotors abreast: FLORIS adds each rotor's vortices (at dx = 0) to
                    // those after it in its stable sort, i.e. of higher index.
                    let near = transverse
                        .then(|| field.chains[j].before_start(pt, rotors[j].position_m, j < k))
                        .flatten();
                    if let Some(at) = near {
                        add_transverse(&at);
                    }
                    continue;
                };
                if transverse {
                    // The vortices reach every rotor downstream (no lateral mask in FLORIS).
                    add_transverse(&at);
                }
                let wake = field.located_wake(j, &at);
                for (iz, &(_, z, _)) in column.iter().enumerate() {
                    let p = iy * ng + iz;
                    let fraction = wake.as_ref().map_or(0.0, |w| field.fraction(w, z));
                    let deficit = fraction * speed[iz];
                    if turbulence::counts_as_overlap(deficit) {
                        s.overlap[j] += 1;
                    }
                    total[iz] = field.wake.combination.combine(total[iz], deficit);
                    s.distance_sum_m[j] += at.distance_m;
                    s.located[j] += 1;
                    s.lateral_m[j * np + p] = at.lateral_m;
                    s.state[j] = at.state;
                }
            }
            for iz in 0..ng {
                s.speeds_mps[iy * ng + iz] = speed[iz] - total[iz];
            }
        }

        // Wake-added turbulence, FLORIS's rules: scaled by the area overlap, within 15 D
        // downstream and 2 D of the wake's centreline, combined with the ambient by root sum
        // of squares and the largest source kept, point by point.
        let ambient = field.ambient_ti;
        s.point_ti.fill(ambient);
        for j in (0..n).filter(|&j| s.overlap[j] > 0) {
            let d_j = field.shedders[j].rotor_diameter_m;
            let distance = s.distance_sum_m[j] / s.located[j] as f64;
            if !turbulence::within_downstream_reach(0.0, distance, d_j) {
                continue;
            }
            let mut src = field.source(j, &s.state[j]);
            src.turbulence_intensity = ambient;
            let added = turbulence::overlap_scaled(
                s.overlap[j],
                np,
                field.wake.turbulence.added_ti(&src, distance),
            );
            let combined = turbulence::combine_with_ambient(added, ambient);
            for p in 0..np {
                // NaN (the point is not in chain j) is never within reach.
                if turbulence::within_lateral_reach(s.lateral_m[j * np + p], d_j) {
                    s.point_ti[p] = s.point_ti[p].max(combined);
                }
            }
        }
        let ti = s.point_ti.iter().sum::<f64>() / np as f64;

        let average = (s.speeds_mps.iter().map(|u| u * u * u).sum::<f64>() / np as f64).cbrt();
        let flow_dir_rad = (-flow_sum[0]).atan2(-flow_sum[1]);
        let nacelle = self.actuators[k].nacelle_rad();
        let yaw_rad = wrap_pi(flow_dir_rad - nacelle);
        let mut op = self
            .farm
            .turbine(k)
            .operating_point(average, yaw_rad, self.air_density_kg_m3);
        // The wake's yaw. In the meandering frame it is taken against the flow without the
        // turbulence (mean and events) at the hub, as the steady model takes it against the
        // mean wind: FLORIS's deflection, like its width, was calibrated on time-averaged
        // wakes, whose spreading already holds the turbulent swings of the inflow direction,
        // and the wake-scale part of those swings moves the chain (σ_m). Deflecting every OP
        // by the point turbulence's yaw (std ≈ 2–3° at a fixed nacelle) counted that spreading
        // again: the chain's 7 D mean wake was 4–6 % wider than its own realised meander
        // allows (docs/validation.md, "Meandering frame"). The rotor's power and Ct keep the
        // yaw it really sees.
        let wake_yaw_rad = if field.meander.is_some() {
            let r = field.resolved_mps(rotor.position_m, rotor.hub_shear_factor);
            wrap_pi((-r[0]).atan2(-r[1]) - nacelle)
        } else {
            yaw_rad
        };
        if self.faults.shut_down[k] {
            (op.power_w, op.thrust_coefficient, op.axial_induction) = (0.0, 0.0, 0.0);
        }
        let mut state = OpState {
            rotor_average_velocity_mps: average,
            u_inf_mps: mean.speed_mps * self.mean_shear_factor,
            ..OpState::classic(wake_yaw_rad, op.thrust_coefficient, op.axial_induction, ti)
        };
        if field.gch.any() && op.thrust_coefficient > 0.0 {
            // (A shut-down rotor sheds no vortices, and its wake-added yaw would be 0/0.)
            let upstream = s.transverse_sum_mps;
            apply_gch(
                field,
                k,
                rotor,
                upstream,
                &dudz_per_s,
                &s.point_ti,
                &mut state,
            );
        }
        let meas = TurbineMeasurement {
            power_w: op.power_w,
            yaw_deg: yaw_rad.to_degrees(),
            nacelle_direction_deg: nacelle.to_degrees().rem_euclid(360.0),
            local_wind_direction_deg: flow_dir_rad.to_degrees().rem_euclid(360.0),
            rotor_average_velocity_mps: average,
            rotor_effective_velocity_mps: op.rotor_effective_velocity_mps,
            thrust_coefficient: op.thrust_coefficient,
            axial_induction: op.axial_induction,
            turbulence_intensity: state.turbulence_intensity,
            wake_centre_m: f64::NAN,
        };
        (state, meas)
    }

    /// Truth: turbine `k`'s wake centre (chain centreline plus the deflection of the state
    /// there) at the configured distance, as y' in the turbine frame of the mean wind.
    fn wake_centre_m(&self, k: usize, mean: &MeanNow) -> f64 {
        let distance = self.wake_centre_distance_m[k];
        let Some((foot, normal, state)) = self.field.chains[k].at_distance(distance) else {
            return f64::NAN;
        };
        let delta = self.field.deflection_m(k, &state, distance);
        let hub = self.rotors[k].position_m;
        let centre = [
            foot[0] + delta * normal[0] - hub[0],
            foot[1] + delta * normal[1] - hub[1],
        ];
        dot(centre, mean.normal)
    }

    fn scan_lidars(&mut self) -> Result<(), SimError> {
        let Some(config) = &self.lidar_config else {
            return Ok(());
        };
        let now = self.field.time_s;
        let due = now >= self.next_scan_s - 1e-9;
        for (scan, &on) in self
            .measurements
            .lidars
            .iter_mut()
            .zip(&self.lidar_scanning)
        {
            scan.fresh = due && on;
        }
        if !due {
            return Ok(());
        }
        let period = config.scan_period_s;
        self.next_scan_s = ((now / period + 1e-9).floor() + 1.0) * period;
        if !self.lidar_scanning.contains(&true) {
            return Ok(());
        }
        // Thousands of points to locate: each chain's extent lets most chains be skipped at
        // once (`Chain::locate_in_reach`).
        for chain in &mut self.field.chains {
            chain.refresh_extent();
        }
        // The scans are independent (each lidar has its own pose, pattern, noise stream and
        // output) and read a field that does not change meanwhile: in parallel, the same bits
        // whatever the threads (a 10 × 10 farm's 100 scans are most of its step).
        let shared = ScanContext {
            field: &self.field,
            config,
            rotors: &self.rotors,
            actuators: &self.actuators,
            lidar_offset_deg: &self.faults.lidar_offset_deg,
            wake_centre_distance_m: &self.wake_centre_distance_m,
            now_s: now,
        };
        self.lidars
            .par_iter_mut()
            .zip(self.lidar_steer_deg.par_iter_mut())
            .zip(self.measurements.lidars.par_iter_mut())
            .zip(self.lidar_rngs.par_iter_mut())
            .zip(self.scratch.candidates.par_iter_mut())
            .enumerate()
            .filter(|(k, _)| self.lidar_scanning[*k])
            .try_for_each(|(k, ((((lidar, steer_deg), scan), rng), candidates))| {
                shared.scan(k, lidar, steer_deg, scan, rng, candidates)
            })
    }
}

/// The GCH terms of turbine `k` (its `rotor`) in the state `state` it is about to emit, in
/// the order of floris-core's sequential solver step: the wake-added yaw from the spanwise
/// velocity `upstream_sum_mps.0` the other turbines' vortices induce over its points (summed)
/// sets the deflection's effective yaw (secondary steering); the yaw-added mixing from those
/// and its own vortices' velocities at its points raises the TI its deficit takes (yaw-added
/// recovery; FLORIS takes the TI of the rotor's first point, `point_ti[0]`). `dudz_per_s`:
/// the free stream's shear at a column's heights. The physics is floris-core's `wake::gch`.
fn apply_gch(
    field: &WindField,
    k: usize,
    rotor: &Rotor,
    upstream_sum_mps: (f64, f64),
    dudz_per_s: &[f64],
    point_ti: &[f64],
    state: &mut OpState,
) {
    let terms = field.gch;
    let np = rotor.points.len() as f64;
    let (mut own_v, mut own_w) = upstream_sum_mps;
    if terms.secondary_steering {
        let source = field.vortex_source(k, state);
        let points = rotor.points.iter().map(|&(dy, z, _)| (dy, z));
        let shape = gch::OwnVortexShape::new(source.rotor_diameter_m, source.hub_height_m, points);
        let added_deg = gch::wake_added_yaw_deg(&source, &shape, own_v / np);
        state.effective_yaw_rad = state.yaw_rad + added_deg.to_radians();
    }
    if terms.transverse_velocities {
        // Its own vortices at its own points (dx = 0: no decay yet), for its mixing.
        let ng = rotor.grid_points;
        for iy in 0..ng {
            let (v, w) = field.transverse_sums(
                k,
                state,
                0.0,
                rotor.points[iy * ng].0,
                &rotor.column_z_m,
                &dudz_per_s[..ng],
            );
            own_v += v;
            own_w += w;
        }
    }
    if terms.yaw_added_recovery {
        let mixing = gch::yaw_added_mixing(
            state.rotor_average_velocity_mps,
            point_ti[0],
            own_v / np,
            own_w / np,
        );
        state.turbulence_intensity += gch::GCH_GAIN * mixing;
    }
}

/// What every lidar scan reads ([`Simulation::scan_lidars`]).
struct ScanContext<'a> {
    field: &'a WindField,
    config: &'a LidarConfig,
    rotors: &'a [Rotor],
    actuators: &'a [YawActuator],
    lidar_offset_deg: &'a [f64],
    wake_centre_distance_m: &'a [f64],
    now_s: f64,
}

impl ScanContext<'_> {
    /// Turbine `k`'s scan: its lidar posed on the nacelle (and, for the steered scan,
    /// re-pointed when the wind angle in its frame moved), the field sampled at its focus
    /// points, the noise added. `candidates` is scratch for the chains that may reach it.
    fn scan(
        &self,
        k: usize,
        lidar: &mut Lidar,
        steer_deg: &mut f64,
        scan: &mut LidarScan,
        rng: &mut ChaCha8Rng,
        candidates: &mut Vec<usize>,
    ) -> Result<(), SimError> {
        let (field, config) = (self.field, self.config);
        let rotor = &self.rotors[k];
        let position = Point3::new(rotor.position_m[0], rotor.position_m[1], rotor.hub_height_m);
        let nacelle_deg = self.actuators[k].nacelle_rad().to_degrees();
        // The beams point where the lidar is (mis)aligned; it steers them from the nacelle.
        let pose_deg = nacelle_deg + self.lidar_offset_deg[k];
        if config.pattern.is_none() {
            // Steer the beams onto the line across the mean wind; rebuilt only when the
            // wind angle in the lidar frame changed (the yaw or the mean direction moved).
            let angle =
                wind_angle_in_lidar_frame_deg(field.mean.direction_rad.to_degrees(), nacelle_deg);
            #[allow(
                clippy::float_cmp,
                reason = "a cache key: rebuild unless the very same angle"
            )]
            let moved = angle != *steer_deg;
            if moved {
                let pattern = steered_pattern(
                    config,
                    self.wake_centre_distance_m[k],
                    rotor.diameter_m,
                    angle.to_radians(),
                );
                *lidar = Lidar::new(position, pose_deg, &pattern)?;
                *steer_deg = angle;
            }
        }
        lidar.set_pose(position, pose_deg)?;
        // The chains that may reach any of the scan's samples, tested once for their
        // bounding box instead of once per sample: the others would add nothing at any.
        let (mut min_m, mut max_m) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for i in 0..lidar.len() {
            for (q, _) in lidar.probe_samples(i) {
                for (c, v) in [q.x, q.y].into_iter().enumerate() {
                    // NaN-keeping, so that a NaN sample keeps every chain in.
                    crate::chain::lower(&mut min_m[c], v);
                    crate::chain::raise(&mut max_m[c], v);
                }
            }
        }
        candidates.clear();
        candidates.extend((0..field.chains.len()).filter(|&j| {
            !field.prune
                || field.chains[j].scan_in_reach(min_m, max_m, field.deflection_bound_distance_m)
        }));
        lidar.measure(
            |p| {
                let [u, v] = field.wind_among_mps([p.x, p.y], p.z, candidates.iter().copied());
                Vector3::new(u, v, 0.0)
            },
            &mut scan.vlos_mps,
        )?;
        config
            .noise
            .apply(lidar.focal_distances_m(), rng, &mut scan.vlos_mps)?;
        scan.time_s = self.now_s;
        Ok(())
    }
}

/// The steered scan in the lidar frame: `config.steered_points` points `distance_m` downstream
/// along the wind and ±`config.steered_half_width_d` D across it, for the wind at `wind_angle_rad` in the lidar
/// frame (lidar-fit's `wind_angle_in_lidar_frame_deg`, = −yaw). lidar-fit's fitter projects a
/// focus point (x, y) to y' = −x sin θ + y cos θ, so these points land at exactly the lateral
/// offsets of the line, at `distance_m` downstream.
fn steered_pattern(
    config: &LidarConfig,
    distance_m: f64,
    rotor_diameter_m: f64,
    wind_angle_rad: f64,
) -> ScanPattern {
    let half_width_m = config.steered_half_width_d * rotor_diameter_m;
    let step_m = 2.0 * half_width_m / (config.steered_points - 1) as f64;
    let (sin, cos) = wind_angle_rad.sin_cos();
    ScanPattern::FocusPoints(
        (0..config.steered_points)
            .map(|i| {
                let across_m = -half_width_m + i as f64 * step_m;
                Point3::new(
                    distance_m * cos - across_m * sin,
                    distance_m * sin + across_m * cos,
                    0.0,
                )
            })
            .collect(),
    )
}

/// The default wake-scale filter: the steady wake's own lateral width σ_y, 5 D behind the
/// first turbine, unyawed, at the hub speed `hub_speed_mps` — the wake's centroid moves with
/// v' averaged over its cross-section. 5 D: midway between the 3 D where the wake centre is
/// measured and the 7 D where it meets the next rotor. An isotropic Gaussian of this σ also
/// low-passes along the wind at a wavelength of ≈ 3 D, the order of DWM's U/(2D) cut-off.
fn default_meander_filter_m(c: &SimConfig, hub_speed_mps: f64) -> Result<f64, SimError> {
    use floris_core::wake::velocity::VelocityDeficit;
    let t = c.farm.turbine(0);
    let op = t.operating_point(hub_speed_mps, 0.0, c.air_density_kg_m3);
    let source = floris_core::WakeSource {
        rotor_diameter_m: t.rotor_diameter_m,
        thrust_coefficient: op.thrust_coefficient,
        axial_induction: op.axial_induction,
        yaw_rad: 0.0,
        turbulence_intensity: c.turbulence_intensity,
        ambient_turbulence_intensity: c.turbulence_intensity,
        hub_height_m: t.hub_height_m,
        tilt_rad: 0.0,
        wake_induced_mixing: 0.0,
    };
    let v = &c.wake.velocity;
    v.slice(&v.prepare(&source), 5.0 * t.rotor_diameter_m)
        .as_ref()
        .and_then(sigma_y_m)
        .ok_or(SimError::OutOfRange {
            field: "turbulence.meander_filter_sigma_m".into(),
            value: f64::NAN,
            expected: "given: the wake model has no lateral Gaussian width to derive it from",
        })
}

fn check_yaw_list(field: &str, yaw_deg: &[f64], n: usize) -> Result<(), SimError> {
    if yaw_deg.len() != n {
        return Err(SimError::LengthMismatch {
            field: field.into(),
            got: yaw_deg.len(),
            expected: n,
        });
    }
    for (k, &y) in yaw_deg.iter().enumerate() {
        finite(format!("{field}[{k}]"), y)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use floris_core::wake::velocity::VelocityDeficit;

    const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

    fn paper_turbulent(seed: u64, meander: crate::turbulence::Meander) -> Simulation {
        paper_turbulent_with(seed, meander, false)
    }

    fn paper_turbulent_with(
        seed: u64,
        meander: crate::turbulence::Meander,
        lidars: bool,
    ) -> Simulation {
        let t = floris_core::Turbine::from_floris_yaml_file(format!(
            "{SHARED}/refs/floris/dtu10mw_floris.yaml"
        ))
        .unwrap();
        let farm = Farm::grid(3, 3, 7.0, 5.0, t).unwrap();
        let flow = FlowConditions {
            wind_speed_mps: 8.0,
            wind_direction_deg: 270.0,
            turbulence_intensity: 0.06,
            wind_shear: 0.12,
            ..FlowConditions::default()
        };
        let mut c = SimConfig::new(farm, &flow).unwrap();
        c.turbulence = Some(TurbulenceConfig {
            meander,
            ..TurbulenceConfig::default()
        });
        c.events = vec![InflowEvent::cross_wind(300.0, 1.0)];
        if lidars {
            c.lidar = Some(LidarConfig::default());
        }
        Simulation::new(c, seed).unwrap()
    }

    /// A lidar switched off stops scanning (its scans are never fresh), and nothing else
    /// changes: the plant and the other lidars' scans are the same bits as with all on.
    #[test]
    fn an_idle_lidar_changes_nothing_else() {
        use crate::turbulence::Meander;
        let mut all = paper_turbulent_with(3, Meander::WakeScale, true);
        let mut some = all.clone();
        for k in [0, 4, 8] {
            some.set_lidar_scanning(k, false).unwrap();
        }
        let yaw = [25.0, 25.0, 25.0, 20.0, 20.0, 20.0, 0.0, 0.0, 0.0];
        for _ in 0..400 {
            all.step(1.0, &yaw).unwrap();
            some.step(1.0, &yaw).unwrap();
            let (a, b) = (all.measurements(), some.measurements());
            // Debug text: NaN (an unset wake centre) equals itself there, and every other
            // value prints in its shortest round-trip form, so equal text is equal bits.
            assert_eq!(format!("{:?}", a.turbines), format!("{:?}", b.turbines));
            for k in 0..9 {
                if [0, 4, 8].contains(&k) {
                    assert!(!b.lidars[k].fresh);
                } else {
                    let (x, y) = (&a.lidars[k], &b.lidars[k]);
                    assert_eq!(
                        format!("{x:?}"),
                        format!("{y:?}"),
                        "lidar {k} at {} s",
                        a.time_s
                    );
                }
            }
        }
        assert!(all.measurements().lidars[4].fresh);
        assert!(matches!(
            some.set_lidar_scanning(9, true),
            Err(SimError::OutOfRange { .. })
        ));
    }

    /// Issue 11 item 6: skipping the wakes that cannot reach a point (`WindField::prune`)
    /// changes no result beyond rounding. A turbulent paper case with a cross-wind, yawed
    /// rows, a yaw step and lidars, both meander models, stepped with and without the skip:
    /// every power, rotor speed, TI, wake centre and line-of-sight speed agrees to 1e-13
    /// (relative), and most are bit-identical (the skip leaves out deficits below 1e-17 of
    /// the speed; see `LN_INV_NEGLIGIBLE`).
    #[test]
    fn skipping_unreachable_wakes_changes_nothing() {
        for meander in [
            crate::turbulence::Meander::WakeScale,
            crate::turbulence::Meander::Point,
        ] {
            let mut pruned = paper_turbulent_with(11, meander, true);
            let mut full = pruned.clone();
            full.field.prune = false;
            let (mut values, mut identical, mut skipped) = (0usize, 0usize, 0usize);
            for step in 0..700 {
                let yaw = if step < 350 {
                    [25.0, 25.0, 25.0, 20.0, 20.0, 20.0, 0.0, 0.0, 0.0]
                } else {
                    [-10.0, 30.0, 0.0, 15.0, -20.0, 5.0, 0.0, 0.0, 0.0]
                };
                let a = pruned.step(1.0, &yaw).unwrap().clone();
                let b = full.step(1.0, &yaw).unwrap();
                let mut pairs: Vec<(f64, f64)> = Vec::new();
                for (ta, tb) in a.turbines.iter().zip(&b.turbines) {
                    pairs.extend([
                        (ta.power_w, tb.power_w),
                        (ta.rotor_average_velocity_mps, tb.rotor_average_velocity_mps),
                        (ta.turbulence_intensity, tb.turbulence_intensity),
                        (ta.yaw_deg, tb.yaw_deg),
                        (ta.wake_centre_m, tb.wake_centre_m),
                    ]);
                }
                for (la, lb) in a.lidars.iter().zip(&b.lidars) {
                    pairs.extend(la.vlos_mps.iter().copied().zip(lb.vlos_mps.iter().copied()));
                }
                for (x, y) in pairs {
                    values += 1;
                    if x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()) {
                        identical += 1;
                    } else {
                        assert!(
                            (x - y).abs() <= 1e-13 * y.abs(),
                            "{meander:?} step {step}: {x} (skipping) vs {y} (full)"
                        );
                    }
                }
            }
            // The skip must have had something to skip: points where some located chain's
            // wake is negligible.
            let f = &pruned.field;
            for k in 0..9 {
                let lidar = pruned.lidar(k).unwrap();
                for p in lidar.focus_points_ground_m() {
                    for (j, chain) in f.chains.iter().enumerate() {
                        if let Some(at) = chain.locate([p.x, p.y]) {
                            skipped += usize::from(f.located_wake(j, &at).is_none());
                        }
                    }
                }
            }
            assert!(
                skipped > 100,
                "{meander:?}: only {skipped} skipped wakes at the lidar points"
            );
            assert!(
                identical * 10 >= values * 9,
                "{meander:?}: only {identical} of {values} values bit-identical"
            );
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// At random points and heights of a turbulent, yawed, cross-winded farm, the wind
        /// with unreachable wakes skipped equals the full evaluation to rounding.
        #[test]
        fn skipped_wind_equals_full_wind_at_random_points(
            steps in 200usize..900,
            points in proptest::collection::vec((0.0..1.0f64, 0.0..1.0f64, 30.0..210.0f64), 200),
        ) {
            let mut sim = paper_turbulent_with(4, crate::turbulence::Meander::WakeScale, false);
            let yaw = [25.0, 25.0, 25.0, 20.0, 20.0, 20.0, 0.0, 0.0, 0.0];
            for _ in 0..steps {
                sim.step(1.0, &yaw).unwrap();
            }
            let dom = sim.domain;
            let mut full = sim.field.clone();
            full.prune = false;
            for (fx, fy, z) in points {
                let p = [
                    dom.x_min_m + fx * (dom.x_max_m - dom.x_min_m),
                    dom.y_min_m + fy * (dom.y_max_m - dom.y_min_m),
                ];
                let (a, b) = (sim.field.wind_mps(p, z), full.wind_mps(p, z));
                let speed = b[0].hypot(b[1]);
                for c in 0..2 {
                    proptest::prop_assert!(
                        (a[c] - b[c]).abs() <= 4.0 * f64::EPSILON * speed,
                        "at {p:?}, z {z}: {a:?} vs {b:?}"
                    );
                }
            }
        }
    }

    /// The wind at `p` as `WindField::wind_mps` computed it before the reach test
    /// (`Chain::locate_in_reach`): every chain located, its wake pruned by `located_wake`.
    fn wind_without_reach_test(f: &crate::field::WindField, p: [f64; 2], z_m: f64) -> [f64; 2] {
        let a = f.ambient_mps(p, f.shear_factor(z_m));
        let speed = (a[0] * a[0] + a[1] * a[1]).sqrt();
        let mut total = 0.0;
        for (j, chain) in f.chains.iter().enumerate() {
            if let Some(at) = chain.locate(p) {
                let fraction = f.located_wake(j, &at).map_or(0.0, |w| f.fraction(&w, z_m));
                total = f.wake.combination.combine(total, fraction * speed);
            }
        }
        let scale = (speed - total) / speed;
        [a[0] * scale, a[1] * scale]
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]
        /// Issue 11 item 6: the reach test, which skips chains before locating a point on
        /// them, never drops a wake whose deficit fraction exceeds the cutoff exp(−39.1) =
        /// 1e-17: at the lidar focus points and at random points and heights of a turbulent
        /// paper case (both meander models, yawed rows, a yaw step, the cross-wind at 300 s),
        /// every wake it drops is one `located_wake` prunes and the full evaluation puts
        /// below the cutoff, and the wind equals the one without the reach test bit for bit
        /// (and the unpruned one to rounding).
        #[test]
        fn reach_test_drops_no_wake_above_the_cutoff(
            wake_scale in proptest::bool::ANY,
            steps in 150usize..800,
            yaw_step_at in 0usize..800,
            points in proptest::collection::vec((0.0..1.0f64, 0.0..1.0f64, 30.0..210.0f64), 150),
        ) {
            let meander = if wake_scale {
                crate::turbulence::Meander::WakeScale
            } else {
                crate::turbulence::Meander::Point
            };
            let mut sim = paper_turbulent_with(5, meander, true);
            for step in 0..steps {
                let yaw = if step < yaw_step_at {
                    [25.0, 25.0, 25.0, 20.0, 20.0, 20.0, 0.0, 0.0, 0.0]
                } else {
                    [-10.0, 30.0, 0.0, 15.0, -20.0, 5.0, 0.0, 0.0, 0.0]
                };
                sim.step(1.0, &yaw).unwrap();
            }
            let f = &sim.field;
            let mut full = f.clone();
            full.prune = false;
            let dom = sim.domain;
            let hub = sim.rotors[0].hub_height_m;
            let mut at: Vec<([f64; 2], f64)> = (0..9)
                .flat_map(|k| {
                    sim.lidar(k).unwrap().focus_points_ground_m().iter().map(|p| ([p.x, p.y], p.z)).collect::<Vec<_>>()
                })
                .collect();
            at.extend(points.iter().map(|&(fx, fy, z)| {
                ([
                    dom.x_min_m + fx * (dom.x_max_m - dom.x_min_m),
                    dom.y_min_m + fy * (dom.y_max_m - dom.y_min_m),
                ], z)
            }));
            let mut dropped = 0usize;
            for &(p, z) in &at {
                for (j, chain) in f.chains.iter().enumerate() {
                    let Some(located) = chain.locate(p) else { continue };
                    if f.locate_for_wind(j, p).is_none() {
                        dropped += 1;
                        proptest::prop_assert!(f.located_wake(j, &located).is_none(), "chain {j} at {p:?}");
                        for dz in [-1.0, -0.5, 0.0, 0.5, 1.0] {
                            let fraction = full.deficit_fraction(j, &located, hub + dz * 178.3);
                            proptest::prop_assert!(
                                fraction < (-crate::field::LN_INV_NEGLIGIBLE).exp(),
                                "chain {j} at {p:?}: dropped a fraction {fraction:e}"
                            );
                        }
                    } else {
                        proptest::prop_assert_eq!(f.locate_for_wind(j, p), Some(located));
                    }
                }
                let (new, old) = (f.wind_mps(p, z), wind_without_reach_test(f, p, z));
                proptest::prop_assert!(
                    new[0].to_bits() == old[0].to_bits() && new[1].to_bits() == old[1].to_bits(),
                    "at {p:?}, z {z}: {new:?} vs {old:?}"
                );
                let b = full.wind_mps(p, z);
                let speed = b[0].hypot(b[1]);
                for c in 0..2 {
                    proptest::prop_assert!((new[c] - b[c]).abs() <= 4.0 * f64::EPSILON * speed);
                }
            }
            proptest::prop_assert!(dropped > 100, "only {dropped} wakes dropped");
        }
    }

    /// Distance from `p` to the chain's polyline (brute force over every segment).
    fn distance_to_polyline(chain: &Chain, p: [f64; 2]) -> f64 {
        let ops = chain.ops();
        (0..ops.len() - 1)
            .map(|i| {
                let (a, b) = (ops[i].position_m, ops[i + 1].position_m);
                let d = crate::inflow::sub(b, a);
                let l2 = dot(d, d);
                let w = if l2 > 0.0 {
                    (dot(crate::inflow::sub(p, a), d) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let f = [a[0] + w * d[0], a[1] + w * d[1]];
                (p[0] - f[0]).hypot(p[1] - f[1])
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Issue 11 item 5: at any instant no chain adds deficit at points farther than 4 σ_y of
    /// its instantaneous Gaussian from its (deflected) centreline. Points on a grid over the
    /// whole farm, at several instants of a turbulent run with a cross-wind, both meander
    /// models.
    #[test]
    fn no_chain_adds_deficit_far_from_its_centreline() {
        for meander in [
            crate::turbulence::Meander::WakeScale,
            crate::turbulence::Meander::Point,
        ] {
            let mut sim = paper_turbulent(3, meander);
            let yaw = [25.0, 25.0, 25.0, 20.0, 20.0, 20.0, 0.0, 0.0, 0.0];
            let mut checked = 0usize;
            for instant in 0..6 {
                for _ in 0..150 {
                    sim.step(1.0, &yaw).unwrap();
                }
                let f = &sim.field;
                let hub_z = sim.rotors[0].hub_height_m;
                let dom = sim.domain;
                for iy in 0..120 {
                    for ix in 0..120 {
                        let p = [
                            dom.x_min_m + (dom.x_max_m - dom.x_min_m) * (ix as f64 + 0.5) / 120.0,
                            dom.y_min_m + (dom.y_max_m - dom.y_min_m) * (iy as f64 + 0.5) / 120.0,
                        ];
                        for (j, chain) in f.chains.iter().enumerate() {
                            let Some(at) = chain.locate(p) else { continue };
                            let src = f.source(j, &at.state);
                            let delta = f.deflection_m(j, &at.state, at.distance_m);
                            let v = &f.wake.velocity;
                            let Some(slice) = v.slice(&v.prepare(&src), at.distance_m) else {
                                continue;
                            };
                            let slice = f.instantaneous(slice, at.distance_m);
                            let sigma = match slice {
                                floris_core::wake::velocity::VelocitySlice::Gauss(s) => s.sigma_y_m,
                                _ => unreachable!(),
                            };
                            let deficit = f.deficit_fraction(j, &at, hub_z);
                            let far = distance_to_polyline(chain, p) - delta.abs();
                            checked += 1;
                            assert!(
                                far <= 4.0 * sigma || deficit < 1e-3,
                                "{meander:?} t = {} s, chain {j} at ({:.0}, {:.0}): deficit \
                                 {deficit:.3} at {far:.0} m from its centreline, 4 sigma = {:.0} m \
                                 (instant {instant})",
                                f.time_s,
                                p[0],
                                p[1],
                                4.0 * sigma
                            );
                        }
                    }
                }
            }
            assert!(checked > 10_000, "{checked} located points");
        }
    }
}
