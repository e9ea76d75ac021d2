//! FLORIS 4.7's `cc_solver` (`core/solver.py`): the farm solve of the cumulative Gauss-curl
//! model ([`crate::wake::velocity::cc`]).
//!
//! It differs from the sequential solver in more than the deficit, and we follow it in each
//! of these, on purpose:
//!
//! - wakes are not superposed by the combination model: each source adds
//!   `U_i·C·shape` to one cumulative deficit, and a source's amplitude C depends, point by
//!   point, on the amplitudes of the sources before it (Λ, summed over m < i − 1: FLORIS's
//!   `range(0, ii - 1)` leaves out the nearest upstream source);
//! - a rotor's inflow is fixed when its turn comes (`turb_inflow_field`); thrust and induction
//!   take the plain cubic mean of its points on either grid;
//! - the GCH terms take the turbine's induction at the undisturbed inflow (FLORIS evaluates
//!   it on `u_sorted`, which `cc_solver` leaves at the free stream), twice the top and bottom
//!   vortices' circulation (`scale=2.0`), and the yaw-added mixing enters with gain 1 (the
//!   sequential solver's is 2);
//! - the wake-added TI of source i on a rotor is scaled by the fraction of that rotor's points
//!   where the **cumulative** deficit exceeds 0.05 m/s, not this wake's own.
//!
//! As in the sequential solver, FLORIS holds the TI per rotor point after the first turbine
//! and point p of a source shapes the wake seen at point p of every other rotor.

use super::{FarmEvaluator, FarmModel};
use crate::flow::FlowConditions;
use crate::grid::RotorGrid;
use crate::wake::WakeSource;
use crate::wake::deflection::Deflection;
use crate::wake::turbulence::{self, AddedTurbulence};
use crate::wake::velocity::VelocityModel;
use crate::wake::velocity::cc::{CcOrder, CcSource, CumulativeGaussCurlVelocityDeficit as Cc};

/// `ln(1e16)`: a source's deficit below 1e-16 of its rotor speed at every point of a rotor is
/// skipped there. That is under the rounding of the sums it would join, so the solve keeps
/// FLORIS's results to the last bits (the sequential solver's 1e-12 raised the reference
/// errors here from 3e-15 to 1e-12, and the tighter one costs no measurable time).
const LN_INV_CC_SKIP_TOLERANCE: f64 = 36.841361487904734;

/// `cc_solver`'s gain on the yaw-added mixing TI.
const CC_GCH_GAIN: f64 = 1.0;
/// `cc_solver`'s `scale` on the top and bottom vortices' circulation (the sequential solver
/// takes FLORIS's default, 1).
const CC_VORTEX_SCALE: f64 = 2.0;

/// `cc_solver`'s state (every vector empty for the other models): per sorted source (index m
/// or i) and rotor point.
#[derive(Debug, Clone)]
pub(super) struct CcState {
    /// The wake amplitudes (FLORIS's `Ctmp`): source m's C at every rotor point, index
    /// `m · n·np + point`.
    pub(super) amplitude: Vec<f64>,
    /// The upstream sources whose Λ term is not exactly 0 for the current source (capacity n,
    /// refilled per source).
    pub(super) active: Vec<usize>,
    /// Each sorted turbine's width constants per rotor point (n·np), a bound on its σ̃² over
    /// the rotors it reaches (`width2_max`) and whether its TI is the same at every point
    /// (`uniform`), stored at its turn.
    pub(super) source: Vec<CcSource>,
    pub(super) width2_max: Vec<f64>,
    pub(super) uniform: Vec<bool>,
    /// The same at each turbine's turn, kept for its own amplitudes; with its number of
    /// distinct point TIs then, its `ct·cos γ`, and which of its amplitudes on each rotor are
    /// computed (n·n: source-major).
    pub(super) own: Vec<CcSource>,
    pub(super) own_nq: Vec<usize>,
    pub(super) ct_cos_yaw: Vec<f64>,
    pub(super) done: Vec<bool>,
    /// Scratch per point for Λ, and per distinct source TI for σ̃ and C's width term.
    pub(super) lambda: Vec<f64>,
    pub(super) sigma: Vec<f64>,
    pub(super) width_term: Vec<f64>,
}

