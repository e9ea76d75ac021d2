//! Re-solving only what a yaw reaches: the sequential solve kept as the wakes between rotors,
//! so that a change of some turbines' yaws re-solves only the turbines whose inflow it changes.
//!
//! The sequential solve is a graph: sorted turbine `i` sheds a wake, and rotor `j` after it
//! takes that wake's deficit fractions at its points (and a raised TI) unless every deficit
//! there is below 1e-12 of the free stream (the solve's own skip,
//! `sequential::LN_INV_SKIP_TOLERANCE`) or masked by the model. A rotor's inflow is then a
//! function of the list of wakes it takes, combined in source order (the combination model;
//! the TI the `max` of the raised values), and a turbine's wake a function of its inflow and
//! its yaw. [`WakeLinks`] keeps, for every rotor, that list (the fractions and the raised TI
//! of each source whose wake acts on it) and for every source the rotors it acts on.
//!
//! A new set of yaws marks the turbines whose yaw bits changed. Visiting the sorted turbines
//! from the first marked one, a turbine whose list changed has its inflow combined again from
//! the list (from the sums saved after every [`WakeLinks::SUMS_EVERY`] entries, restarting
//! after the last saved one before its first changed entry); if that inflow differs in any bit
//! from the one its wake was shed with, or its yaw changed, it sheds its wake again: onto
//! every rotor after it within its lateral reach ([`RotorBlocks`]; the others its wake does
//! not act on), each pair compared with the stored one and the rotor's list updated where it
//! differs. Every other turbine keeps its
//! state and its wakes. The inflow of every rotor is thus combined from exactly the wakes a
//! fresh solve would combine, in the same order, each computed from the same source state: the
//! results are the **same bits** as a fresh solve (no tolerance beyond the solve's own skip).
//!
//! The reach is the solve's own: a Gauss wake has no cut-off, so at 1e-12 of the free stream
//! its reach grows with its width (7.4 σ either side of the deflected centre, about 8 rows of a
//! 5 D grid 200 D downstream); the top-hat `jensen` wake stops at its edge. What a yaw change
//! re-solves in a 32 × 32 grid at 275° is measured by `cargo xtask bench-scale`.
//!
//! Where this applies: the sequential solver without GCH's transverse velocities and without
//! a heterogeneous wind direction (whose curved wakes, `curved`, solve afresh). Those
//! vortices act on every rotor downstream and abreast (their field falls off only as a power
//! of the distance, ~1e-5 m/s still 10 km away, far above what moves a power by 1e-12 through
//! the wake-added yaw), so under them a yaw change moves every later rotor's wake, and the
//! solve restarts from the prefix instead (`prefix`); so do the other solvers (`cc`,
//! `turbopark`, `empirical_gauss`, whose mixing couples every rotor to every source upstream).

use super::conditions::Layout;
use super::sequential::raise_point_ti;
use super::{FarmEvaluator, FarmResult};
use crate::error::Result;
use crate::flow::FlowConditions;
use crate::wake::combination::{Combination, CombinationModel, fls::Fls, max::Max, sosfs::Sosfs};
use crate::wake::velocity::{LateralReach, SolverKind};

