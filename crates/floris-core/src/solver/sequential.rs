//! FLORIS 4.7's `sequential_solver` (`core/solver.py`) on the rotor grid (the module
//! documentation of [`super`] gives its steps), and the per-rotor quantities every solver
//! reads: a turbine's wake source, its rotor average and operating point, and the combination
//! of one source's deficits into a rotor's wake.

use super::FarmEvaluator;
use crate::flow::FlowConditions;
use crate::grid::RotorGrid;
use crate::wake::WakeSource;
use crate::wake::combination::{Combination, CombinationModel};
use crate::wake::deflection::Deflection;
use crate::wake::gch;
use crate::wake::turbulence::{self, AddedTurbulence};
use crate::wake::velocity::{LateralReach, VelocityDeficit};

/// `ln(1e12)`: a wake whose deficit is below 1e-12 of the free stream at every point of a
/// rotor is skipped for that rotor. That changes speeds by < 1e-12 relative (the parity
/// target is 1e-6), never crosses the 0.05 m/s overlap threshold, and so never changes TI.
pub(super) const LN_INV_SKIP_TOLERANCE: f64 = 27.631021115928547;

/// One sorted turbine's wake as its turn in the sequential solve prepared it
/// ([`FarmEvaluator::begin_turn`]); its prepared forms are in the evaluator's scratch.
#[derive(Debug, Clone, Copy)]
pub(super) struct Turn {
    /// The sorted turbine.
    pub(super) i: usize,
    /// How many prepared wakes it has: one, or one per rotor point (per-point TI).
    n_prep: usize,
    /// A bound on its deflection anywhere over the farm (m), for the cheap skip test.
    delta_bound_m: f64,
    ambient_ti: f64,
    /// Its source at the ambient TI, which its added TI takes.
    src_ambient: WakeSource,
}

impl FarmEvaluator {
    /// The sequential solve restarted from the deepest saved state before the first changed
    /// turbine (the `prefix` submodule), saving the state where later calls will restart.
    pub(super) fn solve_sequential_reusing_prefix(
        &mut self,
        yaw_deg: &[f64],
        cond: &FlowConditions,
    ) {
        let np = self.n_points;
        self.links.forget();
        let start = self.checkpoints.restart_level(&self.layout.order, yaw_deg);
        if start == 0 {
            self.reset_rows(cond);
        } else if start < self.farm.len() {
            let tail = start * np;
            let gch_tail = start.min(self.gch.v_sum_mps.len());
            self.checkpoints.restore(
                start,
                &mut [
                    &mut self.state.wake_mps[tail..],
                    &mut self.state.ti[tail..],
                    &mut self.gch.v_sum_mps[gch_tail..],
                    &mut self.gch.w_sum_mps[gch_tail..],
                ],
            );
            // The speed is a function of the deficit (as the solve sets it), so it need not
            // be saved.
            for ((u, &u0), &w) in self.state.u_mps[start * np..]
                .iter_mut()
                .zip(&self.inflow.u_initial_mps[start * np..])
                .zip(&self.state.wake_mps[start * np..])
            {
                *u = u0 - w;
            }
        }
        self.solve_turbines_from(start, yaw_deg, cond, true);
        self.checkpoints.finished(start);
    }

    /// The state before any turbine has shed its wake.
    pub(super) fn reset_rows(&mut self, cond: &FlowConditions) {
        self.state.wake_mps.fill(0.0);
        self.state.u_mps.copy_from_slice(&self.inflow.u_initial_mps);
        self.state.ti.fill(cond.turbulence_intensity);
        self.gch.v_sum_mps.fill(0.0);
        self.gch.w_sum_mps.fill(0.0);
    }

