//! Observation-point (OP) chains (FLORIDyn's idea: Gebraad & van Wingerden 2014; Becker et al.
//! 2022). Each turbine emits one OP per step at its rotor; the OP keeps the turbine's state at
//! emission and drifts with the ambient wind. A chain is the turbine's wake centreline through
//! time: where the wind turned, the chain bends; where the yaw changed, the new state is still
//! travelling downstream.

use std::collections::VecDeque;

use floris_core::wake::velocity::LateralReach;

use crate::inflow::{Domain, dot, sub};

/// The turbine state an OP carries downstream (what the wake equations need).
///
/// The velocity deficit and the deflection take the rotor's state at different points of
/// FLORIS's solver step when the Gauss-Curl Hybrid terms are on: the deflection the yaw plus
/// the wake-added yaw and the TI before the yaw-added mixing raises it, the deficit (and the
/// GCH vortices) the yaw itself and the raised TI. Without GCH each pair holds one value twice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpState {
    /// Yaw misalignment against the local flow at emission, FLORIS sign (rad): the velocity
    /// deficit's and the GCH vortices'.
    pub yaw_rad: f64,
    /// The yaw the deflection takes (rad): `yaw_rad` plus GCH's wake-added yaw (secondary
    /// steering; FLORIS's `effective_yaw_i`), `yaw_rad` without it.
    pub effective_yaw_rad: f64,
    /// FLORIS's `ct_i` (Ct·cos γ) at emission.
    pub thrust_coefficient: f64,
    /// Axial induction at emission.
    pub axial_induction: f64,
    /// Turbulence intensity at the rotor at emission (ambient with wake-added, plus GCH's
    /// yaw-added mixing): the velocity deficit's, and what FLORIS reports.
    pub turbulence_intensity: f64,
    /// `turbulence_intensity` before GCH's yaw-added mixing (the same without it): the
    /// deflection's.
    pub deflection_turbulence_intensity: f64,
    /// The rotor's cubic-mean speed at emission (m/s): the circulation of GCH's
    /// wake-rotation vortex.
    pub rotor_average_velocity_mps: f64,
    /// FLORIS's `U∞` at emission (m/s): the mean free-stream speed over every rotor point of
    /// the farm, which scales GCH's circulations and their decay.
    pub u_inf_mps: f64,
}

impl OpState {
    /// A state without GCH terms (each pair of the deficit's and the deflection's values
    /// equal), for a rotor with no wake yet.
    pub fn classic(
        yaw_rad: f64,
        thrust_coefficient: f64,
        axial_induction: f64,
        turbulence_intensity: f64,
    ) -> Self {
        Self {
            yaw_rad,
            effective_yaw_rad: yaw_rad,
            thrust_coefficient,
            axial_induction,
            turbulence_intensity,
            deflection_turbulence_intensity: turbulence_intensity,
            rotor_average_velocity_mps: 0.0,
            u_inf_mps: 0.0,
        }
    }

    fn lerp(&self, other: &Self, w: f64) -> Self {
        let l = |a: f64, b: f64| a + w * (b - a);
        Self {
            yaw_rad: l(self.yaw_rad, other.yaw_rad),
            effective_yaw_rad: l(self.effective_yaw_rad, other.effective_yaw_rad),
            thrust_coefficient: l(self.thrust_coefficient, other.thrust_coefficient),
            axial_induction: l(self.axial_induction, other.axial_induction),
            turbulence_intensity: l(self.turbulence_intensity, other.turbulence_intensity),
            deflection_turbulence_intensity: l(
                self.deflection_turbulence_intensity,
                other.deflection_turbulence_intensity,
            ),
            rotor_average_velocity_mps: l(
                self.rotor_average_velocity_mps,
                other.rotor_average_velocity_mps,
            ),
            u_inf_mps: l(self.u_inf_mps, other.u_inf_mps),
        }
    }
}

/// One observation point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservationPoint {
    /// Position in the ground frame (m).
    pub position_m: [f64; 2],
    /// Unit vector of the wind that last moved it: the chain's local downstream direction.
    pub direction: [f64; 2],
    /// Path length travelled since emission (m): the wake equations' downstream distance.
    pub distance_m: f64,
    /// The emitting turbine's state.
    pub state: OpState,
}

/// Where a point sits relative to a chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainPosition {
    /// Downstream distance along the chain (m).
    pub distance_m: f64,
    /// Offset from the chain's centreline, positive to the left looking downstream (m).
    pub lateral_m: f64,
    /// The state interpolated between the OPs either side.
    pub state: OpState,
}

