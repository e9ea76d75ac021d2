//! Flow sampling of the cumulative Gauss-curl model (`cc`): FLORIS 4.7's
//! `full_flow_cc_solver` (`core/solver.py`) at points and planes, after a `cc` solve on the
//! 3×3 turbine grid ([`super::cc`]).
//!
//! At a sample point P the sources are visited in sorted order, as the solver visits rotors:
//! source i's amplitude `C_i(P)` takes Λ(P) from the amplitudes `C_m(P)` of the sources
//! m < i − 1 at the same point, and the point's deficit is `Σ_i U_i·C_i(P)·shape_i(P)`. Each
//! wake is shaped by its source's state after the solve: its Ct and induction at the final
//! inflow and rotor-mean TI (the yaw-added mixing included), deflected at the flow solver's
//! effective yaw ([`FarmEvaluator::full_flow_effective_yaw_rad`]).
//!
//! **One deliberate difference from FLORIS.** In Λ, FLORIS's flow solver takes the upstream
//! source m's position (`x_coord[:, m]`, `y_coord[:, m]`, `z_coord[:, m]`) as the mean of the
//! *flow grid's* row m, not of turbine m's rotor: for `calculate_horizontal_plane` the m-th
//! column of the plane (at the plane's mid y), for `sample_flow_at_points` the m-th sample
//! point. A sampled speed there depends on the other samples, and on a plane it disagrees with
//! FLORIS's own turbine solve at the rotor points. We take turbine m's hub, as `cc_solver`
//! does on the turbine grid. FLORIS's points agree with ours where the first points sampled
//! are the hubs in sorted order (what `tests/cc_flow.rs` compares); the size of the
//! difference on planes is in docs/validation.md.

use super::FarmEvaluator;
use crate::wake::WakeSource;
use crate::wake::gch::VortexSource;
use crate::wake::velocity::cc::{CcOrder, CcSource, CumulativeGaussCurlVelocityDeficit as Cc};

/// `full_flow_cc_solver`'s `scale` on the top and bottom vortices' circulation.
const CC_VORTEX_SCALE: f64 = 2.0;

/// One source's state for `cc` flow sampling (sorted order).
#[derive(Debug, Clone, Copy)]
pub(super) struct CcFlowSource {
    /// Wind-frame position: the rotor points' mean x′, the hub's y′ and height (m).
    x_m: f64,
    y_m: f64,
    z_m: f64,
    /// Width constants at the rotor-mean TI.
    width: CcSource,
    /// `Ct·cos γ` at the yaw set-point.
    ct_cos_yaw: f64,
    /// tan γ of the set-point: the rotor plane behind which the wake starts.
    tan_yaw: f64,
    /// The cubic-mean rotor speed the deficit is a fraction of (m/s).
    rotor_speed_mps: f64,
}

impl FarmEvaluator {
    /// The operating point `full_flow_cc_solver` gives sorted turbine `i` after the solve:
    /// at the final inflow's cubic mean and the rotor-mean TI (the solve takes the ambient TI;
    /// the two differ only for operation models whose thrust depends on TI).
    fn cc_flow_operating_point(&self, i: usize) -> crate::turbine::OperatingPoint {
        let cond = self.inflow.conditions.unwrap_or_default();
        let k = self.layout.order[i];
        self.farm.turbine(k).operate(
            self.state.rotor_average_mps[i],
            &self.extra.controls(k, self.state.yaw_rad[i]),
            cond.air_density_kg_m3,
            self.state.ti_mean[i],
        )
    }

    /// The vortex sources of `full_flow_cc_solver`'s secondary steering: each wake's vortices as
    /// `cc_solver` shed them (free-stream induction, `scale` 2), and each rotor's own for its
    /// wake-added yaw at its operating point after the solve.
    pub(super) fn cc_flow_vortex_sources(&self) -> (Vec<VortexSource>, Vec<VortexSource>) {
        let cond = self.inflow.conditions.unwrap_or_default();
        (0..self.farm.len())
            .map(|i| {
                let k = self.layout.order[i];
                let free_ai = self
                    .farm
                    .turbine(k)
                    .operate(
                        self.free_stream_average(i),
                        &self.extra.controls(k, self.state.yaw_rad[i]),
                        cond.air_density_kg_m3,
                        cond.turbulence_intensity,
                    )
                    .axial_induction;
                let shed = self.vortex_source(i, free_ai, CC_VORTEX_SCALE);
                let op = self.cc_flow_operating_point(i);
                let own = VortexSource {
                    thrust_coefficient: CC_VORTEX_SCALE * op.thrust_coefficient,
                    axial_induction: op.axial_induction,
                    ..shed
                };
                (shed, own)
            })
            .unzip()
    }

