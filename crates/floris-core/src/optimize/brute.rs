//! Exhaustive search over a regular yaw grid.
//!
//! Each *group* of turbines shares one yaw: every turbine alone by default, or the rows of a
//! regular farm ([`super::detect_rows`]) when `tie_rows` is set, as the paper optimises its
//! 3×3 farm. Groups are ordered upstream → downstream by their most upstream turbine, and the
//! combinations of their grids are enumerated in lexicographic order with the first group most
//! significant, so consecutive combinations differ in the downstream groups: each solve
//! re-solves only the turbines the changed yaws reach
//! ([`FarmEvaluator::farm_power_w_reusing_wakes`]; or restarts from the saved state before the
//! first changed turbine where the model does not allow that), every combination still solved
//! exactly.
//! The enumeration runs in parallel (rayon): the index range is cut into contiguous chunks,
//! and each chunk gets its own clone of the prepared evaluator, so an evaluation allocates
//! nothing. The best combination wins; on equal power the first in that lexicographic order
//! wins, so the result does not depend on the number of threads.

use rayon::prelude::*;

use super::{Optimum, YawBounds, detect_rows, finish};
use crate::error::{FlorisError, Result, positive};
use crate::solver::FarmEvaluator;
use crate::turbine::Controls;
use crate::wake::velocity::SolverKind;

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
    /// Optimise groups that wake no other turbine (the last row) from their operating points
    /// instead of enumerating them with the others: exact, and a grid length fewer solves.
    /// `false` enumerates every combination with a full solve.
    pub separate_terminal_groups: bool,
}

impl Default for BruteForce {
    /// The paper's search: −40…40° in 1° steps, every turbine free, rows found within 1 m,
    /// terminal groups separated.
    fn default() -> Self {
        Self {
            bounds_deg: YawBounds::default(),
            step_deg: 1.0,
            tie_rows: false,
            row_tolerance_m: 1.0,
            refine_step_deg: None,
            wake_centre_distance_m: None,
            separate_terminal_groups: true,
        }
    }
}

/// Most yaw values on one group's grid (a 1e-3° step over ±90° is 180 001).
pub const MAX_GRID_POINTS: usize = 1_000_000;

/// The grid `lo, lo + step, …, ≤ hi` (a tiny slack keeps `hi` when it is a whole step away),
/// its size checked first; `key` names the step in errors.
fn grid(key: &str, lo: f64, hi: f64, step: f64) -> Result<Vec<f64>> {
    let n = crate::count::grid_points(key, lo, hi, step, MAX_GRID_POINTS)?;
    Ok((0..n).map(|i| lo + i as f64 * step).collect())
}

/// The groups of `settings` on `ev` (conditions set), upstream → downstream, and each group's
/// bounds and coarse grid.
struct Plan {
    groups: Vec<Vec<usize>>,
    group_bounds: Vec<[f64; 2]>,
    grids: Vec<Vec<f64>>,
}

impl Plan {
    fn new(ev: &FarmEvaluator, settings: &BruteForce) -> Result<Self> {
        let n = ev.farm().len();
        positive("step_deg", settings.step_deg)?;
        if let Some(s) = settings.refine_step_deg {
            positive("refine_step_deg", s)?;
        }
        crate::error::non_negative("row_tolerance_m", settings.row_tolerance_m)?;
        let bounds = settings.bounds_deg.per_turbine(n)?;
        let mut groups: Vec<Vec<usize>> = if settings.tie_rows {
            detect_rows(ev, settings.row_tolerance_m)
        } else {
            (0..n).map(|k| vec![k]).collect()
        };
        // Upstream groups most significant: the fastest-changing yaws are then downstream, and
        // a solve re-solves only the turbines from the first changed one on.
        groups.sort_by_key(|g| g.iter().map(|&k| ev.sorted_position(k)).min());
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
            .map(|&[lo, hi]| grid("step_deg", lo, hi, settings.step_deg))
            .collect::<Result<_>>()?;
        Ok(Self {
            groups,
            group_bounds,
            grids,
        })
    }
}

