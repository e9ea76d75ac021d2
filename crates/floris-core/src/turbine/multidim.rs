//! Multi-dimensional power/thrust tables (`multi_dimensional_cp_ct: true`,
//! `power_thrust_data_file`): a CSV whose leading columns are condition keys (e.g. `Tp`, `Hs`)
//! and whose last three are `ws`, `power` (kW) and `thrust_coefficient`. The flow field's
//! `multidim_conditions` select one table as FLORIS 4.7 does (`_select_multidim_condition`):
//! per key, the nearest value among the file's condition rows; that combination must exist.

use std::collections::BTreeMap;

use crate::error::{FlorisError, Result};

/// `(file name, text)` of the data files of the built-in library's multi-dimensional turbines
/// (`power_thrust_data_file`; [`crate::library`]), the fallback of a turbine file's data
/// directory.
pub const BUILT_IN_DATA_FILES: &[(&str, &str)] = &[
    (
        "iea_15MW_multi_dim_Tp_Hs.csv",
        include_str!("../../turbine_library/iea_15MW_multi_dim_Tp_Hs.csv"),
    ),
    (
        "iea_15MW_multi_dim_TI_u.csv",
        include_str!("../../turbine_library/iea_15MW_multi_dim_TI_u.csv"),
    ),
];

/// The built-in data file `name`, if there is one.
pub fn built_in_data_file(name: &str) -> Option<&'static str> {
    BUILT_IN_DATA_FILES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
}

/// One table of a multi-dimensional file: speeds, power (kW), thrust coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// `ws` column.
    pub wind_speed_mps: Vec<f64>,
    /// `power` column (kW, as in FLORIS files).
    pub power_kw: Vec<f64>,
    /// `thrust_coefficient` column.
    pub thrust_coefficient: Vec<f64>,
}

fn parse_err(file: &str, message: String) -> FlorisError {
    FlorisError::Parse {
        what: format!("power_thrust_data_file `{file}`"),
        message,
    }
}

