//! FLORIS 4.7's `turbopark_solver` (`core/solver.py`): the farm solve of the `turbopark`
//! model ([`crate::wake::velocity::turbopark`]).
//!
//! The solve looks upstream: when rotor i's turn comes, the deficit at its point p is
//! `sqrt(Σ_m (C_m·F(r/σ_m, R_i/σ_m))² + (image terms)²)` over every source m upstream of it,
//! with FLORIS's per-point broadcasting: the wake of source m seen at point p of rotor i starts
//! from m's own point p (its position, TI and deflection), and r is the distance from that
//! wake's (deflected) centre line to rotor i's hub. The ground image of the same point enters
//! where the real wake reaches the rotor. Then
//!
//! - the combination model adds the deficit to a rotor that has none yet;
//! - Ct of an upstream source comes from its final inflow; downstream ones do not act;
//! - the deflection enters only when some turbine is yawed (FLORIS evaluates it only then),
//!   with each source's set-point yaw; the GCH terms are refused, as FLORIS raises for them;
//! - FLORIS's Gauss deflection negates its yaw argument in place (`yaw_i *= -1`), and
//!   `turbopark_solver` hands it a view of the farm's sorted yaw array: each rotor after
//!   source m flips m's stored yaw once. Source m's wake reaches rotor i deflected as by the
//!   yaw `(−1)^(i−1−m)·γ_m`: the right way on the next rotor in the downstream order, mirrored
//!   on the one after, and so on. We reproduce it (the thrust takes cos γ and does not see
//!   the sign; the other deflection models do not modify their argument);
//! - the wake-added TI is scaled by the overlap of the rotor's **own** new deficit and applied
//!   downstream of that rotor's mean x′ only: in FLORIS it reaches nobody but, where the mean
//!   of a rotor's point coordinates rounds below them, the rotor itself (at the distance
//!   rounding leaves, with the induction at the free stream, as FLORIS evaluates it). We keep
//!   that too, so the TIs match.

use super::{FarmEvaluator, FarmModel};
use crate::flow::FlowConditions;
use crate::wake::combination::Combination;
use crate::wake::deflection::{Deflection, DeflectionModel};
use crate::wake::turbulence::{self, AddedTurbulence};
use crate::wake::velocity::VelocityModel;
use crate::wake::velocity::jensen::NUM_EPS;
use crate::wake::velocity::turbopark::{
    OverlapTable, RhoCell, TurbOParkVelocityDeficit, TurbOParkWidth,
};

/// `turbopark_solver`'s state (the vectors empty for the other models but `reach_m`, `near`).
#[derive(Debug, Clone)]
pub(super) struct TurboparkState {
    /// How far laterally from its hub each sorted source's wake can reach a rotor (less that
    /// rotor's radius), set at its turn.
    pub(super) reach_m: Vec<f64>,
    /// The sources within reach of the current rotor (a prefix of n slots).
    pub(super) near: Vec<usize>,
    /// The sources done so far as (y′, sorted index), ordered by y′ (capacity n), and the
    /// largest of their reaches (NaN: one has no bound).
    pub(super) by_y: Vec<(f64, usize)>,
    pub(super) reach_max_m: f64,
    /// Each sorted source's σ constants per rotor point (n·np), set at its turn (its Ct and TI
    /// are final then).
    pub(super) width: Vec<TurbOParkWidth>,
}

impl TurboparkState {
    pub(super) fn new(model: &FarmModel, n: usize, np: usize) -> Self {
        Self {
            reach_m: vec![f64::NAN; n],
            near: vec![0; n],
            by_y: Vec::with_capacity(n),
            reach_max_m: f64::NAN,
            width: match model.wake.velocity {
                VelocityModel::Turbopark(m) => vec![m.width(0.5, 0.1, 1.0); n * np],
                _ => Vec::new(),
            },
        }
    }
}