    /// The sequential solve of sorted turbines `start..` on the rows as they are; with
    /// `save_checkpoints`, the state is saved before each wanted level after `start`.
    pub(super) fn solve_turbines_from(
        &mut self,
        start: usize,
        yaw_deg: &[f64],
        cond: &FlowConditions,
        save_checkpoints: bool,
    ) {
        let n = self.farm.len();
        let np = self.n_points;
        for i in start..n {
            if save_checkpoints && i > start && self.checkpoints.wants(i) {
                let gch_tail = i.min(self.gch.v_sum_mps.len());
                self.checkpoints.save(
                    i,
                    &[
                        &self.state.wake_mps[i * np..],
                        &self.state.ti[i * np..],
                        &self.gch.v_sum_mps[gch_tail..],
                        &self.gch.w_sum_mps[gch_tail..],
                    ],
                );
            }
            let Some(turn) = self.begin_turn(i, yaw_deg, cond) else {
                continue;
            };
            for j in i + 1..n {
                if !self.wake_on_rotor(&turn, j) {
                    continue;
                }
                let row = j * np..(j + 1) * np;
                let overlap = self.add_source_fractions(row.clone());
                if let Some(combined) = self.added_ti_on_rotor(&turn, j, overlap) {
                    self.raise_ti(turn.i, j, combined);
                }
            }
        }
        // Rows before `start` are final and unchanged since they were last averaged.
        self.average_ti_from(start);
        self.report_ti_dependent_points(start, cond.air_density_kg_m3);
        self.state.solved = true;
    }

    /// Sorted turbine `i`'s turn in the sequential solve, its inflow final: its operating
    /// point, its GCH terms and its wake prepared for the rotors after it; `None` when the
    /// wake reaches no rotor (nothing to prepare).
    pub(super) fn begin_turn(
        &mut self,
        i: usize,
        yaw_deg: &[f64],
        cond: &FlowConditions,
    ) -> Option<Turn> {
        let n = self.farm.len();
        let np = self.n_points;
        let wake = self.model.wake;
        let ambient = cond.turbulence_intensity;
        let no_reach_m = wake.velocity.no_reach_within_m();
        let k = self.layout.order[i];
        self.operate_sorted(i, yaw_deg, cond);
        // GCH: wake-added yaw, the vortices' transverse velocities downstream and the
        // yaw-added mixing, in `sequential_solver`'s order; `mixing_ti` is added to this
        // rotor's TI after the deflection model has taken it (FLORIS updates the TI array
        // between the two model calls).
        self.state.effective_yaw_rad[i] = self.state.yaw_rad[i];
        let mixing_ti = if self.model.gch.any() {
            self.gch_terms(i, yaw_deg[k], self.state.ai[i], 1.0)
        } else {
            0.0
        };
        let n_prep = self.prepared_point_count(i);
        // No rotor lies beyond the velocity model's downstream mask (the last sorted turbine
        // is the furthest downstream): this wake reaches nobody, nothing to prepare.
        let reaches_nobody = self.layout.x_m[n - 1] <= self.layout.x_m[i] + no_reach_m;
        if !reaches_nobody {
            for q in 0..n_prep {
                let src = self.deflection_source(i, self.state.ti[i * np + q], ambient);
                self.scratch.prep_d[q] = wake.deflection.prepare(&src);
            }
        }
        if mixing_ti != 0.0 {
            for t in &mut self.state.ti[i * np..(i + 1) * np] {
                *t += gch::GCH_GAIN * mixing_ti;
            }
        }
        if reaches_nobody {
            return None;
        }
        for q in 0..n_prep {
            let src = self.source(i, self.state.ti[i * np + q], ambient);
            self.scratch.prep_v[q] = wake.velocity.prepare(&src);
        }
        // A bound on this wake's deflection anywhere over the farm, for the cheap skip test.
        let dx_last = self.layout.x_m[n - 1] - self.layout.x_m[i];
        let mut delta_bound_m = 0.0f64;
        for q in 0..n_prep {
            delta_bound_m = delta_bound_m.max(
                self.model
                    .deflection_bound_m(&self.scratch.prep_d[q], dx_last),
            );
        }
        Some(Turn {
            i,
            n_prep,
            delta_bound_m,
            ambient_ti: ambient,
            src_ambient: self.source(i, ambient, ambient),
        })
    }

