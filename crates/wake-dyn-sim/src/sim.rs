//! The simulation: built from a [`SimConfig`], stepped with yaws held against the mean wind
//! or with nacelle headings, read through its [`Measurements`] and its flow.

use floris_core::Farm;
use floris_core::count;
use floris_core::wake::combination::Combination;

use crate::actuator::{YawActuator, YawActuatorConfig};
use crate::chain::{Chain, ObservationPoint, OpState};
use crate::config::{Resolved, SimConfig, check_angle_list};
use crate::drift::TravellingDrift;
use crate::error::{SimError, finite, positive};
use crate::field::{FlowSnapshot, MeanNow, Shedder, WindField};
use crate::inflow::{Domain, MeanWind, TravellingEvent, dot};
use crate::lidar_bank::{LidarBank, ScanInputs};
use crate::meander::MeanderProfile;
use crate::measurements::{Measurements, TurbineMeasurement};
use crate::rotor::{Rotors, TurbineNow};
use crate::turbulence::{Meander, TurbulenceField};

#[cfg(test)]
mod tests;

/// Most points of one [`Simulation::snapshot`] (10⁸: 1.6 GB of wind vectors).
pub const MAX_SNAPSHOT_POINTS: usize = 100_000_000;
/// Most OPs reserved per chain up front (a chain may grow past it).
const MAX_RESERVED_OPS: usize = 100_000;

/// The plant faults of every turbine (all off by default; switched by the methods in
/// `faults.rs`), read by the step.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct PlantFaults {
    /// Per turbine: the turbine is shut down (power, thrust and induction 0: no wake).
    pub(crate) shut_down: Vec<bool>,
    /// Per turbine: the lidar's mounting error (deg, added to its pose; the lidar and whoever
    /// reads it still take the beams as aimed from the nacelle direction).
    pub(crate) lidar_offset_deg: Vec<f64>,
}

impl PlantFaults {
    fn new(n: usize) -> Self {
        Self {
            shut_down: vec![false; n],
            lidar_offset_deg: vec![0.0; n],
        }
    }
}

/// The dynamic wake simulation. See the crate documentation.
#[derive(Debug, Clone)]
pub struct Simulation {
    farm: Farm,
    air_density_kg_m3: f64,
    field: WindField,
    domain: Domain,
    rotors: Rotors,
    actuator: YawActuatorConfig,
    pub(crate) actuators: Vec<YawActuator>,
    pub(crate) faults: PlantFaults,
    states: Vec<OpState>,
    wake_centre_distance_m: Vec<f64>,
    /// The bias of every turbine's vane (deg; `SimConfig::vane_bias_deg`).
    vane_bias_deg: f64,
    lidars: Option<LidarBank>,
    measurements: Measurements,
}

impl Simulation {
    /// Builds the simulation at t = 0 (wakes start to grow from the rotors). Every random
    /// stream (turbulence, lidar noise) derives from `seed`.
    pub fn new(config: SimConfig, seed: u64) -> Result<Self, SimError> {
        let c = config;
        let n = c.farm.len();
        let resolved = c.validate()?;
        let rotors = Rotors::new(
            &c.farm,
            c.rotor_grid_points,
            resolved.reference_height_m,
            c.wind_shear,
        );
        let field = build_field(&c, &resolved, &rotors, seed)?;
        let mean0 = c.mean_wind.at(0.0);
        let actuators = resolved
            .initial_yaw_deg
            .iter()
            .map(|&y| YawActuator::new(mean0.direction_deg - c.actuator.saturate_deg(y)))
            .collect();
        let wake_centre_distance_m: Vec<f64> = rotors
            .iter()
            .map(|r| c.wake_centre_distance_d * r.diameter_m)
            .collect();
        let lidars = c
            .lidar
            .as_ref()
            .map(|l| LidarBank::new(l, &rotors, &wake_centre_distance_m, seed))
            .transpose()?;
        let measurements = Measurements {
            time_s: 0.0,
            turbines: vec![TurbineMeasurement::default(); n],
            farm_power_w: 0.0,
            lidars: lidars
                .as_ref()
                .map_or_else(Vec::new, LidarBank::empty_scans),
        };
        let mut sim = Self {
            farm: c.farm,
            air_density_kg_m3: c.air_density_kg_m3,
            field,
            domain: resolved.domain,
            rotors,
            actuator: c.actuator,
            actuators,
            faults: PlantFaults::new(n),
            states: vec![OpState::classic(0.0, 0.0, 0.0, c.turbulence_intensity); n],
            wake_centre_distance_m,
            vane_bias_deg: c.vane_bias_deg,
            lidars,
            measurements,
        };
        sim.update_turbines_and_emit()?;
        Ok(sim)
    }

