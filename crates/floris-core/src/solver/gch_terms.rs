//! The Gauss-Curl Hybrid terms in the solvers (FLORIS's `enable_secondary_steering`,
//! `enable_yaw_added_recovery`, `enable_transverse_velocities`; the physics is
//! [`crate::wake::gch`]): at each turbine's turn its wake-added yaw, its vortices' transverse
//! velocities on the rotors after it and its yaw-added mixing; and the vortices and effective
//! yaws FLORIS's flow-field solvers take after the solve.

use super::{FarmEvaluator, FarmModel};
use crate::wake::gch::{self, VortexSource, Vortices};
use crate::wake::velocity::SolverKind;

/// The GCH terms' state: shapes per condition, sums per solve (every vector empty when every
/// term is off; `own_vortex_shape` also without secondary steering).
#[derive(Debug, Clone)]
pub(super) struct GchState {
    /// Spanwise and vertical velocity summed over each sorted turbine's rotor points (GCH uses
    /// them only as rotor means).
    pub(super) v_sum_mps: Vec<f64>,
    pub(super) w_sum_mps: Vec<f64>,
    /// The vortices' decay coefficient 4ν/U∞ per sorted turbine × rotor point, for the mixing
    /// length of a source of diameter `decay_diameter_m` (recomputed when a source's differs).
    pub(super) decay_coefficient: Vec<f64>,
    pub(super) decay_diameter_m: f64,
    /// Each sorted turbine's own vortices' spanwise speeds per unit circulation over its
    /// points, for its wake-added yaw.
    pub(super) own_vortex_shape: Vec<gch::OwnVortexShape>,
    /// Each sorted turbine's [`gch::shear_speed_ratios`] at the current conditions.
    pub(super) shear_speed_ratios: Vec<[f64; 2]>,
    /// Every rotor's points form the n×n grid [`Vortices::rotor_sums_grid`] takes (the
    /// lateral offset per column, the height and shear per row), at the current conditions.
    pub(super) grid_rows: bool,
}

impl GchState {
    pub(super) fn new(model: &FarmModel, n: usize, np: usize) -> Self {
        let any = model.gch.any();
        Self {
            v_sum_mps: vec![0.0; if any { n } else { 0 }],
            w_sum_mps: vec![0.0; if any { n } else { 0 }],
            decay_coefficient: vec![0.0; if any { n * np } else { 0 }],
            decay_diameter_m: f64::NAN,
            own_vortex_shape: vec![
                gch::OwnVortexShape::default();
                if model.gch.secondary_steering { n } else { 0 }
            ],
            shear_speed_ratios: vec![[1.0; 2]; if any { n } else { 0 }],
            grid_rows: false,
        }
    }

    /// Floats a prefix checkpoint saves per turbine for these terms: the two rotor sums.
    pub(super) fn checkpoint_floats(&self) -> usize {
        if self.v_sum_mps.is_empty() { 0 } else { 2 }
    }
}

impl FarmEvaluator {
    /// Sorted turbine `i` as a shedder of GCH vortices, at its operating point as it stands
    /// (see [`Self::gch_terms`] for `axial_induction` and `vortex_scale`).
    pub(super) fn vortex_source(
        &self,
        i: usize,
        axial_induction: f64,
        vortex_scale: f64,
    ) -> VortexSource {
        VortexSource {
            rotor_diameter_m: self.layout.diameter_m[i],
            hub_height_m: self.layout.hub_m[i],
            // The circulation is linear in Ct and the scale a power of two: scaling Ct is
            // FLORIS's `scale * gamma(…)` to the bit.
            thrust_coefficient: vortex_scale * self.state.ct[i],
            axial_induction,
            tsr: self.farm.turbine(self.layout.order[i]).tsr,
            rotor_average_velocity_mps: self.state.rotor_average_mps[i],
            u_inf_mps: self.inflow.u_inf_mps,
            shear_speed_ratios: self.gch.shear_speed_ratios[i],
        }
    }