    /// How far sideways the wake of `turn` can act, from its hub's lateral position: the
    /// widest reach of its prepared wakes at the skip tolerance
    /// ([`crate::wake::velocity::VelocityDeficit::lateral_reach`]) and the bound on its
    /// deflection over the farm. [`Self::wake_on_rotor`] is false for every rotor after it
    /// whose hub lies farther sideways than `reach.at_m(dx) + deflection bound + the rotor's
    /// half-width` (the reach's cross-section test holds at its nearest point).
    pub(super) fn turn_lateral_reach(&self, turn: &Turn) -> (LateralReach, f64) {
        let velocity = self.model.wake.velocity;
        let reach = (0..turn.n_prep)
            .map(|q| velocity.lateral_reach(&self.scratch.prep_v[q], LN_INV_SKIP_TOLERANCE))
            .reduce(LateralReach::max)
            .unwrap_or(LateralReach::UNBOUNDED);
        (reach, turn.delta_bound_m)
    }

    /// Whether the wake of `turn` acts on rotor `j` (after it): if so, its deficit fractions
    /// at the rotor's points are in `self.scratch.fractions`; if not, every deficit there is
    /// below 1e-12 of the free stream ([`LN_INV_SKIP_TOLERANCE`]) or masked by the model.
    pub(super) fn wake_on_rotor(&mut self, turn: &Turn, j: usize) -> bool {
        let np = self.n_points;
        let ng = self.model.turbine_grid_points;
        let wake = self.model.wake;
        let (i, n_prep) = (turn.i, turn.n_prep);
        // One prepared wake serves every point (np = 1 is uniform too).
        let uniform = n_prep == 1;
        let separable = self.model.grid == RotorGrid::Turbine;
        let (x_i, y_i, hub_i) = (self.layout.x_m[i], self.layout.y_m[i], self.layout.hub_m[i]);
        let x_j = self.layout.x_m[j];
        // The model's downstream mask (Gauss: FLORIS's `x > xR + 0.1`).
        if x_j <= x_i + wake.velocity.no_reach_within_m() {
            return false;
        }
        let dx = x_j - x_i;
        // Cheap test first: the rotor lies laterally beyond the wake's reach even for the
        // largest deflection; it implies the exact test below.
        let nearest_bound =
            (self.layout.y_m[j] - y_i).abs() - self.layout.half_width_m[j] - turn.delta_bound_m;
        if nearest_bound > 0.0
            && (0..n_prep).all(|q| {
                wake.velocity.negligible_at(
                    &self.scratch.prep_v[q],
                    dx,
                    nearest_bound,
                    LN_INV_SKIP_TOLERANCE,
                )
            })
        {
            return false;
        }
        // The same cheap test at this distance's own deflection, before building any
        // cross-section (its divisions and root are most of a skipped rotor's cost). It is
        // asked at a tolerance 1e-9 tighter, so that rounding at the boundary can never make
        // it skip a rotor the exact test below would keep.
        let follows_deflection = wake.velocity.follows_deflection();
        let mut all_negligible = true;
        for q in 0..n_prep {
            let delta = if follows_deflection {
                self.model.lateral_deflection_m(&self.scratch.prep_d[q], dx)
            } else {
                0.0
            };
            self.scratch.delta_m[q] = delta;
            let nearest =
                ((self.layout.y_m[j] - y_i - delta).abs() - self.layout.half_width_m[j]).max(0.0);
            all_negligible &= wake.velocity.negligible_at(
                &self.scratch.prep_v[q],
                dx,
                nearest,
                LN_INV_SKIP_TOLERANCE * (1.0 + 1e-9),
            );
        }
        if all_negligible {
            return false;
        }
        // One cross-section per distinct source TI (one when the TI is uniform).
        let mut reachable = false;
        for q in 0..n_prep {
            let delta = self.scratch.delta_m[q];
            self.scratch.slices[q] = wake.velocity.slice(&self.scratch.prep_v[q], dx);
            let Some(slice) = self.scratch.slices[q] else {
                continue;
            };
            // Nearest rotor point laterally: the hub's offset less the grid's half-width.
            let nearest =
                ((self.layout.y_m[j] - y_i - delta).abs() - self.layout.half_width_m[j]).max(0.0);
            reachable |= !wake
                .velocity
                .slice_negligible(&slice, nearest, LN_INV_SKIP_TOLERANCE);
        }
        if !reachable {
            // Every deficit here is below 1e-12 of the free stream (see the constant).
            return false;
        }
        // Rotor j's points.
        let row = j * np..(j + 1) * np;
        let (point_y_m, point_z_m) = (
            &self.layout.point_y_m[row.clone()],
            &self.layout.point_z_m[row.clone()],
        );
        if uniform && separable {
            // One cross-section for the whole rotor: evaluate it on the n×n grid.
            if let Some(slice) = &self.scratch.slices[0] {
                for (dy, &y) in self
                    .scratch
                    .grid_dy_m
                    .iter_mut()
                    .zip(point_y_m.iter().step_by(ng))
                {
                    *dy = y - y_i - self.scratch.delta_m[0];
                }
                for (dz, &z) in self.scratch.grid_dz_m.iter_mut().zip(&point_z_m[..ng]) {
                    *dz = z - hub_i;
                }
                wake.velocity.slice_fraction_grid(
                    slice,
                    &self.scratch.grid_dy_m,
                    &self.scratch.grid_dz_m,
                    &mut self.scratch.fractions,
                );
            } else {
                self.scratch.fractions.fill(0.0);
            }
        } else if uniform {
            // One cross-section for every point of a non-separable grid: the model
            // picked once for the rotor's points.
            if let Some(slice) = &self.scratch.slices[0] {
                for (dy, &y) in self.scratch.point_dy_m.iter_mut().zip(point_y_m) {
                    *dy = y - y_i - self.scratch.delta_m[0];
                }
                for (dz, &z) in self.scratch.point_dz_m.iter_mut().zip(point_z_m) {
                    *dz = z - hub_i;
                }
                wake.velocity.slice_fraction_points(
                    slice,
                    &self.scratch.point_dy_m,
                    &self.scratch.point_dz_m,
                    &mut self.scratch.fractions,
                );
            } else {
                self.scratch.fractions.fill(0.0);
            }
        } else {
            // FLORIS's per-point TI: point p of this rotor sees the wake shaped by the
            // source's TI at its own point p.
            let points = point_y_m.iter().zip(point_z_m);
            for (q, (f, (&y, &z))) in self.scratch.fractions.iter_mut().zip(points).enumerate() {
                *f = match &self.scratch.slices[q] {
                    Some(slice) => wake.velocity.slice_fraction(
                        slice,
                        y - y_i - self.scratch.delta_m[q],
                        z - hub_i,
                    ),
                    None => 0.0,
                };
            }
        }
        true
    }

