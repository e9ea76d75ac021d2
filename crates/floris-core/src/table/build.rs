//! Building a yaw table: the set-points at every node of directions × speeds × TIs.
//!
//! [`build_table`] stores each node's optimiser result ([`Method`]) alone, as FLORIS builds its
//! tables. [`build_table_with`] adds, by [`TableOptions`]:
//!
//! - **Branch consistency** (`continuity_tolerance_pct`, default 0.1 %). A farm whose rows are
//!   abreast of the wind has mirror-image optima of almost equal power (every wake steered to one
//!   side or the other), and a per-node optimiser picks between them by rounding, so its table
//!   flips between ±25° near 270° (docs/validation.md). Here each node gets a set of
//!   candidates, and the table sweeps each (speed, TI) column in direction order, taking at
//!   each node the candidate nearest the previous node's set-point — fewest branch flips
//!   ([`crate::optimize::branch`]), then the smallest distance — among those whose objective is
//!   within the tolerance of the node's best candidate. The candidates:
//!   - Serial-Refine nodes: Serial-Refine from zero yaw (FLORIS's start), with every turbine's
//!     range cut to its positive half and to its negative half (the two mirror branches), and
//!     continued from the previous node's set-point (its first window one first-pass grid step
//!     either side of it);
//!   - brute-force nodes: the grid's best, and the grid combination nearest the previous
//!     node's set-point among those within the tolerance ([`brute::brute_force_nearest`]).
//!
//!   The first node of a column has no predecessor: it takes its best candidate. On a
//!   full-circle direction axis (the reader's rule: its wrap gap no wider than its widest
//!   step) the sweep then goes on past the last node to the first and beyond, re-choosing each
//!   node from its new predecessor, until a node's choice does not change (at most one more
//!   lap); on a sector it ends at the last node.
//! - **Robustness** (`direction_std_deg` = σ > 0): Serial-Refine maximises the expected farm
//!   power over the direction uncertainty ([`ExpectedPower`], FLORIS's `UncertainFlorisModel`
//!   with `fix_yaw_to_nominal_direction = True`), and the table's powers are expectations.
//! - **Brute force where rows are abreast** (`abreast`): at a node where some row of turbines
//!   shares one downstream coordinate (the 3×3 farm at 270°), a brute force with the rows tied
//!   replaces Serial-Refine when its enumeration is within a budget.
//!
//! `node_method` records which candidate each node holds.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{FORMAT, VERSION, YawTable, check_axes};
use crate::error::{FlorisError, Result};
use crate::farm::Farm;
use crate::flow::FlowConditions;
use crate::optimize::branch::{continuity_key, prefers};
use crate::optimize::serial_refine::{self, Start};
use crate::optimize::{
    BruteForce, ExpectedPower, Method, Objective, Optimum, SerialRefine, brute, detect_rows,
    finish_with,
};
use crate::solver::{FarmEvaluator, FarmModel};

/// Progress callback: `(steps done, steps in total)`, called from worker threads. A step is one
/// condition's independent optimisations and, in a branch-consistent build, one condition's
/// choice.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// How [`build_table_with`] builds a table beyond its per-node optimiser.
#[derive(Debug, Clone, PartialEq)]
pub struct TableOptions {
    /// σ (deg) of the wind-direction uncertainty whose expected farm power the set-points
    /// maximise ([`ExpectedPower`]); 0 = the nominal farm power. σ > 0 needs Serial-Refine.
    pub direction_std_deg: f64,
    /// Branch-consistent: the candidates within this percentage of a node's best are equally
    /// good, and the one nearest the previous node's set-point is taken (module documentation).
    /// `None`: each node holds its optimiser's result alone.
    pub continuity_tolerance_pct: Option<f64>,
    /// Brute force with tied rows where rows are abreast (with a Serial-Refine method only).
    pub abreast: Option<AbreastBruteForce>,
}

