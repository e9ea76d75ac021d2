//! Serial-Refine (Fleming et al. 2022), as FLORIS 4.7's `YawOptimizationSR` does it.
//!
//! Turbines are visited upstream → downstream (argsort of the rotated x, FLORIS's
//! `_get_turbine_orders`; or in an order given, [`serial_refine_in_order`]), in
//! `ny_passes.len()` passes. In the first pass turbine k tries
//! `linspace(lb, ub, Ny)` with the others held at the current optimum; in later passes
//! `linspace(lb, ub, Ny + 1)` without its middle point (already evaluated). A candidate that
//! raises the farm power strictly is kept, and only then the turbine's window shrinks to
//! ±½ grid step around it (clipped to the bounds) — FLORIS's rule, including that a turbine
//! which never improved keeps its full window. Candidates within 0.01° of the current optimum
//! take its stored power instead of a new evaluation (FLORIS's memory); the first maximum wins
//! (`nanargmax`).
//!
//! One deliberate difference: FLORIS starts from the zero-yaw baseline even when 0 is outside
//! the bounds; we start from the yaw nearest 0 inside the bounds (FLORIS's own `x0` rule), so
//! the result always respects the bounds. With 0 inside the bounds both are the same.
//!
//! The `Ny` candidates of one step are evaluated in parallel, one evaluator per thread, each
//! taking a contiguous run of them. A candidate's yaws differ from its evaluator's previous
//! ones at the current turbine only (the first of a run also at the previous turbine): the
//! solve re-solves only the turbines those yaws reach
//! ([`FarmEvaluator::farm_power_w_reusing_wakes`], the same bits as a fresh solve; under GCH's
//! transverse velocities and on the other solvers it restarts from the prefix instead). Each
//! evaluator keeps the wakes between its rotors: the deficit fractions of every pair whose
//! wake acts (`points + 2` floats a pair, and `2 × points` floats of saved sums per 8 pairs).
//!
//! The passes run on any [`Objective`]: the farm power ([`serial_refine`]) or its expectation
//! over an uncertain direction ([`serial_refine_expected`], FLORIS's `YawOptimizationSR` on an
//! `UncertainFlorisModel`). The table builder (`crate::table::build`) also starts them from a
//! half range or from a neighbouring node's set-point.

use rayon::prelude::*;

use super::objective::{ExpectedPower, Objective};
use super::{Optimum, YawBounds, finish};
use crate::error::{FlorisError, Result};
use crate::grid::linspace;
use crate::solver::FarmEvaluator;

/// Settings of [`serial_refine`].
#[derive(Debug, Clone, PartialEq)]
pub struct SerialRefine {
    /// Yaw bounds.
    pub bounds_deg: YawBounds,
    /// Candidates per turbine in each pass (FLORIS's `Ny_passes`): each ≥ 2, all but the
    /// first even.
    pub ny_passes: Vec<usize>,
    /// Distance of the reported wake centres; `None` = 3 D of the largest rotor.
    pub wake_centre_distance_m: Option<f64>,
}

impl Default for SerialRefine {
    /// FLORIS's `Ny_passes = [5, 4]` over the paper's −40…40°.
    fn default() -> Self {
        Self {
            bounds_deg: YawBounds::default(),
            ny_passes: vec![5, 4],
            wake_centre_distance_m: None,
        }
    }
}

impl SerialRefine {
    fn validate(&self) -> Result<()> {
        if self.ny_passes.is_empty() {
            return Err(FlorisError::WrongLength {
                field: "ny_passes".into(),
                expected: 1,
                got: 0,
            });
        }
        for (p, &ny) in self.ny_passes.iter().enumerate() {
            if ny < 2 || (p > 0 && ny % 2 == 1) {
                return Err(FlorisError::InvalidValue {
                    field: format!("ny_passes[{p}]"),
                    value: ny as f64,
                    reason: "each pass needs >= 2 candidates, and passes after the first an even number",
                });
            }
        }
        Ok(())
    }
}

/// Runs Serial-Refine on `ev` (conditions set), visiting the turbines by the default rule
/// (see [`serial_refine_in_order`]).
pub fn serial_refine(ev: &mut FarmEvaluator, settings: &SerialRefine) -> Result<Optimum> {
    serial_refine_in_order(ev, settings, None)
}

