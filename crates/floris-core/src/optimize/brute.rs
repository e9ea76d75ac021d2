//! Exhaustive search over a regular yaw grid.
//!
//! Each *group* of turbines shares one yaw: every turbine alone by default, or the rows of a
//! regular farm ([`super::detect_rows`]) when `tie_rows` is set, as the paper optimises its
//! 3×3 farm. The combinations of the groups' grids are enumerated in parallel (rayon): the
//! index range is cut into chunks, and each chunk gets its own clone of the prepared evaluator,
//! so an evaluation allocates nothing. The best combination wins; on equal power the first in
//! lexicographic grid order (group 0 most significant) wins, so the result does not depend on
//! the number of threads.

use rayon::prelude::*;

use super::{Optimum, YawBounds, detect_rows, finish};
use crate::error::{FlorisError, Result, positive};
use crate::solver::FarmEvaluator;

/// Most combinations one search may enumerate (minutes for a 9-turbine farm).
pub const MAX_COMBINATIONS: u64 = 100_000_000;

/// Settings of [`brute_force`].
#[derive(Debug, Clone, PartialEq)]
pub struct BruteForce {
    /// Yaw bounds; a tied row takes the intersection of its turbines' bounds.
    pub bounds_deg: YawBounds,
    /// Grid step: the grid of a group is `lo, lo + step, …` up to `hi`.
    pub step_deg: f64,
    /// Tie the turbines of each row (same downstream coordinate) to one yaw.
    pub tie_rows: bool,
    /// Turbines whose downstream coordinates differ by at most this are one row.
    pub row_tolerance_m: f64,
    /// If set, a second search on this finer step over ±`step_deg` around the coarse optimum
    /// (clipped to the bounds).
    pub refine_step_deg: Option<f64>,
    /// Distance of the reported wake centres; `None` = 3 D of the largest rotor.
    pub wake_centre_distance_m: Option<f64>,
}

impl Default for BruteForce {
    /// The paper's search: −40…40° in 1° steps, every turbine free, rows found within 1 m.
    fn default() -> Self {
        Self {
            bounds_deg: YawBounds::default(),
            step_deg: 1.0,
            tie_rows: false,
            row_tolerance_m: 1.0,
            refine_step_deg: None,
            wake_centre_distance_m: None,
        }
    }
}

/// The grid `lo, lo + step, …, ≤ hi` (a tiny slack keeps `hi` when it is a whole step away).
fn grid(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let n = ((hi - lo) / step + 1e-9).floor() as usize + 1;
    (0..n).map(|i| lo + i as f64 * step).collect()
}

/// Searches the yaw grid of `settings` on `ev` (conditions set) for the highest farm power.
pub fn brute_force(ev: &mut FarmEvaluator, settings: &BruteForce) -> Result<Optimum> {
    let n = ev.farm().len();
    positive("step_deg", settings.step_deg)?;
    if let Some(s) = settings.refine_step_deg {
        positive("refine_step_deg", s)?;
    }
    crate::error::non_negative("row_tolerance_m", settings.row_tolerance_m)?;
    let bounds = settings.bounds_deg.per_turbine(n)?;
    let groups: Vec<Vec<usize>> = if settings.tie_rows {
        detect_rows(ev, settings.row_tolerance_m)
    } else {
        (0..n).map(|k| vec![k]).collect()
    };
    let mut group_bounds = Vec::with_capacity(groups.len());
    for g in &groups {
        let lo = g
            .iter()
            .map(|&k| bounds[k][0])
            .fold(f64::NEG_INFINITY, f64::max);
        let hi = g
            .iter()
            .map(|&k| bounds[k][1])
            .fold(f64::INFINITY, f64::min);
        if lo > hi {
            return Err(FlorisError::InvalidValue {
                field: format!("bounds_deg[{}].lo", g[0]),
                value: lo,
                reason: "the bounds of a tied row do not overlap",
            });
        }
        group_bounds.push([lo, hi]);
    }

    let grids: Vec<Vec<f64>> = group_bounds
        .iter()
        .map(|&[lo, hi]| grid(lo, hi, settings.step_deg))
        .collect();
    let (mut best_yaw, mut evaluations) =
        search(ev, &groups, &grids, "step_deg", settings.step_deg)?;

    if let Some(fine) = settings.refine_step_deg {
        let coarse = settings.step_deg;
        let fine_grids: Vec<Vec<f64>> = groups
            .iter()
            .zip(&group_bounds)
            .map(|(g, &[lo, hi])| {
                let centre = best_yaw[g[0]];
                grid((centre - coarse).max(lo), (centre + coarse).min(hi), fine)
            })
            .collect();
        let (yaw, evals) = search(ev, &groups, &fine_grids, "refine_step_deg", fine)?;
        best_yaw = yaw;
        evaluations += evals;
    }
    finish(ev, best_yaw, settings.wake_centre_distance_m, evaluations)
}

/// Enumerates every combination of `grids` (one per group) and returns the best yaw vector
/// and the number of evaluations.
fn search(
    ev: &FarmEvaluator,
    groups: &[Vec<usize>],
    grids: &[Vec<f64>],
    step_field: &str,
    step_deg: f64,
) -> Result<(Vec<f64>, u64)> {
    let n = ev.farm().len();
    let total = grids
        .iter()
        .try_fold(1u64, |acc, g| acc.checked_mul(g.len() as u64))
        .filter(|&t| t <= MAX_COMBINATIONS)
        .ok_or_else(|| FlorisError::InvalidValue {
            field: step_field.into(),
            value: step_deg,
            reason: "grid has more than 1e8 combinations: coarsen the step, narrow the bounds, tie rows or use serial-refine",
        })?;
    let set_yaw = |idx: u64, yaw: &mut [f64]| {
        // Group 0 is the most significant digit.
        let mut rest = idx;
        for (g, values) in groups.iter().zip(grids).rev() {
            let len = values.len() as u64;
            let value = values[(rest % len) as usize];
            rest /= len;
            for &k in g {
                yaw[k] = value;
            }
        }
    };

    let chunks = (rayon::current_num_threads() as u64 * 8).min(total).max(1);
    let chunk_len = total.div_ceil(chunks);
    let (_, best_idx) = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut ev = ev.clone();
            let mut yaw = vec![0.0; n];
            let mut best = (f64::NEG_INFINITY, u64::MAX);
            for idx in c * chunk_len..((c + 1) * chunk_len).min(total) {
                set_yaw(idx, &mut yaw);
                let p = ev.farm_power_w(&yaw)?;
                if p > best.0 {
                    best = (p, idx);
                }
            }
            Ok(best)
        })
        .try_reduce(
            || (f64::NEG_INFINITY, u64::MAX),
            |a, b| {
                Ok(if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
                    b
                } else {
                    a
                })
            },
        )?;
    let mut yaw = vec![0.0; n];
    set_yaw(best_idx, &mut yaw);
    Ok((yaw, total))
}