/// Searches the yaw grid of `settings` on `ev` (conditions set) for the highest farm power.
pub fn brute_force(ev: &mut FarmEvaluator, settings: &BruteForce) -> Result<Optimum> {
    let Plan {
        groups,
        group_bounds,
        grids,
    } = Plan::new(ev, settings)?;
    let separate = settings.separate_terminal_groups;
    let (mut best_yaw, mut evaluations) = search(
        ev,
        &groups,
        &grids,
        separate,
        "step_deg",
        settings.step_deg,
        &Select::MaxPower,
    )?
    .ok_or_else(no_finite_power)?;

    if let Some(fine) = settings.refine_step_deg {
        let coarse = settings.step_deg;
        let fine_grids: Vec<Vec<f64>> = groups
            .iter()
            .zip(&group_bounds)
            .map(|(g, &[lo, hi])| {
                let centre = best_yaw[g[0]];
                grid(
                    "refine_step_deg",
                    (centre - coarse).max(lo),
                    (centre + coarse).min(hi),
                    fine,
                )
            })
            .collect::<Result<_>>()?;
        let (yaw, evals) = search(
            ev,
            &groups,
            &fine_grids,
            separate,
            "refine_step_deg",
            fine,
            &Select::MaxPower,
        )?
        .ok_or_else(no_finite_power)?;
        best_yaw = yaw;
        evaluations += evals;
    }
    finish(ev, best_yaw, settings.wake_centre_distance_m, evaluations)
}

/// How many farm solves the coarse search of `settings` on `ev` (conditions set) makes: the
/// product of the grid lengths of the groups that are enumerated (not the separated terminal
/// ones). Saturates at `u64::MAX`.
pub fn combinations(ev: &FarmEvaluator, settings: &BruteForce) -> Result<u64> {
    let plan = Plan::new(ev, settings)?;
    let terminal = if settings.separate_terminal_groups {
        terminal_groups(ev, &plan.groups)
    } else {
        vec![false; plan.groups.len()]
    };
    Ok(plan
        .grids
        .iter()
        .zip(&terminal)
        .filter(|&(_, &t)| !t)
        .fold(1u64, |acc, (g, _)| acc.saturating_mul(g.len() as u64)))
}

/// Among the combinations of the coarse grid of `settings` on `ev` (conditions set) whose farm
/// power is at least `min_power_w`, the one nearest `reference_yaw_deg` (fewest branch flips,
/// then the smallest squared distance: [`super::branch::continuity_key`]; the first in the
/// enumeration order on a tie), with its farm power; `None` if no combination reaches
/// `min_power_w`. Separated terminal groups take their best value for each combination of the
/// others (they change only their own power), so these are the combinations considered. The
/// refinement step is not searched.
pub fn brute_force_nearest(
    ev: &mut FarmEvaluator,
    settings: &BruteForce,
    reference_yaw_deg: &[f64],
    min_power_w: f64,
) -> Result<Option<(Vec<f64>, f64)>> {
    let n = ev.farm().len();
    if reference_yaw_deg.len() != n {
        return Err(FlorisError::WrongLength {
            field: "reference_yaw_deg".into(),
            expected: n,
            got: reference_yaw_deg.len(),
        });
    }
    let plan = Plan::new(ev, settings)?;
    let select = Select::Nearest {
        reference_yaw_deg,
        min_power_w,
    };
    let found = search(
        ev,
        &plan.groups,
        &plan.grids,
        settings.separate_terminal_groups,
        "step_deg",
        settings.step_deg,
        &select,
    )?;
    match found {
        None => Ok(None),
        Some((yaw, _)) => {
            let power = ev.farm_power_w(&yaw)?;
            Ok(Some((yaw, power)))
        }
    }
}

fn no_finite_power() -> FlorisError {
    FlorisError::InvalidValue {
        field: "farm_power_w".into(),
        value: f64::NEG_INFINITY,
        reason: "no yaw combination gave a finite farm power",
    }
}

/// Which groups wake nobody: every turbine of the group has no turbine further downstream than
/// the velocity model's reach starts (the solver's own mask: 0.1 m for Gauss), so its yaw
/// changes only its own power. None under `cc` and `turbopark`: their wakes are not single
/// wakes with such a mask (`cc_solver` couples the rotors at or beyond a source's x′, abreast
/// ones included, and through the single-wake interface both reach nobody), so every group is
/// enumerated.
fn terminal_groups(ev: &FarmEvaluator, groups: &[Vec<usize>]) -> Vec<bool> {
    if matches!(ev.model().solver(), SolverKind::Cc | SolverKind::Turbopark) {
        return vec![false; groups.len()];
    }
    let farm = ev.farm();
    let x: Vec<f64> = (0..farm.len())
        .map(|k| {
            ev.to_wind_frame(farm.layout_x_m()[k], farm.layout_y_m()[k])
                .0
        })
        .collect();
    let x_max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let no_reach_m = ev.model().wake.velocity.no_reach_within_m();
    groups
        .iter()
        .map(|g| g.iter().all(|&k| x_max <= x[k] + no_reach_m))
        .collect()
}