/// Runs Serial-Refine on `ev` (conditions set), visiting the turbines in `visiting_order`
/// (input indices, any permutation; FLORIS's is `YawOptimizationSR`'s
/// `turbines_ordered_array_subset[findex]`), or when `None` by ascending
/// `cos(wd − 270)·x − sin(wd − 270)·y` (FLORIS's `_get_turbine_orders` coordinate), turbines
/// abreast in input order. FLORIS sorts with numpy's `argsort`, which is not stable: where
/// turbines are abreast its order, and so its optimum, can differ between machines. Errors
/// name `visiting_order[i]` and the value there.
pub fn serial_refine_in_order(
    ev: &mut FarmEvaluator,
    settings: &SerialRefine,
    visiting_order: Option<&[usize]>,
) -> Result<Optimum> {
    let (order, bounds) = prepare(ev, settings, visiting_order)?;
    let start = Start::zero(&bounds);
    let mut objective = ev.clone();
    let (yaw, _, evaluations) = search(&mut objective, &order, &bounds, settings, start)?;
    finish(ev, yaw, settings.wake_centre_distance_m, evaluations)
}

/// Serial-Refine on the expected farm power over a wind-direction uncertainty of standard
/// deviation `direction_std_deg` around the conditions of `ev` ([`ExpectedPower`]: FLORIS's
/// `YawOptimizationSR` on an `UncertainFlorisModel` with `fix_yaw_to_nominal_direction = True`).
/// The turbine order is the nominal direction's (as FLORIS's). The [`Optimum`]'s
/// `farm_power_w` and `baseline_farm_power_w` are expectations; its wake centres are the
/// nominal direction's at the set-points. σ = 0 gives [`serial_refine`]'s set-points.
pub fn serial_refine_expected(
    ev: &mut FarmEvaluator,
    settings: &SerialRefine,
    direction_std_deg: f64,
) -> Result<Optimum> {
    let (order, bounds) = prepare(ev, settings, None)?;
    let mut objective = ExpectedPower::new(ev, direction_std_deg)?;
    let start = Start::zero(&bounds);
    let (yaw, power, evaluations) = search(&mut objective, &order, &bounds, settings, start)?;
    let baseline = objective.value_w(&vec![0.0; yaw.len()])?;
    super::finish_with(
        ev,
        yaw,
        baseline,
        Some(power),
        settings.wake_centre_distance_m,
        evaluations,
    )
}

/// The visiting order (`visiting_order` once checked, else the default rule) and the checked
/// bounds of `settings` on `ev` (conditions set).
pub(crate) fn prepare(
    ev: &FarmEvaluator,
    settings: &SerialRefine,
    visiting_order: Option<&[usize]>,
) -> Result<(Vec<usize>, Vec<[f64; 2]>)> {
    settings.validate()?;
    let bounds = settings.bounds_deg.per_turbine(ev.farm().len())?;
    let wd = ev
        .conditions()
        .ok_or_else(|| FlorisError::InvalidValue {
            field: "conditions".into(),
            value: f64::NAN,
            reason: "call set_conditions before optimising",
        })?
        .wind_direction_deg;
    let order = match visiting_order {
        Some(order) => {
            check_visiting_order(order, ev.farm().len())?;
            order.to_vec()
        }
        None => turbine_order(ev, wd),
    };
    Ok((order, bounds))
}

/// Where a search starts: the yaws and each turbine's first window.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Start {
    /// Initial yaws, inside the bounds.
    pub yaw_deg: Vec<f64>,
    /// The window of the first pass, inside the bounds.
    pub window_deg: Vec<[f64; 2]>,
}

impl Start {
    /// FLORIS's start: the yaw nearest 0 inside the bounds, the whole range as the first window.
    pub fn zero(bounds: &[[f64; 2]]) -> Self {
        Self {
            yaw_deg: bounds
                .iter()
                .map(|&[lo, hi]| 0.0f64.clamp(lo, hi))
                .collect(),
            window_deg: bounds.to_vec(),
        }
    }

    /// A search that continues from `yaw_deg` (clamped to the bounds): the first pass's window
    /// is one first-pass grid step of the whole range either side of it (clipped), so the
    /// search refines the set-point it starts from instead of looking over the whole range.
    pub fn around(yaw_deg: &[f64], bounds: &[[f64; 2]], settings: &SerialRefine) -> Self {
        let ny = settings.ny_passes[0] as f64;
        let (yaw, window) = yaw_deg
            .iter()
            .zip(bounds)
            .map(|(&y, &[lo, hi])| {
                let y = y.clamp(lo, hi);
                let step = (hi - lo) / (ny - 1.0);
                (y, [(y - step).max(lo), (y + step).min(hi)])
            })
            .unzip();
        Self {
            yaw_deg: yaw,
            window_deg: window,
        }
    }
}

