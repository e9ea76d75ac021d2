//! The inflow of one condition and the layout it sorts: the wind frame (FLORIS's
//! `rotate_coordinates_rel_west`), the turbines sorted downstream, their rotor points and the
//! sheared free stream at them; and the settings beyond the power-law profile: a heterogeneous
//! inflow (speed multipliers interpolated at each rotor point, in the ground frame as FLORIS's
//! `x_sorted_inertial_frame`) and wind veer (passed to the wake models).

use std::sync::Arc;

use super::{FarmEvaluator, FarmModel};
use crate::error::{FlorisError, Result};
use crate::farm::Farm;
use crate::flow::{FlowConditions, HeterogeneousInflow};
use crate::grid::{RotorGrid, cubature_point, rotor_point_offset_m, rotor_point_reach_m};
use crate::wake::gch;

/// The inflow of the current condition.
#[derive(Debug, Clone)]
pub(super) struct Inflow {
    /// The conditions last set (`None` before, and after the heterogeneous map changes).
    pub(super) conditions: Option<FlowConditions>,
    /// The height of the reference speed (m): the conditions', else the mean hub height.
    pub(super) reference_wind_height_m: f64,
    /// Centre of rotation (layout bounding-box centre), ground frame.
    pub(super) centre_m: (f64, f64),
    /// Rotation from ground to wind frame: (cos θ, sin θ), θ = (wd − 270) mod 360.
    pub(super) rotation: (f64, f64),
    /// Heterogeneous inflow map and its multiplier row.
    pub(super) heterogeneous: Option<(Arc<HeterogeneousInflow>, usize)>,
    /// The free stream per sorted turbine × rotor point (m/s).
    pub(super) u_initial_mps: Vec<f64>,
    /// Free-stream shear du/dz per sorted turbine × rotor point (1/s; the GCH vortices' decay
    /// takes it, empty when every GCH term is off).
    pub(super) dudz_per_s: Vec<f64>,
    /// FLORIS's `Uinf`: the mean free-stream speed over every rotor point.
    pub(super) u_inf_mps: f64,
}

impl Inflow {
    pub(super) fn new(farm: &Farm, n_rotor_points: usize, with_shear: bool) -> Self {
        Self {
            conditions: None,
            reference_wind_height_m: farm.mean_hub_height_m(),
            centre_m: (0.0, 0.0),
            rotation: (1.0, 0.0),
            heterogeneous: None,
            u_initial_mps: vec![0.0; n_rotor_points],
            dudz_per_s: vec![0.0; if with_shear { n_rotor_points } else { 0 }],
            u_inf_mps: 0.0,
        }
    }
}

/// The turbines in the wind frame of the current condition, sorted downstream (index i), and
/// their rotor points (index `i·n² + q`, point q = iy·n + iz).
#[derive(Debug, Clone)]
pub(super) struct Layout {
    /// The input index of each sorted turbine.
    pub(super) order: Vec<usize>,
    /// Inverse of `order`: the sorted position of each input turbine.
    pub(super) position: Vec<usize>,
    /// Hub position in the wind frame (x′ downstream, y′ lateral) and height (m).
    pub(super) x_m: Vec<f64>,
    pub(super) y_m: Vec<f64>,
    pub(super) hub_m: Vec<f64>,
    pub(super) diameter_m: Vec<f64>,
    /// FLORIS's `x_i` as numpy computes it (the mean of the rotor points' x′): the masks
    /// FLORIS takes against it (transverse velocities' `dx ≥ 0`, `cc`, `turbopark`).
    pub(super) x_mean_m: Vec<f64>,
    /// Largest lateral offset of a rotor point from its hub.
    pub(super) half_width_m: Vec<f64>,
    /// Every rotor point's y′ and height (m).
    pub(super) point_y_m: Vec<f64>,
    pub(super) point_z_m: Vec<f64>,
    /// The rotor points' offsets from the hub for the last diameter placed.
    pub(super) offsets: PointOffsets,
}

impl Layout {
    pub(super) fn new(n: usize, np: usize) -> Self {
        Self {
            order: (0..n).collect(),
            position: (0..n).collect(),
            x_m: vec![0.0; n],
            y_m: vec![0.0; n],
            hub_m: vec![0.0; n],
            diameter_m: vec![0.0; n],
            x_mean_m: vec![0.0; n],
            half_width_m: vec![0.0; n],
            point_y_m: vec![0.0; n * np],
            point_z_m: vec![0.0; n * np],
            offsets: PointOffsets {
                offset_m: vec![(0.0, 0.0); np],
                weight: vec![1.0; np],
                half_width_m: 0.0,
                diameter_m: f64::NAN,
            },
        }
    }
}