impl FarmEvaluator {
    /// The `turbopark` solve of every turbine (no prefix reuse).
    pub(super) fn solve_turbopark(&mut self, yaw_deg: &[f64], cond: &FlowConditions) {
        let VelocityModel::Turbopark(model) = self.model.wake.velocity else {
            unreachable!("solve_turbopark runs the turbopark model only");
        };
        let n = self.farm.len();
        let np = self.n_points;
        let ambient = cond.turbulence_intensity;
        let rho = cond.air_density_kg_m3;
        let table = OverlapTable::get();
        self.reset_rows(cond);
        self.turbopark.by_y.clear();
        // A clone keeps the length, not the capacity: reserved once here, not per insert.
        self.turbopark.by_y.reserve(n);
        self.turbopark.reach_max_m = 0.0;
        for i in 0..n {
            self.state.yaw_rad[i] = yaw_deg[self.layout.order[i]].to_radians();
            self.state.effective_yaw_rad[i] = self.state.yaw_rad[i];
        }
        let deflect = yaw_deg.iter().any(|&y| y != 0.0);

        for i in 0..n {
            let k = self.layout.order[i];
            self.turbopark_deficit_at(&model, table, i, deflect, ambient);
            let row = i * np..(i + 1) * np;
            let mut overlap = 0usize;
            for p in row.clone() {
                let deficit = self.scratch.fractions[p - i * np] * self.inflow.u_initial_mps[p];
                if turbulence::counts_as_overlap(deficit) {
                    overlap += 1;
                }
                self.state.wake_mps[p] = self.model.wake.combination.combine(0.0, deficit);
                self.state.u_mps[p] = self.inflow.u_initial_mps[p] - self.state.wake_mps[p];
            }
            // FLORIS's wake-added TI reaches only points beyond the rotor's mean x′: its own
            // points where that mean rounds below them (see the module documentation).
            let (x_i, d_i) = (self.layout.x_mean_m[i], self.layout.diameter_m[i]);
            if overlap > 0
                && self.layout.x_m[i] > x_i
                && turbulence::within_downstream_reach(x_i, self.layout.x_m[i], d_i)
            {
                // The induction on `u_sorted` before this rotor's deficit: the free stream.
                self.state.rotor_average_mps[i] = self.free_stream_average(i);
                let free = self.solver_operating_point(i, k, rho, ambient);
                self.state.ai[i] = free.axial_induction;
                self.state.ct[i] = free.thrust_coefficient;
                let src = self.source(i, ambient, ambient);
                let added = turbulence::overlap_scaled(
                    overlap,
                    np,
                    self.model
                        .wake
                        .turbulence
                        .added_ti(&src, self.layout.x_m[i] - x_i),
                );
                let combined = turbulence::combine_with_ambient(added, ambient);
                let y_i = self.layout.y_m[i];
                for (ti, &y) in self.state.ti[row.clone()]
                    .iter_mut()
                    .zip(&self.layout.point_y_m[row])
                {
                    if turbulence::within_lateral_reach(y_i - y, d_i) {
                        *ti = ti.max(combined);
                    }
                }
            }
            // The rotor's inflow is final: its operating point, and its Ct for the rotors after.
            self.operate_sorted(i, yaw_deg, cond);
            // Its Ct and TI are final: how far its wake can reach, for the rotors after it.
            self.turbopark_store_reach(&model, i, deflect, ambient);
        }
        self.average_ti_from(0);
        self.report_ti_dependent_points(0, rho);
        self.state.solved = true;
    }

    /// A bound on how far laterally from its hub sorted source `m`'s wake can reach any rotor
    /// after it, less that rotor's radius: the wake's reach ([`TurbOParkVelocityDeficit::reach_bound_m`]
    /// over every one of its points' TI, out to the last rotor), the offset of its points from
    /// its hub and, when the deflection enters, a bound on it. Into `self.turbopark.reach_m[m]`.
    fn turbopark_store_reach(
        &mut self,
        model: &TurbOParkVelocityDeficit,
        m: usize,
        deflect: bool,
        ambient: f64,
    ) {
        let n = self.farm.len();
        let np = self.n_points;
        let d_m = self.layout.diameter_m[m];
        // The deflection takes dx from the mean x′, the width from x′: the larger of the two.
        let far_m = (self.layout.x_m[n - 1] - self.layout.x_m[m])
            .max(self.layout.x_m[n - 1] - self.layout.x_mean_m[m]);
        let deflection = self.model.wake.deflection;
        let mut reach = 0.0f64;
        for p in 0..np {
            let ti_m = self.state.ti[m * np + p];
            let width = model.width(self.state.ct[m], ti_m, d_m);
            self.turbopark.width[m * np + p] = width;
            let wake = model.reach_bound_of_m(&width, far_m / d_m);
            // The Gauss deflection's sign flips (`yaw_sign`) leave its magnitude bound as it is.
            let delta = if deflect {
                let q = deflection.prepare(&self.deflection_source(m, ti_m, ambient));
                self.model.deflection_bound_m(&q, far_m) * (1.0 + 1e-9) + 1e-6
            } else {
                0.0
            };
            // NaN (no bound) stays NaN: nothing is skipped.
            reach = if wake.is_nan() || reach.is_nan() {
                f64::NAN
            } else {
                reach.max(wake + delta)
            };
        }
        self.turbopark.reach_m[m] = reach + self.layout.half_width_m[m];
        // NaN (no bound) stays NaN: every source is looked at.
        self.turbopark.reach_max_m = if reach.is_nan() {
            f64::NAN
        } else {
            self.turbopark.reach_max_m.max(self.turbopark.reach_m[m])
        };
        let y_m = self.layout.y_m[m];
        let at = self.turbopark.by_y.partition_point(|&(y, _)| y < y_m);
        self.turbopark.by_y.insert(at, (y_m, m));
    }