/// The Serial-Refine passes of `settings` on `objective` from `start`, visiting the turbines in
/// `order`; returns the yaws, the objective there and the number of evaluations.
pub(crate) fn search<O: Objective>(
    objective: &mut O,
    order: &[usize],
    bounds: &[[f64; 2]],
    settings: &SerialRefine,
    start: Start,
) -> Result<(Vec<f64>, f64, u64)> {
    let Start {
        yaw_deg: mut yaw,
        window_deg: mut window,
    } = start;
    let mut power = objective.value_w(&yaw)?;
    let mut evaluations = 1u64;

    let max_ny = settings.ny_passes.iter().copied().max().unwrap_or(2);
    // One worker per thread, each taking a contiguous run of a step's candidates: its
    // consecutive candidates differ at the current turbine only, so each re-solves only what
    // that yaw reaches (the first of a step also what the previous turbine's did).
    let n_workers = rayon::current_num_threads().clamp(1, max_ny);
    let mut workers: Vec<(O, Vec<f64>)> = (0..n_workers)
        .map(|_| (objective.clone(), yaw.clone()))
        .collect();
    let mut candidates = vec![0.0; max_ny];
    let mut powers = vec![0.0; max_ny];

    for (pass, &ny) in settings.ny_passes.iter().enumerate() {
        for &k in order {
            let [lo, hi] = bounds[k];
            let lb = window[k][0].clamp(lo, hi);
            let ub = window[k][1].clamp(lo, hi);
            let cands = &mut candidates[..ny];
            if pass == 0 {
                for (i, c) in cands.iter_mut().enumerate() {
                    *c = linspace(lb, ub, ny, i);
                }
            } else {
                // linspace(lb, ub, ny + 1) without its middle point.
                let mid = ny / 2;
                for (i, c) in cands.iter_mut().enumerate() {
                    let j = if i < mid { i } else { i + 1 };
                    *c = linspace(lb, ub, ny + 1, j);
                }
            }
            let current = (yaw[k], power);
            let run = ny.div_ceil(n_workers);
            let new_evals = workers
                .par_iter_mut()
                .zip(cands.par_chunks(run))
                .zip(powers[..ny].par_chunks_mut(run))
                .map(|(((w_ev, w_yaw), cands), powers)| {
                    let mut evals = 0u64;
                    w_yaw.copy_from_slice(&yaw);
                    for (&c, p) in cands.iter().zip(powers) {
                        if (c - current.0).abs() < 0.01 {
                            *p = current.1;
                            continue;
                        }
                        w_yaw[k] = c;
                        *p = w_ev.value_w_reusing(w_yaw)?;
                        evals += 1;
                    }
                    Ok::<u64, FlorisError>(evals)
                })
                .try_reduce(|| 0, |a, b| Ok(a + b))?;
            evaluations += new_evals;

            // First maximum, as numpy's argmax.
            let mut best = 0;
            for i in 1..ny {
                if powers[i] > powers[best] {
                    best = i;
                }
            }
            if powers[best] > power {
                power = powers[best];
                yaw[k] = cands[best];
                let dx = cands[1] - cands[0];
                window[k] = [
                    (yaw[k] - 0.5 * dx).clamp(lo, hi),
                    (yaw[k] + 0.5 * dx).clamp(lo, hi),
                ];
            }
        }
    }
    Ok((yaw, power, evaluations))
}

/// Checks an explicit visiting order: a permutation of the `n` turbines.
fn check_visiting_order(order: &[usize], n: usize) -> Result<()> {
    if order.len() != n {
        return Err(FlorisError::WrongLength {
            field: "visiting_order".into(),
            expected: n,
            got: order.len(),
        });
    }
    let mut seen = vec![false; n];
    for (i, &k) in order.iter().enumerate() {
        if k >= n || seen[k] {
            return Err(FlorisError::InvalidValue {
                field: format!("visiting_order[{i}]"),
                value: k as f64,
                reason: "not a permutation of the turbines (an index past them, or repeated)",
            });
        }
        seen[k] = true;
    }
    Ok(())
}

/// The default visiting order: a stable argsort of FLORIS's `cos(wd − 270)·x − sin(wd − 270)·y`.
fn turbine_order(ev: &FarmEvaluator, wind_direction_deg: f64) -> Vec<usize> {
    let farm = ev.farm();
    let theta = (wind_direction_deg - 270.0) * std::f64::consts::PI / 180.0;
    let (s, c) = theta.sin_cos();
    let x_rot: Vec<f64> = (0..farm.len())
        .map(|k| c * farm.layout_x_m()[k] - s * farm.layout_y_m()[k])
        .collect();
    let mut order: Vec<usize> = (0..farm.len()).collect();
    order.sort_by(|&a, &b| x_rot[a].total_cmp(&x_rot[b]));
    order
}