/// The wakes between the rotors of the last solve on this path (module documentation).
#[derive(Debug, Clone, Default)]
pub(super) struct WakeLinks {
    /// Turned off by [`FarmEvaluator::set_wake_reuse`]: the `*_reusing_wakes` methods restart
    /// from the prefix.
    off: bool,
    /// The links hold the evaluator's last solve (any other solve and new conditions clear it).
    current: bool,
    /// Per sorted rotor j: the sources whose wakes act on it, ascending.
    sources: Vec<Vec<u32>>,
    /// Per sorted rotor j: their deficit fractions, `n²` per source in the order of `sources`.
    fractions: Vec<Vec<f64>>,
    /// Per sorted rotor j: the TI each raises its points to (NaN: none), order of `sources`.
    raised_ti: Vec<Vec<f64>>,
    /// Per sorted source i: the rotors its wake acts on, ascending.
    targets: Vec<Vec<u32>>,
    /// The yaw bits per sorted turbine of the last solve.
    yaw_bits: Vec<u64>,
    /// Per sorted rotor and point: the TI its wake was shed with, before its own GCH mixing.
    inflow_ti: Vec<f64>,
    /// Scratch per solve: turbines to shed again, rotors whose list changed.
    shed: Vec<bool>,
    touched: Vec<bool>,
    /// Per sorted rotor: the first position in its list changed since its inflow was last
    /// combined (`u32::MAX`: none); the entries before it still give the saved sums.
    first_changed: Vec<u32>,
    /// Per sorted rotor: its combined deficits and raised TI after each
    /// [`WakeLinks::SUMS_EVERY`] entries of its list (`n²` each per saved sum), so that a
    /// rebuild restarts after the last unchanged ones.
    partial_wake_mps: Vec<Vec<f64>>,
    partial_ti: Vec<Vec<f64>>,
    /// Scratch: the rotors one wake acts on in this solve.
    new_targets: Vec<u32>,
    /// The sorted rotors by position, to find the ones a wake may reach.
    blocks: RotorBlocks,
    /// Scratch: the rotors after one source that its wake may reach, ascending.
    candidates: Vec<u32>,
    /// Scratch: one rotor's combined deficits, speeds and TI (n² each).
    wake_mps: Vec<f64>,
    u_mps: Vec<f64>,
    ti: Vec<f64>,
}

impl WakeLinks {
    /// Another solve changed the evaluator's state: the links no longer describe it.
    pub(super) fn forget(&mut self) {
        self.current = false;
    }

    /// Sized for `n` turbines of `np` points, every list empty (storage kept), the rotors
    /// indexed by position.
    fn clear(&mut self, n: usize, np: usize, layout: &Layout) {
        self.blocks.index(layout);
        for v in [&mut self.sources, &mut self.targets] {
            v.resize_with(n, Vec::new);
            v.iter_mut().for_each(Vec::clear);
        }
        for v in [
            &mut self.fractions,
            &mut self.raised_ti,
            &mut self.partial_wake_mps,
            &mut self.partial_ti,
        ] {
            v.resize_with(n, Vec::new);
            v.iter_mut().for_each(Vec::clear);
        }
        self.first_changed.clear();
        self.first_changed.resize(n, u32::MAX);
        self.yaw_bits.resize(n, 0);
        self.inflow_ti.resize(n * np, 0.0);
        self.shed.resize(n, false);
        self.touched.resize(n, false);
        for v in [&mut self.wake_mps, &mut self.u_mps, &mut self.ti] {
            v.resize(np, 0.0);
        }
    }

    /// Sets the wake of source `i` on rotor `j` (`fractions`, `raised_ti`); returns whether it
    /// differs from the stored one (or is new).
    fn set(&mut self, i: usize, j: usize, fractions: &[f64], raised_ti: f64) -> bool {
        let np = fractions.len();
        let sources = &mut self.sources[j];
        match sources.binary_search(&(i as u32)) {
            Ok(at) => {
                let stored = &mut self.fractions[j][at * np..(at + 1) * np];
                let same = stored
                    .iter()
                    .zip(fractions)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
                    && self.raised_ti[j][at].to_bits() == raised_ti.to_bits();
                if !same {
                    stored.copy_from_slice(fractions);
                    self.raised_ti[j][at] = raised_ti;
                    self.changed_at(j, at);
                }
                !same
            }
            Err(at) => {
                sources.insert(at, i as u32);
                let f = &mut self.fractions[j];
                f.splice(at * np..at * np, fractions.iter().copied());
                self.raised_ti[j].insert(at, raised_ti);
                self.changed_at(j, at);
                true
            }
        }
    }

    /// Removes the wake of source `i` from rotor `j`'s list (present).
    fn remove(&mut self, i: usize, j: usize, np: usize) {
        if let Ok(at) = self.sources[j].binary_search(&(i as u32)) {
            self.sources[j].remove(at);
            self.fractions[j].drain(at * np..(at + 1) * np);
            self.raised_ti[j].remove(at);
            self.changed_at(j, at);
        }
    }

