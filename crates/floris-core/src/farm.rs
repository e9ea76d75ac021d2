//! A farm: a layout and the turbine at each position.

use crate::error::{FlorisError, Result, finite};
use crate::turbine::Turbine;

/// Turbine positions (ground frame) with a turbine type for each.
#[derive(Debug, Clone, PartialEq)]
pub struct Farm {
    layout_x_m: Vec<f64>,
    layout_y_m: Vec<f64>,
    turbine_types: Vec<Turbine>,
    type_index: Vec<usize>,
}

/// Most turbines a generated grid layout may have (the largest farms built are a few hundred;
/// FLORIS solves are quadratic in the count).
pub const MAX_TURBINES: usize = 100_000;

impl Farm {
    /// A farm of one turbine type. Checks finiteness, lengths and that no two turbines are
    /// closer than a rotor diameter.
    pub fn new(layout_x_m: Vec<f64>, layout_y_m: Vec<f64>, turbine: Turbine) -> Result<Self> {
        let n = layout_x_m.len();
        Self::with_types(layout_x_m, layout_y_m, vec![turbine], vec![0; n])
    }

    /// A regular `rows × columns` farm of one turbine type, rows `spacing_x_d` rotor diameters
    /// apart along +x (row 0 is the front row for wind from 270°) and columns `spacing_y_d`
    /// apart along +y. Turbine k = row · columns + column. Errors name `farm.grid.*`.
    pub fn grid(
        rows: usize,
        columns: usize,
        spacing_x_d: f64,
        spacing_y_d: f64,
        turbine: Turbine,
    ) -> Result<Self> {
        crate::error::positive("farm.grid.spacing_x_d", spacing_x_d)?;
        crate::error::positive("farm.grid.spacing_y_d", spacing_y_d)?;
        if rows == 0 || columns == 0 {
            return Err(FlorisError::InvalidValue {
                field: "farm.grid.rows/columns".into(),
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        let n = crate::count::product(
            "farm.grid.rows*columns",
            rows,
            columns,
            "turbines",
            MAX_TURBINES,
        )?;
        let d = turbine.rotor_diameter_m;
        let (mut x, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for r in 0..rows {
            for c in 0..columns {
                x.push(r as f64 * spacing_x_d * d);
                y.push(c as f64 * spacing_y_d * d);
            }
        }
        Self::new(x, y, turbine)
    }

    /// A farm with several turbine types: turbine k is `turbine_types[type_index[k]]`.
    pub fn with_types(
        layout_x_m: Vec<f64>,
        layout_y_m: Vec<f64>,
        turbine_types: Vec<Turbine>,
        type_index: Vec<usize>,
    ) -> Result<Self> {
        let n = layout_x_m.len();
        if n == 0 {
            return Err(FlorisError::WrongLength {
                field: "layout_x".into(),
                expected: 1,
                got: 0,
            });
        }
        for (field, len) in [
            ("layout_y", layout_y_m.len()),
            ("turbine_type", type_index.len()),
        ] {
            if len != n {
                return Err(FlorisError::WrongLength {
                    field: field.into(),
                    expected: n,
                    got: len,
                });
            }
        }
        for (k, (&x, &y)) in layout_x_m.iter().zip(&layout_y_m).enumerate() {
            finite(&format!("layout_x[{k}]"), x)?;
            finite(&format!("layout_y[{k}]"), y)?;
        }
        for t in &turbine_types {
            t.validate()?;
        }
        for (k, &t) in type_index.iter().enumerate() {
            if t >= turbine_types.len() {
                return Err(FlorisError::InvalidValue {
                    field: format!("turbine_type[{k}]"),
                    value: t as f64,
                    reason: "index past the list of turbine types",
                });
            }
        }
        let farm = Self {
            layout_x_m,
            layout_y_m,
            turbine_types,
            type_index,
        };
        farm.check_spacing()?;
        Ok(farm)
    }

    fn check_spacing(&self) -> Result<()> {
        let n = self.len();
        for i in 0..n {
            for j in i + 1..n {
                let d = self
                    .turbine(i)
                    .rotor_diameter_m
                    .max(self.turbine(j).rotor_diameter_m);
                let dist = (self.layout_x_m[i] - self.layout_x_m[j])
                    .hypot(self.layout_y_m[i] - self.layout_y_m[j]);
                if dist < d {
                    return Err(FlorisError::TurbinesTooClose {
                        first: i,
                        second: j,
                        distance_m: dist,
                        diameter_m: d,
                    });
                }
            }
        }
        Ok(())
    }

    /// Number of turbines.
    pub fn len(&self) -> usize {
        self.layout_x_m.len()
    }

    /// Always false: a farm has at least one turbine.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Ground-frame x (east) of each turbine.
    pub fn layout_x_m(&self) -> &[f64] {
        &self.layout_x_m
    }

    /// Ground-frame y (north) of each turbine.
    pub fn layout_y_m(&self) -> &[f64] {
        &self.layout_y_m
    }

    /// The turbine at position `k` (input order).
    pub fn turbine(&self, k: usize) -> &Turbine {
        &self.turbine_types[self.type_index[k]]
    }

    /// The distinct turbine types.
    pub fn turbine_types(&self) -> &[Turbine] {
        &self.turbine_types
    }

    /// The mean hub height, FLORIS's reference height when none is given.
    pub fn mean_hub_height_m(&self) -> f64 {
        (0..self.len())
            .map(|k| self.turbine(k).hub_height_m)
            .sum::<f64>()
            / self.len() as f64
    }

    /// Returns the farm translated by (dx, dy): used by tests of invariance.
    pub fn translated(&self, dx_m: f64, dy_m: f64) -> Result<Self> {
        Self::with_types(
            self.layout_x_m.iter().map(|x| x + dx_m).collect(),
            self.layout_y_m.iter().map(|y| y + dy_m).collect(),
            self.turbine_types.clone(),
            self.type_index.clone(),
        )
    }
}