    /// The TI the wake of `turn` raises rotor `j`'s points to (where they lie within its
    /// lateral reach, [`Self::raise_ti`]), given how many of them its deficit overlaps;
    /// `None` when it raises none (no overlap, or beyond its downstream reach).
    pub(super) fn added_ti_on_rotor(&self, turn: &Turn, j: usize, overlap: usize) -> Option<f64> {
        let i = turn.i;
        let (x_i, d_i) = (self.layout.x_m[i], self.layout.diameter_m[i]);
        let x_j = self.layout.x_m[j];
        if overlap == 0 || !turbulence::within_downstream_reach(x_i, x_j, d_i) {
            return None;
        }
        let added = turbulence::overlap_scaled(
            overlap,
            self.n_points,
            self.model
                .wake
                .turbulence
                .added_ti(&turn.src_ambient, x_j - x_i),
        );
        Some(turbulence::combine_with_ambient(added, turn.ambient_ti))
    }

    /// Raises the TI of rotor `j`'s points within the lateral reach of source `i`'s added TI
    /// to `combined` (FLORIS's `max`).
    pub(super) fn raise_ti(&mut self, i: usize, j: usize, combined: f64) {
        let np = self.n_points;
        let row = j * np..(j + 1) * np;
        raise_point_ti(
            &mut self.state.ti[row.clone()],
            &self.layout.point_y_m[row],
            self.layout.y_m[i],
            self.layout.diameter_m[i],
            combined,
        );
    }