    /// Entries of a list whose sums are saved together.
    const SUMS_EVERY: usize = 8;

    /// Rotor `j`'s list changed at position `at` (entries before it kept their places).
    fn changed_at(&mut self, j: usize, at: usize) {
        self.first_changed[j] = self.first_changed[j].min(at as u32);
    }

    /// Rotor `j`'s inflow combined from its list into `wake_mps`, `u_mps` and `ti`, in source
    /// order as the sequential solve adds it: from the saved sums after the entries before
    /// its first changed one (the same operations on the same entries, so the same bits),
    /// saving the sums anew from there. `u0_mps` and `point_y_m` are its points' free-stream
    /// speeds and lateral positions; `source_y_m`, `source_diameter_m` per sorted turbine.
    #[allow(
        clippy::too_many_arguments,
        reason = "one rotor's inputs, borrowed apart"
    )]
    fn combine_inflow(
        &mut self,
        j: usize,
        combination: CombinationModel,
        ambient_ti: f64,
        u0_mps: &[f64],
        point_y_m: &[f64],
        source_y_m: &[f64],
        source_diameter_m: &[f64],
    ) {
        let np = u0_mps.len();
        let every = Self::SUMS_EVERY;
        let len = self.sources[j].len();
        let kept = (self.first_changed[j] as usize).min(len) / every;
        self.first_changed[j] = u32::MAX;
        if kept == 0 {
            self.wake_mps.fill(0.0);
            self.ti.fill(ambient_ti);
        } else {
            let saved = (kept - 1) * np..kept * np;
            self.wake_mps
                .copy_from_slice(&self.partial_wake_mps[j][saved.clone()]);
            self.ti.copy_from_slice(&self.partial_ti[j][saved]);
        }
        self.partial_wake_mps[j].resize(len / every * np, 0.0);
        self.partial_ti[j].resize(len / every * np, 0.0);
        for chunk in kept..len.div_ceil(every) {
            let entries = chunk * every..((chunk + 1) * every).min(len);
            combine_list(
                combination,
                &self.fractions[j][entries.start * np..entries.end * np],
                u0_mps,
                &mut self.wake_mps,
            );
            for s in entries.clone() {
                let raised = self.raised_ti[j][s];
                if !raised.is_nan() {
                    let source = self.sources[j][s] as usize;
                    raise_point_ti(
                        &mut self.ti,
                        point_y_m,
                        source_y_m[source],
                        source_diameter_m[source],
                        raised,
                    );
                }
            }
            if entries.len() == every {
                let saved = chunk * np..(chunk + 1) * np;
                self.partial_wake_mps[j][saved.clone()].copy_from_slice(&self.wake_mps);
                self.partial_ti[j][saved].copy_from_slice(&self.ti);
            }
        }
        // The speed the solve leaves after the last source (it sets it from the deficit
        // after each).
        for ((u, &u0), &w) in self.u_mps.iter_mut().zip(u0_mps).zip(&self.wake_mps) {
            *u = u0 - w;
        }
    }
}

/// The sorted rotors in blocks of [`RotorBlocks::LEN`] consecutive sorted indices (so of
/// nearby downstream distances), each block's rotors also ordered by lateral position: a
/// wake's candidate rotors in a block are then the few within its lateral reach at the
/// block's farthest distance, found by two binary searches instead of a test of every rotor
/// after the source (most of which a wake, however wide its 1e-12 tails, does not reach).
#[derive(Debug, Clone, Default)]
struct RotorBlocks {
    /// Per block, its farthest downstream position (m).
    x_max_m: Vec<f64>,
    /// Block `b`'s sorted indices at `b·LEN..`, ordered by their lateral positions.
    by_y: Vec<u32>,
    /// The lateral positions in the order of `by_y` (m).
    y_m: Vec<f64>,
    /// The largest half-width of a rotor's points (m).
    half_width_max_m: f64,
}

impl RotorBlocks {
    /// Sorted indices per block.
    const LEN: usize = 32;