impl CcState {
    pub(super) fn new(model: &FarmModel, n: usize, np: usize) -> Self {
        let VelocityModel::Cc(cc) = model.wake.velocity else {
            return Self {
                amplitude: Vec::new(),
                active: Vec::new(),
                source: Vec::new(),
                width2_max: Vec::new(),
                uniform: Vec::new(),
                own: Vec::new(),
                own_nq: Vec::new(),
                ct_cos_yaw: Vec::new(),
                done: Vec::new(),
                lambda: Vec::new(),
                sigma: Vec::new(),
                width_term: Vec::new(),
            };
        };
        let placeholder = cc.source(0.5, 0.1, 1.0);
        Self {
            amplitude: vec![0.0; n * n * np],
            active: Vec::with_capacity(n),
            source: vec![placeholder; n * np],
            width2_max: vec![0.0; n],
            uniform: vec![true; n],
            own: vec![placeholder; n * np],
            own_nq: vec![1; n],
            ct_cos_yaw: vec![0.0; n],
            done: vec![false; n * n],
            lambda: vec![0.0; np],
            sigma: vec![0.0; np],
            width_term: vec![0.0; np],
        }
    }
}

impl FarmEvaluator {
    /// The `cc` solve of every turbine (no prefix reuse).
    pub(super) fn solve_cc(&mut self, yaw_deg: &[f64], cond: &FlowConditions) {
        let VelocityModel::Cc(model) = self.model.wake.velocity else {
            unreachable!("solve_cc runs the cc model only");
        };
        let n = self.farm.len();
        let np = self.n_points;
        let wake = self.model.wake;
        let ambient = cond.turbulence_intensity;
        let rho = cond.air_density_kg_m3;
        // `self.cc.amplitude` and `self.cc.done` need no reset: Λ reads source m's C only on
        // rotors at or beyond m's x′, for each of which m has set `done` at its turn in this
        // solve.
        self.reset_rows(cond);
        // The first sorted turbine level with each turbine: targets of a source are the
        // rotors at or beyond its x' (equal x' included: FLORIS's masks see them).
        let mut first_level = 0;

        for i in 0..n {
            let k = self.layout.order[i];
            self.state.yaw_rad[i] = yaw_deg[k].to_radians();
            // The rotor's inflow is the free stream less the cumulative deficit so far.
            for p in i * np..(i + 1) * np {
                self.state.u_mps[p] = self.inflow.u_initial_mps[p] - self.state.wake_mps[p];
            }
            self.state.rotor_average_mps[i] = self.cubic_mean(i);
            let op = self.solver_operating_point(i, k, rho, ambient);
            self.state.ct[i] = op.thrust_coefficient;
            self.state.ai[i] = op.axial_induction;
            self.state.op[i] = op;

            self.state.effective_yaw_rad[i] = self.state.yaw_rad[i];
            let mixing_ti = if self.model.gch.any() {
                let free = self.free_stream_average(i);
                let free_ai = self
                    .farm
                    .turbine(k)
                    .operate(
                        free,
                        &self.extra.controls(k, self.state.yaw_rad[i]),
                        rho,
                        ambient,
                    )
                    .axial_induction;
                self.gch_terms(i, yaw_deg[k], free_ai, CC_VORTEX_SCALE)
            } else {
                0.0
            };
            let n_prep = self.prepared_point_count(i);
            // The deflection takes the TI before the yaw-added mixing, the deficit after it.
            for q in 0..n_prep {
                let src = self.deflection_source(i, self.state.ti[i * np + q], ambient);
                self.scratch.prep_d[q] = wake.deflection.prepare(&src);
            }
            if mixing_ti != 0.0 {
                for t in &mut self.state.ti[i * np..(i + 1) * np] {
                    *t += CC_GCH_GAIN * mixing_ti;
                }
            }

            while self.layout.x_m[first_level] < self.layout.x_m[i] {
                first_level += 1;
            }
            // Its TI is final now (but see `cc_added_turbulence`): the width constants for Λ,
            // and a copy that stays as they are now for its own amplitudes.
            self.cc_store_source(&model, i);
            let row = i * np..(i + 1) * np;
            self.cc.own[row.clone()].copy_from_slice(&self.cc.source[row]);
            self.cc_source_on_targets(&model, i, first_level, n_prep);
            self.cc_added_turbulence(&model, i, first_level, ambient);
        }
        self.average_ti_from(0);
        // The operating points stand at the cubic mean (above); FLORIS reports the grid's
        // average (cubature weights on the cubature grid).
        self.report_ti_dependent_points(0, rho);
        for i in 0..n {
            self.state.rotor_average_mps[i] = self.rotor_average(i);
            if self.model.grid == RotorGrid::Cubature {
                // FLORIS's reported thrust and induction are evaluated after the solve on the
                // grid's average; its power keeps the cubic mean.
                let k = self.layout.order[i];
                let reported = self.farm.turbine(k).operate(
                    self.state.rotor_average_mps[i],
                    &self.extra.controls(k, self.state.yaw_rad[i]),
                    rho,
                    self.state.ti_mean[i],
                );
                self.state.op[i].thrust_coefficient = reported.thrust_coefficient;
                self.state.op[i].axial_induction = reported.axial_induction;
            }
        }
        self.state.solved = true;
    }