    /// Each sorted source's `cc` flow state after a `cc` solve, with its deflection source at
    /// `effective_yaw_rad` (the flow solver's) and the rotor-mean TI.
    pub(super) fn cc_flow_sources(
        &self,
        model: &Cc,
        effective_yaw_rad: &[f64],
    ) -> Vec<(CcFlowSource, WakeSource)> {
        let ambient = self
            .inflow
            .conditions
            .unwrap_or_default()
            .turbulence_intensity;
        (0..self.farm.len())
            .map(|i| {
                let op = self.cc_flow_operating_point(i);
                let ct = op.thrust_coefficient;
                let (sin_yaw, cos_yaw) = self.state.yaw_rad[i].sin_cos();
                let ti = self.state.ti_mean[i];
                let flow = CcFlowSource {
                    x_m: self.layout.x_mean_m[i],
                    y_m: self.layout.y_m[i],
                    z_m: self.layout.hub_m[i],
                    width: model.source(ct, ti, self.layout.diameter_m[i]),
                    ct_cos_yaw: ct * cos_yaw,
                    tan_yaw: sin_yaw / cos_yaw,
                    rotor_speed_mps: self.state.rotor_average_mps[i],
                };
                let deflection = WakeSource {
                    thrust_coefficient: ct,
                    axial_induction: op.axial_induction,
                    yaw_rad: effective_yaw_rad[i],
                    ..self.source(i, ti, ambient)
                };
                (flow, deflection)
            })
            .collect()
    }

    /// The `cc` wakes' total deficit (m/s) at wind-frame point (x, y, z) with free-stream
    /// speed `u0_mps` there, leaving out source `skip`'s own deficit if given (its amplitude
    /// still enters the Λ of the sources after it). `amplitudes` is scratch, one slot per
    /// source (resized here; no allocation once it has the farm's length).
    pub(super) fn cc_deficit_mps(
        &self,
        model: &Cc,
        point_m: [f64; 3],
        u0_mps: f64,
        skip: Option<usize>,
        amplitudes: &mut Vec<f64>,
    ) -> f64 {
        self.cc_deficit_mps_each(model, point_m, u0_mps, skip, amplitudes, &mut |_, _| {})
    }

    /// [`Self::cc_deficit_mps`], calling `after_source(i, total)` with the running total
    /// (m/s) once source `i`'s deficit is in (FLORIS's `turb_u_wake` after turbine `i`, which
    /// its flow solver's wake-added TI tests for overlap).
    pub(super) fn cc_deficit_mps_each(
        &self,
        model: &Cc,
        point_m: [f64; 3],
        u0_mps: f64,
        skip: Option<usize>,
        amplitudes: &mut Vec<f64>,
        after_source: &mut impl FnMut(usize, f64),
    ) -> f64 {
        let [x, y, z] = point_m;
        amplitudes.clear();
        let mut total = 0.0;
        for (i, s) in self.flow.cc.iter().enumerate() {
            let d = s.width.diameter_m;
            let dx = x - s.x_m;
            let sigma = Cc::sigma_tilde(&s.width, dx);
            let delta = self
                .model
                .lateral_deflection_m(&self.flow.deflection[i], dx);
            // Λ over m < i − 1 (FLORIS's `range(0, ii - 1)`), each with C_m at this point.
            let mut lambda = 0.0;
            for (m, sm) in self.flow.cc.iter().enumerate().take(i.saturating_sub(1)) {
                let sigma_m = Cc::sigma_tilde(&sm.width, x - sm.x_m);
                let term = Cc::overlap_term(sigma, sigma_m, s.y_m - sm.y_m - delta, s.z_m - sm.z_m);
                lambda += term * (amplitudes[m] / u0_mps);
            }
            let order = CcOrder::new(model.order(dx, d));
            let c = order.amplitude(order.width_term(sigma), s.ct_cos_yaw, lambda);
            amplitudes.push(c);
            if Some(i) == skip {
                continue;
            }
            // Behind the rotor plane turned by the yaw.
            let y_rel = y - s.y_m;
            if x - (y_rel * s.tan_yaw + s.x_m) >= 0.1 {
                let r = (y_rel - delta).hypot(z - s.z_m);
                total += s.rotor_speed_mps * Cc::shape(c, order.n, sigma, r, d);
            }
            after_source(i, total);
        }
        total
    }
}