    /// Indexes the sorted rotors of `layout` (storage kept).
    fn index(&mut self, layout: &Layout) {
        let n = layout.x_m.len();
        self.by_y.clear();
        self.by_y.extend(0..n as u32);
        self.x_max_m.clear();
        for block in self.by_y.chunks_mut(Self::LEN) {
            block.sort_unstable_by(|&a, &b| {
                layout.y_m[a as usize].total_cmp(&layout.y_m[b as usize])
            });
            let xs = block.iter().map(|&j| layout.x_m[j as usize]);
            self.x_max_m.push(xs.fold(f64::NEG_INFINITY, f64::max));
        }
        self.y_m.clear();
        self.y_m
            .extend(self.by_y.iter().map(|&j| layout.y_m[j as usize]));
        self.half_width_max_m = layout.half_width_m.iter().copied().fold(0.0, f64::max);
    }

    /// The rotors after sorted source `i` (at `x_m`, `y_m`) whose hub lies within its wake's
    /// lateral reach (`FarmEvaluator::turn_lateral_reach`) plus the largest half-width, each
    /// block's bound taken at its farthest distance (the reach grows with the distance),
    /// into `out`, ascending; every rotor after `i` when the reach is unbounded. Every rotor
    /// left out is one the wake does not act on (`wake_on_rotor` is false there).
    fn candidates(
        &self,
        i: usize,
        x_m: f64,
        y_m: f64,
        reach: LateralReach,
        deflection_bound_m: f64,
        out: &mut Vec<u32>,
    ) {
        let n = self.by_y.len();
        out.clear();
        let bounded = reach.at_rotor_m.is_finite()
            && reach.per_m.is_finite()
            && reach.per_m >= 0.0
            && deflection_bound_m.is_finite();
        if !bounded {
            out.extend(i as u32 + 1..n as u32);
            return;
        }
        for b in (i + 1) / Self::LEN..self.x_max_m.len() {
            // The reach is nondecreasing in the distance: its largest over the block.
            let dx_far_m = (self.x_max_m[b] - x_m).max(0.0);
            let half_m = (reach.at_m(dx_far_m) + deflection_bound_m + self.half_width_max_m)
                * (1.0 + 1e-9)
                + 1e-6;
            let at = b * Self::LEN..((b + 1) * Self::LEN).min(n);
            let ys = &self.y_m[at.clone()];
            let lo = ys.partition_point(|&y| y < y_m - half_m);
            let hi = ys.partition_point(|&y| y <= y_m + half_m);
            let from = out.len();
            out.extend(
                self.by_y[at.start + lo..at.start + hi]
                    .iter()
                    .filter(|&&j| j as usize > i),
            );
            out[from..].sort_unstable();
        }
    }
}

impl FarmEvaluator {
    /// [`Self::farm_power_w`], re-solving only the turbines that the yaws changed since the
    /// previous call of a `*_reusing_wakes` method reach (through their wakes, and the wakes
    /// of the turbines those reach, …); every other turbine keeps its state and its wakes.
    /// The same bits as [`Self::farm_power_w`] (the solve's own 1e-12 skip of negligible wakes
    /// is the only reach bound). For the sequential solver without GCH's transverse
    /// velocities; the other models restart from the prefix instead
    /// ([`Self::farm_power_w_reusing_prefix`], also the same bits). Any other solve and
    /// [`Self::set_conditions`] discard the kept wakes; allocation-free once each rotor's list
    /// of wakes has held its most (the storage is kept).
    ///
    /// ```
    /// use floris_core::{Farm, FarmEvaluator, FarmModel, FlowConditions, library};
    ///
    /// let x = vec![0.0, 630.0, 1260.0, 0.0, 630.0, 1260.0];
    /// let y = vec![0.0, 0.0, 0.0, 2000.0, 2000.0, 2000.0];
    /// let farm = Farm::new(x, y, library::turbine("nrel_5MW")?)?;
    /// let mut ev = FarmEvaluator::new(&farm, &FarmModel::default())?;
    /// ev.set_conditions(&FlowConditions::default())?;
    /// let mut fresh = ev.clone();
    /// for front_yaw_deg in [-20.0, 0.0, 20.0] {
    ///     // Only the first row's wakes change: the second row, 2 km away, is not re-solved.
    ///     let yaw = [front_yaw_deg, 10.0, 0.0, 5.0, 5.0, 0.0];
    ///     assert_eq!(ev.farm_power_w_reusing_wakes(&yaw)?, fresh.farm_power_w(&yaw)?);
    /// }
    /// # Ok::<(), floris_core::FlorisError>(())
    /// ```
    pub fn farm_power_w_reusing_wakes(&mut self, yaw_deg: &[f64]) -> Result<f64> {
        self.extra.clear();
        self.check_yaw(yaw_deg)?;
        let cond = self.current_conditions()?;
        self.solve_reusing(yaw_deg, &cond);
        Ok(self.farm_power_sum_w())
    }