/// One turbine's OPs, newest (at the rotor) first, in one contiguous ring buffer.
#[derive(Debug, Clone)]
pub struct Chain {
    ops: VecDeque<ObservationPoint>,
    /// Per OP, same order: a bound on |deflection| of a wake with its state (m), given at
    /// emission (see [`Self::deflection_bound_m`]).
    op_deflection_bound_m: VecDeque<f64>,
    /// The largest of `op_deflection_bound_m`.
    deflection_bound_m: f64,
    /// Per OP, same order: a bound on the lateral reach of a wake with its state (about its
    /// deflected centre), given at emission (see [`Self::locate_in_reach`]).
    op_reach: VecDeque<LateralReach>,
    /// The component-wise largest reach bound of any OP emitted so far: a bound for the
    /// chain's OPs (not lowered as OPs leave, which would cost a pass per step).
    reach: LateralReach,
    /// Where the whole chain is, from [`Self::refresh_extent`] (kept by [`Self::emit`]);
    /// `None` once the OPs have moved since.
    extent: Option<Extent>,
    /// Where each block of [`BLOCK_OPS`] segments is, with the largest reach bound of its
    /// OPs, from [`Self::refresh_extent`]; emptied when an OP is emitted or the OPs move.
    blocks: Vec<(Extent, LateralReach)>,
}

/// How near the plane of a rotor a point counts as abreast of it (m; [`Chain::before_start`]):
/// far above the rounding of positions in a farm (< 1e-9 m), far below any spacing of rotors.
pub const ABREAST_M: f64 = 1e-6;

/// Segments per block of [`Chain::scan_in_reach`]: a block's box is about 64 OP spacings
/// long (≈ 0.5 km at 8 m/s and 1 s steps), short against a chain of kilometres, whose one box
/// widened by the reach at its far end covers a whole farm.
const BLOCK_OPS: usize = 64;

/// Where a chain's OPs are: what [`Chain::locate_in_reach`] tests first, before any search.
#[derive(Debug, Clone, Copy)]
struct Extent {
    /// The bounding box of the OPs' positions (m); empty (min > max) without OPs.
    min_m: [f64; 2],
    max_m: [f64; 2],
    /// The largest path distance of an OP (m).
    max_distance_m: f64,
    /// Over the segments, the largest L1 length and L1 change of direction, and the smallest
    /// of |direction|² and of the two directions' dot product: what bounds the along-flow
    /// slack of a foot ([`Self::slack_m`]).
    max_segment_l1_m: f64,
    max_turn_l1: f64,
    min_direction_dot: f64,
}

impl Default for Extent {
    fn default() -> Self {
        Self {
            min_m: [f64::INFINITY; 2],
            max_m: [f64::NEG_INFINITY; 2],
            max_distance_m: 0.0,
            max_segment_l1_m: 0.0,
            max_turn_l1: 0.0,
            min_direction_dot: f64::INFINITY,
        }
    }
}

/// `*m = min(*m, v)`, but a NaN, once in, stays (unlike with `f64::min`): nothing compares
/// below or above it, so a bounding box with a NaN rules nothing out.
#[inline]
pub(crate) fn lower(m: &mut f64, v: f64) {
    if !m.is_nan() && (v < *m || v.is_nan()) {
        *m = v;
    }
}

/// [`lower`]'s counterpart for the maximum.
#[inline]
pub(crate) fn raise(m: &mut f64, v: f64) {
    if !m.is_nan() && (v > *m || v.is_nan()) {
        *m = v;
    }
}

impl Extent {
    /// Adds OP `b`, `a` being its neighbour (if any). A NaN, once in, stays (unlike with
    /// `f64::min`) and disables the test: nothing compares below or above NaN.
    #[inline]
    fn include(&mut self, a: Option<&ObservationPoint>, b: &ObservationPoint) {
        for c in 0..2 {
            lower(&mut self.min_m[c], b.position_m[c]);
            raise(&mut self.max_m[c], b.position_m[c]);
        }
        raise(&mut self.max_distance_m, b.distance_m);
        lower(&mut self.min_direction_dot, dot(b.direction, b.direction));
        if let Some(a) = a {
            let l1 = |v: [f64; 2]| v[0].abs() + v[1].abs();
            raise(
                &mut self.max_segment_l1_m,
                l1(sub(b.position_m, a.position_m)),
            );
            raise(&mut self.max_turn_l1, l1(sub(b.direction, a.direction)));
            lower(&mut self.min_direction_dot, dot(a.direction, b.direction));
        }
    }