impl Default for TableOptions {
    /// Branch-consistent within 0.1 %, the nominal power, Serial-Refine everywhere.
    fn default() -> Self {
        Self {
            direction_std_deg: 0.0,
            continuity_tolerance_pct: Some(0.1),
            abreast: None,
        }
    }
}

impl TableOptions {
    /// Each node's optimiser result alone, at the nominal power: what [`build_table`] builds.
    pub fn per_node() -> Self {
        Self {
            continuity_tolerance_pct: None,
            ..Self::default()
        }
    }

    fn validate(&self, method: &Method) -> Result<()> {
        crate::error::non_negative("direction_std_deg", self.direction_std_deg)?;
        if let Some(t) = self.continuity_tolerance_pct {
            crate::error::non_negative("continuity_tolerance_pct", t)?;
        }
        let brute = matches!(method, Method::BruteForce(_)) || self.abreast.is_some();
        if self.direction_std_deg > 0.0 && brute {
            return Err(FlorisError::Unsupported {
                option: "direction_std_deg".into(),
                value: self.direction_std_deg.to_string(),
                hint: "a robust table (direction_std_deg > 0) is built with Serial-Refine only: \
                       use the serial-refine method without abreast brute force",
            });
        }
        Ok(())
    }
}

/// The brute force a Serial-Refine table uses at nodes whose rows are abreast.
#[derive(Debug, Clone, PartialEq)]
pub struct AbreastBruteForce {
    /// The search; its rows are tied whatever `tie_rows` says, and a node is abreast when
    /// [`detect_rows`] with its `row_tolerance_m` finds a row of two or more turbines.
    pub settings: BruteForce,
    /// Serial-Refine is kept where the search would make more farm solves than this
    /// ([`brute::combinations`]).
    pub max_combinations: u64,
}

impl Default for AbreastBruteForce {
    /// The paper's search (−40…40° in 1° steps, rows tied), up to 10⁶ solves (~10 s).
    fn default() -> Self {
        Self {
            settings: BruteForce {
                tie_rows: true,
                ..BruteForce::default()
            },
            max_combinations: 1_000_000,
        }
    }
}

/// What found a node's set-point (`node_method` in the file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum NodeMethod {
    /// Serial-Refine from zero yaw (FLORIS's `YawOptimizationSR`).
    #[serde(rename = "serial-refine")]
    SerialRefine,
    /// Serial-Refine with every turbine's range cut to its positive half.
    #[serde(rename = "serial-refine/positive")]
    SerialRefinePositive,
    /// Serial-Refine with every turbine's range cut to its negative half.
    #[serde(rename = "serial-refine/negative")]
    SerialRefineNegative,
    /// Serial-Refine continued from the previous node's set-point.
    #[serde(rename = "serial-refine/continued")]
    SerialRefineContinued,
    /// The best of a brute-force grid.
    #[serde(rename = "brute-force")]
    BruteForce,
    /// The brute-force grid's combination nearest the previous node's set-point within the
    /// tolerance.
    #[serde(rename = "brute-force/nearest")]
    BruteForceNearest,
}

impl NodeMethod {
    /// The name the file writes (`serial-refine`, `serial-refine/positive`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::SerialRefine => "serial-refine",
            Self::SerialRefinePositive => "serial-refine/positive",
            Self::SerialRefineNegative => "serial-refine/negative",
            Self::SerialRefineContinued => "serial-refine/continued",
            Self::BruteForce => "brute-force",
            Self::BruteForceNearest => "brute-force/nearest",
        }
    }
}

/// One candidate set-point of a node.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Yaw per turbine (deg, input order).
    pub yaw_deg: Vec<f64>,
    /// The objective there (W): farm power, or its expectation when σ > 0.
    pub objective_w: f64,
    /// What found it.
    pub method: NodeMethod,
}

/// A node's candidates and which one the table holds.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeReport {
    /// Every candidate, in the order they were found.
    pub candidates: Vec<Candidate>,
    /// Index of the one the table holds.
    pub chosen: usize,
}

