//! Rows of a regular farm: turbines at the same downstream coordinate x' in the wind frame.

use crate::solver::FarmEvaluator;

/// Groups the turbines of `ev`'s farm into rows for its current conditions: turbines whose
/// wind-frame x' lies within `tolerance_m` of the row's most upstream member. Rows are
/// ordered upstream → downstream; each row lists input indices in increasing order.
///
/// Before any `set_conditions` the evaluator's frame is the ground frame (wind from 270°).
pub fn detect_rows(ev: &FarmEvaluator, tolerance_m: f64) -> Vec<Vec<usize>> {
    let farm = ev.farm();
    let mut by_x: Vec<(f64, usize)> = (0..farm.len())
        .map(|k| {
            (
                ev.to_wind_frame(farm.layout_x_m()[k], farm.layout_y_m()[k])
                    .0,
                k,
            )
        })
        .collect();
    by_x.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut row_start_x = f64::NEG_INFINITY;
    for (x, k) in by_x {
        match rows.last_mut() {
            Some(row) if x - row_start_x <= tolerance_m => row.push(k),
            _ => {
                rows.push(vec![k]);
                row_start_x = x;
            }
        }
    }
    for row in &mut rows {
        row.sort_unstable();
    }
    rows
}