    /// [`Self::evaluate`], re-solving only what the yaws changed since the previous call of a
    /// `*_reusing_wakes` method reach ([`Self::farm_power_w_reusing_wakes`]); the same bits.
    pub fn evaluate_reusing_wakes(&mut self, yaw_deg: &[f64], out: &mut FarmResult) -> Result<()> {
        self.extra.clear();
        self.check_yaw(yaw_deg)?;
        let cond = self.current_conditions()?;
        self.solve_reusing(yaw_deg, &cond);
        self.write_results(yaw_deg, out);
        Ok(())
    }

    /// Whether the `*_reusing_wakes` methods re-solve only what a yaw reaches: for the
    /// sequential solver without GCH's transverse velocities and without a heterogeneous wind
    /// direction, unless turned off ([`Self::set_wake_reuse`]); elsewhere they restart from the
    /// prefix (which under a direction field solves afresh).
    pub fn reuses_wakes(&self) -> bool {
        !self.links.off
            && self.model.solver() == SolverKind::Sequential
            && !self.model.gch.transverse_velocities
            && !self.curved.active
    }

    /// Turns the wake reuse of the `*_reusing_wakes` methods on (the default) or off, when
    /// they restart from the prefix as the `*_reusing_prefix` methods do (the same bits either
    /// way; what `cargo xtask bench-scale` compares).
    pub fn set_wake_reuse(&mut self, on: bool) {
        self.links.off = !on;
        self.links.forget();
    }

    fn solve_reusing(&mut self, yaw_deg: &[f64], cond: &FlowConditions) {
        if self.reuses_wakes() {
            self.solve_reusing_wakes(yaw_deg, cond);
        } else {
            self.solve_reusing_prefix(yaw_deg, cond);
        }
    }