    /// Whether every rotor's points are an n×n grid in rows for [`Vortices::rotor_sums_grid`]:
    /// point `iy·n + iz` at its column's lateral offset and its row's height and shear (the
    /// turbine grid unless a heterogeneous inflow varies the shear across the rotor). The
    /// decay coefficients, a function of height and shear, then vary by row only.
    pub(super) fn rotor_points_in_grid_rows(&self) -> bool {
        let (np, ng) = (self.n_points, self.model.turbine_grid_points);
        if self.inflow.dudz_per_s.is_empty() || ng * ng != np {
            return false;
        }
        (0..self.farm.len() * np).all(|p| {
            let (rotor, q) = (p / np * np, p % np);
            let (column, row) = (rotor + q / ng * ng, rotor + q % ng);
            self.layout.point_y_m[p].to_bits() == self.layout.point_y_m[column].to_bits()
                && self.layout.point_z_m[p].to_bits() == self.layout.point_z_m[row].to_bits()
                && self.inflow.dudz_per_s[p].to_bits() == self.inflow.dudz_per_s[row].to_bits()
        })
    }

    /// The GCH terms of sorted turbine `i` (input turbine `k` at `yaw_deg`), after its
    /// operating point is known: sets its effective yaw (secondary steering), adds its
    /// vortices' transverse velocities to the rotors after it, and returns the yaw-added
    /// mixing TI (0 when that term is off), which the caller adds to the rotor's TI.
    ///
    /// `axial_induction` is the induction the vortices take: the turbine's own in the
    /// sequential solver, its free-stream one in `cc_solver` (which evaluates it on the
    /// undisturbed flow). `vortex_scale` is FLORIS's `scale` on the top and bottom vortices'
    /// circulation: 1 in the sequential solver, 2 in `cc_solver`.
    pub(super) fn gch_terms(
        &mut self,
        i: usize,
        yaw_deg: f64,
        axial_induction: f64,
        vortex_scale: f64,
    ) -> f64 {
        let np = self.n_points;
        let terms = self.model.gch;
        let vs = self.vortex_source(i, axial_induction, vortex_scale);
        let y_i = self.layout.y_m[i];
        if terms.secondary_steering {
            let mean_v = self.gch.v_sum_mps[i] / np as f64;
            let added_deg = gch::wake_added_yaw_deg(&vs, &self.gch.own_vortex_shape[i], mean_v);
            // FLORIS adds degrees: effective_yaw = yaw + added.
            self.state.effective_yaw_rad[i] = (yaw_deg + added_deg).to_radians();
        }
        let (mut own_v, mut own_w) = (self.gch.v_sum_mps[i], self.gch.w_sum_mps[i]);
        if terms.transverse_velocities {
            let d = self.layout.diameter_m[i];
            #[allow(
                clippy::float_cmp,
                reason = "a cache key: recompute unless the very same diameter"
            )]
            let other_diameter = d != self.gch.decay_diameter_m;
            if other_diameter {
                let lambda = Vortices::mixing_lambda_m(d);
                for ((a, &z), &dudz) in self
                    .gch
                    .decay_coefficient
                    .iter_mut()
                    .zip(&self.layout.point_z_m)
                    .zip(&self.inflow.dudz_per_s)
                {
                    *a = gch::decay_coefficient(z, dudz, lambda, self.inflow.u_inf_mps);
                }
                self.gch.decay_diameter_m = d;
            }
            let vortices = Vortices::new(&vs, self.state.yaw_rad[i]);
            let layout = if self.gch.grid_rows {
                gch::RotorLayout::Grid(self.model.turbine_grid_points)
            } else {
                gch::RotorLayout::Points(np)
            };
            let (x_m, point_y_m, point_z_m, decay) = (
                &self.layout.x_m,
                &self.layout.point_y_m,
                &self.layout.point_z_m,
                &self.gch.decay_coefficient,
            );
            let rotors = |r: std::ops::Range<usize>| gch::GridRotors {
                x_m: &x_m[r.clone()],
                point_y_m: &point_y_m[r.start * np..r.end * np],
                point_z_m: &point_z_m[r.start * np..r.end * np],
                decay: &decay[r.start * np..r.end * np],
            };
            // FLORIS's `x_i`: the mean x′ of the rotor's points.
            let source = (self.layout.x_mean_m[i], y_i);
            // This rotor's own points (dx = x' − mean x': 0 or one rounding either side, as in
            // FLORIS), for its mixing below, then every rotor after it.
            let (mut own_v_sum, mut own_w_sum) = ([own_v], [own_w]);
            vortices.add_sums(
                layout,
                source,
                &rotors(i..i + 1),
                &mut own_v_sum,
                &mut own_w_sum,
            );
            (own_v, own_w) = (own_v_sum[0], own_w_sum[0]);
            let n = self.farm.len();
            let (v_sum, w_sum) = (
                &mut self.gch.v_sum_mps[i + 1..],
                &mut self.gch.w_sum_mps[i + 1..],
            );
            vortices.add_sums(layout, source, &rotors(i + 1..n), v_sum, w_sum);
        }
        if terms.yaw_added_recovery {
            gch::yaw_added_mixing(
                self.state.rotor_average_mps[i],
                self.state.ti[i * np],
                own_v / np as f64,
                own_w / np as f64,
            )
        } else {
            0.0
        }
    }

    /// The GCH vortices of FLORIS's flow-field solver after a solve, per sorted turbine:
    /// `(shed, own)`, those each wake shed in the solve (they make the turbine grid's final
    /// spanwise velocity) and those of each rotor at its state after the solve (its wake-added
    /// yaw, and what it sheds on the flow grid). The same in the sequential solver; `cc`'s
    /// differ ([`Self::cc_flow_vortex_sources`]).
    pub(super) fn full_flow_vortex_sources(&self) -> (Vec<VortexSource>, Vec<VortexSource>) {
        if self.model.wake.velocity.solver_kind() == SolverKind::Cc {
            return self.cc_flow_vortex_sources();
        }
        let sources: Vec<_> = (0..self.farm.len())
            .map(|s| self.vortex_source(s, self.state.ai[s], 1.0))
            .collect();
        (sources.clone(), sources)
    }

    /// The yaw (rad) the deflection model sees for each sorted turbine in FLORIS's flow-field
    /// solver, after a solve at `yaw_deg`: the set-point plus the wake-added yaw of the
    /// rotor's spanwise velocity as `full_flow_sequential_solver` reads it, the turbine grid's
    /// **final** `v` at the rotor (its `turbine_grid_flow_field.v_sorted`). The turbine solve
    /// takes `v` as it stands when it reaches the rotor (the vortices of the rotors before it);
    /// the final `v` also holds the rotor's own vortices (FLORIS's `dx ≥ 0` mask keeps them:
    /// `x′ − mean x′` is 0 or one rounding either side on the rotor's own points) and those of
    /// later rotors abreast. Without transverse velocities `v` is 0 at every rotor throughout
    /// and the turbine solve's effective yaw is the flow solver's.
    ///
    /// `shed` and `own` are [`Self::full_flow_vortex_sources`].
    pub(super) fn full_flow_effective_yaw_rad(
        &self,
        yaw_deg: &[f64],
        shed: &[VortexSource],
        own: &[VortexSource],
    ) -> Vec<f64> {
        let terms = self.model.gch;
        if !(terms.secondary_steering && terms.transverse_velocities) {
            return self.state.effective_yaw_rad.clone();
        }
        let (n, np) = (self.farm.len(), self.n_points);
        let vortices: Vec<Vortices> = (0..n)
            .map(|s| Vortices::new(&shed[s], self.state.yaw_rad[s]))
            .collect();
        let mut decay = vec![0.0; np];
        (0..n)
            .map(|i| {
                let row = i * np..(i + 1) * np;
                // `v_sum_mps[i]` holds the vortices of the rotors before `i`; add the rest.
                let mut sum_v = self.gch.v_sum_mps[i];
                for (s, vortices) in vortices.iter().enumerate().skip(i) {
                    let lambda = Vortices::mixing_lambda_m(self.layout.diameter_m[s]);
                    for ((a, &z), &dudz) in decay
                        .iter_mut()
                        .zip(&self.layout.point_z_m[row.clone()])
                        .zip(&self.inflow.dudz_per_s[row.clone()])
                    {
                        *a = gch::decay_coefficient(z, dudz, lambda, self.inflow.u_inf_mps);
                    }
                    sum_v += vortices
                        .rotor_sums(
                            self.layout.x_m[i] - self.layout.x_mean_m[s],
                            &self.layout.point_y_m[row.clone()],
                            self.layout.y_m[s],
                            &self.layout.point_z_m[row.clone()],
                            &decay,
                        )
                        .0;
                }
                let shape = &self.gch.own_vortex_shape[i];
                let added_deg = gch::wake_added_yaw_deg(&own[i], shape, sum_v / np as f64);
                // FLORIS adds degrees, as in the turbine solve.
                (yaw_deg[self.layout.order[i]] + added_deg).to_radians()
            })
            .collect()
    }
}
