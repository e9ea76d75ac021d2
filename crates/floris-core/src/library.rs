//! The built-in turbine library, addressable by FLORIS `turbine_type` name.
//!
//! Copies of FLORIS 4.7's turbine files (nrel_5MW, iea_10MW, iea_15MW, iea_22MW; BSD-3, licence
//! in `turbine_library/LICENSE-FLORIS.txt`) and the DTU 10 MW reference turbine of the paper
//! (`dtu_10MW`), embedded in the binary.

use crate::error::{FlorisError, Result};
use crate::turbine::Turbine;

/// `(turbine_type, FLORIS v4 YAML text)` of every built-in turbine.
pub const BUILT_IN: &[(&str, &str)] = &[
    ("nrel_5MW", include_str!("../turbine_library/nrel_5MW.yaml")),
    ("iea_10MW", include_str!("../turbine_library/iea_10MW.yaml")),
    ("iea_15MW", include_str!("../turbine_library/iea_15MW.yaml")),
    ("iea_22MW", include_str!("../turbine_library/iea_22MW.yaml")),
    ("dtu_10MW", include_str!("../turbine_library/dtu_10MW.yaml")),
];

/// The built-in turbine `name` (a FLORIS `turbine_type`), or [`FlorisError::UnknownTurbine`].
pub fn turbine(name: &str) -> Result<Turbine> {
    let (_, text) =
        BUILT_IN
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| FlorisError::UnknownTurbine {
                name: name.to_string(),
                known: names().join(", "),
            })?;
    Turbine::from_floris_yaml(text)
}

/// Names of the built-in turbines.
pub fn names() -> Vec<&'static str> {
    BUILT_IN.iter().map(|(n, _)| *n).collect()
}