    /// Stores sorted turbine `m`'s width constants per rotor point (the Λ of every later
    /// source reads them) and a bound on its σ̃² over every rotor it can reach, at its turn and
    /// again whenever its TI changes after that (see [`Self::cc_added_turbulence`]).
    fn cc_store_source(&mut self, model: &Cc, m: usize) {
        let n = self.farm.len();
        let np = self.n_points;
        let x_m = self.layout.x_mean_m[m];
        // The rotors it reaches lie from its own x' to the last one, at |dx| ≤ `far`. σ̃ is
        // affine in |dx| and σ̃² convex: its largest value is at |dx| = 0 or at `far`.
        let far = (self.layout.x_m[n - 1] - x_m)
            .abs()
            .max((self.layout.x_m[m] - x_m).abs());
        let mut width2_max = 0.0f64;
        for p in 0..np {
            let src = model.source(
                self.state.ct[m],
                self.state.ti[m * np + p],
                self.layout.diameter_m[m],
            );
            let (a, b) = (Cc::sigma_tilde(&src, 0.0), Cc::sigma_tilde(&src, far));
            width2_max = width2_max.max(a * a).max(b * b);
            self.cc.source[m * np + p] = src;
        }
        self.cc.width2_max[m] = width2_max;
        self.cc.uniform[m] = self.prepared_point_count(m) == 1;
    }

