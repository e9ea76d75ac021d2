//! `wakesteer lidar-fit`'s scan reader, then the fit with the CLI's default settings.
#![no_main]
use libfuzzer_sys::fuzz_target;
use wakesteer::cli::lidar_fit::{Args, LossArg, fit_scan, parse_scan};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(scan) = parse_scan(text) else {
        return;
    };
    // The first byte picks one or two Gaussians, so both fitters see every input.
    let args = Args {
        profile: "fuzz.csv".into(),
        gaussians: 1 + usize::from(data.first().is_some_and(|b| b % 2 == 0)),
        loss: LossArg::Linear,
        loss_scale_mps: 0.25,
        rotor_diameter_m: 178.3,
        wind_angle_deg: 0.0,
        expected_m: None,
        json: false,
    };
    let _ = fit_scan(&scan, &args);
});