    /// Advances the simulation by `dt_s` holding the yaws `yaw_commands_deg` (one per
    /// turbine, FLORIS sign, against the current mean wind direction; saturated to the
    /// actuator's bounds): each nacelle turns at its rate limit toward `mean direction − yaw`,
    /// and the step returns what the sensors saw. For open-loop runs; a controller commands
    /// nacelle headings instead ([`Self::step_to_headings`]).
    ///
    /// Bad arguments are rejected before anything changes. A yaw misalignment of 90° or more
    /// (the wind turned faster than the drive follows) is an error raised mid-step: the
    /// simulation should not be stepped further after it.
    pub fn step(&mut self, dt_s: f64, yaw_commands_deg: &[f64]) -> Result<&Measurements, SimError> {
        positive("dt_s", dt_s)?;
        check_angle_list("yaw_commands_deg", yaw_commands_deg, self.farm.len())?;
        let mean_dir = self.field.mean.direction_rad;
        let actuator = self.actuator;
        self.advance_actuators(dt_s, yaw_commands_deg, |yaw| {
            mean_dir - actuator.saturate_deg(yaw).to_radians()
        });
        self.advance_flow(dt_s)
    }

    /// Advances the simulation by `dt_s` with the nacelle headings `nacelle_direction_deg`
    /// (one per turbine, the meteorological direction each rotor is to face, as a farm
    /// controller commands it): each nacelle turns toward its heading along the shorter way at
    /// the rate limit. The heading is taken as given: the yaw bounds are the commanding
    /// controller's, against its own reference direction (docs/conventions.md, "Yaw"), and the
    /// actuator's `min_yaw_deg`/`max_yaw_deg` do not apply. Returns what the sensors saw.
    ///
    /// Errors as [`Self::step`].
    pub fn step_to_headings(
        &mut self,
        dt_s: f64,
        nacelle_direction_deg: &[f64],
    ) -> Result<&Measurements, SimError> {
        positive("dt_s", dt_s)?;
        check_angle_list(
            "nacelle_direction_deg",
            nacelle_direction_deg,
            self.farm.len(),
        )?;
        self.advance_actuators(dt_s, nacelle_direction_deg, f64::to_radians);
        self.advance_flow(dt_s)
    }

    /// Turns every drive toward `target_rad(command)` by at most one step of its rate limit.
    fn advance_actuators(&mut self, dt_s: f64, commands: &[f64], target_rad: impl Fn(f64) -> f64) {
        let max_step_rad = self.actuator.rate_limit_deg_s.to_radians() * dt_s;
        for (a, &command) in self.actuators.iter_mut().zip(commands) {
            a.advance(target_rad(command), max_step_rad);
        }
    }