/// Parses the CSV text of `file` and returns the table `conditions` select.
pub fn select(file: &str, text: &str, conditions: Option<&BTreeMap<String, f64>>) -> Result<Table> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| parse_err(file, "empty file".into()))?
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let n = header.len();
    let want = ["ws", "power", "thrust_coefficient"];
    if n < 3 || header[n - 3..] != want {
        return Err(parse_err(
            file,
            format!(
                "the last three columns must be `ws,power,thrust_coefficient` (header: {})",
                header.join(",")
            ),
        ));
    }
    let keys = &header[..n - 3];
    // (condition values) -> rows in file order.
    let mut groups: BTreeMap<Vec<OrdF64>, Table> = BTreeMap::new();
    for (r, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != n {
            return Err(parse_err(
                file,
                format!("row {} has {} columns, the header {n}", r + 1, cells.len()),
            ));
        }
        let mut vals = Vec::with_capacity(n);
        for (c, cell) in cells.iter().enumerate() {
            let v: f64 = cell.parse().map_err(|_| {
                parse_err(
                    file,
                    format!(
                        "row {} column `{}`: `{cell}` is not a number",
                        r + 1,
                        header[c]
                    ),
                )
            })?;
            if !v.is_finite() {
                return Err(FlorisError::InvalidValue {
                    field: format!("{file} row {} column `{}`", r + 1, header[c]),
                    value: v,
                    reason: "must be finite",
                });
            }
            vals.push(v);
        }
        let key: Vec<OrdF64> = vals[..n - 3].iter().map(|&v| OrdF64(v)).collect();
        let t = groups.entry(key).or_insert_with(|| Table {
            wind_speed_mps: Vec::new(),
            power_kw: Vec::new(),
            thrust_coefficient: Vec::new(),
        });
        t.wind_speed_mps.push(vals[n - 3]);
        t.power_kw.push(vals[n - 2]);
        t.thrust_coefficient.push(vals[n - 1]);
    }
    if groups.is_empty() {
        return Err(parse_err(file, "no data rows".into()));
    }
    let Some(conditions) = conditions else {
        return Err(FlorisError::Parse {
            what: "flow_field.multidim_conditions".into(),
            message: format!(
                "a multi-dimensional turbine needs `flow_field.multidim_conditions` with keys {}",
                keys.join(", ")
            ),
        });
    };
    let given: Vec<&String> = conditions.keys().collect();
    let mut expected: Vec<&String> = keys.iter().collect();
    expected.sort();
    if given != expected {
        return Err(FlorisError::Parse {
            what: "flow_field.multidim_conditions".into(),
            message: format!(
                "keys {} do not match the table's condition keys {} (`{file}`)",
                given
                    .iter()
                    .map(|s| s.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                keys.join(", ")
            ),
        });
    }
    // Per key, the nearest value; the first of equal distances in the file's sorted
    // condition rows (numpy's `argmin` over `np.unique(..., axis=0)`).
    let mut chosen = Vec::with_capacity(keys.len());
    for (i, key) in keys.iter().enumerate() {
        let c = conditions[key];
        crate::error::finite(&format!("flow_field.multidim_conditions.{key}"), c)?;
        let mut best = (f64::INFINITY, f64::NAN);
        for k in groups.keys() {
            let d = (k[i].0 - c).abs();
            if d < best.0 {
                best = (d, k[i].0);
            }
        }
        chosen.push(OrdF64(best.1));
    }
    groups.remove(&chosen).ok_or_else(|| FlorisError::Parse {
        what: "flow_field.multidim_conditions".into(),
        message: format!(
            "the nearest values per key ({}) are not a condition of `{file}`",
            keys.iter()
                .zip(&chosen)
                .map(|(k, v)| format!("{k} = {}", v.0))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    })
}

/// A finite f64 ordered totally, as a map key.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OrdF64(f64);
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str = "Tp,Hs,ws,power,thrust_coefficient\n\
        2,1,3,10,0.8\n2,1,4,20,0.7\n4,1,3,11,0.81\n4,1,4,21,0.71\n";

    fn conds(tp: f64, hs: f64) -> BTreeMap<String, f64> {
        [("Tp".to_string(), tp), ("Hs".to_string(), hs)].into()
    }

    #[test]
    fn nearest_condition_is_selected() {
        let t = select("f.csv", CSV, Some(&conds(3.5, 1.4))).unwrap();
        assert_eq!(t.power_kw, vec![11.0, 21.0]);
        // Equidistant: the smaller value (first in sorted order), as numpy's argmin.
        let t = select("f.csv", CSV, Some(&conds(3.0, 1.0))).unwrap();
        assert_eq!(t.power_kw, vec![10.0, 20.0]);
    }

    #[test]
    fn bad_files_are_errors_naming_the_problem() {
        let e = select("f.csv", "Tp,ws,power\n1,2,3\n", Some(&conds(1.0, 1.0))).unwrap_err();
        assert!(e.to_string().contains("ws,power,thrust_coefficient"), "{e}");
        let e = select(
            "f.csv",
            "Tp,Hs,ws,power,thrust_coefficient\n2,1,x,1,1\n",
            None,
        )
        .unwrap_err();
        assert!(e.to_string().contains("`x` is not a number"), "{e}");
        let e = select(
            "f.csv",
            "Tp,Hs,ws,power,thrust_coefficient\n2,1,nan,1,1\n",
            None,
        )
        .unwrap_err();
        assert!(matches!(e, FlorisError::InvalidValue { .. }), "{e}");
        let e = select("f.csv", CSV, Some(&[("Tp".to_string(), 2.0)].into())).unwrap_err();
        assert!(e.to_string().contains("do not match"), "{e}");
        let e = select("f.csv", CSV, None).unwrap_err();
        assert!(e.to_string().contains("multidim_conditions"), "{e}");
    }
}