/// What [`search`] looks for.
enum Select<'a> {
    /// The highest farm power.
    MaxPower,
    /// The combination nearest `reference_yaw_deg` with at least `min_power_w`.
    Nearest {
        reference_yaw_deg: &'a [f64],
        min_power_w: f64,
    },
}

/// The best combination found by one worker: power, continuity key (for
/// [`Select::Nearest`]), index over the enumerated groups, and the grid index chosen for each
/// terminal group.
#[derive(Debug, Clone)]
struct Best {
    power_w: f64,
    key: (usize, f64),
    index: u64,
    terminal_choice: Vec<usize>,
}

impl Best {
    fn none() -> Self {
        Self {
            power_w: f64::NEG_INFINITY,
            key: (usize::MAX, f64::INFINITY),
            index: u64::MAX,
            terminal_choice: Vec::new(),
        }
    }
    /// Whether `self` (found at a higher index) beats `other` under `select`.
    fn beats(&self, other: &Self, select: &Select<'_>) -> bool {
        match select {
            Select::MaxPower => self.power_w > other.power_w,
            Select::Nearest { .. } => super::branch::prefers(self.key, other.key),
        }
    }
    /// The preferred of two workers' bests; on a tie the lower index, so the result is
    /// thread-count-free.
    #[allow(
        clippy::float_cmp,
        reason = "a tie is exactly equal power; near-equal powers are not ties"
    )]
    fn better(self, other: Self, select: &Select<'_>) -> Self {
        let tie = match select {
            Select::MaxPower => other.power_w == self.power_w,
            Select::Nearest { .. } => other.key == self.key,
        };
        if other.beats(&self, select) || (tie && other.index < self.index) {
            other
        } else {
            self
        }
    }
}