/// The rotor points' offsets from the hub (lateral, vertical; m), point q = iy·n + iz, for
/// rotors of diameter `diameter_m` (NaN: none yet), and their largest lateral one.
#[derive(Debug, Clone)]
pub(super) struct PointOffsets {
    pub(super) offset_m: Vec<(f64, f64)>,
    /// The cubature grid's normalised point weights (sum n²); 1 on the turbine grid.
    pub(super) weight: Vec<f64>,
    pub(super) half_width_m: f64,
    pub(super) diameter_m: f64,
}

impl PointOffsets {
    /// The offsets for a rotor of diameter `d_m` under `model`'s grid, computed again only
    /// where the diameter changes (a cubature point costs a sine and a cosine).
    fn set_diameter(&mut self, model: &FarmModel, d_m: f64) {
        if d_m.to_bits() == self.diameter_m.to_bits() {
            return;
        }
        let ng = model.turbine_grid_points;
        let mut half_width_m = 0.0f64;
        for iy in 0..ng {
            for iz in 0..ng {
                let q = iy * ng + iz;
                self.offset_m[q] = match model.grid {
                    RotorGrid::Turbine => {
                        half_width_m = rotor_point_reach_m(d_m, ng);
                        (
                            rotor_point_offset_m(d_m, ng, iy),
                            rotor_point_offset_m(d_m, ng, iz),
                        )
                    }
                    RotorGrid::Cubature => {
                        let (dy, dz, w) =
                            cubature_point(d_m, ng, q).expect("n checked by FarmModel::validate");
                        self.weight[q] = w;
                        half_width_m = half_width_m.max(dy.abs());
                        (dy, dz)
                    }
                };
            }
        }
        self.half_width_m = half_width_m;
        self.diameter_m = d_m;
    }
}

/// How far (m) a turbine may lie upstream of the one before it in an explicit solve order:
/// turbines abreast to within rounding (FLORIS's x′ from numpy's trigonometry can differ from
/// ours in the last bits) may come in either order; anything more is a wrong order.
pub const SOLVE_ORDER_TOLERANCE_M: f64 = 1e-6;

impl FarmEvaluator {
    /// Sets the inflow: rotation, sorting, rotor points and sheared inflow, once per condition.
    ///
    /// Turbines are solved upstream to downstream: ascending x′ (the wind-frame downstream
    /// coordinate), turbines abreast (equal x′) in input order (a stable sort). Under the GCH
    /// terms (and `cc` with them) the order of abreast turbines changes the result: a rotor
    /// solved after another at the same x′ sees its transverse velocities; so it does under
    /// yawed `turbopark`, whose deflection flips the sign of the yaw at every rotor in turn.
    /// FLORIS takes the order from numpy's `argsort`, which is not stable and differs between
    /// CPUs; [`Self::set_conditions_in_order`] takes FLORIS's (its `sorted_coord_indices`).
    /// docs/case-format.md, "Turbines abreast".
    pub fn set_conditions(&mut self, conditions: &FlowConditions) -> Result<()> {
        self.set_conditions_in_order(conditions, None)
    }