impl NodeReport {
    /// The highest objective among the candidates.
    pub fn best_w(&self) -> f64 {
        best_w(&self.candidates)
    }

    /// The candidate the table holds.
    pub fn chosen(&self) -> &Candidate {
        &self.candidates[self.chosen]
    }
}

/// A table and how each node was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct TableBuild {
    /// The table.
    pub table: YawTable,
    /// One report per node, flattened `[i_wd][i_ws][i_ti]`.
    pub nodes: Vec<NodeReport>,
}

impl TableBuild {
    /// The report of node (`i_wd`, `i_ws`, `i_ti`).
    ///
    /// # Panics
    /// If an index is past its axis.
    pub fn node(&self, i_wd: usize, i_ws: usize, i_ti: usize) -> &NodeReport {
        let (ns, nt) = (
            self.table.wind_speeds_mps.len(),
            self.table.turbulence_intensities.len(),
        );
        assert!(i_ws < ns && i_ti < nt, "node index past an axis");
        &self.nodes[(i_wd * ns + i_ws) * nt + i_ti]
    }
}

/// The three axes of a table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TableAxes {
    /// Wind directions (deg, meteorological), strictly increasing, each in [0, 360).
    pub wind_directions_deg: Vec<f64>,
    /// Wind speeds, strictly increasing.
    pub wind_speeds_mps: Vec<f64>,
    /// Ambient turbulence intensities (fractions), strictly increasing.
    pub turbulence_intensities: Vec<f64>,
}

/// Optimises every condition of `axes` (the other inflow settings from `base`) with `method`,
/// in parallel, reporting progress after each condition: each node's optimum alone
/// ([`TableOptions::per_node`]).
pub fn build_table(
    farm: &Farm,
    model: &FarmModel,
    base: &FlowConditions,
    axes: &TableAxes,
    method: &Method,
    progress: Progress<'_>,
) -> Result<YawTable> {
    Ok(build_table_with(
        farm,
        model,
        base,
        axes,
        method,
        &TableOptions::per_node(),
        progress,
    )?
    .table)
}

/// How a node is optimised.
#[derive(Debug, Clone)]
enum Kind {
    SerialRefine(SerialRefine),
    BruteForce(BruteForce),
}

/// A node's optimisations that do not depend on its neighbours.
#[derive(Debug, Clone)]
struct Independent {
    kind: Kind,
    candidates: Vec<Candidate>,
}

