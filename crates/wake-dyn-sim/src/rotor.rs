//! The rotors: each turbine's rotor points (FLORIS's grid) fixed at construction, and its state
//! after a step — FLORIS's rotor averaging, operation model, wake-added turbulence and GCH
//! terms, with the wakes read off the other turbines' chains.

use floris_core::grid::rotor_point_offset_m;
use floris_core::wake::combination::Combination;
use floris_core::wake::gch;
use floris_core::wake::turbulence::{self, AddedTurbulence};
use floris_core::{Farm, FlowConditions, Turbine};

use crate::actuator::wrap_pi;
use crate::chain::{ChainPosition, OpState};
use crate::field::{MeanNow, WindField};
use crate::measurements::TurbineMeasurement;

/// Largest n of the n×n rotor grid: floris-core's.
pub(crate) const MAX_ROTOR_GRID_POINTS: usize = floris_core::grid::MAX_TURBINE_GRID_POINTS;

/// Per-turbine geometry fixed at construction.
#[derive(Debug, Clone)]
pub(crate) struct Rotor {
    pub position_m: [f64; 2],
    pub hub_height_m: f64,
    pub diameter_m: f64,
    /// Rotor points: (lateral offset along y', height) (m), and their shear factors.
    pub points: Vec<(f64, f64, f64)>,
    /// n of the n×n grid: `points[iy * n + iz]`, iy across, iz up.
    pub grid_points: usize,
    /// The heights of a column of the grid (the same for each), `iz` up (m).
    pub column_z_m: Vec<f64>,
    /// Per height of a column: the free stream's shear du/dz per unit of the mean speed at
    /// the reference height, `α·(1/z_ref)^α·z^(α−1)` (1/m; GCH's decay).
    pub column_shear_gradient_per_m: Vec<f64>,
    pub hub_shear_factor: f64,
}

impl Rotor {
    /// Turbine `k` of `farm` on FLORIS's turbine grid: n×n points over ±D/4 in y' and z
    /// about the hub, in the power-law shear `wind_shear` about `reference_height_m`.
    fn new(
        farm: &Farm,
        k: usize,
        grid_points: usize,
        reference_height_m: f64,
        wind_shear: f64,
    ) -> Self {
        let ng = grid_points;
        let shear = |z: f64| (z / reference_height_m).powf(wind_shear);
        let t = farm.turbine(k);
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
            wind_shear,
            ..FlowConditions::default()
        };
        let column_shear_gradient_per_m = column_z_m
            .iter()
            .map(|&z| unit_wind.shear_at_height_per_s(z, reference_height_m))
            .collect();
        Self {
            position_m: [farm.layout_x_m()[k], farm.layout_y_m()[k]],
            hub_height_m: t.hub_height_m,
            diameter_m: t.rotor_diameter_m,
            points,
            grid_points: ng,
            column_z_m,
            column_shear_gradient_per_m,
            hub_shear_factor: shear(t.hub_height_m),
        }
    }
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
}

/// A turbine as its rotor's state takes it this step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TurbineNow<'a> {
    pub turbine: &'a Turbine,
    /// The direction the nacelle faces (rad, meteorological).
    pub nacelle_rad: f64,
    /// Shut down (a fault): no power, no thrust.
    pub shut_down: bool,
    pub air_density_kg_m3: f64,
}

/// Every turbine's rotor, and the scratch their state is computed in.
#[derive(Debug, Clone)]
pub(crate) struct Rotors {
    rotors: Vec<Rotor>,
    /// The mean of the shear factor over every rotor point of the farm: FLORIS's `U∞` is the
    /// mean wind speed times it.
    mean_shear_factor: f64,
    scratch: Scratch,
}

impl std::ops::Index<usize> for Rotors {
    type Output = Rotor;
    fn index(&self, k: usize) -> &Rotor {
        &self.rotors[k]
    }
}

impl Rotors {
    /// Every turbine of `farm` on FLORIS's n×n grid (`grid_points`), in the power-law shear
    /// `wind_shear` about `reference_height_m`.
    pub fn new(farm: &Farm, grid_points: usize, reference_height_m: f64, wind_shear: f64) -> Self {
        let n = farm.len();
        let rotors: Vec<Rotor> = (0..n)
            .map(|k| Rotor::new(farm, k, grid_points, reference_height_m, wind_shear))
            .collect();
        let point_count: usize = rotors.iter().map(|r| r.points.len()).sum();
        let mean_shear_factor = rotors
            .iter()
            .flat_map(|r| r.points.iter().map(|&(_, _, shear)| shear))
            .sum::<f64>()
            / point_count as f64;
        let np = grid_points * grid_points;
        Self {
            rotors,
            mean_shear_factor,
            scratch: Scratch {
                speeds_mps: vec![0.0; np],
                overlap: vec![0; n],
                distance_sum_m: vec![0.0; n],
                located: vec![0; n],
                lateral_m: vec![f64::NAN; n * np],
                state: vec![OpState::classic(0.0, 0.0, 0.0, 0.0); n],
                transverse_sum_mps: (0.0, 0.0),
                point_ti: vec![0.0; np],
            },
        }
    }

    /// Turbine `k`'s rotor, if there is one.
    pub fn get(&self, k: usize) -> Option<&Rotor> {
        self.rotors.get(k)
    }

    /// The rotors, layout order.
    pub fn iter(&self) -> std::slice::Iter<'_, Rotor> {
        self.rotors.iter()
    }

    /// Turbine `k`'s state from its rotor points: FLORIS's rotor averaging, operation model
    /// and wake-added turbulence rules, with the wakes read off the other turbines' chains.
    pub fn state(
        &mut self,
        k: usize,
        field: &WindField,
        turbine: TurbineNow<'_>,
        mean: &MeanNow,
    ) -> (OpState, TurbineMeasurement) {
        let rotors = &self.rotors;
        let rotor = &rotors[k];
        let s = &mut self.scratch;
        let n = rotors.len();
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
        let nacelle = turbine.nacelle_rad;
        let yaw_rad = wrap_pi(flow_dir_rad - nacelle);
        let mut op = turbine
            .turbine
            .operating_point(average, yaw_rad, turbine.air_density_kg_m3);
        // The wake's yaw. In the meandering frame it is taken against the flow without the
        // turbulence (mean and events) at the hub, as the steady model takes it against the
        // mean wind: FLORIS's deflection, like its width, was calibrated on time-averaged
        // wakes, whose spreading already holds the turbulent swings of the inflow direction,
        // and the wake-scale part of those swings moves the chain (σ_m). Deflecting every OP
        // by the point turbulence's yaw (std ≈ 2–3° at a fixed nacelle) counted that spreading
        // again: the chain's 7 D mean wake was 4–6 % wider than its own realised meander
        // allows (docs/validation.md, "Meandering frame"). The rotor's power and Ct keep the
        // yaw it really sees.
        let resolved = field.resolved_mps(rotor.position_m, rotor.hub_shear_factor);
        let inflow_dir_rad = (-resolved[0]).atan2(-resolved[1]);
        let wake_yaw_rad = if field.meander.is_some() {
            wrap_pi(inflow_dir_rad - nacelle)
        } else {
            yaw_rad
        };
        if turbine.shut_down {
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
            inflow_direction_deg: inflow_dir_rad.to_degrees().rem_euclid(360.0),
        };
        (state, meas)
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