    /// The solve at `yaw_deg` re-solving only the turbines whose inflow or yaw changed since
    /// the last solve on this path (module documentation); the same bits as a fresh solve.
    /// The first call after other solves or new conditions solves every turbine.
    pub(super) fn solve_reusing_wakes(&mut self, yaw_deg: &[f64], cond: &FlowConditions) {
        let n = self.farm.len();
        let np = self.n_points;
        // The prefix checkpoints no longer match the state this leaves.
        self.checkpoints.forget();
        let mut links = std::mem::take(&mut self.links);
        let first = if links.current {
            let mut first = n;
            for (i, &k) in self.layout.order.iter().enumerate() {
                let bits = yaw_deg[k].to_bits();
                links.shed[i] = bits != links.yaw_bits[i];
                if links.shed[i] {
                    links.yaw_bits[i] = bits;
                    first = first.min(i);
                }
            }
            links.touched.fill(false);
            first
        } else {
            links.clear(n, np, &self.layout);
            self.reset_rows(cond);
            links.inflow_ti.copy_from_slice(&self.state.ti);
            for (i, &k) in self.layout.order.iter().enumerate() {
                links.yaw_bits[i] = yaw_deg[k].to_bits();
            }
            links.shed.fill(true);
            links.touched.fill(false);
            0
        };
        let combination = self.model.wake.combination;
        let ambient = cond.turbulence_intensity;
        for i in first..n {
            let row = i * np..(i + 1) * np;
            if links.touched[i] {
                links.combine_inflow(
                    i,
                    combination,
                    ambient,
                    &self.inflow.u_initial_mps[row.clone()],
                    &self.layout.point_y_m[row.clone()],
                    &self.layout.y_m,
                    &self.layout.diameter_m,
                );
                let same_bits =
                    |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
                if !same_bits(&links.wake_mps, &self.state.wake_mps[row.clone()])
                    || !same_bits(&links.ti, &links.inflow_ti[row.clone()])
                {
                    self.state.wake_mps[row.clone()].copy_from_slice(&links.wake_mps);
                    self.state.u_mps[row.clone()].copy_from_slice(&links.u_mps);
                    links.inflow_ti[row.clone()].copy_from_slice(&links.ti);
                    links.shed[i] = true;
                }
            }
            if !links.shed[i] {
                continue;
            }
            // Its own GCH mixing is added at its turn, to the TI it takes from upstream.
            self.state.ti[row.clone()].copy_from_slice(&links.inflow_ti[row]);
            links.new_targets.clear();
            if let Some(turn) = self.begin_turn(i, yaw_deg, cond) {
                let (reach, deflection_bound_m) = self.turn_lateral_reach(&turn);
                links.blocks.candidates(
                    i,
                    self.layout.x_m[i],
                    self.layout.y_m[i],
                    reach,
                    deflection_bound_m,
                    &mut links.candidates,
                );
                for c in 0..links.candidates.len() {
                    let j = links.candidates[c] as usize;
                    if !self.wake_on_rotor(&turn, j) {
                        continue;
                    }
                    let u0 = &self.inflow.u_initial_mps[j * np..(j + 1) * np];
                    let overlap = self
                        .scratch
                        .fractions
                        .iter()
                        .zip(u0)
                        .filter(|&(&f, &u0)| crate::wake::turbulence::counts_as_overlap(f * u0))
                        .count();
                    let raised = self
                        .added_ti_on_rotor(&turn, j, overlap)
                        .unwrap_or(f64::NAN);
                    if links.set(i, j, &self.scratch.fractions, raised) {
                        links.touched[j] = true;
                    }
                    links.new_targets.push(j as u32);
                }
            }
            // The rotors it no longer acts on (both lists ascending).
            let mut at = 0;
            for t in 0..links.targets[i].len() {
                let j = links.targets[i][t];
                while at < links.new_targets.len() && links.new_targets[at] < j {
                    at += 1;
                }
                if links.new_targets.get(at) != Some(&j) {
                    links.remove(i, j as usize, np);
                    links.touched[j as usize] = true;
                }
            }
            let WakeLinks {
                targets,
                new_targets,
                ..
            } = &mut links;
            targets[i].clear();
            targets[i].extend_from_slice(new_targets);
        }
        links.current = true;
        self.links = links;
        self.average_ti_from(first.min(n));
        self.report_ti_dependent_points(first.min(n), cond.air_density_kg_m3);
        self.state.solved = true;
    }
}

/// Combines a rotor's list of wakes, `fractions` (`u0_mps.len()` per source, in source order)
/// × the free stream `u0_mps`, into its deficits `wake_mps` (zero on entry): the sums
/// [`super::sequential::combine_fractions`] forms, in the same order and so to the same bits,
/// without its overlap count (a rebuild needs none) and with the model picked once, so that
/// the per-point loop vectorises (the `sosfs` square roots dominate a rebuild).
fn combine_list(
    combination: CombinationModel,
    fractions: &[f64],
    u0_mps: &[f64],
    wake_mps: &mut [f64],
) {
    fn each<C: Combination>(c: C, fractions: &[f64], u0_mps: &[f64], wake_mps: &mut [f64]) {
        for source in fractions.chunks_exact(u0_mps.len()) {
            for ((w, &f), &u0) in wake_mps.iter_mut().zip(source).zip(u0_mps) {
                *w = c.combine(*w, f * u0);
            }
        }
    }
    match combination {
        CombinationModel::Sosfs => each(Sosfs, fractions, u0_mps, wake_mps),
        CombinationModel::Fls => each(Fls, fractions, u0_mps, wake_mps),
        CombinationModel::Max => each(Max, fractions, u0_mps, wake_mps),
    }
}
