//! Wakes carried along a heterogeneous wind direction (an extension FLORIS 4.7 does not have;
//! the field is [`HeterogeneousDirection`]).
//!
//! Each wake's **centreline** is the streamline of the direction field from its rotor's hub:
//! in the condition's wind frame the local flow heads at ψ = −offset (a direction clockwise of
//! the condition's turns the flow to −y′), and the centreline y_c(x′) solves dy/dx′ = tan ψ with
//! arc length s(x′), ds/dx′ = 1/cos ψ (fourth-order Runge–Kutta, [`STEPS_PER_DIAMETER`] steps
//! per smallest rotor diameter, traced once per condition). A point P is placed in a wake's
//! **local frame** by projecting it on the centreline at its own x′: with Δy = y_P − y_c(x′)
//! and ψ the heading there, the lateral offset is Δy·cos ψ and the distance downstream
//! s(x′) + Δy·sin ψ — exact for a straight centreline, first order in its curvature otherwise.
//! Each rotor faces the flow at its hub: its points lie across the local heading. The deficit
//! and the deflection are then the model's own in that frame: the cross-section at the
//! rotor hub's distance s, the deflection δ(s) added across the centreline, the point's lateral
//! offset less δ and its height from the source's hub; the added TI takes s and the undeflected
//! lateral offset, as the straight solve takes x′ − x_i and y′ − y_i. Yaw set-points stay
//! relative to the wind at each rotor (as a yaw controller measures it).
//!
//! Turbines are still solved in the condition frame's x′ order (give the condition the field's
//! mean direction); a wake acts on the rotors after it whose hub lies downstream along its
//! centreline. Supported on the sequential solver (the Gauss and Jensen deficits, their
//! deflections) with the GCH terms off; flow sampling is refused. A row of zero offsets
//! leaves the solve today's, bit for bit (this module is not entered).

use std::f64::consts::PI;
use std::sync::Arc;

use super::FarmEvaluator;
use super::sequential::LN_INV_SKIP_TOLERANCE;
use crate::error::{FlorisError, Result};
use crate::flow::{FlowConditions, HeterogeneousDirection};
use crate::wake::deflection::Deflection;
use crate::wake::turbulence::{self, AddedTurbulence};
use crate::wake::velocity::{SolverKind, VelocityDeficit};

/// Centreline samples per diameter of the smallest rotor.
pub const STEPS_PER_DIAMETER: f64 = 8.0;

/// The rotor's half-width is taken this many times over in the skip test of a wake that
/// cannot reach a rotor: the projection on a curved centreline moves a turned rotor's points
/// across it by about their offsets from the hub, not more than twice that.
const SKIP_MARGIN: f64 = 2.0;

/// The direction field, its row, and each wake's centreline for the current condition.
#[derive(Debug, Clone, Default)]
pub(super) struct CurvedWakes {
    field: Option<(Arc<HeterogeneousDirection>, usize)>,
    /// The field applies to the current condition (set, and its row not zero everywhere).
    pub(super) active: bool,
    step_m: f64,
    /// Samples per centreline.
    samples: usize,
    /// Per sorted source i and sample m (`i·samples + m`), at x′ = x_i + m·step: the
    /// centreline's y′, arc length from the hub and heading (rad, wind frame).
    centre_y_m: Vec<f64>,
    arc_m: Vec<f64>,
    heading_rad: Vec<f64>,
    /// Every rotor point's wind-frame x′, y′, the rotor turned to face the flow at its hub.
    point_x_m: Vec<f64>,
    point_y_m: Vec<f64>,
    /// One rotor's points' lateral offsets from the current source's centreline.
    lateral_m: Vec<f64>,
}

impl FarmEvaluator {
    /// Sets (or, with `None`, removes) a heterogeneous wind-direction field and the row of
    /// offsets that applies to the conditions set next (module [`crate::solver`]'s `curved`
    /// submodule). Takes effect at the next [`Self::set_conditions`]. Errors: a row past the
    /// field's, or a model the curved wakes do not support (a solver other than the
    /// sequential one, or any GCH term on).
    pub fn set_heterogeneous_direction(
        &mut self,
        field: Option<(Arc<HeterogeneousDirection>, usize)>,
    ) -> Result<()> {
        if let Some((map, row)) = &field {
            if *row >= map.rows() {
                return Err(FlorisError::InvalidValue {
                    field: "heterogeneous_inflow_config.wind_direction_offsets (row)".into(),
                    value: *row as f64,
                    reason: "row past the number of offset rows",
                });
            }
            let velocity = self.model.wake.velocity;
            if velocity.solver_kind() != SolverKind::Sequential {
                return Err(FlorisError::Unsupported {
                    option: "wake.model_strings.velocity_model".into(),
                    value: velocity.name().into(),
                    hint: "a heterogeneous wind direction is supported with the sequential solver's models (gauss, jensen)",
                });
            }
            if self.model.gch.any() {
                return Err(FlorisError::Unsupported {
                    option: "wake.enable_secondary_steering / enable_yaw_added_recovery / enable_transverse_velocities".into(),
                    value: "true".into(),
                    hint: "a heterogeneous wind direction is supported with every GCH term off",
                });
            }
        }
        self.curved.field = field;
        self.inflow.conditions = None;
        Ok(())
    }

