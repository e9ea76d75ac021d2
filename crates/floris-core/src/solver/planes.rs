//! Planes of the flow: FLORIS 4.7's `FlowFieldPlanarGrid` (`calculate_horizontal_plane`,
//! `calculate_y_plane`, `calculate_cross_plane`), streamwise speed and, under GCH's transverse
//! velocities, the spanwise and vertical components FLORIS's flow solvers add to the plane.
//!
//! A plane is a regular grid in the **wind frame** (FLORIS's rotated coordinates), normal to
//! one axis at `coordinate_m` along it:
//!
//! | normal | x1 | x2 | FLORIS's default bounds (x1; x2) |
//! |---|---|---|---|
//! | `z` (horizontal) | x′ | y′ | min x′ − 2D … max x′ + 10D; min y′ − 2D … max y′ + 2D |
//! | `x` (cross plane) | y′ | z | min y′ − 2D … max y′ + 2D; 0.001 … 6·max hub height |
//! | `y` (along the wind) | x′ | z | min x′ − 2D … max x′ + 10D; 0.001 … 6·max hub height |
//!
//! (D the largest rotor diameter, x′ and y′ of the hubs.)
//!
//! The transverse velocities follow FLORIS's `calculate_transverse_velocity` on the flow grid,
//! source by source in sorted order at the set-point yaw, with one FLORIS rule that makes them
//! depend on the plane: its U∞ (the vortices' circulation and decay) is the mean free stream
//! over **the flow grid's own points** — for a horizontal plane the three levels FLORIS builds
//! it from, `coordinate − 10 m`, `coordinate` and `+ 10 m` — not over the rotors as in the
//! turbine solve. We follow it: these components exist only as FLORIS's plane output.

use super::FarmEvaluator;
use crate::error::{FlorisError, Result};
use crate::grid::linspace;
use crate::wake::gch::{self, VortexSource, Vortices};

/// A plane's bounds along its two axes (m, wind frame), `(lo, hi)` each; `None` takes FLORIS's
/// default for that axis (module doc).
pub type PlaneBounds = (Option<(f64, f64)>, Option<(f64, f64)>);

/// The axis a plane is normal to (FLORIS's `normal_vector`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlaneNormal {
    /// A cross plane at x′ = coordinate: x1 = y′, x2 = z.
    X,
    /// A vertical plane along the wind at y′ = coordinate: x1 = x′, x2 = z.
    Y,
    /// A horizontal plane at height = coordinate: x1 = x′, x2 = y′.
    Z,
}

impl PlaneNormal {
    /// FLORIS's string for it.
    pub fn name(self) -> &'static str {
        match self {
            Self::X => "x",
            Self::Y => "y",
            Self::Z => "z",
        }
    }

    /// The wind-frame point (x′, y′, z) at plane coordinates (x1, x2) of a plane at `c`.
    #[inline]
    fn point(self, x1: f64, x2: f64, c: f64) -> [f64; 3] {
        match self {
            Self::X => [c, x1, x2],
            Self::Y => [x1, c, x2],
            Self::Z => [x1, x2, c],
        }
    }
}

/// A plane of the flow, wind frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowPlane {
    /// The axis it is normal to.
    pub normal: PlaneNormal,
    /// Where it cuts that axis (m).
    pub coordinate_m: f64,
    /// The first in-plane coordinates (m; see [`PlaneNormal`]).
    pub x1_m: Vec<f64>,
    /// The second in-plane coordinates (m).
    pub x2_m: Vec<f64>,
    /// Streamwise speed at (`x1[i]`, `x2[j]`), index `i * x2_m.len() + j` (m/s).
    pub u_mps: Vec<f64>,
    /// Spanwise speed there (m/s): 0 unless the GCH transverse velocities are on.
    pub v_mps: Vec<f64>,
    /// Vertical speed there (m/s): 0 unless the GCH transverse velocities are on.
    pub w_mps: Vec<f64>,
}

/// A horizontal plane of streamwise speed, wind frame.
#[derive(Debug, Clone, PartialEq)]
pub struct HorizontalPlane {
    /// Downstream coordinates x' (m).
    pub x_wind_m: Vec<f64>,
    /// Lateral coordinates y' (m).
    pub y_wind_m: Vec<f64>,
    /// Height of the plane.
    pub height_m: f64,
    /// Speed at (`x'[i]`, `y'[j]`) at index `i * y_wind_m.len() + j`.
    pub u_mps: Vec<f64>,
}