    /// Source `i`'s amplitudes and deficits at every point of the rotors from sorted position
    /// `first_level` on (FLORIS's `CumulativeGaussCurlVelocityDeficit.function`), with `n_q`
    /// distinct point TIs (1: uniform). What depends on the target distance only (the order
    /// n and its Γ, the width, the deflection) is evaluated once per rotor, not per point.
    fn cc_source_on_targets(&mut self, model: &Cc, i: usize, first_level: usize, n_q: usize) {
        let n = self.farm.len();
        let np = self.n_points;
        let stride = n * np;
        let uniform = n_q == 1;
        let (x_i, y_i, z_i, d_i) = (
            self.layout.x_mean_m[i],
            self.layout.y_m[i],
            self.layout.hub_m[i],
            self.layout.diameter_m[i],
        );
        let (sin_yaw, cos_yaw) = self.state.yaw_rad[i].sin_cos();
        let tan_yaw = sin_yaw / cos_yaw;
        let ct_cos_yaw = self.state.ct[i] * cos_yaw;
        // FLORIS multiplies each point's shape by the source's cubic-mean rotor speed.
        let u_avg_i = self.state.rotor_average_mps[i];
        // Sources whose amplitudes enter Λ: m < i − 1 (FLORIS's `range(0, ii - 1)`).
        let delta_max = self.cc_lambda_sources(i, n_q);
        // Without such a source Λ = 0 and C depends on this source alone: it is computed now
        // only where its deficit may matter and otherwise when a later source's Λ asks for it
        // (`cc_amplitudes_without_lambda`), with the same bits.
        let lazy = self.cc.active.is_empty();
        self.cc.ct_cos_yaw[i] = ct_cos_yaw;
        self.cc.own_nq[i] = n_q;
        let mut last_dx = None;
        let mut order = CcOrder::new(f64::NAN);
        for j in first_level..n {
            let dx = self.layout.x_m[j] - x_i;
            let n_order = model.order(dx, d_i);
            if lazy && self.cc_lazy_far(i, j, n_order, dx, delta_max) {
                self.cc.done[i * n + j] = false;
                continue;
            }
            for a in 0..self.cc.active.len() {
                let m = self.cc.active[a];
                if !self.cc.done[m * n + j] {
                    self.cc_amplitudes_without_lambda(model, m, j);
                }
            }
            // Rotors at one x′ (a row across the wind) share dx and so everything here.
            if last_dx != Some(dx.to_bits()) {
                last_dx = Some(dx.to_bits());
                order = CcOrder::new(n_order);
                for q in 0..n_q {
                    let sigma = Cc::sigma_tilde(&self.cc.own[i * np + q], dx);
                    self.cc.sigma[q] = sigma;
                    self.cc.width_term[q] = order.width_term(sigma);
                    self.scratch.delta_m[q] =
                        self.model.lateral_deflection_m(&self.scratch.prep_d[q], dx);
                }
            }
            // Λ at each point, the sources m in FLORIS's order for every point. Where neither
            // source's TI varies over its points, m's term is the same at every point but for
            // its C_m/U₀.
            self.cc.lambda.fill(0.0);
            for &m in &self.cc.active {
                let dx_m = self.layout.x_m[j] - self.layout.x_mean_m[m];
                let (dy_m, dz_m) = (y_i - self.layout.y_m[m], z_i - self.layout.hub_m[m]);
                let shared = uniform && self.cc.uniform[m];
                let mut term = 0.0;
                for p in 0..np {
                    if p == 0 || !shared {
                        let q = if uniform { 0 } else { p };
                        let sigma_m = Cc::sigma_tilde(&self.cc.source[m * np + p], dx_m);
                        term = Cc::overlap_term(
                            self.cc.sigma[q],
                            sigma_m,
                            dy_m - self.scratch.delta_m[q],
                            dz_m,
                        );
                    }
                    let at = j * np + p;
                    self.cc.lambda[p] +=
                        term * (self.cc.amplitude[m * stride + at] / self.inflow.u_initial_mps[at]);
                }
            }
            let mut c_max = 0.0f64;
            let mut c_nan = false;
            for p in 0..np {
                let q = if uniform { 0 } else { p };
                let c = order.amplitude(self.cc.width_term[q], ct_cos_yaw, self.cc.lambda[p]);
                self.cc.amplitude[i * stride + j * np + p] = c;
                c_max = c_max.max(c.abs());
                c_nan |= c.is_nan();
            }
            self.cc.done[i * n + j] = true;
            // Skip the deficit where it is below 1e-16 of the source's rotor speed at every
            // point of the rotor (the nearest point's lateral offset from the deflected centre
            // bounds its distance r). It could move the cumulative deficit across the 0.05 m/s
            // overlap threshold of the added TI only if that lay within 1e-15 m/s of it.
            let negligible = !c_nan
                && (0..n_q).all(|q| {
                    let nearest = ((self.layout.y_m[j] - y_i - self.scratch.delta_m[q]).abs()
                        - self.layout.half_width_m[j])
                        .max(0.0);
                    Cc::shape_negligible(
                        c_max.ln(),
                        order.n,
                        self.cc.sigma[q],
                        nearest,
                        d_i,
                        LN_INV_CC_SKIP_TOLERANCE,
                    )
                });
            if negligible {
                continue;
            }
            for p in 0..np {
                let at = j * np + p;
                let q = if uniform { 0 } else { p };
                // Behind the rotor plane turned by the yaw.
                let y_rel = self.layout.point_y_m[at] - y_i;
                let x_rotor = y_rel * tan_yaw + x_i;
                if self.layout.x_m[j] - x_rotor >= 0.1 {
                    let r =
                        (y_rel - self.scratch.delta_m[q]).hypot(self.layout.point_z_m[at] - z_i);
                    let c = self.cc.amplitude[i * stride + at];
                    self.state.wake_mps[at] +=
                        u_avg_i * Cc::shape(c, order.n, self.cc.sigma[q], r, d_i);
                }
            }
        }
    }