    /// [`Self::set_conditions`] with the turbines solved in `solve_order` (input indices,
    /// upstream first), or by the default rule when `None`. The order must be a permutation of
    /// the turbines whose x′ does not decrease by more than [`SOLVE_ORDER_TOLERANCE_M`] from
    /// one to the next: it decides only which of the turbines abreast goes first. FLORIS's
    /// `fmodel.core.grid.sorted_coord_indices[findex]` is one. Errors name
    /// `solve_order[i]` and the turbine there.
    pub fn set_conditions_in_order(
        &mut self,
        conditions: &FlowConditions,
        solve_order: Option<&[usize]>,
    ) -> Result<()> {
        conditions.validate_for(self.model.takes_wind_veer())?;
        let farm = &self.farm;
        let n = farm.len();
        let np = self.n_points;
        let z_ref = conditions
            .reference_wind_height_m
            .unwrap_or_else(|| farm.mean_hub_height_m());

        let (xs, ys) = (farm.layout_x_m(), farm.layout_y_m());
        let bbox_mid = |v: &[f64]| {
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (lo + hi) / 2.0
        };
        let (xc, yc) = (bbox_mid(xs), bbox_mid(ys));
        let theta = (conditions.wind_direction_deg - 270.0)
            .rem_euclid(360.0)
            .to_radians();
        let (s, c) = theta.sin_cos();

        let mut rotated: Vec<(f64, f64)> = Vec::with_capacity(n);
        for k in 0..n {
            let (dx, dy) = (xs[k] - xc, ys[k] - yc);
            rotated.push((dx * c - dy * s + xc, dx * s + dy * c + yc));
        }
        if let Some(order) = solve_order {
            // Checked before any state changes: an error leaves the evaluator as it was.
            check_solve_order(order, &rotated)?;
        }
        self.inflow.reference_wind_height_m = z_ref;
        self.inflow.centre_m = (xc, yc);
        self.inflow.rotation = (c, s);
        match solve_order {
            Some(order) => {
                self.layout.order.clear();
                self.layout.order.extend_from_slice(order);
            }
            None => {
                // The default rule: ascending x', abreast turbines in input order.
                self.layout.order.clear();
                self.layout.order.extend(0..n);
                self.layout
                    .order
                    .sort_by(|&a, &b| rotated[a].0.total_cmp(&rotated[b].0));
            }
        }

        for (i, &k) in self.layout.order.iter().enumerate() {
            self.layout.position[k] = i;
            let t = farm.turbine(k);
            self.layout.x_m[i] = rotated[k].0;
            self.layout.y_m[i] = rotated[k].1;
            self.layout.hub_m[i] = t.hub_height_m;
            self.layout.diameter_m[i] = t.rotor_diameter_m;
            let d = t.rotor_diameter_m;
            // The rotor points' heights depend on the hub height and diameter alone (one
            // power per point otherwise, a tenth of a rotor-grid solve for the cheap models).
            let same_heights_as_previous = i > 0
                && self.layout.hub_m[i - 1].to_bits() == t.hub_height_m.to_bits()
                && self.layout.diameter_m[i - 1].to_bits() == d.to_bits();
            // The points' offsets from the hub depend on the diameter alone (a cubature point
            // costs a sine and a cosine): computed again only where it changes.
            self.layout.offsets.set_diameter(&self.model, d);
            self.layout.half_width_m[i] = self.layout.offsets.half_width_m;
            for (q, &(dy, dz)) in self.layout.offsets.offset_m.iter().enumerate() {
                let p = i * np + q;
                self.layout.point_y_m[p] = rotated[k].1 + dy;
                self.layout.point_z_m[p] = t.hub_height_m + dz;
                if same_heights_as_previous {
                    // The same point heights as the turbine before: the same inflow.
                    self.inflow.u_initial_mps[p] = self.inflow.u_initial_mps[p - np];
                    if !self.inflow.dudz_per_s.is_empty() {
                        self.inflow.dudz_per_s[p] = self.inflow.dudz_per_s[p - np];
                    }
                    continue;
                }
                self.inflow.u_initial_mps[p] =
                    conditions.speed_at_height_mps(self.layout.point_z_m[p], z_ref);
                if !self.inflow.dudz_per_s.is_empty() {
                    self.inflow.dudz_per_s[p] =
                        conditions.shear_at_height_per_s(self.layout.point_z_m[p], z_ref);
                }
            }
            if !self.gch.shear_speed_ratios.is_empty() {
                self.gch.shear_speed_ratios[i] = if same_heights_as_previous {
                    self.gch.shear_speed_ratios[i - 1]
                } else {
                    gch::shear_speed_ratios(d, t.hub_height_m, conditions.wind_shear)
                };
            }
            if !self.gch.own_vortex_shape.is_empty() {
                self.gch.own_vortex_shape[i] = if same_heights_as_previous {
                    self.gch.own_vortex_shape[i - 1]
                } else {
                    let points = self.layout.offsets.offset_m.iter();
                    let points = points.map(|&(dy, dz)| (dy, t.hub_height_m + dz));
                    gch::OwnVortexShape::new(d, t.hub_height_m, points)
                };
            }
            self.layout.x_mean_m[i] = numpy_mean_of_copies(self.layout.x_m[i], np);
        }
        self.apply_heterogeneous_inflow();
        self.prepare_curved_wakes();
        self.model
            .wake
            .deflection
            .set_wind_veer_deg(conditions.wind_veer_deg);
        self.model
            .wake
            .velocity
            .set_wind_veer_deg(conditions.wind_veer_deg);
        self.inflow.u_inf_mps =
            self.inflow.u_initial_mps.iter().sum::<f64>() / self.inflow.u_initial_mps.len() as f64;
        self.gch.decay_diameter_m = f64::NAN;
        self.gch.grid_rows = self.rotor_points_in_grid_rows();
        self.inflow.conditions = Some(*conditions);
        self.state.solved = false;
        self.checkpoints.reset();
        self.links.forget();
        Ok(())
    }

    /// Rotates a ground-frame point into the wind frame of the current conditions.
    pub fn to_wind_frame(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let (xc, yc) = self.inflow.centre_m;
        let (c, s) = self.inflow.rotation;
        let (dx, dy) = (x_m - xc, y_m - yc);
        (dx * c - dy * s + xc, dx * s + dy * c + yc)
    }