    /// Sorted turbine `i`'s operating point from its inflow as it stands (final once every
    /// turbine upstream has shed its wake): yaw, rotor average, Ct, induction and power.
    pub(super) fn operate_sorted(&mut self, i: usize, yaw_deg: &[f64], cond: &FlowConditions) {
        let k = self.layout.order[i];
        self.state.yaw_rad[i] = yaw_deg[k].to_radians();
        self.state.rotor_average_mps[i] = self.rotor_average(i);
        let op =
            self.solver_operating_point(i, k, cond.air_density_kg_m3, cond.turbulence_intensity);
        self.state.ct[i] = op.thrust_coefficient;
        self.state.ai[i] = op.axial_induction;
        // The rotor's inflow is final now (only rotors upstream shed wakes onto it), so this
        // is also the turbine's reported operating point.
        self.state.op[i] = op;
        if self.model.grid == RotorGrid::Cubature {
            // FLORIS 4.7's `get_turbine_powers` does not pass the grid's averaging method:
            // on the cubature grid the power takes the plain cubic mean of the points, while
            // thrust, induction and the reported average take the cubature weights.
            let p = self.farm.turbine(k).operating_point(
                self.cubic_mean(i),
                self.state.yaw_rad[i],
                cond.air_density_kg_m3,
            );
            self.state.op[i].power_w = p.power_w;
            self.state.op[i].rotor_effective_velocity_mps = p.rotor_effective_velocity_mps;
        }
    }

    /// The wake source of sorted turbine `i` with turbulence intensity `ti`.
    #[inline]
    pub(super) fn source(&self, i: usize, ti: f64, ambient_ti: f64) -> WakeSource {
        WakeSource {
            rotor_diameter_m: self.layout.diameter_m[i],
            thrust_coefficient: self.state.ct[i],
            axial_induction: self.state.ai[i],
            yaw_rad: self.state.yaw_rad[i],
            turbulence_intensity: ti,
            ambient_turbulence_intensity: ambient_ti,
            hub_height_m: self.layout.hub_m[i],
            tilt_rad: self.state.tilt_rad[i],
            wake_induced_mixing: self.state.wake_mixing[i],
        }
    }

    /// The wake source of sorted turbine `i` as the deflection model sees it: at its
    /// effective yaw (the set-point plus GCH's wake-added yaw).
    #[inline]
    pub(super) fn deflection_source(&self, i: usize, ti: f64, ambient_ti: f64) -> WakeSource {
        WakeSource {
            yaw_rad: self.state.effective_yaw_rad[i],
            ..self.source(i, ti, ambient_ti)
        }
    }

    /// The cubic mean of sorted turbine `i`'s rotor-point speeds.
    #[inline]
    pub(super) fn cubic_mean(&self, i: usize) -> f64 {
        let np = self.n_points;
        cubic_mean_of(&self.state.u_mps[i * np..(i + 1) * np])
    }

    /// FLORIS's rotor average of sorted turbine `i`'s point speeds (see [`Self::grid_average`]).
    #[inline]
    pub(super) fn rotor_average(&self, i: usize) -> f64 {
        let np = self.n_points;
        self.grid_average(&self.state.u_mps[i * np..(i + 1) * np])
    }

    /// The free-stream rotor average of sorted turbine `i` (what FLORIS's induction sees on
    /// `u_sorted` in `cc_solver` and `turbopark_solver`, before the rotor's own deficit).
    pub(super) fn free_stream_average(&self, i: usize) -> f64 {
        let np = self.n_points;
        self.grid_average(&self.inflow.u_initial_mps[i * np..(i + 1) * np])
    }