/// Finds the combination of `grids` (one per group) that `select` asks for; returns its yaw
/// vector and the number of farm solves, or `None` if no combination qualified (no finite
/// power, or none reaching [`Select::Nearest`]'s power).
///
/// With `separate_terminal`, groups that wake nobody ([`terminal_groups`]) are not enumerated
/// with the others: their turbines' rotor-average speeds do not depend on their own yaw, so
/// one solve per combination of the other groups gives those speeds, and each terminal group's
/// best yaw is found from the turbines' operating points alone. This is exact — the same
/// powers the full solve gives — and turns the paper's 81³ solves into 81² solves.
fn search(
    ev: &FarmEvaluator,
    groups: &[Vec<usize>],
    grids: &[Vec<f64>],
    separate_terminal: bool,
    step_field: &str,
    step_deg: f64,
    select: &Select<'_>,
) -> Result<Option<(Vec<f64>, u64)>> {
    let n = ev.farm().len();
    let terminal = if separate_terminal {
        terminal_groups(ev, groups)
    } else {
        vec![false; groups.len()]
    };
    let enumerated: Vec<usize> = (0..groups.len()).filter(|&g| !terminal[g]).collect();
    let separate: Vec<usize> = (0..groups.len()).filter(|&g| terminal[g]).collect();
    let total = enumerated
        .iter()
        .try_fold(1u64, |acc, &g| acc.checked_mul(grids[g].len() as u64))
        .filter(|&t| t <= MAX_COMBINATIONS)
        .ok_or_else(|| FlorisError::InvalidValue {
            field: step_field.into(),
            value: step_deg,
            reason: "grid has more than 1e8 combinations: coarsen the step, narrow the bounds, tie rows or use serial-refine",
        })?;
    let set_yaw = |idx: u64, yaw: &mut [f64]| {
        // The first enumerated group is the most significant digit.
        let mut rest = idx;
        for &g in enumerated.iter().rev() {
            let len = grids[g].len() as u64;
            let value = grids[g][(rest % len) as usize];
            rest /= len;
            for &k in &groups[g] {
                yaw[k] = value;
            }
        }
    };
    let air_density = ev
        .conditions()
        .map(|c| c.air_density_kg_m3)
        .unwrap_or(1.225);
    let farm = ev.farm();
    let mut in_terminal = vec![false; n];
    for &g in &separate {
        for &k in &groups[g] {
            in_terminal[k] = true;
        }
    }

    let chunks = (rayon::current_num_threads() as u64 * 8).min(total).max(1);
    let chunk_len = total.div_ceil(chunks);
    let best = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut ev = ev.clone();
            let mut yaw = vec![0.0; n];
            // The full yaw vector of a combination, terminal groups included (Select::Nearest).
            let mut full = vec![0.0; n];
            for &g in &separate {
                for &k in &groups[g] {
                    yaw[k] = grids[g][0];
                }
            }
            let mut out = crate::solver::FarmResult::default();
            let mut choice = vec![0usize; separate.len()];
            // Each terminal turbine's power at its group's best value so far, and at the value
            // being tried.
            let (mut terminal_power, mut candidate_power) = (vec![0.0; n], vec![0.0; n]);
            let mut best = Best::none();
            best.terminal_choice = vec![0usize; separate.len()];
            for idx in c * chunk_len..((c + 1) * chunk_len).min(total) {
                set_yaw(idx, &mut yaw);
                let p = if separate.is_empty() {
                    ev.farm_power_w_reusing_wakes(&yaw)?
                } else {
                    ev.evaluate_reusing_wakes(&yaw, &mut out)?;
                    // Turbine k's power at yaw `value` from its operating point in this solve
                    // (its rotor speed does not depend on its own yaw).
                    let power_at = |k: usize, value: f64| {
                        let t = &out.turbines[k];
                        // The speed the power is taken at (the cubature grid's plain cube mean).
                        let v = ev.power_speed_mps(k);
                        let controls = Controls::yaw(value.to_radians());
                        farm.turbine(k)
                            .operate(v, &controls, air_density, t.turbulence_intensity)
                            .power_w
                    };
                    for (s, &g) in separate.iter().enumerate() {
                        let mut group_best = f64::NEG_INFINITY;
                        for (i, &value) in grids[g].iter().enumerate() {
                            let mut q = 0.0;
                            for &k in &groups[g] {
                                candidate_power[k] = power_at(k, value);
                                q += candidate_power[k];
                            }
                            if q > group_best {
                                group_best = q;
                                choice[s] = i;
                                for &k in &groups[g] {
                                    terminal_power[k] = candidate_power[k];
                                }
                            }
                        }
                    }
                    // Summed over the turbines in input order as the full solve sums its farm
                    // power: the same yaw gives the same bits, so exact ties (e.g. mirrored
                    // wakes covering a rotor alike) break as in the full enumeration.
                    (0..n)
                        .map(|k| {
                            if in_terminal[k] {
                                terminal_power[k]
                            } else {
                                out.turbines[k].power_w
                            }
                        })
                        .sum()
                };
                let candidate = match select {
                    Select::MaxPower => p > best.power_w,
                    Select::Nearest {
                        reference_yaw_deg,
                        min_power_w,
                    } if p >= *min_power_w => {
                        full.copy_from_slice(&yaw);
                        for (s, &g) in separate.iter().enumerate() {
                            for &k in &groups[g] {
                                full[k] = grids[g][choice[s]];
                            }
                        }
                        let key = super::branch::continuity_key(reference_yaw_deg, &full);
                        let nearer = super::branch::prefers(key, best.key);
                        if nearer {
                            best.key = key;
                        }
                        nearer
                    }
                    Select::Nearest { .. } => false,
                };
                if candidate {
                    best.power_w = p;
                    best.index = idx;
                    best.terminal_choice.copy_from_slice(&choice);
                }
            }
            Ok::<_, FlorisError>(best)
        })
        .try_reduce(Best::none, |a, b| Ok(a.better(b, select)))?;
    if best.index == u64::MAX {
        return Ok(None);
    }
    let mut yaw = vec![0.0; n];
    set_yaw(best.index, &mut yaw);
    for (s, &g) in separate.iter().enumerate() {
        for &k in &groups[g] {
            yaw[k] = grids[g][best.terminal_choice[s]];
        }
    }
    Ok(Some((yaw, total)))
}