    /// The flow's part of a step (the actuators have moved), then the turbines and sensors.
    fn advance_flow(&mut self, dt_s: f64) -> Result<&Measurements, SimError> {
        // OPs drift with the ambient wind at their position and hub height.
        // (The ambient wind does not depend on the chains, so they can move out meanwhile.)
        let mut chains = std::mem::take(&mut self.field.chains);
        let field = &self.field;
        for (chain, rotor) in chains.iter_mut().zip(self.rotors.iter()) {
            chain.advect(dt_s, &self.domain, |p| {
                field.advection_mps(p, rotor.hub_shear_factor)
            });
        }
        self.field.chains = chains;
        let m = self.field.mean;
        self.field.turbulence_offset_m[0] += m.speed_mps * m.unit[0] * dt_s;
        self.field.turbulence_offset_m[1] += m.speed_mps * m.unit[1] * dt_s;
        self.field.time_s += dt_s;
        self.field.refresh_inflow();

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
    pub fn lidar(&self, k: usize) -> Option<&lidar_fit::Lidar> {
        self.lidars.as_ref().and_then(|b| b.get(k))
    }

    /// Whether turbine `k`'s lidar scans (all do from construction). A caller that reads only
    /// some lidars switches the others off: their scans are half of a 3×3 step's cost. An
    /// idle lidar's scan is never fresh and its noise stream does not advance, so the scans
    /// of the others, and the plant, are the same bits as with every lidar on.
    pub fn set_lidar_scanning(&mut self, k: usize, scanning: bool) -> Result<(), SimError> {
        match &mut self.lidars {
            Some(bank) => bank.set_scanning(k, scanning),
            None => Err(SimError::OutOfRange {
                field: "set_lidar_scanning: turbine".into(),
                value: k as f64,
                expected: "the index of a turbine with a lidar (lidars configured)",
            }),
        }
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
        let n = self.farm.len();
        let mean = self.field.mean;
        let mut farm_power_w = 0.0;
        for k in 0..n {
            let turbine = TurbineNow {
                turbine: self.farm.turbine(k),
                nacelle_rad: self.actuators[k].nacelle_rad(),
                shut_down: self.faults.shut_down[k],
                air_density_kg_m3: self.air_density_kg_m3,
            };
            let (state, meas) = self.rotors.state(k, &self.field, turbine, &mean);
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
            self.measurements.turbines[k] = meas.read_by_vane(self.vane_bias_deg);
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

    /// The lidars' scans, when due.
    fn scan_lidars(&mut self) -> Result<(), SimError> {
        let Some(bank) = &mut self.lidars else {
            return Ok(());
        };
        let now_s = self.field.time_s;
        if !bank.start_scans(now_s, &mut self.measurements.lidars) {
            return Ok(());
        }
        // Thousands of points to locate: each chain's extent lets most chains be skipped at
        // once (`Chain::locate_in_reach`).
        for chain in &mut self.field.chains {
            chain.refresh_extent();
        }
        let inputs = ScanInputs {
            field: &self.field,
            rotors: &self.rotors,
            actuators: &self.actuators,
            lidar_offset_deg: &self.faults.lidar_offset_deg,
            wake_centre_distance_m: &self.wake_centre_distance_m,
            vane_bias_deg: self.vane_bias_deg,
            now_s,
        };
        bank.scan(inputs, &mut self.measurements.lidars)
    }
}

/// The wind field at t = 0: the inflow (mean series, events placed on the domain's inflow
/// boundary, the turbulence of `seed`), the wake model and one empty chain per turbine.
fn build_field(
    c: &SimConfig,
    resolved: &Resolved,
    rotors: &Rotors,
    seed: u64,
) -> Result<WindField, SimError> {
    let domain = &resolved.domain;
    let mean0 = c.mean_wind.at(0.0);
    let span = (domain.x_max_m - domain.x_min_m).hypot(domain.y_max_m - domain.y_min_m);
    let (turbulence, meander) = build_turbulence(c, domain, rotors, seed)?;
    let events = c
        .events
        .iter()
        .map(|&e| TravellingEvent::new(e, &c.mean_wind, domain))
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
    // Enough OPs to cross the domain at a third of the mean speed with 1 s steps: a
    // reservation only (a chain grows past it), bounded so a near-calm start cannot ask
    // for terabytes.
    let capacity = ((3.0 * span / mean0.speed_mps).ceil() as usize + 2).min(MAX_RESERVED_OPS);
    let mean = MeanNow::new(mean0);
    Ok(WindField {
        wake: c.plant_wake(),
        gch: c.gch,
        ambient_ti: c.turbulence_intensity,
        wind_shear: c.wind_shear,
        reference_height_m: resolved.reference_height_m,
        series: c.mean_wind.clone(),
        events,
        drift: c
            .direction_drift
            .map(|d| TravellingDrift::new(d, mean0, domain, seed)),
        turbulence,
        meander,
        deflection_scale: c.deflection_scale,
        turbulence_offset_m: [0.0, 0.0],
        turbulence_axes: [mean.unit, mean.normal],
        time_s: 0.0,
        mean,
        shedders,
        chains: (0..c.farm.len())
            .map(|_| Chain::with_capacity(capacity))
            .collect(),
        prune: true,
        // OPs leave at the domain's edge: a path four times its diagonal is far beyond
        // any chain's (past it nothing is skipped).
        deflection_bound_distance_m: 4.0 * span,
    })
}

/// The turbulence of `seed` over `domain` (none when off or at zero TI; negated for the
/// antithetic run), and in the meandering frame its wake-scale part's meander profile σ_m(x).
fn build_turbulence(
    c: &SimConfig,
    domain: &Domain,
    rotors: &Rotors,
    seed: u64,
) -> Result<(Option<TurbulenceField>, Option<MeanderProfile>), SimError> {
    let Some(t) = c
        .turbulence
        .as_ref()
        .filter(|_| c.turbulence_intensity > 0.0)
    else {
        return Ok((None, None));
    };
    t.validate()?;
    let mean0 = c.mean_wind.at(0.0);
    let hub_speed_mps = mean0.speed_mps * rotors[0].hub_shear_factor;
    let wake_scale = t.meander == Meander::WakeScale;
    let filter = match (wake_scale, t.meander_filter_sigma_m) {
        (false, _) => None,
        (true, Some(s)) => Some(s),
        (true, None) => Some(c.default_meander_filter_m(hub_speed_mps)?),
    };
    let mut field = TurbulenceField::generate_with_meander(
        t,
        c.turbulence_intensity * mean0.speed_mps,
        [
            domain.x_max_m - domain.x_min_m,
            domain.y_max_m - domain.y_min_m,
        ],
        seed,
        filter,
    )?;
    let span = (domain.x_max_m - domain.x_min_m).hypot(domain.y_max_m - domain.y_min_m);
    let profile = wake_scale
        .then(|| MeanderProfile::derive(&field, hub_speed_mps, mean0.speed_mps, span, 1.0));
    if c.antithetic_turbulence {
        // After σ_m: the partners of a pair differ by the fluctuations' sign alone.
        field.negate();
    }
    Ok((Some(field), profile))
}
