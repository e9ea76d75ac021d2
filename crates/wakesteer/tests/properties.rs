//! Properties of the study's bookkeeping: window means, energy windows (angle wrapping is
//! farm-controller's, tested there).

use proptest::prelude::*;
use wakesteer::closed_loop::Record;
use wakesteer::config::StudyConfig;
use wakesteer::study::{energy, mean_over};

fn study(spin_up_s: f64, disturbance_s: f64, end_s: f64) -> StudyConfig {
    let text = format!(
        "[farm]\ngrid = {{ rows = 1, columns = 2, spacing_x_d = 5.0, spacing_y_d = 5.0 }}\n\
         [disturbance]\nstart_time_s = {disturbance_s}\n\
         [simulation]\nspin_up_s = {spin_up_s}\nend_time_s = {end_s}\n"
    );
    StudyConfig::from_toml_str(&text, std::path::Path::new(".")).expect("study")
}

proptest! {
    #[test]
    fn window_mean_lies_between_the_window_extremes(
        values in prop::collection::vec(-100.0f64..100.0, 2..200),
        lo in 0.0f64..100.0,
        width in 1.0f64..100.0,
    ) {
        let t: Vec<f64> = (0..values.len()).map(|i| i as f64).collect();
        let inside: Vec<f64> = t.iter().zip(&values)
            .filter(|(t, _)| **t >= lo && **t <= lo + width).map(|(_, v)| *v).collect();
        match mean_over(&t, &values, (lo, lo + width)) {
            Some(m) => {
                let min = inside.iter().copied().fold(f64::INFINITY, f64::min);
                let max = inside.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                prop_assert!(m >= min - 1e-9 && m <= max + 1e-9);
            }
            None => prop_assert!(inside.is_empty()),
        }
    }

    #[test]
    fn energy_windows_add_up_and_scale_with_power(
        power_mw in prop::collection::vec(0.0f64..30.0, 50..300),
        spin_up in 0.0f64..20.0,
        scale in 0.1f64..10.0,
    ) {
        let n = power_mw.len() as f64;
        let s = study(spin_up, spin_up + 0.5 * (n - spin_up).max(1.0), n + 1.0);
        let rec = |k: f64| Record {
            time_s: (1..=power_mw.len()).map(|i| i as f64).collect(),
            farm_power_w: power_mw.iter().map(|p| k * p * 1e6).collect(),
            ..Record::default()
        };
        let e = energy(&rec(1.0), &s);
        prop_assert!((e.before_mwh + e.after_mwh - e.total_mwh).abs() <= 1e-12 * e.total_mwh.max(1.0));
        let counted: f64 = power_mw.iter().enumerate()
            .filter(|(i, _)| (*i + 1) as f64 > spin_up).map(|(_, p)| p).sum::<f64>() / 3600.0;
        prop_assert!((e.total_mwh - counted).abs() <= 1e-9 * counted.max(1.0));
        let e2 = energy(&rec(scale), &s);
        prop_assert!((e2.total_mwh - scale * e.total_mwh).abs() <= 1e-9 * e2.total_mwh.max(1.0));
    }
}