/// Builds the table of `axes` (the other inflow settings from `base`) with `method` per node and
/// `options` (module documentation), in parallel over the conditions (the branch-consistent
/// sweep over the (speed, TI) columns).
pub fn build_table_with(
    farm: &Farm,
    model: &FarmModel,
    base: &FlowConditions,
    axes: &TableAxes,
    method: &Method,
    options: &TableOptions,
    progress: Progress<'_>,
) -> Result<TableBuild> {
    check_axes(
        &axes.wind_directions_deg,
        &axes.wind_speeds_mps,
        &axes.turbulence_intensities,
    )?;
    options.validate(method)?;
    let sigma = options.direction_std_deg;
    let largest_bound = method
        .bounds_deg()
        .per_turbine(farm.len())?
        .iter()
        .map(|b| b[0].abs().max(b[1].abs()))
        .fold(0.0, f64::max);
    if sigma > 0.0 && largest_bound + 2.0 * sigma >= 90.0 {
        return Err(FlorisError::InvalidValue {
            field: "direction_std_deg".into(),
            value: sigma,
            reason: "the largest yaw bound plus 2 sigma (the outer sample) must stay below 90 deg",
        });
    }
    let (nd, ns, nt) = (
        axes.wind_directions_deg.len(),
        axes.wind_speeds_mps.len(),
        axes.turbulence_intensities.len(),
    );
    let nodes = nd * ns * nt;
    let conditions = |flat: usize| {
        let (i_wd, i_ws, i_ti) = (flat / (ns * nt), (flat / nt) % ns, flat % nt);
        FlowConditions {
            wind_direction_deg: axes.wind_directions_deg[i_wd],
            wind_speed_mps: axes.wind_speeds_mps[i_ws],
            turbulence_intensity: axes.turbulence_intensities[i_ti],
            ..*base
        }
    };
    let tolerance = options.continuity_tolerance_pct;
    let total = nodes * if tolerance.is_some() { 2 } else { 1 };
    let template = FarmEvaluator::new(farm, model)?;
    let done = AtomicUsize::new(0);
    let step_done = || progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
    progress(0, total);

    let independent = (0..nodes)
        .into_par_iter()
        .map_init(
            || template.clone(),
            |ev, flat| {
                ev.set_conditions(&conditions(flat))?;
                let node = independent_candidates(ev, method, options)?;
                step_done();
                Ok(node)
            },
        )
        .collect::<Result<Vec<_>>>()?;

    let reports: Vec<NodeReport> = match tolerance {
        None => independent
            .into_iter()
            .map(|node| NodeReport {
                chosen: first_best(&node.candidates),
                candidates: node.candidates,
            })
            .collect(),
        Some(tol) => {
            let periodic = is_periodic(&axes.wind_directions_deg);
            let columns = (0..ns * nt)
                .into_par_iter()
                .map(|column| {
                    let flat: Vec<usize> = (0..nd).map(|d| d * ns * nt + column).collect();
                    let mut ev = template.clone();
                    sweep(
                        &flat,
                        periodic,
                        |position, previous| {
                            let f = flat[position];
                            ev.set_conditions(&conditions(f))?;
                            choose(&mut ev, &independent[f], previous, sigma, tol)
                        },
                        &step_done,
                    )
                })
                .collect::<Result<Vec<_>>>()?;
            let mut reports: Vec<Option<NodeReport>> = vec![None; nodes];
            for (column, column_reports) in columns.into_iter().enumerate() {
                for (d, report) in column_reports.into_iter().enumerate() {
                    reports[d * ns * nt + column] = Some(report);
                }
            }
            reports.into_iter().flatten().collect()
        }
    };

    let distance = method.wake_centre_distance_m();
    let optima = (0..nodes)
        .into_par_iter()
        .map_init(
            || template.clone(),
            |ev, flat| {
                ev.set_conditions(&conditions(flat))?;
                finish_node(ev, reports[flat].chosen().yaw_deg.clone(), sigma, distance)
            },
        )
        .collect::<Result<Vec<_>>>()?;

    let table = assemble(farm, model, axes, method, options, &optima, &reports)?;
    Ok(TableBuild {
        table,
        nodes: reports,
    })
}

/// Sweeps one column's nodes (`flat`, in direction order) with `choose(position, previous
/// set-point)`, then, on a full circle, on past the last node until a choice stays the same.
fn sweep(
    flat: &[usize],
    periodic: bool,
    mut choose: impl FnMut(usize, Option<&[f64]>) -> Result<NodeReport>,
    step_done: &(dyn Fn() + Sync),
) -> Result<Vec<NodeReport>> {
    let mut reports: Vec<NodeReport> = Vec::with_capacity(flat.len());
    for position in 0..flat.len() {
        let previous = reports.last().map(|r| r.chosen().yaw_deg.as_slice());
        let report = choose(position, previous)?;
        reports.push(report);
        step_done();
    }
    if periodic && flat.len() > 1 {
        for position in 0..flat.len() {
            let before = if position == 0 {
                flat.len() - 1
            } else {
                position - 1
            };
            let previous = reports[before].chosen().yaw_deg.clone();
            let report = choose(position, Some(&previous))?;
            let unchanged = report.chosen().yaw_deg == reports[position].chosen().yaw_deg;
            reports[position] = report;
            if unchanged {
                break;
            }
        }
    }
    Ok(reports)
}