    /// The deficit fractions at rotor `i`'s points from every source upstream of it, into
    /// `self.scratch.fractions` (FLORIS's `TurbOParkVelocityDeficit.function`).
    fn turbopark_deficit_at(
        &mut self,
        model: &TurbOParkVelocityDeficit,
        table: &OverlapTable,
        i: usize,
        deflect: bool,
        ambient: f64,
    ) {
        let np = self.n_points;
        let (x_i, y_i, z_i) = (
            self.layout.x_mean_m[i],
            self.layout.y_m[i],
            self.layout.hub_m[i],
        );
        let radius_i = self.layout.diameter_m[i] / 2.0;
        let deflection = self.model.wake.deflection;
        let flips = matches!(deflection, DeflectionModel::Gauss(_));
        let yaw_sign = |i: usize, m: usize| {
            if flips && (i - 1 - m) % 2 == 1 {
                -1.0
            } else {
                1.0
            }
        };
        self.scratch.fractions.fill(0.0);
        // Beyond a source's reach (with the rotor's radius) FLORIS's overlap mask is false at
        // every point: the wake adds exactly nothing, so only the sources within it are visited.
        // They lie within the largest reach of y_i: the upstream sources sorted by y give them
        // without a pass over all n²/2 pairs (the window widened for rounding; each source's
        // own test follows). A NaN reach (no bound) keeps every source.
        let window_m = (self.turbopark.reach_max_m + radius_i) * (1.0 + 1e-12) + 1e-6;
        let candidates = if window_m.is_nan() {
            &self.turbopark.by_y[..]
        } else {
            let lo = self
                .turbopark
                .by_y
                .partition_point(|&(y, _)| y < y_i - window_m);
            let hi = self
                .turbopark
                .by_y
                .partition_point(|&(y, _)| y <= y_i + window_m);
            &self.turbopark.by_y[lo..hi]
        };
        let mut near = 0;
        for &(y_m, m) in candidates {
            let beyond = (y_i - y_m).abs() > self.turbopark.reach_m[m] + radius_i;
            if !beyond {
                self.turbopark.near[near] = m;
                near += 1;
            }
        }
        // FLORIS sums the sources' squares in the sorted order.
        self.turbopark.near[..near].sort_unstable();
        for a in 0..near {
            let m = self.turbopark.near[a];
            let d_m = self.layout.diameter_m[m];
            let ct_m = self.state.ct[m];
            for p in 0..np {
                let at = m * np + p;
                let dx = x_i - self.layout.x_m[m];
                // FLORIS's `x_i - x >= NUM_EPS` mask, then `x_dist > 0`.
                if dx < NUM_EPS {
                    continue;
                }
                let ti_m = self.state.ti[at];
                let sigma = self.turbopark.width[at].sigma_m(dx / d_m);
                let delta = if deflect {
                    // Source m's deflection at rotor i's point p (dx from m's mean x′), at the
                    // yaw sign FLORIS has left for it (see `gauss_yaw_sign`).
                    let mut src = self.deflection_source(m, ti_m, ambient);
                    src.yaw_rad *= yaw_sign(i, m);
                    let q = deflection.prepare(&src);
                    let dx_m = self.layout.x_m[i] - self.layout.x_mean_m[m];
                    self.model.lateral_deflection_m(&q, dx_m)
                } else {
                    0.0
                };
                // FLORIS's distances, `sqrt(dy² + dz²)` as it writes them (not hypot: farm
                // distances are far from overflow).
                let dy = y_i - (self.layout.point_y_m[at] + delta);
                let dz = z_i - self.layout.point_z_m[at];
                let r = (dy * dy + dz * dz).sqrt();
                if !model.reaches(sigma, radius_i, r) {
                    continue;
                }
                let dz_image = z_i + self.layout.point_z_m[at];
                let r_image = (dy * dy + dz_image * dz_image).sqrt();
                let c = TurbOParkVelocityDeficit::amplitude(ct_m, sigma, d_m);
                // The wake and its image share ρ = R/σ (NaN beyond the table: no deficit).
                let (real, image) = match RhoCell::new(radius_i / sigma) {
                    Some(cell) => (
                        nan_to_zero(c * table.interpolate_in(r / sigma, &cell)),
                        nan_to_zero(c * table.interpolate_in(r_image / sigma, &cell)),
                    ),
                    None => (0.0, 0.0),
                };
                // Squares summed here, the root taken below.
                self.scratch.fractions[p] += real * real + image * image;
            }
        }
        for f in &mut self.scratch.fractions {
            *f = f.sqrt();
        }
    }
}

/// numpy's `nan_to_num` for the values that occur here (NaN only).
#[inline]
fn nan_to_zero(v: f64) -> f64 {
    if v.is_nan() { 0.0 } else { v }
}