impl FarmEvaluator {
    /// The plane normal to `normal` at `coordinate_m` (FLORIS's `calculate_horizontal_plane`
    /// for `Z`, `calculate_cross_plane` for `X`, `calculate_y_plane` for `Y`) after solving at
    /// `yaw_deg`, on a `resolution` grid; a bound not given takes FLORIS's default (module
    /// doc). Every set-point but yaw at FLORIS's default (see [`Self::flow_plane_setpoints`]).
    pub fn flow_plane(
        &mut self,
        yaw_deg: &[f64],
        normal: PlaneNormal,
        coordinate_m: f64,
        resolution: (usize, usize),
        bounds_m: PlaneBounds,
    ) -> Result<FlowPlane> {
        self.extra.clear();
        self.check_yaw(yaw_deg)?;
        self.flow_plane_loaded(yaw_deg, normal, coordinate_m, resolution, bounds_m)
    }

    /// [`Self::flow_plane`] at the set-points already loaded (yaw checked).
    pub(super) fn flow_plane_loaded(
        &mut self,
        yaw_deg: &[f64],
        normal: PlaneNormal,
        coordinate_m: f64,
        resolution: (usize, usize),
        bounds_m: PlaneBounds,
    ) -> Result<FlowPlane> {
        let cond = self.current_conditions()?;
        let coordinate_field = match normal {
            PlaneNormal::X => "x",
            PlaneNormal::Y => "y",
            PlaneNormal::Z => "height",
        };
        crate::error::finite(coordinate_field, coordinate_m)?;
        if normal == PlaneNormal::Z {
            crate::error::non_negative("height", coordinate_m)?;
        }
        let (n1, n2) = resolution;
        for (field, r) in [("x1_resolution", n1), ("x2_resolution", n2)] {
            if r < 2 {
                return Err(FlorisError::InvalidValue {
                    field: field.into(),
                    value: r as f64,
                    reason: "must be >= 2",
                });
            }
        }
        let (b1, b2) = self.plane_bounds_m(normal, bounds_m);
        for (field, (lo, hi)) in [("x1_bounds", b1), ("x2_bounds", b2)] {
            for v in [lo, hi] {
                crate::error::finite(field, v)?;
            }
        }
        if normal != PlaneNormal::Z && b2.0.min(b2.1) < 0.0 {
            return Err(FlorisError::InvalidValue {
                field: "x2_bounds".into(),
                value: b2.0.min(b2.1),
                reason: "heights must be >= 0 (above ground)",
            });
        }
        self.solve_for_sampling(yaw_deg, &cond)?;
        let x1_m: Vec<f64> = (0..n1).map(|i| linspace(b1.0, b1.1, n1, i)).collect();
        let x2_m: Vec<f64> = (0..n2).map(|j| linspace(b2.0, b2.1, n2, j)).collect();
        let mut u_mps = Vec::with_capacity(n1 * n2);
        let mut scratch = Vec::with_capacity(self.farm.len());
        for &a in &x1_m {
            for &b in &x2_m {
                let [x, y, z] = normal.point(a, b, coordinate_m);
                u_mps.push(self.speed_wind_frame(x, y, z, None, &mut scratch));
            }
        }
        let (v_mps, w_mps) = if self.model.gch.transverse_velocities {
            self.plane_transverse_mps(normal, coordinate_m, &x1_m, &x2_m)
        } else {
            (vec![0.0; n1 * n2], vec![0.0; n1 * n2])
        };
        Ok(FlowPlane {
            normal,
            coordinate_m,
            x1_m,
            x2_m,
            u_mps,
            v_mps,
            w_mps,
        })
    }

    /// The horizontal plane at `height_m` (FLORIS's `calculate_horizontal_plane`): a regular
    /// grid in the wind frame, by default over x' ∈ [min − 2D, max + 10D], y' ∈ [min − 2D,
    /// max + 2D] of the rotated layout (D the largest diameter). Every set-point but yaw at
    /// FLORIS's default (see [`Self::horizontal_plane_setpoints`]).
    pub fn horizontal_plane(
        &mut self,
        yaw_deg: &[f64],
        height_m: f64,
        resolution: (usize, usize),
        bounds_m: Option<((f64, f64), (f64, f64))>,
    ) -> Result<HorizontalPlane> {
        self.extra.clear();
        self.check_yaw(yaw_deg)?;
        self.horizontal_plane_loaded(yaw_deg, height_m, resolution, bounds_m)
    }

