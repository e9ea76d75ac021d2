//! The lidar scan file's reader (`lidar_fit::ScanFile`, what `wakesteer lidar-fit` reads), then
//! the fit with the CLI's default settings.
#![no_main]
use libfuzzer_sys::fuzz_target;
use lidar_fit::{FitConfig, Fitter, ScanFile};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(scan) = ScanFile::parse_csv(text) else {
        return;
    };
    // The first byte picks one or two Gaussians, so both fitters see every input.
    let config = FitConfig {
        gaussians: 1 + usize::from(data.first().is_some_and(|b| b % 2 == 0)),
        ..FitConfig::for_rotor(178.3)
    };
    let Ok(mut fitter) = Fitter::new(config) else {
        return;
    };
    let _ = match &scan {
        ScanFile::Profile { y_m, u_mps } => fitter.fit_profile(y_m, u_mps),
        ScanFile::Los { points_m, vlos_mps } => fitter.fit_los(points_m, vlos_mps, 0.0),
    };
});
