//! FLORIS 4.7's `empirical_gauss_solver` (`core/solver.py`): the sequential solve of the
//! empirical Gauss family, step by step, turbine by turbine in sorted order:
//!
//! 1. the turbine's operating point from its rotor-average speed, at the ambient TI (this
//!    solver never raises the TI field), and its tilt: the floating tilt table at the rotor
//!    average with `correct_cp_ct_for_tilt`, else the turbine's `ref_tilt`;
//! 2. its own mixing terms: with `enable_yaw_added_recovery` the yaw-added mixing at 1 D, with
//!    `enable_active_wake_mixing` the AWC-added mixing of a helix turbine;
//! 3. its wake-induced mixing `m_i = ‖mixing_factor[i, :]‖₂` (FLORIS's `np.linalg.norm` over
//!    the contributions of every turbine, its own included);
//! 4. its wake's lateral and vertical deflection and deficit at every rotor point downstream,
//!    combined into the wake field by the combination model;
//! 5. for each downstream rotor j, the wake's area overlap (the fraction of j's points where
//!    this deficit exceeds 0.05 m/s) times `wake_induced_mixing`'s `a_i/x²` (and, with
//!    `enable_yaw_added_recovery`, the yaw-added mixing at x) is added to `mixing_factor[j, i]`,
//!    x the distance in **j's** rotor diameters (FLORIS divides by the target's diameter),
//!    at least 0.1.
//!
//! FLORIS's flow-field solver (`full_flow_empirical_gauss_solver`) takes each source's mixing
//! as the plain **sum** of its row, not the norm; [`FarmEvaluator::full_flow_mixing`] gives
//! that for flow sampling.

use super::FarmEvaluator;
use super::sequential::LN_INV_SKIP_TOLERANCE;
use crate::flow::FlowConditions;
use crate::grid::RotorGrid;
use crate::wake::deflection::{Deflection, DeflectionModel};
use crate::wake::turbulence::TurbulenceModel;
use crate::wake::velocity::{VelocityDeficit, VelocityModel};