/// How node `ev` (conditions set) is optimised, and its candidates that need no neighbour.
fn independent_candidates(
    ev: &mut FarmEvaluator,
    method: &Method,
    options: &TableOptions,
) -> Result<Independent> {
    let kind = node_kind(ev, method, options)?;
    let candidates = match &kind {
        Kind::BruteForce(b) => {
            let best = crate::optimize::brute_force(ev, b)?;
            vec![Candidate {
                yaw_deg: best.yaw_deg,
                objective_w: best.farm_power_w,
                method: NodeMethod::BruteForce,
            }]
        }
        Kind::SerialRefine(s) => {
            let (order, bounds) = serial_refine::prepare(ev, s, None)?;
            let objective = ExpectedPower::new(ev, options.direction_std_deg)?;
            let mut out = vec![refine(
                &objective,
                &order,
                &bounds,
                s,
                Start::zero(&bounds),
                NodeMethod::SerialRefine,
            )?];
            if options.continuity_tolerance_pct.is_some() {
                for (positive, method) in [
                    (true, NodeMethod::SerialRefinePositive),
                    (false, NodeMethod::SerialRefineNegative),
                ] {
                    if let Some(half) = one_sign(&bounds, positive) {
                        out.push(refine(
                            &objective,
                            &order,
                            &half,
                            s,
                            Start::zero(&half),
                            method,
                        )?);
                    }
                }
            }
            out
        }
    };
    Ok(Independent { kind, candidates })
}

/// Brute force where rows are abreast and the search is within budget, else the method's.
fn node_kind(ev: &FarmEvaluator, method: &Method, options: &TableOptions) -> Result<Kind> {
    match method {
        Method::BruteForce(b) => Ok(Kind::BruteForce(b.clone())),
        Method::SerialRefine(s) => {
            if let Some(a) = &options.abreast {
                let tied = BruteForce {
                    tie_rows: true,
                    ..a.settings.clone()
                };
                let abreast = detect_rows(ev, tied.row_tolerance_m)
                    .iter()
                    .any(|row| row.len() > 1);
                if abreast && brute::combinations(ev, &tied)? <= a.max_combinations {
                    return Ok(Kind::BruteForce(tied));
                }
            }
            Ok(Kind::SerialRefine(s.clone()))
        }
    }
}

/// Every turbine's bounds cut to their positive (or negative) half where they straddle 0; `None`
/// when no turbine's do.
fn one_sign(bounds: &[[f64; 2]], positive: bool) -> Option<Vec<[f64; 2]>> {
    let mut changed = false;
    let half = bounds
        .iter()
        .map(|&[lo, hi]| {
            let straddles = lo < 0.0 && hi > 0.0;
            changed |= straddles;
            match (straddles, positive) {
                (true, true) => [0.0, hi],
                (true, false) => [lo, 0.0],
                (false, _) => [lo, hi],
            }
        })
        .collect();
    changed.then_some(half)
}

/// One Serial-Refine search on a clone of `objective`.
fn refine(
    objective: &ExpectedPower,
    order: &[usize],
    bounds: &[[f64; 2]],
    settings: &SerialRefine,
    start: Start,
    method: NodeMethod,
) -> Result<Candidate> {
    let mut objective = objective.clone();
    let (yaw_deg, objective_w, _) =
        serial_refine::search(&mut objective, order, bounds, settings, start)?;
    Ok(Candidate {
        yaw_deg,
        objective_w,
        method,
    })
}

/// The node's candidates (its independent ones and, after a predecessor, the one that
/// continues from it) and the one the table holds.
fn choose(
    ev: &mut FarmEvaluator,
    node: &Independent,
    previous: Option<&[f64]>,
    sigma: f64,
    tolerance_pct: f64,
) -> Result<NodeReport> {
    let mut candidates = node.candidates.clone();
    if let Some(previous) = previous {
        match &node.kind {
            Kind::SerialRefine(s) => {
                let (order, bounds) = serial_refine::prepare(ev, s, None)?;
                let objective = ExpectedPower::new(ev, sigma)?;
                candidates.push(refine(
                    &objective,
                    &order,
                    &bounds,
                    s,
                    Start::around(previous, &bounds, s),
                    NodeMethod::SerialRefineContinued,
                )?);
            }
            Kind::BruteForce(b) => {
                let floor = tolerance_floor(best_w(&candidates), tolerance_pct);
                if let Some((yaw_deg, objective_w)) =
                    brute::brute_force_nearest(ev, b, previous, floor)?
                {
                    candidates.push(Candidate {
                        yaw_deg,
                        objective_w,
                        method: NodeMethod::BruteForceNearest,
                    });
                }
            }
        }
    }
    let chosen = match previous {
        None => first_best(&candidates),
        Some(previous) => nearest(&candidates, previous, tolerance_pct),
    };
    Ok(NodeReport { candidates, chosen })
}

