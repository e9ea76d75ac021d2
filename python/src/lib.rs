//! `wakesteer._wakesteer`: the Rust half of the `wakesteer` Python package (PyO3, abi3).
//!
//! The pure-Python package (`python/wakesteer/`) gives the FLORIS-compatible API on top of
//! these types; every computation is floris-core's (or the other project crates'), called
//! through their public API with the GIL released.

mod control;
mod core;
mod errors;
mod optimize;
mod pool;
mod study;
mod view;

use pyo3::prelude::*;

/// Reads a YAML document and returns it as JSON text (the FLORIS input as a Python dict,
/// without a YAML package). FLORIS's `!include <file>` tag (used by its example inputs for
/// turbine files) is replaced by the file's content, read relative to `dir`.
#[pyfunction]
fn yaml_to_json(py: Python<'_>, text: &str, dir: &str) -> PyResult<String> {
    let value = read_yaml(text, std::path::Path::new(dir))
        .map_err(|e| errors::py_error(py, errors::Kind::Input, e))?;
    serde_json::to_string(&value).map_err(|e| {
        errors::py_error(
            py,
            errors::Kind::Input,
            format!("cannot convert the YAML input: {e}"),
        )
    })
}

fn read_yaml(text: &str, dir: &std::path::Path) -> Result<serde_json::Value, String> {
    let mut value: serde_norway::Value =
        serde_norway::from_str(text).map_err(|e| format!("cannot parse the YAML input: {e}"))?;
    resolve_includes(&mut value, dir)?;
    serde_json::to_value(&value).map_err(|e| format!("cannot convert the YAML input: {e}"))
}

fn resolve_includes(value: &mut serde_norway::Value, dir: &std::path::Path) -> Result<(), String> {
    use serde_norway::Value;
    match value {
        Value::Tagged(tagged) => {
            let tag = tagged.tag.to_string();
            let (Some("include"), Value::String(file)) = (tag.strip_prefix('!'), &tagged.value)
            else {
                return Err(format!(
                    "unsupported YAML tag `{tag}` (only FLORIS's `!include <file>`)"
                ));
            };
            let path = dir.join(file);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read `{}` (!include): {e}", path.display()))?;
            let mut inner: Value = serde_norway::from_str(&text)
                .map_err(|e| format!("cannot parse `{}`: {e}", path.display()))?;
            resolve_includes(&mut inner, path.parent().unwrap_or(dir))?;
            *value = inner;
        }
        Value::Sequence(items) => {
            for v in items {
                resolve_includes(v, dir)?;
            }
        }
        Value::Mapping(map) => {
            for (_, v) in map.iter_mut() {
                resolve_includes(v, dir)?;
            }
        }
        _ => {}
    }
    Ok(())
}

/// The FLORIS v4 YAML text of floris-core's built-in turbine `name`, or `None` (for
/// `FlorisModel.set_operation_model`, which edits the turbine definition as FLORIS does).
#[pyfunction]
fn builtin_turbine_yaml(name: &str) -> Option<&'static str> {
    floris_core::library::BUILT_IN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

/// floris-core's built-in turbine library as files: `(file name, text)` of each turbine
/// (`<turbine_type>.yaml`) and of the data files they name (FLORIS's
/// `core.farm.internal_turbine_library` folder holds the same kind of files).
#[pyfunction]
fn builtin_library_files() -> Vec<(String, &'static str)> {
    let turbines = floris_core::library::BUILT_IN
        .iter()
        .map(|(name, text)| (format!("{name}.yaml"), *text));
    let data = floris_core::turbine::multidim::BUILT_IN_DATA_FILES
        .iter()
        .map(|(name, text)| ((*name).to_string(), *text));
    turbines.chain(data).collect()
}

/// Panics in Rust, to test that a panic surfaces as `wakesteer.InternalError`.
#[pyfunction]
fn _panic_for_test(py: Python<'_>, message: String) -> PyResult<()> {
    errors::detached(py, move || -> Result<(), errors::RustError> {
        panic!("{message}")
    })
}

#[pymodule]
fn _wakesteer(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<core::Core>()?;
    m.add_function(wrap_pyfunction!(yaml_to_json, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_turbine_yaml, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_library_files, m)?)?;
    m.add_function(wrap_pyfunction!(optimize::optimize_yaw, m)?)?;
    m.add_function(wrap_pyfunction!(optimize::yaw_table, m)?)?;
    m.add_function(wrap_pyfunction!(study::run_study, m)?)?;
    m.add_function(wrap_pyfunction!(core::_time_run, m)?)?;
    m.add_function(wrap_pyfunction!(control::fit_wake, m)?)?;
    m.add_function(wrap_pyfunction!(control::tune, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(pool::set_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(pool::get_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(pool::_after_fork_in_child, m)?)?;
    m.add_function(wrap_pyfunction!(view::solve_count, m)?)?;
    m.add_function(wrap_pyfunction!(view::wind_frame, m)?)?;
    m.add_function(wrap_pyfunction!(view::rotor_offsets, m)?)?;
    m.add_function(wrap_pyfunction!(view::tilt_deg, m)?)?;
    m.add_function(wrap_pyfunction!(view::default_wake_parameters, m)?)?;
    Ok(())
}