    /// [`Self::horizontal_plane`] at the set-points already loaded (yaw checked).
    pub(super) fn horizontal_plane_loaded(
        &mut self,
        yaw_deg: &[f64],
        height_m: f64,
        resolution: (usize, usize),
        bounds_m: Option<((f64, f64), (f64, f64))>,
    ) -> Result<HorizontalPlane> {
        for (field, r) in [
            ("x_resolution", resolution.0),
            ("y_resolution", resolution.1),
        ] {
            if r < 2 {
                return Err(FlorisError::InvalidValue {
                    field: field.into(),
                    value: r as f64,
                    reason: "must be >= 2",
                });
            }
        }
        let bounds = bounds_m.map_or((None, None), |(x, y)| (Some(x), Some(y)));
        let plane =
            self.flow_plane_loaded(yaw_deg, PlaneNormal::Z, height_m, resolution, bounds)?;
        Ok(HorizontalPlane {
            x_wind_m: plane.x1_m,
            y_wind_m: plane.x2_m,
            height_m,
            u_mps: plane.u_mps,
        })
    }

    /// The plane's bounds: those given, FLORIS's rules of thumb for the others.
    fn plane_bounds_m(&self, normal: PlaneNormal, given: PlaneBounds) -> ((f64, f64), (f64, f64)) {
        let d = self.layout.diameter_m.iter().copied().fold(0.0, f64::max);
        let lo = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let along = (
            lo(&self.layout.x_m) - 2.0 * d,
            hi(&self.layout.x_m) + 10.0 * d,
        );
        let across = (
            lo(&self.layout.y_m) - 2.0 * d,
            hi(&self.layout.y_m) + 2.0 * d,
        );
        let up = (0.001, 6.0 * hi(&self.layout.hub_m));
        let (d1, d2) = match normal {
            PlaneNormal::Z => (along, across),
            PlaneNormal::X => (across, up),
            PlaneNormal::Y => (along, up),
        };
        (given.0.unwrap_or(d1), given.1.unwrap_or(d2))
    }

    /// The GCH transverse velocities (v, w) on a plane, after [`Self::solve_for_sampling`]:
    /// each source's vortices as the flow solver sheds them (`flow.vortices`) at its set-point
    /// yaw, summed over the sources, with U∞ the mean free stream over FLORIS's grid for the
    /// plane (module doc).
    fn plane_transverse_mps(
        &self,
        normal: PlaneNormal,
        coordinate_m: f64,
        x1_m: &[f64],
        x2_m: &[f64],
    ) -> (Vec<f64>, Vec<f64>) {
        let cond = self.inflow.conditions.unwrap_or_default();
        let z_ref = self.inflow.reference_wind_height_m;
        let u_initial = |p: [f64; 3]| {
            cond.speed_at_height_mps(p[2], z_ref) * self.speed_up_wind_frame(p[0], p[1], p[2])
        };
        // FLORIS builds a horizontal plane from three levels, 10 m apart.
        let levels: &[f64] = if normal == PlaneNormal::Z {
            &[-10.0, 0.0, 10.0]
        } else {
            &[0.0]
        };
        let mut sum = 0.0;
        for &a in x1_m {
            for &b in x2_m {
                for &dz in levels {
                    let [x, y, z] = normal.point(a, b, coordinate_m);
                    sum += u_initial([x, y, z + dz]);
                }
            }
        }
        let u_inf_mps = sum / (x1_m.len() * x2_m.len() * levels.len()) as f64;
        let vortices: Vec<Vortices> = self
            .flow
            .vortices
            .iter()
            .enumerate()
            .map(|(s, vs)| {
                let vs = VortexSource { u_inf_mps, ..*vs };
                Vortices::new(&vs, self.state.yaw_rad[s])
            })
            .collect();
        let (mut v_mps, mut w_mps) = (Vec::new(), Vec::new());
        for &a in x1_m {
            for &b in x2_m {
                let [x, y, z] = normal.point(a, b, coordinate_m);
                let dudz = cond.shear_at_height_per_s(z, z_ref) * self.speed_up_wind_frame(x, y, z);
                let (mut v, mut w) = (0.0, 0.0);
                for (s, vortices) in vortices.iter().enumerate() {
                    let lambda = Vortices::mixing_lambda_m(self.layout.diameter_m[s]);
                    let decay = gch::decay_coefficient(z, dudz, lambda, u_inf_mps);
                    // FLORIS: dx from the mean x′ of the source's rotor points.
                    let dx = x - self.layout.x_mean_m[s];
                    let (vs, ws) =
                        vortices.rotor_sums(dx, &[y], self.layout.y_m[s], &[z], &[decay]);
                    v += vs;
                    w += ws;
                }
                v_mps.push(v);
                w_mps.push(w);
            }
        }
        (v_mps, w_mps)
    }
}
