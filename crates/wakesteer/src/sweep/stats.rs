//! The sweep's statistics: a row from its runs, the standard errors over antithetic pairs,
//! what the pairs bought, and the targets (issue 24 item 6) evaluated on the rows.
//!
//! A row's runs come in seed order: with antithetic pairs, runs 2i and 2i + 1 are seed i as
//! drawn and negated. Every comparison between two controllers is paired
//! run by run (the same seed, pair member and variant), and a target counts as missed only
//! when the paired difference is beyond 2 standard errors on the wrong side.

use lidar_fit::Frame;
use serde::Serialize;

use super::{Params, Row, RunMetrics, Scenario, SeedEnergy, Setpoints, SweepController};

/// The share of the oracle's gain the best other controller must reach (issue 24 item 6).
pub const ORACLE_SHARE: f64 = 0.8;
/// How far below the better of FF and FFS `ffa` may fall in any variant (pp).
pub const FFA_TOLERANCE_PP: f64 = 0.5;
/// How far above both `ffa` must be in the mismatch and vane-bias variants (pp).
pub const FFA_MARGIN_PP: f64 = 2.0;
/// The FF bias above which each FB row's bias must be below FF's (m).
pub const BIAS_FLOOR_M: f64 = 3.0;
/// A target is missed only beyond this many standard errors.
pub const SEM_MARGIN: f64 = 2.0;

/// Mean and sample standard deviation (0 for fewer than two values).
pub fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, v.sqrt())
}

/// The standard error of the mean of `x`: over the pair means (x₂ᵢ + x₂ᵢ₊₁) / 2 when
/// `antithetic`, else over the values.
pub fn sem(x: &[f64], antithetic: bool) -> f64 {
    let means: Vec<f64>;
    let values = if antithetic {
        means = pair_means(x);
        &means
    } else {
        x
    };
    mean_std(values).1 / (values.len() as f64).sqrt()
}

fn pair_means(x: &[f64]) -> Vec<f64> {
    x.chunks_exact(2).map(|p| 0.5 * (p[0] + p[1])).collect()
}

/// What [`row`] is made from.
pub(crate) struct RowInput<'a> {
    /// The frame a controller with feedback holds ([`Row::held_frame`]).
    pub held_frame: Option<Frame>,
    pub scenario: Scenario,
    pub params: Params,
    pub setpoints: Option<Setpoints>,
    pub controller: SweepController,
    pub variant: usize,
    /// (seed, antithetic) of every run, in run order.
    pub runs: &'a [(u64, bool)],
    pub own: Vec<RunMetrics>,
    /// BL's runs of the same variant, in the same order.
    pub baseline: &'a [RunMetrics],
    pub antithetic: bool,
}

fn mean_of(x: impl Iterator<Item = f64>) -> f64 {
    mean_std(&x.collect::<Vec<_>>()).0
}

/// The mean of the values present (`None` if none is).
fn mean_present(x: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let v: Vec<f64> = x.flatten().collect();
    (!v.is_empty()).then(|| mean_std(&v).0)
}

/// A row from its runs, its gains paired with BL's run by run (no oracle fraction yet:
/// [`set_oracle_fractions`]).
pub(crate) fn row(input: RowInput<'_>) -> Row {
    let own = &input.own;
    let energies: Vec<f64> = own.iter().map(|m| m.energy_mwh).collect();
    let gains = gains_pct(own, input.baseline);
    let (e, es) = mean_std(&energies);
    let (g, gs) = mean_std(&gains);
    // A feedback's figures in the frame it holds only: in the other, a feedback holding the
    // reference frame is by design off the flow frame's set-points (and the reverse).
    let tracked = |frame: Frame, figure: fn(&RunMetrics, Frame) -> Option<f64>| {
        if input.held_frame.is_some_and(|held| held != frame) {
            return None;
        }
        mean_present(own.iter().map(|m| figure(m, frame)))
    };
    Row {
        scenario: input.scenario,
        params: input.params,
        setpoints: input.setpoints,
        controller: input.controller,
        seeds: own.len() as u64,
        energy_mwh_mean: e,
        energy_mwh_std: es,
        energy_mwh_by_seed: input
            .runs
            .iter()
            .zip(&energies)
            .map(|(&(seed, antithetic), &energy_mwh)| SeedEnergy {
                seed,
                antithetic,
                energy_mwh,
            })
            .collect(),
        gain_pct_mean: g,
        gain_pct_std: gs,
        gain_pct_sem: sem(&gains, input.antithetic),
        oracle_fraction: None,
        wake_bias_flow_m_mean: tracked(Frame::Flow, RunMetrics::bias_m),
        wake_bias_reference_m_mean: tracked(Frame::Reference, RunMetrics::bias_m),
        wake_error_rms_flow_m_mean: tracked(Frame::Flow, RunMetrics::rms_m),
        wake_error_rms_reference_m_mean: tracked(Frame::Reference, RunMetrics::rms_m),
        yaw_travel_deg_mean: mean_of(own.iter().map(|m| m.figures.yaw_travel_deg)),
        time_at_bound_pct: mean_of(own.iter().map(|m| m.figures.time_at_bound_pct)),
        variant: input.variant,
        held_frame: input.held_frame,
        runs: input.own,
    }
}