    /// Rotates a wind-frame point back into the ground frame.
    pub fn to_ground_frame(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let (xc, yc) = self.inflow.centre_m;
        let (c, s) = self.inflow.rotation;
        let (dx, dy) = (x_m - xc, y_m - yc);
        (dx * c + dy * s + xc, -dx * s + dy * c + yc)
    }

    /// The position of turbine `k` (input order) in the downstream order of the solve.
    pub(crate) fn sorted_position(&self, k: usize) -> usize {
        self.layout.position[k]
    }

    /// Sets (or, with `None`, removes) a heterogeneous inflow map and the row of multipliers
    /// that applies to the conditions set next. Takes effect at the next
    /// [`Self::set_conditions`].
    pub fn set_heterogeneous_inflow(
        &mut self,
        inflow: Option<(Arc<HeterogeneousInflow>, usize)>,
    ) -> Result<()> {
        if let Some((map, row)) = &inflow
            && *row >= map.rows()
        {
            return Err(FlorisError::InvalidValue {
                field: "heterogeneous_inflow_config.speed_multipliers (row)".into(),
                value: *row as f64,
                reason: "row past the number of multiplier rows",
            });
        }
        self.inflow.heterogeneous = inflow;
        self.inflow.conditions = None;
        Ok(())
    }

    /// The speed multiplier at a wind-frame point (1 without a map).
    #[inline]
    pub(super) fn speed_up_wind_frame(&self, x_m: f64, y_m: f64, z_m: f64) -> f64 {
        match &self.inflow.heterogeneous {
            None => 1.0,
            Some((map, row)) => {
                let (xg, yg) = self.to_ground_frame(x_m, y_m);
                map.speed_up(*row, xg, yg, z_m)
            }
        }
    }

    /// Scales the free stream and its shear at every rotor point by the map's multipliers
    /// (FLORIS's `u_initial · speed_ups`, `dudz_initial · speed_ups`).
    fn apply_heterogeneous_inflow(&mut self) {
        if self.inflow.heterogeneous.is_none() {
            return;
        }
        let np = self.n_points;
        for i in 0..self.farm.len() {
            for p in i * np..(i + 1) * np {
                let s = self.speed_up_wind_frame(
                    self.layout.x_m[i],
                    self.layout.point_y_m[p],
                    self.layout.point_z_m[p],
                );
                self.inflow.u_initial_mps[p] *= s;
                if !self.inflow.dudz_per_s.is_empty() {
                    self.inflow.dudz_per_s[p] *= s;
                }
            }
        }
    }
}

/// Checks an explicit solve order against the turbines' wind-frame positions `rotated`
/// (x′, y′): a permutation of the turbines, x′ non-decreasing to within
/// [`SOLVE_ORDER_TOLERANCE_M`].
fn check_solve_order(order: &[usize], rotated: &[(f64, f64)]) -> Result<()> {
    let n = rotated.len();
    if order.len() != n {
        return Err(FlorisError::WrongLength {
            field: "solve_order".into(),
            expected: n,
            got: order.len(),
        });
    }
    let mut seen = vec![false; n];
    for (i, &k) in order.iter().enumerate() {
        let bad = |reason| FlorisError::InvalidValue {
            field: format!("solve_order[{i}]"),
            value: k as f64,
            reason,
        };
        if k >= n {
            return Err(bad("not a turbine index (0 to the number of turbines - 1)"));
        }
        if seen[k] {
            return Err(bad("turbine repeated: the order must be a permutation"));
        }
        seen[k] = true;
        if i > 0 && rotated[k].0 < rotated[order[i - 1]].0 - SOLVE_ORDER_TOLERANCE_M {
            return Err(bad(
                "turbine upstream of the one before it (the order must be by ascending x' in the wind frame)",
            ));
        }
    }
    Ok(())
}

/// `numpy.mean` of `n` copies of `x`, bit for bit: numpy's pairwise summation (eight
/// accumulators up to 128 terms, halving above), then the division. FLORIS takes a turbine's
/// `x_i` as this mean of its rotor points' x', which can differ from x' by a rounding; the
/// transverse velocities' `dx >= 0` mask between turbines of equal x' depends on it.
pub(crate) fn numpy_mean_of_copies(x: f64, n: usize) -> f64 {
    fn pairwise(x: f64, n: usize) -> f64 {
        if n < 8 {
            let mut s = x;
            for _ in 1..n {
                s += x;
            }
            s
        } else if n <= 128 {
            let mut r = [x; 8];
            let mut i = 8;
            while i < n - n % 8 {
                for a in &mut r {
                    *a += x;
                }
                i += 8;
            }
            let mut s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
            for _ in n - n % 8..n {
                s += x;
            }
            s
        } else {
            let mut n2 = n / 2;
            n2 -= n2 % 8;
            pairwise(x, n2) + pairwise(x, n - n2)
        }
    }
    pairwise(x, n) / n as f64
}
