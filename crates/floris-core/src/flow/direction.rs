//! Heterogeneous wind direction (an extension FLORIS 4.7 does not have): the wind direction's
//! deviation from the condition's, given at points of the ground frame, one row per wind
//! condition, interpolated as the speed multipliers of [`super::HeterogeneousInflow`] are
//! (piecewise linear on the points' Delaunay triangulation, or the nearest point), 0 outside
//! the points' hull. The key is `heterogeneous_inflow_config.wind_direction_offsets`
//! (docs/case-format.md, "Heterogeneous wind direction"); the solver carries each wake along
//! the streamline from its rotor through this field (`solver::curved`).

use super::heterogeneous::{HeterogeneousInflow, InterpMethod};
use crate::error::{FlorisError, Result};

/// The largest deviation from the condition's direction accepted (deg): the wakes' centrelines
/// are traced as functions of the condition frame's x′, which needs them to head downstream.
pub const MAX_DIRECTION_OFFSET_DEG: f64 = 45.0;

/// A heterogeneous wind-direction map. See the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct HeterogeneousDirection {
    /// The offsets (deg, clockwise as wind directions are) as the interpolated values.
    map: HeterogeneousInflow,
    /// Whether each row is 0 at every point (the condition's own direction everywhere).
    zero_rows: Vec<bool>,
}

impl HeterogeneousDirection {
    /// Checks the inputs (naming `heterogeneous_inflow_config.x`, `.y`,
    /// `.wind_direction_offsets[r][k]`) and triangulates the points (ground frame, m).
    pub fn new(
        x_m: Vec<f64>,
        y_m: Vec<f64>,
        offsets_deg: Vec<Vec<f64>>,
        method: InterpMethod,
    ) -> Result<Self> {
        for (r, row) in offsets_deg.iter().enumerate() {
            for (k, &o) in row.iter().enumerate() {
                if o.abs() > MAX_DIRECTION_OFFSET_DEG {
                    return Err(FlorisError::InvalidValue {
                        field: format!(
                            "flow_field.heterogeneous_inflow_config.wind_direction_offsets[{r}][{k}]"
                        ),
                        value: o,
                        reason: "more than 45 deg from the condition's wind direction",
                    });
                }
            }
        }
        let zero_rows = offsets_deg
            .iter()
            .map(|row| row.iter().all(|&o| o == 0.0))
            .collect();
        let map = HeterogeneousInflow::with_values(
            "wind_direction_offsets",
            x_m,
            y_m,
            None,
            offsets_deg,
            method,
        )?;
        Ok(Self { map, zero_rows })
    }

    /// Number of offset rows (wind conditions).
    pub fn rows(&self) -> usize {
        self.map.rows()
    }

    /// Whether row `row` is the condition's direction everywhere (the solve is then today's).
    pub fn is_uniform_zero(&self, row: usize) -> bool {
        self.zero_rows[row]
    }

    /// Row `row`'s deviation from the condition's wind direction (deg, clockwise) at
    /// ground-frame point `(x, y)`.
    pub fn offset_deg(&self, row: usize, x_m: f64, y_m: f64) -> f64 {
        self.map.value_at(row, x_m, y_m, 0.0).unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_field_is_reproduced_and_zero_outside() {
        let f = HeterogeneousDirection::new(
            vec![-1000.0, 3000.0, -1000.0, 3000.0],
            vec![-1000.0, -1000.0, 2000.0, 2000.0],
            vec![vec![-5.0, 15.0, -5.0, 15.0]],
            InterpMethod::Linear,
        )
        .unwrap();
        // 5 deg per 1000 m in x.
        assert!((f.offset_deg(0, 1000.0, 500.0) - 5.0).abs() < 1e-12);
        assert!((f.offset_deg(0, 2200.0, 1900.0) - 11.0).abs() < 1e-12);
        assert_eq!(f.offset_deg(0, 5000.0, 0.0), 0.0);
        assert!(!f.is_uniform_zero(0));
    }

    #[test]
    fn offsets_past_45_deg_name_the_entry() {
        let e = HeterogeneousDirection::new(
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
            vec![vec![0.0, 0.0, 0.0], vec![0.0, 50.0, 0.0]],
            InterpMethod::Linear,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("wind_direction_offsets[1][1]"), "{e}");
    }
}