    /// A bound on how far the centreline point [`Chain::locate`] finds on a segment from OP
    /// `a` to OP `b` (the foot) lies off the located point's cross-flow line, along the flow
    /// (m). With `s = b − a`, `e = b.direction − a.direction` and the foot at weight `w`, the
    /// point's offset along the unnormalised interpolated direction `d(w)` is exactly
    /// `w(1 − w)·s·e` (the weight puts it between the two cross-flow lines by linear
    /// interpolation), so |along| ≤ `|s|·|e| / (4|d(w)|)`, and `|d(w)|² ≥ min(|a.dir|²,
    /// |b.dir|², a.dir·b.dir)` (a combination of the three with non-negative weights summing
    /// to one). L1 norms bound the Euclidean ones. Infinite where the directions turn by 90°
    /// or more.
    /// Whether a point of the box `[min_m, max_m]` may lie within `reach` (at this extent's
    /// largest distance) plus `deflection_bound_m` plus the slack of a foot of a segment in
    /// this extent: the box widened by all that overlaps the OPs' box.
    #[inline]
    fn may_reach(
        &self,
        reach: LateralReach,
        deflection_bound_m: f64,
        min_m: [f64; 2],
        max_m: [f64; 2],
    ) -> bool {
        let reach = reach.at_rotor_m + reach.per_m.max(0.0) * self.max_distance_m;
        // Margins far beyond the rounding of positions (< 1e-9 m in a domain of 1e5 m).
        let w = (reach + deflection_bound_m + self.slack_m()) * (1.0 + 1e-9) + 1e-3;
        // Written as the negation of "out" so that a NaN anywhere keeps the chain in.
        !(max_m[0] < self.min_m[0] - w
            || min_m[0] > self.max_m[0] + w
            || max_m[1] < self.min_m[1] - w
            || min_m[1] > self.max_m[1] + w)
    }

    fn slack_m(&self) -> f64 {
        if self.min_direction_dot > 0.0 {
            0.25 * self.max_segment_l1_m * self.max_turn_l1 / self.min_direction_dot.sqrt()
                * (1.0 + 1e-9)
        } else {
            f64::INFINITY
        }
    }
}

impl Default for Chain {
    fn default() -> Self {
        Self::with_capacity(0)
    }
}

