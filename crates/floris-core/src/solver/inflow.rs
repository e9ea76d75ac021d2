//! Flow-field settings beyond the power-law profile: heterogeneous inflow (speed multipliers
//! interpolated at each rotor point, in the ground frame as FLORIS's
//! `x_sorted_inertial_frame`) and wind veer (passed to the deflection model).

use std::sync::Arc;

use super::FarmEvaluator;
use crate::error::{FlorisError, Result};
use crate::flow::HeterogeneousInflow;

impl FarmEvaluator {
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
        self.inflow = inflow;
        self.conditions = None;
        Ok(())
    }

    /// The speed multiplier at a wind-frame point (1 without a map).
    #[inline]
    pub(super) fn speed_up_wind_frame(&self, x_m: f64, y_m: f64, z_m: f64) -> f64 {
        match &self.inflow {
            None => 1.0,
            Some((map, row)) => {
                let (xg, yg) = self.to_ground_frame(x_m, y_m);
                map.speed_up(*row, xg, yg, z_m)
            }
        }
    }

    /// Scales the free stream and its shear at every rotor point by the map's multipliers
    /// (FLORIS's `u_initial · speed_ups`, `dudz_initial · speed_ups`).
    pub(super) fn apply_heterogeneous_inflow(&mut self) {
        if self.inflow.is_none() {
            return;
        }
        let np = self.n_points;
        for i in 0..self.farm.len() {
            for p in i * np..(i + 1) * np {
                let s = self.speed_up_wind_frame(self.x_m[i], self.point_y_m[p], self.point_z_m[p]);
                self.u_initial_mps[p] *= s;
                if !self.dudz_per_s.is_empty() {
                    self.dudz_per_s[p] *= s;
                }
            }
        }
    }
}