/// Every run's gain over BL's same run (%).
fn gains_pct(own: &[RunMetrics], baseline: &[RunMetrics]) -> Vec<f64> {
    own.iter()
        .zip(baseline)
        .map(|(o, b)| 100.0 * (o.energy_mwh / b.energy_mwh - 1.0))
        .collect()
}

/// Every row's gain over the oracle's of its variant, where the oracle gains (> 0); BL and
/// the oracle itself get none.
pub(crate) fn set_oracle_fractions(rows: &mut [Row]) {
    let oracle: Vec<(usize, f64)> = rows
        .iter()
        .filter(|r| r.controller == SweepController::Oracle)
        .map(|r| (r.variant, r.gain_pct_mean))
        .collect();
    for r in rows.iter_mut() {
        if matches!(r.controller, SweepController::Bl | SweepController::Oracle) {
            continue;
        }
        r.oracle_fraction = oracle
            .iter()
            .find(|(v, _)| *v == r.variant)
            .filter(|(_, g)| *g > 0.0)
            .map(|(_, g)| r.gain_pct_mean / g);
    }
}

/// What the antithetic pairs bought over a set of rows: the variance of a pair mean of the
/// gain over what two independent runs' mean would have (1 = nothing, < 1 = less), pooled.
///
/// Per row, with m_i the pair means and d_i = (x_2i − x_2i+1)/2 the half-differences of the
/// gains, s²(m) estimates σ²(1 + ρ)/2 and Σ d_i²/P estimates σ²(1 − ρ)/2 (both members have
/// the same distribution, so E d = 0); their sum estimates σ², and the ratio is
/// 2 s²(m) / (s²(m) + Σd²/P), pooled over rows as sums.
#[derive(Debug, Clone, Serialize)]
pub struct VarianceReduction {
    /// The family; `None` (null) for every row together.
    pub scenario: Option<Scenario>,
    /// Rows pooled (every controller but BL, whose gain is 0).
    pub rows: usize,
    /// Variance of a pair mean over that of the mean of two independent runs.
    pub variance_ratio: f64,
}

pub(crate) fn variance_reduction(rows: &[Row]) -> Vec<VarianceReduction> {
    let baseline = |r: &Row| {
        rows.iter()
            .find(|b| b.variant == r.variant && b.controller == SweepController::Bl)
            .map(|b| gains_pct(&r.runs, &b.runs))
    };
    let mut families: Vec<Option<Scenario>> = Vec::new();
    for r in rows {
        if !families.contains(&Some(r.scenario)) {
            families.push(Some(r.scenario));
        }
    }
    families.push(None);
    families
        .into_iter()
        .filter_map(|family| {
            let (mut between, mut within, mut n) = (0.0, 0.0, 0usize);
            for r in rows.iter().filter(|r| {
                r.controller != SweepController::Bl && family.is_none_or(|f| f == r.scenario)
            }) {
                let Some(g) = baseline(r) else { continue };
                let m = pair_means(&g);
                let s2m = mean_std(&m).1.powi(2);
                let s2d = g
                    .chunks_exact(2)
                    .map(|p| (0.5 * (p[0] - p[1])).powi(2))
                    .sum::<f64>()
                    / m.len() as f64;
                between += s2m;
                within += s2d;
                n += 1;
            }
            (n > 0 && between + within > 0.0).then(|| VarianceReduction {
                scenario: family,
                rows: n,
                variance_ratio: 2.0 * between / (between + within),
            })
        })
        .collect()
}

/// One target in one variant, evaluated.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    /// Which target: `best_vs_oracle` (the best non-oracle controller ≥ 80 % of the oracle's
    /// gain), `ffa_vs_feedforward` (`ffa` ≥ max(FF, FFS) − 0.5 pp), `ffa_beyond_feedforward`
    /// (`ffa` ≥ max(FF, FFS) + 2 pp, mismatch and vane bias only), `fb_bias_below_ff` (an FB
    /// row's bias below its feedforward's in its frame, where that exceeds 3 m).
    pub target: &'static str,
    /// The family.
    pub scenario: Scenario,
    /// The variant (as the tables label it).
    pub variant: String,
    /// What is held to the target (a controller; for the bias, the FB row and its frame).
    pub subject: String,
    /// Its figure: a gain (%) or a bias (m), mean over runs.
    pub value: f64,
    /// What it is held against, mean over runs (e.g. 0.8 × the oracle's gain).
    pub threshold: f64,
    /// The standard error of the paired difference value − threshold.
    pub sem: f64,
    /// Whether the target holds: the difference on the right side, or on the wrong one by at
    /// most 2 standard errors.
    pub met: bool,
}