impl Chain {
    /// An empty chain with room for `capacity` OPs.
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            ops: VecDeque::with_capacity(capacity),
            op_deflection_bound_m: VecDeque::with_capacity(capacity),
            deflection_bound_m: 0.0,
            op_reach: VecDeque::with_capacity(capacity),
            reach: LateralReach {
                at_rotor_m: 0.0,
                per_m: 0.0,
            },
            extent: None,
            blocks: Vec::new(),
        }
    }

    /// The OPs, newest first.
    pub fn ops(&self) -> &VecDeque<ObservationPoint> {
        &self.ops
    }

    /// Adds a freshly emitted OP at the rotor, with a bound on the magnitude of the
    /// deflection a wake of its state can have along the chain (m; `f64::INFINITY` if none is
    /// known) and one on the lateral reach of that wake about its deflected centre
    /// (floris-core's [`VelocityDeficit::lateral_reach`]; [`LateralReach::UNBOUNDED`] if none
    /// is known).
    ///
    /// [`VelocityDeficit::lateral_reach`]: floris_core::wake::velocity::VelocityDeficit::lateral_reach
    pub fn emit(&mut self, op: ObservationPoint, deflection_bound_m: f64, reach: LateralReach) {
        if let Some(e) = &mut self.extent {
            e.include(self.ops.front(), &op);
        }
        self.blocks.clear();
        self.ops.push_front(op);
        self.op_deflection_bound_m.push_front(deflection_bound_m);
        self.deflection_bound_m = self.deflection_bound_m.max(deflection_bound_m);
        self.op_reach.push_front(reach);
        self.reach = self.reach.max(reach);
    }

    /// Takes the chain's extent (its OPs' bounding box and what bounds the slack of a foot)
    /// for [`Self::locate_in_reach`]'s first test, valid until the OPs next move: a pass over
    /// the OPs, worth it before many points are located (a lidar scan), not for a few.
    /// The blocks of [`Self::scan_in_reach`] are taken too: block `b` holds OPs
    /// `b·BLOCK_OPS ..= (b + 1)·BLOCK_OPS`, so each segment lies wholly in one block.
    pub fn refresh_extent(&mut self) {
        let mut e = Extent::default();
        self.blocks.clear();
        let mut block = (Extent::default(), self.reach);
        for (i, op) in self.ops.iter().enumerate() {
            let previous = i.checked_sub(1).map(|j| &self.ops[j]);
            e.include(previous, op);
            let reach = self.op_reach[i];
            if i % BLOCK_OPS == 0 {
                // `op` closes the block before (if any) and opens the next.
                if i > 0 {
                    block.0.include(previous, op);
                    block.1 = block.1.max(reach);
                    self.blocks.push(block);
                }
                block = (Extent::default(), reach);
                block.0.include(None, op);
            } else {
                block.0.include(previous, op);
                block.1 = block.1.max(reach);
            }
        }
        if self.ops.len() % BLOCK_OPS != 1 {
            // The last block has a segment (one OP alone past a boundary has none).
            self.blocks.push(block);
        }
        self.extent = Some(e);
    }

    /// The largest deflection bound of the chain's OPs, given at emission (m): what lets a
    /// caller skip the wake at points laterally far from the chain without evaluating the
    /// deflection.
    pub fn deflection_bound_m(&self) -> f64 {
        self.deflection_bound_m
    }

    /// Moves every OP with `wind_mps(position)` (ground frame, m/s) for `dt_s`, then drops
    /// the oldest OPs that have left `domain`.
    pub fn advect(
        &mut self,
        dt_s: f64,
        domain: &Domain,
        mut wind_mps: impl FnMut([f64; 2]) -> [f64; 2],
    ) {
        for op in &mut self.ops {
            let w = wind_mps(op.position_m);
            let speed = (w[0] * w[0] + w[1] * w[1]).sqrt();
            op.position_m = [
                op.position_m[0] + w[0] * dt_s,
                op.position_m[1] + w[1] * dt_s,
            ];
            op.distance_m += speed * dt_s;
            if speed > 0.0 {
                op.direction = [w[0] / speed, w[1] / speed];
            }
        }
        let mut dropped = false;
        while self
            .ops
            .back()
            .is_some_and(|op| !domain.contains(op.position_m))
        {
            self.ops.pop_back();
            self.op_deflection_bound_m.pop_back();
            self.op_reach.pop_back();
            dropped = true;
        }
        if dropped {
            self.deflection_bound_m = self
                .op_deflection_bound_m
                .iter()
                .copied()
                .fold(0.0, f64::max);
        }
        self.extent = None;
        self.blocks.clear();
    }

    /// Locates `p` against the chain: the segment between the last OP that `p` lies
    /// downstream of and the next one. `None` upstream of the rotor or beyond the chain's end.
    #[inline]
    pub fn locate(&self, p: [f64; 2]) -> Option<ChainPosition> {
        self.segment(p).map(|i| self.on_segment(i, p))
    }

    /// [`Self::locate`], but also `None` where `p` is surely out of the reach of the chain's
    /// wake: laterally farther from the centreline than the chain's deflection bound plus the
    /// lateral reach ([`Self::emit`]) of the larger of the two OPs' reaches around `p` — where
    /// floris-core's `slice_negligible` is true of the located wake, so a caller skipping
    /// it changes nothing. The test is made before the centreline point is normalised and,
    /// first, for the whole chain at once: `p` farther from the OPs' bounding box than the
    /// largest reach at the largest distance, plus the deflection bound, plus the largest
    /// along-flow slack of a foot (`Extent::slack_m`), lies at least that far laterally from
    /// every segment (this first test only after [`Self::refresh_extent`]). Nothing is skipped
    /// beyond `max_distance_m` downstream (where the deflection bound no longer holds).
    #[inline]
    pub fn locate_in_reach(&self, p: [f64; 2], max_distance_m: f64) -> Option<ChainPosition> {
        if !self.box_in_reach(p, p, max_distance_m) {
            return None;
        }
        let i = self.segment(p)?;
        let (w, foot, dir) = self.segment_foot(i, p);
        let (a, b) = (&self.ops[i], &self.ops[i + 1]);
        let distance_m = a.distance_m + w * (b.distance_m - a.distance_m);
        if distance_m <= max_distance_m {
            // |lateral| = |u| / |dir| with u the offset across the unnormalised direction.
            let reach = self.op_reach[i].max(self.op_reach[i + 1]).at_m(distance_m);
            let need = (reach + self.deflection_bound_m).max(0.0) + 1e-6;
            let q = sub(p, foot);
            let u = q[1] * dir[0] - q[0] * dir[1];
            if u * u * (1.0 - 1e-12) > need * need * dot(dir, dir) {
                return None;
            }
        }
        Some(self.position_at_foot(i, p, (w, foot, dir)))
    }

    /// Whether any point of the box `[min_m, max_m]` may be in reach of the chain's wake:
    /// `false` only where [`Self::locate_in_reach`] is `None` for every point of it, by its
    /// first test (the OPs' bounding box widened by the reach, the deflection bound and the
    /// slack of a foot; always `true` before [`Self::refresh_extent`] or where the chain is
    /// longer than `max_distance_m`). One test for a whole lidar scan instead of one per point.
    #[inline]
    pub fn box_in_reach(&self, min_m: [f64; 2], max_m: [f64; 2], max_distance_m: f64) -> bool {
        match self
            .extent
            .as_ref()
            .filter(|e| e.max_distance_m <= max_distance_m)
        {
            Some(e) => e.may_reach(self.reach, self.deflection_bound_m, min_m, max_m),
            None => true,
        }
    }

    /// [`Self::box_in_reach`], sharper for a box far smaller than the chain (a lidar scan):
    /// `false` also where the box is out of reach of each block of segments, by the same test
    /// on the block's own box and reach (a point in reach of a segment lies within the reach,
    /// the deflection bound and the slack of its foot, and the foot lies in the segment's
    /// block). One pass over the blocks; `true` before [`Self::refresh_extent`] or after an
    /// emission.
    pub fn scan_in_reach(&self, min_m: [f64; 2], max_m: [f64; 2], max_distance_m: f64) -> bool {
        if !self.box_in_reach(min_m, max_m, max_distance_m) {
            return false;
        }
        if self.extent.is_none() || self.blocks.is_empty() {
            return true;
        }
        self.blocks.iter().any(|(e, reach)| {
            e.max_distance_m > max_distance_m
                || e.may_reach(*reach, self.deflection_bound_m, min_m, max_m)
        })
    }

    /// The segment [`Self::locate`] places `p` on: the index `i` of its first OP, `p` lying
    /// downstream of OP `i`'s cross-flow line and upstream of OP `i + 1`'s.
    #[inline]
    fn segment(&self, p: [f64; 2]) -> Option<usize> {
        let n = self.ops.len();
        if n < 2 {
            return None;
        }
        // OPs are ordered by age; p is downstream of the young ones, upstream of the old ones.
        // Most points a farm asks about are upstream of a given rotor: answer those at once.
        let downstream_of = |op: &ObservationPoint| dot(sub(p, op.position_m), op.direction) >= 0.0;
        if !downstream_of(&self.ops[0]) || downstream_of(&self.ops[n - 1]) {
            return None;
        }
        // OPs are about evenly spaced along the chain, so the distance along the newest OP's
        // direction guesses the segment; gallop from the guess, then bisect. (A plain binary
        // search over hundreds of OPs was the simulator's hottest loop.)
        let first = &self.ops[0];
        let spacing = self.ops[n - 1].distance_m / (n - 1) as f64;
        let along = dot(sub(p, first.position_m), first.direction);
        let guess = if spacing > 0.0 {
            ((along / spacing) as usize).clamp(1, n - 1)
        } else {
            1
        };
        // Invariant for the bisection: p is downstream of OP `lo` and upstream of OP `hi`.
        let (mut lo, mut hi);
        if downstream_of(&self.ops[guess]) {
            (lo, hi) = (guess, n - 1);
            let mut step = 1;
            while lo + step < n - 1 {
                if !downstream_of(&self.ops[lo + step]) {
                    hi = lo + step;
                    break;
                }
                lo += step;
                step *= 2;
            }
        } else {
            (lo, hi) = (0, guess);
            let mut step = 1;
            while hi > step {
                if downstream_of(&self.ops[hi - step]) {
                    lo = hi - step;
                    break;
                }
                hi -= step;
                step *= 2;
            }
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if downstream_of(&self.ops[mid]) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo)
    }

    /// The position of `p` relative to the segment from OP `i` to OP `i + 1`, `p` lying
    /// downstream of OP `i`'s cross-flow line and upstream of OP `i + 1`'s (what
    /// [`Self::locate`] found).
    ///
    /// The wake's cross-section is across the flow that carried the OPs, so `p` is placed
    /// between the two cross-flow lines: the weight is the fraction of the way from the
    /// first line to the second, the centreline point (foot) the segment at that weight, and
    /// the lateral offset measured along the interpolated cross-flow direction. Where the
    /// segment runs along the flow this is the perpendicular foot on the segment. Measured
    /// perpendicular to the *segment* instead, a point far to the side of a segment the
    /// meandering had turned across the flow projected beyond the segment's end onto its
    /// extension, and read a lateral offset near zero: thin streaks of deficit along that
    /// extension, across the wind, far outside the wake (issue 11).
    #[inline]
    fn on_segment(&self, i: usize, p: [f64; 2]) -> ChainPosition {
        self.position_at_foot(i, p, self.segment_foot(i, p))
    }

    /// [`Self::on_segment`] from [`Self::segment_foot`]'s result.
    #[inline]
    fn position_at_foot(
        &self,
        i: usize,
        p: [f64; 2],
        (w, foot, dir): (f64, [f64; 2], [f64; 2]),
    ) -> ChainPosition {
        let (a, b) = (&self.ops[i], &self.ops[i + 1]);
        let l = dir[0].hypot(dir[1]);
        let along = if l > 0.0 {
            [dir[0] / l, dir[1] / l]
        } else {
            a.direction
        };
        let left = [-along[1], along[0]];
        ChainPosition {
            distance_m: a.distance_m + w * (b.distance_m - a.distance_m),
            lateral_m: dot(sub(p, foot), left),
            state: a.state.lerp(&b.state, w),
        }
    }

    /// [`Self::on_segment`]'s weight, foot and interpolated (unnormalised) direction.
    #[inline]
    fn segment_foot(&self, i: usize, p: [f64; 2]) -> (f64, [f64; 2], [f64; 2]) {
        let (a, b) = (&self.ops[i], &self.ops[i + 1]);
        let ahead_a = dot(sub(p, a.position_m), a.direction);
        let ahead_b = dot(sub(p, b.position_m), b.direction);
        let w = if ahead_a > ahead_b {
            (ahead_a / (ahead_a - ahead_b)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = sub(b.position_m, a.position_m);
        let foot = [a.position_m[0] + w * d[0], a.position_m[1] + w * d[1]];
        let dir = [
            a.direction[0] + w * (b.direction[0] - a.direction[0]),
            a.direction[1] + w * (b.direction[1] - a.direction[1]),
        ];
        (w, foot, dir)
    }

    /// Where `p` lies before the chain starts: between the plane of the rotor at `rotor_m`
    /// (the chain's turbine) and its newest OP, which the wind has carried a step downstream
    /// since its emission. The distance is measured from the rotor along the newest OP's
    /// direction, the lateral offset from the rotor's axis, and the state is the newest OP's.
    /// `None` elsewhere, or without OPs. A point abreast of the rotor (within
    /// [`ABREAST_M`] of its plane, as the rotors of a row across an aligned wind are)
    /// counts only if `abreast_counts`, at distance 0.
    ///
    /// Only GCH's transverse velocities reach there: FLORIS adds a rotor's vortices to every
    /// point with dx ≥ 0, from its own plane on, while its Gaussian deficit is nil so close.
    pub fn before_start(
        &self,
        p: [f64; 2],
        rotor_m: [f64; 2],
        abreast_counts: bool,
    ) -> Option<ChainPosition> {
        let first = self.ops.front()?;
        let r = sub(p, rotor_m);
        let along = dot(r, first.direction);
        let abreast = along.abs() <= ABREAST_M;
        if (abreast && !abreast_counts) || (!abreast && along < 0.0) || along >= first.distance_m {
            return None;
        }
        Some(ChainPosition {
            distance_m: if abreast { 0.0 } else { along },
            lateral_m: dot(r, [-first.direction[1], first.direction[0]]),
            state: first.state,
        })
    }

    /// The centreline point at path distance `distance_m`, its left normal and the state
    /// there; `None` if the chain is shorter.
    pub fn at_distance(&self, distance_m: f64) -> Option<([f64; 2], [f64; 2], OpState)> {
        let n = self.ops.len();
        let k = self.ops.partition_point(|op| op.distance_m <= distance_m);
        if k == 0 || k == n {
            return None;
        }
        let (a, b) = (&self.ops[k - 1], &self.ops[k]);
        let span = b.distance_m - a.distance_m;
        let w = if span > 0.0 {
            (distance_m - a.distance_m) / span
        } else {
            0.0
        };
        let d = sub(b.position_m, a.position_m);
        let l = d[0].hypot(d[1]);
        let along = if l > 0.0 {
            [d[0] / l, d[1] / l]
        } else {
            a.direction
        };
        Some((
            [a.position_m[0] + w * d[0], a.position_m[1] + w * d[1]],
            [-along[1], along[0]],
            a.state.lerp(&b.state, w),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(yaw_rad: f64) -> OpState {
        OpState::classic(yaw_rad, 0.8, 0.25, 0.06)
    }

    fn domain() -> Domain {
        Domain {
            x_min_m: -100.0,
            x_max_m: 1000.0,
            y_min_m: -500.0,
            y_max_m: 500.0,
        }
    }

    /// A chain grown for `steps` steps of 1 s in a uniform wind `w`, yaw = step index.
    fn grown(w: [f64; 2], steps: usize) -> Chain {
        let mut chain = Chain::with_capacity(steps);
        let speed = w[0].hypot(w[1]);
        for i in 0..steps {
            chain.advect(1.0, &domain(), |_| w);
            chain.emit(
                ObservationPoint {
                    position_m: [0.0, 0.0],
                    direction: [w[0] / speed, w[1] / speed],
                    distance_m: 0.0,
                    state: state(i as f64),
                },
                0.0,
                LateralReach::UNBOUNDED,
            );
        }
        chain
    }

    #[test]
    fn straight_chain_locates_points_exactly() {
        let chain = grown([8.0, 0.0], 100);
        let hit = chain.locate([300.0, 25.0]).unwrap();
        assert!((hit.distance_m - 300.0).abs() < 1e-9);
        assert!((hit.lateral_m - 25.0).abs() < 1e-9);
        // The OP at 300 m was emitted 37.5 steps before the newest (index 99): yaw 61.5.
        assert!((hit.state.yaw_rad - 61.5).abs() < 1e-9);
        assert!(chain.locate([-5.0, 0.0]).is_none(), "upstream of the rotor");
        assert!(chain.locate([900.0, 0.0]).is_none(), "beyond the chain");
    }

    /// Between a rotor and its newest OP (a step downstream) a point is placed from the
    /// rotor's plane; abreast of the rotor only if asked; never upstream or past the OP.
    #[test]
    fn points_before_the_chain_start_are_placed_from_the_rotor() {
        let chain = grown([8.0, 0.0], 10);
        // The newest OP was emitted at the rotor (0, 0) and has not moved yet.
        assert!(chain.before_start([4.0, 30.0], [0.0, 0.0], true).is_none());
        let mut moved = chain.clone();
        moved.advect(1.0, &domain(), |_| [8.0, 0.0]);
        let at = moved.before_start([3.0, -25.0], [0.0, 0.0], false).unwrap();
        assert!((at.distance_m - 3.0).abs() < 1e-12 && (at.lateral_m + 25.0).abs() < 1e-12);
        assert_eq!(at.state, moved.ops()[0].state);
        let abreast = [0.5 * ABREAST_M, 900.0];
        assert_eq!(moved.before_start(abreast, [0.0, 0.0], false), None);
        let at = moved.before_start(abreast, [0.0, 0.0], true).unwrap();
        assert_eq!(at.distance_m, 0.0);
        assert!(moved.before_start([-1.0, 0.0], [0.0, 0.0], true).is_none());
        assert!(moved.before_start([8.5, 0.0], [0.0, 0.0], true).is_none());
    }

    #[test]
    fn tilted_chain_measures_perpendicular_to_itself() {
        let chain = grown([8.0, 1.0], 100);
        let hit = chain.locate([400.0, 50.0]).unwrap();
        // The centreline is y = x/8: at x = 400 it is at y = 50, so lateral 0.
        assert!(hit.lateral_m.abs() < 1e-9);
        assert!((hit.distance_m - 400.0 * (1.0f64 + 1.0 / 64.0).sqrt()).abs() < 1e-9);
        let (p, normal, _) = chain.at_distance(hit.distance_m).unwrap();
        assert!((p[0] - 400.0).abs() < 1e-9 && (p[1] - 50.0).abs() < 1e-9);
        assert!(normal[1] > 0.99);
    }

    proptest::proptest! {
        /// The galloping search finds the same segment as a plain binary search, also on a
        /// meandering chain with uneven spacing.
        #[test]
        fn gallop_agrees_with_binary_search(
            winds in proptest::collection::vec((4.0..12.0f64, -2.0..2.0f64), 3..120),
            px in -50.0..1200.0f64,
            py in -200.0..200.0f64,
        ) {
            let mut chain = Chain::with_capacity(winds.len());
            for (i, &(u, v)) in winds.iter().enumerate() {
                chain.advect(1.0, &domain(), |_| [u, v]);
                let s = (u * u + v * v).sqrt();
                chain.emit(ObservationPoint {
                    position_m: [0.0, 0.0],
                    direction: [u / s, v / s],
                    distance_m: 0.0,
                    state: state(i as f64),
                }, 0.0, LateralReach::UNBOUNDED);
            }
            let p = [px, py];
            let n = chain.ops().len();
            let k = chain
                .ops()
                .partition_point(|op| dot(sub(p, op.position_m), op.direction) >= 0.0);
            let expected = (n >= 2 && k > 0 && k < n).then(|| chain.on_segment(k - 1, p));
            // The predicate need not be monotone on a meandering chain; where it is, the
            // two searches must agree.
            let monotone = chain.ops().iter().map(|op| dot(sub(p, op.position_m), op.direction) >= 0.0)
                .collect::<Vec<_>>()
                .windows(2)
                .all(|w| w[0] || !w[1]);
            if monotone {
                proptest::prop_assert_eq!(chain.locate(p), expected);
            }
        }
    }

    /// A meandering chain grown in `winds` (with a sheared, turning field on top), every OP
    /// with `reach` and `deflection_bound_m`; checks `locate_in_reach` against `locate` at
    /// `points` and returns how many located points it dropped and kept, and how many boxes
    /// around them `scan_in_reach` left out that the whole chain's box keeps.
    fn check_reach_test(
        winds: &[(f64, f64)],
        reach: LateralReach,
        deflection_bound_m: f64,
        points: &[(f64, f64)],
    ) -> (usize, usize, usize) {
        let mut chain = Chain::with_capacity(winds.len());
        for (i, &(u, v)) in winds.iter().enumerate() {
            chain.advect(1.0, &domain(), |p| [u + 0.002 * p[1], v - 0.003 * p[0]]);
            if i + 1 == winds.len() {
                // As before a lidar scan, but with one more OP emitted after it.
                chain.refresh_extent();
            }
            let s = (u * u + v * v).sqrt();
            chain.emit(
                ObservationPoint {
                    position_m: [0.0, 0.0],
                    direction: [u / s, v / s],
                    distance_m: 0.0,
                    state: state(i as f64),
                },
                deflection_bound_m,
                reach,
            );
        }
        // As in a lidar scan: the extent and blocks taken after the last emission.
        let mut fresh = chain.clone();
        fresh.refresh_extent();
        let (mut dropped, mut kept, mut by_blocks) = (0, 0, 0);
        for &(x, y) in points {
            let p = [x, y];
            let full = chain.locate(p);
            // A box the blocks' test leaves out holds no point in reach (corners and centre).
            let (lo, hi) = ([x - 7.0, y - 3.0], [x + 5.0, y + 11.0]);
            assert!(
                fresh.box_in_reach(lo, hi, f64::INFINITY)
                    || !fresh.scan_in_reach(lo, hi, f64::INFINITY)
            );
            if !fresh.scan_in_reach(lo, hi, f64::INFINITY) {
                by_blocks += usize::from(fresh.box_in_reach(lo, hi, f64::INFINITY));
                for q in [p, lo, hi, [lo[0], hi[1]], [hi[0], lo[1]]] {
                    assert_eq!(
                        fresh.locate_in_reach(q, f64::INFINITY),
                        None,
                        "{q:?} in {lo:?}..{hi:?}"
                    );
                    if let Some(b) = fresh.locate(q) {
                        assert!(
                            b.lateral_m.abs() - deflection_bound_m > reach.at_m(b.distance_m),
                            "box {lo:?}..{hi:?} left out, but {q:?} is located at {b:?}, within the reach"
                        );
                    }
                }
            }
            // Nothing is left out where the deflection bound does not hold.
            assert!(fresh.scan_in_reach(lo, hi, -1.0));
            match (chain.locate_in_reach(p, f64::INFINITY), full) {
                (Some(a), Some(b)) => {
                    kept += 1;
                    assert_eq!(a, b, "at {p:?}");
                }
                (None, Some(b)) => {
                    dropped += 1;
                    assert!(
                        b.lateral_m.abs() - deflection_bound_m > reach.at_m(b.distance_m),
                        "dropped {p:?}, located at {b:?}, within the reach {reach:?}"
                    );
                }
                (Some(a), None) => panic!("{a:?} at {p:?}, which locate does not locate"),
                (None, None) => {}
            }
            // Nothing is dropped where the deflection bound does not hold.
            assert_eq!(chain.locate_in_reach(p, -1.0), full);
            // Without the extent, only the test on the segment drops points.
            let mut moved = chain.clone();
            moved.extent = None;
            assert_eq!(
                moved.locate_in_reach(p, f64::INFINITY),
                chain.locate_in_reach(p, f64::INFINITY)
            );
        }
        (dropped, kept, by_blocks)
    }

    proptest::proptest! {
        /// Issue 11 item 6: `locate_in_reach` leaves out only points whose located lateral
        /// offset is beyond the deflection bound plus the reach, on meandering chains whose
        /// directions turn by up to ≈ 30° from one OP to the next, and returns `locate`'s
        /// answer bit for bit elsewhere.
        #[test]
        fn reach_test_drops_only_points_out_of_reach(
            winds in proptest::collection::vec((4.0..12.0f64, -2.5..2.5f64), 3..160),
            reach in (0.0..300.0f64, 0.0..0.2f64),
            deflection_bound_m in 0.0..80.0f64,
            points in proptest::collection::vec((-200.0..1400.0f64, -900.0..900.0f64), 64),
        ) {
            let reach = LateralReach { at_rotor_m: reach.0, per_m: reach.1 };
            check_reach_test(&winds, reach, deflection_bound_m, &points);
        }
    }

    /// The test has something to test: on a meandering chain both whole-chain and per-segment
    /// drops happen, and points near the centreline are kept.
    #[test]
    fn reach_test_drops_far_points_and_keeps_near_ones() {
        let winds: Vec<(f64, f64)> = (0..140)
            .map(|i| (8.0 + (i as f64 * 0.3).sin(), 2.0 * (i as f64 * 0.11).cos()))
            .collect();
        let points: Vec<(f64, f64)> = (0..40)
            .flat_map(|i| {
                (0..40).map(move |j| (-100.0 + 30.0 * i as f64, -800.0 + 40.0 * j as f64))
            })
            .collect();
        let reach = LateralReach {
            at_rotor_m: 60.0,
            per_m: 0.1,
        };
        let (dropped, kept, by_blocks) = check_reach_test(&winds, reach, 20.0, &points);
        assert!(dropped > 200 && kept > 50, "dropped {dropped}, kept {kept}");
        assert!(
            by_blocks > 20,
            "only {by_blocks} boxes left out by the blocks alone"
        );
    }

    #[test]
    fn ops_leave_with_the_domain() {
        let chain = grown([8.0, 0.0], 200);
        // OPs sit at 0, 8, ..., 1000 m (the edge is inside); older ones are gone.
        assert_eq!(chain.ops().len(), 126);
        assert!(
            chain
                .ops()
                .iter()
                .all(|op| domain().contains(op.position_m))
        );
    }
}