    /// Traces every wake's centreline and turns the rotors to the local flow, for the
    /// conditions just set (called by `set_conditions`; nothing without an active field).
    pub(super) fn prepare_curved_wakes(&mut self) {
        let active = matches!(&self.curved.field, Some((map, row)) if !map.is_uniform_zero(*row));
        self.curved.active = active;
        if !active {
            return;
        }
        let n = self.farm.len();
        let np = self.n_points;
        let d_min = self
            .layout
            .diameter_m
            .iter()
            .fold(f64::INFINITY, |a, &d| a.min(d));
        let d_max = self.layout.diameter_m.iter().fold(0.0f64, |a, &d| a.max(d));
        let step = d_min / STEPS_PER_DIAMETER;
        // Every rotor point lies within half a diameter of its hub's x′.
        let span = self.layout.x_m[n - 1] - self.layout.x_m[0] + d_max;
        let samples = (span / step).ceil() as usize + 2;
        let cw = &mut self.curved;
        cw.step_m = step;
        cw.samples = samples;
        cw.centre_y_m.resize(n * samples, 0.0);
        cw.arc_m.resize(n * samples, 0.0);
        cw.heading_rad.resize(n * samples, 0.0);
        cw.point_x_m.resize(n * np, 0.0);
        cw.point_y_m.resize(n * np, 0.0);
        cw.lateral_m.resize(np, 0.0);
        for i in 0..n {
            let (x0, y0) = (self.layout.x_m[i], self.layout.y_m[i]);
            let base = i * samples;
            let (mut y, mut s) = (y0, 0.0);
            for m in 0..samples {
                let x = x0 + m as f64 * step;
                let psi = self.heading_rad(x, y);
                self.curved.centre_y_m[base + m] = y;
                self.curved.arc_m[base + m] = s;
                self.curved.heading_rad[base + m] = psi;
                // One RK4 step of (y, s) in x′: dy/dx = tan ψ, ds/dx = 1/cos ψ.
                let k1 = psi;
                let k2 = self.heading_rad(x + 0.5 * step, y + 0.5 * step * k1.tan());
                let k3 = self.heading_rad(x + 0.5 * step, y + 0.5 * step * k2.tan());
                let k4 = self.heading_rad(x + step, y + step * k3.tan());
                y += step / 6.0 * (k1.tan() + 2.0 * k2.tan() + 2.0 * k3.tan() + k4.tan());
                s += step / 6.0
                    * (1.0 / k1.cos() + 2.0 / k2.cos() + 2.0 / k3.cos() + 1.0 / k4.cos());
            }
            // Rotor i faces the flow at its hub: its points across the local heading.
            let psi = self.heading_rad(x0, y0);
            let (sin, cos) = psi.sin_cos();
            for p in i * np..(i + 1) * np {
                let r = self.layout.point_y_m[p] - y0;
                self.curved.point_x_m[p] = x0 - r * sin;
                self.curved.point_y_m[p] = y0 + r * cos;
            }
        }
    }

    /// The local flow's heading in the wind frame (rad) at wind-frame point (x′, y′).
    fn heading_rad(&self, x_m: f64, y_m: f64) -> f64 {
        let Some((map, row)) = &self.curved.field else {
            return 0.0;
        };
        let (xg, yg) = self.to_ground_frame(x_m, y_m);
        -map.offset_deg(*row, xg, yg) * PI / 180.0
    }

    /// Wind-frame point (x′, y′) in sorted source `i`'s local frame: (distance downstream
    /// along the centreline, lateral offset from it); `None` upstream of the source's x′.
    #[inline]
    fn local_frame(&self, i: usize, x_m: f64, y_m: f64) -> Option<(f64, f64)> {
        let cw = &self.curved;
        let t = (x_m - self.layout.x_m[i]) / cw.step_m;
        if t.is_nan() || t < 0.0 {
            return None;
        }
        let m = (t.floor() as usize).min(cw.samples - 2);
        let f = t - m as f64;
        let at = |v: &[f64]| {
            let b = i * cw.samples + m;
            v[b] + f * (v[b + 1] - v[b])
        };
        let (yc, arc, psi) = (at(&cw.centre_y_m), at(&cw.arc_m), at(&cw.heading_rad));
        let dy = y_m - yc;
        let (sin, cos) = psi.sin_cos();
        Some((arc + dy * sin, dy * cos))
    }

