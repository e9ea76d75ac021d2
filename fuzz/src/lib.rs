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

/// The yaw bound of [`rosco_link()`]'s actuator (deg).
pub const ROSCO_YAW_BOUND_DEG: f64 = 25.0;

/// A 3-turbine link in feedforward + feedback (fixed feedforward, so it builds in microseconds),
/// as rosco-link's own tests make it.
pub fn rosco_link() -> rosco_link::Link {
    let config = farm_controller::ControllerConfig::from_toml_str(&format!(
        r#"
        ts_s = 1.0
        mode = "feedforward_feedback"
        turbine_names = ["T1", "T2", "T3"]
        [feedforward]
        source = "fixed"
        yaw_deg = [20.0, -10.0, 0.0]
        wake_centre_m = [-30.0, 15.0, 0.0]
        [feedback]
        kp_deg_per_m = 0.1
        ki_deg_per_m_s = 0.01
        dropout_timeout_s = 5.0
        [actuator]
        yaw_min_deg = -{ROSCO_YAW_BOUND_DEG}
        yaw_max_deg = {ROSCO_YAW_BOUND_DEG}
        rate_deg_s = 0.3
        "#
    ))
    .expect("the fuzz controller's config");
    let link = rosco_link::LinkConfig {
        convention: rosco_link::HeadingConvention::Compass,
        turbulence_intensity: 0.06,
    };
    rosco_link::Link::new(config, None, link).expect("the fuzz link")
}

/// What ROSCO's `zmq_client.c` reads from a reply: at most its 357-byte buffer, cut at the
/// first NUL (which must be there: the buffer is not terminated), 8 comma-separated finite
/// values. Panics (the fuzzer's finding) otherwise.
pub fn assert_rosco_reads(reply: &[u8]) -> [f64; 8] {
    assert!(
        reply.len() <= rosco_link::CLIENT_BUFFER_BYTES,
        "{} bytes",
        reply.len()
    );
    let nul = reply
        .iter()
        .position(|&b| b == 0)
        .expect("reply without a NUL");
    let text = std::str::from_utf8(&reply[..nul]).expect("reply is not text");
    let values: Vec<f64> = text.split(',').map(|v| v.parse().expect(v)).collect();
    let values: [f64; 8] = values.try_into().expect("8 values");
    assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
    values
}
