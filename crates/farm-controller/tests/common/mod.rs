//! Helpers shared by the integration tests and examples.

#[allow(
    dead_code,
    reason = "used by the branch-hold tests, not every test that shares `common`"
)]
pub mod dither;
pub mod optimizer;
pub mod synthetic;