/// The lowest objective within `tolerance_pct` of `best_w`.
fn tolerance_floor(best_w: f64, tolerance_pct: f64) -> f64 {
    best_w - best_w.abs() * tolerance_pct / 100.0
}

fn best_w(candidates: &[Candidate]) -> f64 {
    candidates
        .iter()
        .map(|c| c.objective_w)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The first candidate with the highest objective.
fn first_best(candidates: &[Candidate]) -> usize {
    let mut best = 0;
    for (i, c) in candidates.iter().enumerate() {
        if c.objective_w > candidates[best].objective_w {
            best = i;
        }
    }
    best
}

/// Among the candidates within `tolerance_pct` of the best, the one nearest `previous`
/// ([`continuity_key`]); on a tie the higher objective, then the first.
#[allow(
    clippy::float_cmp,
    reason = "a tie is exactly the same key; near-equal distances are not ties"
)]
fn nearest(candidates: &[Candidate], previous: &[f64], tolerance_pct: f64) -> usize {
    let floor = tolerance_floor(best_w(candidates), tolerance_pct);
    let mut chosen = first_best(candidates);
    let mut chosen_key = continuity_key(previous, &candidates[chosen].yaw_deg);
    for (i, c) in candidates.iter().enumerate() {
        if c.objective_w < floor {
            continue;
        }
        let key = continuity_key(previous, &c.yaw_deg);
        if prefers(key, chosen_key)
            || (key == chosen_key && c.objective_w > candidates[chosen].objective_w)
        {
            chosen = i;
            chosen_key = key;
        }
    }
    chosen
}

/// The node's [`Optimum`] at the chosen `yaw_deg`: objective at zero yaw and there, wake
/// centres at the nominal direction.
fn finish_node(
    ev: &mut FarmEvaluator,
    yaw_deg: Vec<f64>,
    sigma: f64,
    wake_centre_distance_m: Option<f64>,
) -> Result<Optimum> {
    let mut objective = ExpectedPower::new(ev, sigma)?;
    let baseline = objective.value_w(&vec![0.0; yaw_deg.len()])?;
    let value = objective.value_w(&yaw_deg)?;
    finish_with(
        ev,
        yaw_deg,
        baseline,
        Some(value),
        wake_centre_distance_m,
        0,
    )
}

/// The direction axis covers the circle when its wrap gap (last → first + 360°) is no wider
/// than its widest interior step (docs/yaw-table-format.md; farm-controller reads it so).
fn is_periodic(directions_deg: &[f64]) -> bool {
    let n = directions_deg.len();
    if n < 2 {
        return false;
    }
    let widest_step = directions_deg
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(0.0, f64::max);
    directions_deg[0] + 360.0 - directions_deg[n - 1] <= widest_step + 1e-9
}