    /// The upstream sources m < i − 1 whose Λ term can be nonzero somewhere on the targets of
    /// source `i`, into `self.cc.active`. The term carries `exp(−(Δy − δ)²/(2S))` with the hub
    /// offset Δy in metres against `S = σ̃² + σ̃_m²` in diameters²: beyond a few tens of metres
    /// laterally it underflows to exactly 0, so leaving such a source out changes no bit (with
    /// bounds on |δ| and S over every target). FLORIS's sum is O(N³) in turbines; this makes it
    /// about O(N²) times the sources in line with each one.
    ///
    /// Returns the bound on |δ| it used (over every target, with a margin).
    fn cc_lambda_sources(&mut self, i: usize, n_q: usize) -> f64 {
        // exp(−x) is 0.0 in f64 for x > 745.2.
        const EXP_UNDERFLOW: f64 = 746.0;
        let n = self.farm.len();
        let (x_i, y_i) = (self.layout.x_mean_m[i], self.layout.y_m[i]);
        let far_m = (self.layout.x_m[n - 1] - x_i)
            .abs()
            .max((self.layout.x_m[i] - x_i).abs());
        let mut delta_max = 0.0f64;
        for q in 0..n_q {
            delta_max = delta_max.max(
                self.model
                    .deflection_bound_m(&self.scratch.prep_d[q], far_m),
            );
        }
        // Margin for targets a rounding upstream of x_i (dx < 0 by one ulp).
        let delta_max = delta_max * (1.0 + 1e-9) + 1e-6;
        let s_i = self.cc.width2_max[i];
        self.cc.active.clear();
        for m in 0..i.saturating_sub(1) {
            let gap = (y_i - self.layout.y_m[m]).abs() - delta_max;
            if gap > 0.0 && gap * gap / (2.0 * (s_i + self.cc.width2_max[m])) > EXP_UNDERFLOW {
                continue;
            }
            self.cc.active.push(m);
        }
        delta_max
    }