    /// FLORIS's rotor average of one rotor's point speeds: the cubic mean on the turbine grid,
    /// the weighted simple mean (`simple-cubature`) on the cubature grid.
    #[inline]
    fn grid_average(&self, pts: &[f64]) -> f64 {
        match self.model.grid {
            RotorGrid::Turbine => cubic_mean_of(pts),
            RotorGrid::Cubature => {
                pts.iter()
                    .zip(&self.layout.offsets.weight)
                    .map(|(u, w)| u * w)
                    .sum::<f64>()
                    / pts.len() as f64
            }
        }
    }

    /// Each sorted turbine's reported TI from `start` on: the mean of its point TIs.
    pub(super) fn average_ti_from(&mut self, start: usize) {
        let np = self.n_points;
        for (i, mean) in self.state.ti_mean.iter_mut().enumerate().skip(start) {
            *mean = self.state.ti[i * np..(i + 1) * np].iter().sum::<f64>() / np as f64;
        }
    }

    /// Combines one source's deficits, `self.scratch.fractions` × the free-stream speed, into rotor
    /// `row`'s wake deficits (the combination model) and speeds; returns how many of the points
    /// count as overlapped by it (FLORIS's overlap count, which scales the wake-added TI).
    #[inline]
    pub(crate) fn add_source_fractions(&mut self, row: std::ops::Range<usize>) -> usize {
        combine_fractions(
            self.model.wake.combination,
            &self.scratch.fractions,
            &self.inflow.u_initial_mps[row.clone()],
            &mut self.state.wake_mps[row.clone()],
            &mut self.state.u_mps[row],
        )
    }

    /// How many of sorted turbine `i`'s rotor points need their own prepared wake: one when
    /// every point's TI is the same (the fast path), else one per point.
    #[inline]
    pub(crate) fn prepared_point_count(&self, i: usize) -> usize {
        let np = self.n_points;
        let ti_i = &self.state.ti[i * np..(i + 1) * np];
        #[allow(
            clippy::float_cmp,
            reason = "the fast path only where every point's TI is bit-identical"
        )]
        let uniform = ti_i.iter().all(|&t| t == ti_i[0]);
        if uniform { 1 } else { np }
    }
}

/// Combines one source's deficit fractions at a rotor's points (× the free stream `u0_mps`)
/// into the rotor's wake deficits `wake_mps` (the combination model) and speeds `u_mps`;
/// returns how many of the points count as overlapped by it (FLORIS's overlap count, which
/// scales the wake-added TI).
#[inline]
pub(super) fn combine_fractions(
    combination: CombinationModel,
    fractions: &[f64],
    u0_mps: &[f64],
    wake_mps: &mut [f64],
    u_mps: &mut [f64],
) -> usize {
    let mut overlap = 0usize;
    let rotor = wake_mps.iter_mut().zip(u_mps).zip(u0_mps);
    for (((w, u), &u0), &f) in rotor.zip(fractions) {
        let deficit = f * u0;
        if turbulence::counts_as_overlap(deficit) {
            overlap += 1;
        }
        *w = combination.combine(*w, deficit);
        *u = u0 - *w;
    }
    overlap
}

/// Raises the TI of a rotor's points (`ti`, at lateral positions `point_y_m`) within the
/// lateral reach of the added TI of a source at `y_source_m` of diameter `source_diameter_m`
/// to `combined` (FLORIS's `max`).
#[inline]
pub(super) fn raise_point_ti(
    ti: &mut [f64],
    point_y_m: &[f64],
    y_source_m: f64,
    source_diameter_m: f64,
    combined: f64,
) {
    for (ti, &y) in ti.iter_mut().zip(point_y_m) {
        if turbulence::within_lateral_reach(y_source_m - y, source_diameter_m) {
            *ti = ti.max(combined);
        }
    }
}

/// The cubic mean of a rotor's point speeds (FLORIS's `cubic-mean`).
#[inline]
fn cubic_mean_of(pts: &[f64]) -> f64 {
    (pts.iter().map(|u| u * u * u).sum::<f64>() / pts.len() as f64).cbrt()
}