/// The document: nested `[direction][speed][TI]` arrays and the provenance.
fn assemble(
    farm: &Farm,
    model: &FarmModel,
    axes: &TableAxes,
    method: &Method,
    options: &TableOptions,
    optima: &[Optimum],
    reports: &[NodeReport],
) -> Result<YawTable> {
    let (nd, ns, nt) = (
        axes.wind_directions_deg.len(),
        axes.wind_speeds_mps.len(),
        axes.turbulence_intensities.len(),
    );
    fn cube<T>(nd: usize, ns: usize, nt: usize, f: impl Fn(usize) -> T) -> Vec<Vec<Vec<T>>> {
        (0..nd)
            .map(|d| {
                (0..ns)
                    .map(|s| (0..nt).map(|t| f((d * ns + s) * nt + t)).collect())
                    .collect()
            })
            .collect()
    }
    let mut provenance = serde_json::Map::new();
    let names: Vec<&str> = farm
        .turbine_types()
        .iter()
        .map(|t| t.name.as_str())
        .collect();
    provenance.insert("turbine_type".into(), names.join(",").into());
    provenance.insert("wake_model".into(), model.wake.name().into());
    // wakesteer's model extensions, where they change the model.
    for (key, value) in [
        ("deflection_gain", model.deflection_gain),
        ("expansion_scale", model.expansion_scale),
    ] {
        #[allow(clippy::float_cmp, reason = "recorded unless exactly the default")]
        if value != 1.0 {
            provenance.insert(key.into(), value.into());
        }
    }
    provenance.insert("method".into(), method.name().into());
    match method {
        Method::BruteForce(b) => {
            provenance.insert("step_deg".into(), b.step_deg.into());
            provenance.insert("tie_rows".into(), b.tie_rows.into());
            if let Some(r) = b.refine_step_deg {
                provenance.insert("refine_step_deg".into(), r.into());
            }
        }
        Method::SerialRefine(s) => {
            provenance.insert("ny_passes".into(), serde_json::json!(s.ny_passes));
        }
    }
    if let Some(a) = &options.abreast {
        provenance.insert(
            "abreast_brute_force".into(),
            serde_json::json!({
                "step_deg": a.settings.step_deg,
                "row_tolerance_m": a.settings.row_tolerance_m,
                "refine_step_deg": a.settings.refine_step_deg,
                "max_combinations": a.max_combinations,
            }),
        );
    }
    let table = YawTable {
        format: FORMAT.into(),
        version: VERSION,
        turbine_names: (1..=farm.len()).map(|k| format!("T{k}")).collect(),
        wind_directions_deg: axes.wind_directions_deg.clone(),
        wind_speeds_mps: axes.wind_speeds_mps.clone(),
        turbulence_intensities: axes.turbulence_intensities.clone(),
        wake_centre_distance_m: optima[0].wake_centre_distance_m,
        yaw_deg: cube(nd, ns, nt, |i| optima[i].yaw_deg.clone()),
        wake_centre_m: cube(nd, ns, nt, |i| optima[i].wake_centre_m.clone()),
        farm_power_w: cube(nd, ns, nt, |i| optima[i].farm_power_w),
        baseline_farm_power_w: cube(nd, ns, nt, |i| optima[i].baseline_farm_power_w),
        direction_std_deg: options.direction_std_deg,
        continuity_tolerance_pct: options.continuity_tolerance_pct,
        node_method: Some(cube(nd, ns, nt, |i| reports[i].chosen().method)),
        provenance,
    };
    table.validate()?;
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::{NodeMethod, one_sign};

    #[test]
    fn node_method_names_are_what_the_file_writes() {
        use NodeMethod::*;
        for m in [
            SerialRefine,
            SerialRefinePositive,
            SerialRefineNegative,
            SerialRefineContinued,
            BruteForce,
            BruteForceNearest,
        ] {
            assert_eq!(serde_json::to_value(m).unwrap(), m.name());
        }
    }

    #[test]
    fn halves_cut_only_ranges_that_straddle_zero() {
        let b = [[-40.0, 40.0], [0.0, 25.0], [-10.0, -5.0]];
        assert_eq!(
            one_sign(&b, true).unwrap(),
            [[0.0, 40.0], [0.0, 25.0], [-10.0, -5.0]]
        );
        assert_eq!(
            one_sign(&b, false).unwrap(),
            [[-40.0, 0.0], [0.0, 25.0], [-10.0, -5.0]]
        );
        assert_eq!(one_sign(&b[1..], true), None);
    }
}