    /// Input turbine `k`'s wake centreline at wind-frame x′ `x_m` (m): its y′ there, without
    /// the yaw deflection (`None` without an active field, or upstream of the turbine). For
    /// plots and the analytic checks (docs/validation.md).
    pub fn wake_centreline_y_m(&self, k: usize, x_m: f64) -> Option<f64> {
        if !self.curved.active || k >= self.farm.len() {
            return None;
        }
        let i = self.layout.position[k];
        let cw = &self.curved;
        let t = (x_m - self.layout.x_m[i]) / cw.step_m;
        if t.is_nan() || t < 0.0 || t > (cw.samples - 1) as f64 {
            return None;
        }
        let m = (t.floor() as usize).min(cw.samples - 2);
        let f = t - m as f64;
        let b = i * cw.samples + m;
        Some(cw.centre_y_m[b] + f * (cw.centre_y_m[b + 1] - cw.centre_y_m[b]))
    }

    /// The sequential solve with every wake in its local frame (the module documentation).
    pub(super) fn solve_curved(&mut self, yaw_deg: &[f64], cond: &FlowConditions) {
        let n = self.farm.len();
        let np = self.n_points;
        let wake = self.model.wake;
        let ambient = cond.turbulence_intensity;
        let no_reach_m = wake.velocity.no_reach_within_m();
        let follows_deflection = wake.velocity.follows_deflection();
        for i in 0..n {
            self.operate_sorted(i, yaw_deg, cond);
            self.state.effective_yaw_rad[i] = self.state.yaw_rad[i];
            let n_prep = self.prepared_point_count(i);
            for q in 0..n_prep {
                let ti = self.state.ti[i * np + q];
                let src_d = self.deflection_source(i, ti, ambient);
                self.scratch.prep_d[q] = wake.deflection.prepare(&src_d);
                let src = self.source(i, ti, ambient);
                self.scratch.prep_v[q] = wake.velocity.prepare(&src);
            }
            let src_ambient = self.source(i, ambient, ambient);
            let (hub_i, d_i) = (self.layout.hub_m[i], self.layout.diameter_m[i]);
            for j in i + 1..n {
                let Some((s_j, n_j)) = self.local_frame(i, self.layout.x_m[j], self.layout.y_m[j])
                else {
                    continue;
                };
                if s_j <= no_reach_m {
                    continue;
                }
                let mut reachable = false;
                for q in 0..n_prep {
                    let delta = if follows_deflection {
                        self.model
                            .lateral_deflection_m(&self.scratch.prep_d[q], s_j)
                    } else {
                        0.0
                    };
                    self.scratch.delta_m[q] = delta;
                    self.scratch.slices[q] = wake.velocity.slice(&self.scratch.prep_v[q], s_j);
                    // The straight solve's skip, with the rotor's half-width taken SKIP_MARGIN
                    // times over (see the constant).
                    if let Some(slice) = &self.scratch.slices[q] {
                        let nearest = ((n_j - delta).abs()
                            - SKIP_MARGIN * self.layout.half_width_m[j])
                            .max(0.0);
                        reachable |=
                            !wake
                                .velocity
                                .slice_negligible(slice, nearest, LN_INV_SKIP_TOLERANCE);
                    }
                }
                if !reachable {
                    // Every deficit on this rotor is below 1e-12 of the free stream.
                    continue;
                }
                let row = j * np..(j + 1) * np;
                for (p, point) in row.clone().enumerate() {
                    let lateral = self
                        .local_frame(
                            i,
                            self.curved.point_x_m[point],
                            self.curved.point_y_m[point],
                        )
                        .map_or(f64::INFINITY, |(_, lateral)| lateral);
                    self.curved.lateral_m[p] = lateral;
                    let q = if n_prep == 1 { 0 } else { p };
                    self.scratch.fractions[p] = match &self.scratch.slices[q] {
                        Some(slice) => wake.velocity.slice_fraction(
                            slice,
                            lateral - self.scratch.delta_m[q],
                            self.layout.point_z_m[point] - hub_i,
                        ),
                        None => 0.0,
                    };
                }
                let overlap = self.add_source_fractions(row.clone());
                if overlap > 0 && turbulence::within_downstream_reach(0.0, s_j, d_i) {
                    let added = turbulence::overlap_scaled(
                        overlap,
                        np,
                        wake.turbulence.added_ti(&src_ambient, s_j),
                    );
                    let combined = turbulence::combine_with_ambient(added, ambient);
                    for (ti, &lateral) in self.state.ti[row].iter_mut().zip(&self.curved.lateral_m)
                    {
                        if turbulence::within_lateral_reach(lateral, d_i) {
                            *ti = ti.max(combined);
                        }
                    }
                }
            }
        }
        self.average_ti_from(0);
        self.report_ti_dependent_points(0, cond.air_density_kg_m3);
        self.state.solved = true;
    }
}