impl FarmEvaluator {
    /// The empirical Gauss solve of every turbine (no prefix reuse).
    pub(super) fn solve_empirical_gauss(&mut self, yaw_deg: &[f64], cond: &FlowConditions) {
        let wake = self.model.wake;
        let (
            VelocityModel::EmpiricalGauss(velocity),
            DeflectionModel::EmpiricalGauss(deflection),
            TurbulenceModel::WakeInducedMixing(mixing_model),
        ) = (wake.velocity, wake.deflection, wake.turbulence)
        else {
            unreachable!("the input readers keep the empirical Gauss models together")
        };
        self.reset_rows(cond);
        let n = self.farm.len();
        let np = self.n_points;
        let ambient = cond.turbulence_intensity;
        let gain = self.model.deflection_gain;
        let yaw_added = self.model.gch.yaw_added_recovery;
        let ng = self.model.turbine_grid_points;
        let separable = self.model.grid == RotorGrid::Turbine;
        // FLORIS seeds each turbine's own mixing with `atmospheric_ti_gain · TI∞`.
        self.mixing_factor.fill(0.0);
        for i in 0..n {
            self.mixing_factor[i * n + i] = mixing_model.atmospheric_ti_gain * ambient;
        }
        for i in 0..n {
            let k = self.layout.order[i];
            self.operate_sorted(i, yaw_deg, cond);
            self.state.effective_yaw_rad[i] = self.state.yaw_rad[i];
            let turbine = self.farm.turbine(k);
            let tilt_deg = match &turbine.tilt_correction {
                Some(table) => table.tilt_deg(self.state.rotor_average_mps[i]),
                // Checked at construction (`FarmEvaluator::new`).
                None => turbine.ref_tilt_deg.unwrap_or(0.0),
            };
            self.state.tilt_rad[i] = tilt_deg.to_radians();
            let (ai, yaw) = (self.state.ai[i], self.state.yaw_rad[i]);
            if yaw_added {
                self.mixing_factor[i * n + i] += deflection.yaw_added_mixing(ai, yaw, 1.0);
            }
            if self.model.active_wake_mixing {
                self.mixing_factor[i * n + i] += velocity
                    .awc_added_mixing(self.extra.awc_mode[k], self.extra.awc_amplitude_deg[k]);
            }
            let row = &self.mixing_factor[i * n..(i + 1) * n];
            self.state.wake_mixing[i] = row.iter().map(|m| m * m).sum::<f64>().sqrt();

            let src = self.source(i, ambient, ambient);
            let prep_v = wake.velocity.prepare(&src);
            let prep_d = deflection.prepare(&src);
            let (x_i, y_i, hub_i) = (self.layout.x_m[i], self.layout.y_m[i], self.layout.hub_m[i]);
            // Cheap test first: how far the wake reaches sideways and a bound on its lateral
            // deflection anywhere over the farm. A rotor beyond both fails the slice test
            // below too, so this skips exactly the rotors that test would.
            let reach = wake.velocity.lateral_reach(&prep_v, LN_INV_SKIP_TOLERANCE);
            let delta_bound =
                gain * deflection.deflection_bound_m(&prep_d, self.layout.x_m[n - 1] - x_i);
            for j in i + 1..n {
                let dx = self.layout.x_m[j] - x_i;
                let nearest_bound =
                    (self.layout.y_m[j] - y_i).abs() - self.layout.half_width_m[j] - delta_bound;
                if nearest_bound > reach.at_m(dx) {
                    continue;
                }
                let Some(slice) = wake.velocity.slice(&prep_v, dx) else {
                    continue;
                };
                let (delta_y, delta_z) = deflection.deflections_m(&prep_d, dx);
                // The deflection gain acts on the lateral deflection only.
                let delta_y = gain * delta_y;
                let nearest = ((self.layout.y_m[j] - y_i - delta_y).abs()
                    - self.layout.half_width_m[j])
                    .max(0.0);
                if wake
                    .velocity
                    .slice_negligible(&slice, nearest, LN_INV_SKIP_TOLERANCE)
                {
                    // Below 1e-12 of the free stream at every point: no speed change beyond
                    // that and no overlap (0.05 m/s), so no mixing either.
                    continue;
                }
                let rows = j * np..(j + 1) * np;
                let (point_y, point_z) = (
                    &self.layout.point_y_m[rows.clone()],
                    &self.layout.point_z_m[rows.clone()],
                );
                if separable {
                    // The turbine grid's points are a product of n lateral and n vertical offsets.
                    for (dy, &y) in self
                        .scratch
                        .grid_dy_m
                        .iter_mut()
                        .zip(point_y.iter().step_by(ng))
                    {
                        *dy = y - y_i - delta_y;
                    }
                    for (dz, &z) in self.scratch.grid_dz_m.iter_mut().zip(&point_z[..ng]) {
                        *dz = z - hub_i - delta_z;
                    }
                    wake.velocity.slice_fraction_grid(
                        &slice,
                        &self.scratch.grid_dy_m,
                        &self.scratch.grid_dz_m,
                        &mut self.scratch.fractions,
                    );
                } else {
                    for (f, (&y, &z)) in self
                        .scratch
                        .fractions
                        .iter_mut()
                        .zip(point_y.iter().zip(point_z))
                    {
                        *f = wake.velocity.slice_fraction(
                            &slice,
                            y - y_i - delta_y,
                            z - hub_i - delta_z,
                        );
                    }
                }
                let overlap = self.add_source_fractions(rows.clone());
                if overlap > 0 {
                    let area = overlap as f64 / np as f64;
                    let distance_d = ((self.layout.x_mean_m[j] - self.layout.x_mean_m[i])
                        / self.layout.diameter_m[j])
                        .max(0.1);
                    let cell = &mut self.mixing_factor[j * n + i];
                    *cell += area * mixing_model.mixing(ai, distance_d);
                    if yaw_added {
                        *cell += area * deflection.yaw_added_mixing(ai, yaw, distance_d);
                    }
                }
            }
        }
        // The TI field stays ambient: every turbine reports the mean of its points' (ambient) TI.
        self.average_ti_from(0);
        self.report_ti_dependent_points(0, cond.air_density_kg_m3);
        self.state.solved = true;
    }

    /// The mixing FLORIS's flow-field solver gives sorted turbine `i`'s wake: the sum of its
    /// row of `mixing_factor` after the solve (the turbine solve takes the norm). 0 for the
    /// other models.
    pub(super) fn full_flow_mixing(&self, i: usize) -> f64 {
        let n = self.farm.len();
        if self.mixing_factor.is_empty() {
            return 0.0;
        }
        self.mixing_factor[i * n..(i + 1) * n].iter().sum()
    }
}