/// Every target the rows allow, variant by variant (a target whose controllers are not in
/// the sweep is not evaluated).
pub(crate) fn targets(rows: &[Row], antithetic: bool) -> Vec<Verdict> {
    let mut out = Vec::new();
    let mut variants: Vec<usize> = rows.iter().map(|r| r.variant).collect();
    variants.dedup();
    for v in variants {
        let in_v: Vec<&Row> = rows.iter().filter(|r| r.variant == v).collect();
        let Some(bl) = in_v.iter().find(|r| r.controller == SweepController::Bl) else {
            continue;
        };
        let gains = |r: &Row| gains_pct(&r.runs, &bl.runs);
        let named = |c: SweepController| in_v.iter().copied().find(|r| r.controller == c);
        let label = super::output::variant_label(bl);
        let verdict = |target, subject: String, value: &[f64], threshold: &[f64], higher| {
            let d: Vec<f64> = value.iter().zip(threshold).map(|(a, b)| a - b).collect();
            let (dm, s) = (mean_std(&d).0, sem(&d, antithetic));
            Verdict {
                target,
                scenario: bl.scenario,
                variant: label.clone(),
                subject,
                value: mean_std(value).0,
                threshold: mean_std(threshold).0,
                sem: s,
                met: if higher {
                    dm >= -SEM_MARGIN * s
                } else {
                    dm <= SEM_MARGIN * s
                },
            }
        };
        if let Some(oracle) = named(SweepController::Oracle) {
            let best = in_v
                .iter()
                .filter(|r| r.controller != SweepController::Oracle)
                .max_by(|a, b| a.gain_pct_mean.total_cmp(&b.gain_pct_mean));
            if let Some(best) = best {
                let share: Vec<f64> = gains(oracle).iter().map(|g| ORACLE_SHARE * g).collect();
                out.push(verdict(
                    "best_vs_oracle",
                    row_name(best),
                    &gains(best),
                    &share,
                    true,
                ));
            }
        }
        let feedforward = [named(SweepController::Ff), named(SweepController::Ffs)]
            .into_iter()
            .flatten()
            .max_by(|a, b| a.gain_pct_mean.total_cmp(&b.gain_pct_mean));
        if let (Some(ffa), Some(ff)) = (named(SweepController::Ffa), feedforward) {
            let mut checks = vec![("ffa_vs_feedforward", -FFA_TOLERANCE_PP)];
            if matches!(bl.scenario, Scenario::Mismatch | Scenario::VaneBias) {
                checks.push(("ffa_beyond_feedforward", FFA_MARGIN_PP));
            }
            for (target, offset) in checks {
                let threshold: Vec<f64> = gains(ff).iter().map(|g| g + offset).collect();
                out.push(verdict(
                    target,
                    format!("ffa vs {}", ff.controller.key()),
                    &gains(ffa),
                    &threshold,
                    true,
                ));
            }
        }
        // `ffa_fb` holds the adapted set-points, which `ffa` has none of to compare with:
        // issue 24 asks its rows, no target.
        let fb_rows = in_v
            .iter()
            .filter(|r| r.controller.feedback() && r.controller != SweepController::FfaFb);
        for fb in fb_rows {
            // The feedforward the feedback is around, on the same set-points.
            let ff_of = if fb.controller.case_and_frame().0.scheduled() {
                SweepController::Ffs
            } else {
                SweepController::Ff
            };
            let ff_key = ff_of.key();
            let Some(ff) = named(ff_of).filter(|ff| ff.setpoints == fb.setpoints) else {
                continue;
            };
            let frames = [(Frame::Flow, "flow"), (Frame::Reference, "reference")];
            for (frame, name) in frames
                .into_iter()
                .filter(|&(f, _)| fb.held_frame == Some(f))
            {
                let bias = |runs: &[RunMetrics]| -> Option<Vec<f64>> {
                    runs.iter().map(|m| m.bias_m(frame)).collect()
                };
                let (Some(own), Some(base)) = (bias(&fb.runs), bias(&ff.runs)) else {
                    continue;
                };
                if mean_std(&base).0 <= BIAS_FLOOR_M {
                    continue;
                }
                out.push(verdict(
                    "fb_bias_below_ff",
                    format!("{} ({name} frame) vs {ff_key}", row_name(fb)),
                    &own,
                    &base,
                    false,
                ));
            }
        }
    }
    out
}

/// A row's controller and, where a variant has more than one, its set-point source.
fn row_name(r: &Row) -> String {
    match r.setpoints {
        Some(Setpoints::Model) => format!("{} (model set-points)", r.controller.key()),
        _ => r.controller.key().to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The standard error of antithetic pairs is the one of their means: perfectly
    /// anticorrelated members leave none, and independent-looking values give std/√P.
    #[test]
    fn sem_over_pair_means() {
        assert_eq!(sem(&[1.0, -1.0, 3.0, -3.0], true), 0.0);
        let x = [1.0, 3.0, 5.0, 7.0];
        // Pair means 2 and 6: std 2√2, over √2 pairs.
        assert!((sem(&x, true) - 2.0).abs() < 1e-12);
        // Over the four values: std √(20/3), over √4.
        assert!((sem(&x, false) - (20.0f64 / 3.0).sqrt() / 2.0).abs() < 1e-12);
    }
}