    /// Whether the deficit of source `i` (whose Λ is 0) on rotor `j` at `dx`, where its order
    /// is `n_order`, is below the skip tolerance at every point, from bounds alone (before its
    /// amplitudes, which are then left for a later source's Λ to ask for). With Λ = 0,
    /// `C = a1 − sqrt(max(0, a2 − n·ct·cos γ/w))` with the subtracted term ≥ 0 (n, σ̃ > 0 make
    /// w > 0; ct·cos γ ≥ 0) and `a2 = a1²`, so `0 ≤ C ≤ a1 = 2^(2/n−1)` (widened for rounding);
    /// the rotor's nearest point lies at least its hub's lateral offset less its half-width
    /// and the deflection bound `delta_max` from the wake centre.
    fn cc_lazy_far(&self, i: usize, j: usize, n_order: f64, dx: f64, delta_max: f64) -> bool {
        let np = self.n_points;
        if !(n_order > 0.0 && self.cc.ct_cos_yaw[i] >= 0.0) {
            return false;
        }
        let nearest = (self.layout.y_m[j] - self.layout.y_m[i]).abs()
            - self.layout.half_width_m[j]
            - delta_max;
        let ln_c_max = (2.0 / n_order - 1.0) * std::f64::consts::LN_2 + 1e-9;
        (0..self.cc.own_nq[i]).all(|q| {
            let sigma = Cc::sigma_tilde(&self.cc.own[i * np + q], dx);
            sigma > 0.0
                && Cc::shape_negligible(
                    ln_c_max,
                    n_order,
                    sigma,
                    nearest,
                    self.layout.diameter_m[i],
                    LN_INV_CC_SKIP_TOLERANCE,
                )
        })
    }

    /// Source `m`'s amplitudes on rotor `j` where its Λ is 0 (no source before it reaches it):
    /// FLORIS's C from `m`'s own width constants at its turn alone.
    fn cc_amplitudes_without_lambda(&mut self, model: &Cc, m: usize, j: usize) {
        let n = self.farm.len();
        let np = self.n_points;
        let dx = self.layout.x_m[j] - self.layout.x_mean_m[m];
        let order = CcOrder::new(model.order(dx, self.layout.diameter_m[m]));
        let uniform = self.cc.own_nq[m] == 1;
        let mut width_term = 0.0;
        for p in 0..np {
            if p == 0 || !uniform {
                width_term = order.width_term(Cc::sigma_tilde(&self.cc.own[m * np + p], dx));
            }
            // Λ = 0: FLORIS's sum over no source.
            self.cc.amplitude[(m * n + j) * np + p] =
                order.amplitude(width_term, self.cc.ct_cos_yaw[m], 0.0);
        }
        self.cc.done[m * n + j] = true;
    }

    /// Source `i`'s wake-added TI on the rotors downstream of it, scaled by each rotor's
    /// cumulative-deficit overlap, limited to 2 D laterally and 15 D downstream. A rotor whose
    /// turn has come already (one of x′ equal to i's where i's mean x′ rounds below it) has its
    /// width constants stored again: FLORIS's Λ reads the TI as it stands.
    fn cc_added_turbulence(&mut self, model: &Cc, i: usize, first_level: usize, ambient: f64) {
        let n = self.farm.len();
        let np = self.n_points;
        let turbulence_model = self.model.wake.turbulence;
        let (x_i, y_i, d_i) = (
            self.layout.x_mean_m[i],
            self.layout.y_m[i],
            self.layout.diameter_m[i],
        );
        let src: WakeSource = self.source(i, ambient, ambient);
        for j in first_level..n {
            let x_j = self.layout.x_m[j];
            if !(x_j > x_i && turbulence::within_downstream_reach(x_i, x_j, d_i)) {
                continue;
            }
            let row = j * np..(j + 1) * np;
            let outside = self.state.wake_mps[row.clone()]
                .iter()
                .filter(|&&w| !turbulence::counts_as_overlap(w))
                .count();
            let overlap = 1.0 - outside as f64 / np as f64;
            let added = overlap * turbulence_model.added_ti(&src, x_j - x_i);
            let combined = turbulence::combine_with_ambient(added, ambient);
            let mut raised = false;
            for (ti, &y) in self.state.ti[row.clone()]
                .iter_mut()
                .zip(&self.layout.point_y_m[row])
            {
                if turbulence::within_lateral_reach(y_i - y, d_i) {
                    let new = ti.max(combined);
                    raised |= new.to_bits() != ti.to_bits();
                    *ti = new;
                }
            }
            if raised && j <= i {
                self.cc_store_source(model, j);
            }
        }
    }
}
