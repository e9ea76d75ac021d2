//! Helpers shared by the fuzz targets.

use std::path::{Path, PathBuf};

/// A scratch directory for this fuzzing process (readers that take a path get the input
/// through a file in it).
pub fn scratch_dir() -> &'static Path {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("wakesteer-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("creating the fuzz scratch directory");
        dir
    })
}

/// Writes `data` to `name` in the scratch directory and returns its path.
pub fn scratch_file(name: &str, data: &[u8]) -> PathBuf {
    let path = scratch_dir().join(name);
    std::fs::write(&path, data).expect("writing the fuzz input");
    path
}

/// Evaluates a parsed case as `wakesteer eval` does (first conditions only, small farms only, so
/// one input stays well under the per-input timeout); errors are fine, panics are not.
pub fn evaluate_case(case: &floris_core::input::Case) {
    use floris_core::{FarmEvaluator, FarmResult};
    if case.farm.len() > 30 {
        return;
    }
    let Ok(mut ev) = FarmEvaluator::new(&case.farm, &case.model) else {
        return;
    };
    let mut result = FarmResult::default();
    for c in case.conditions.iter().take(3) {
        if ev.set_conditions(c).is_ok() {
            let _ = ev.evaluate(&case.yaw_deg, &mut result);
        }
    }
}
