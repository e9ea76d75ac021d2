//! The sweep's outputs: `sweep.json`, `sweep.csv`, one PNG per family (`sweep_<family>.png`)
//! and the Markdown table with the targets' verdicts.

use std::path::Path;

use plotters::prelude::*;

use super::stats::{self, Verdict};
use super::{Row, Scenario, Setpoints, SweepResult};
use crate::error::{Result, StudyError};
use crate::report::{csv_cell, ensure_parent, write_text};

/// A variant's parameter as its family varies it (the x tick of its plot): the study's own
/// value on a row of another family, so the neutral row reads as the family's zero point.
pub fn parameter_label(scenario: Scenario, r: &Row) -> String {
    let p = &r.params;
    match scenario {
        Scenario::Crosswind => format!("{:+.2} m/s", p.cross_wind_mps),
        Scenario::Mismatch => format!("deflection ×{}", p.deflection_scale),
        Scenario::RecoveryMismatch => format!("expansion ×{}", p.expansion_scale),
        Scenario::VaneBias => format!("vane {:+}°", p.vane_bias_deg),
        Scenario::LidarDropout => format!("scan dropout {}", p.dropout_probability),
        Scenario::Conditions => format!("{} m/s, TI {}", p.wind_speed_mps, p.turbulence_intensity),
        Scenario::DirectionDrift => match p.drift {
            None => "no drift".into(),
            Some(d) if d.kind == "ou" => format!(
                "OU {}° / {} s",
                d.std_deg.unwrap_or(f64::NAN),
                d.time_scale_s.unwrap_or(f64::NAN)
            ),
            Some(d) => format!(
                "ramp {}° / {} s",
                d.ramp_deg.unwrap_or(f64::NAN),
                d.ramp_s.unwrap_or(f64::NAN)
            ),
        },
    }
}

/// The number a family varies (`None` for the drifts and conditions, which have no one
/// axis): its plot's categories stand in its order.
fn parameter_value(scenario: Scenario, r: &Row) -> Option<f64> {
    let p = &r.params;
    match scenario {
        Scenario::Crosswind => Some(p.cross_wind_mps),
        Scenario::Mismatch => Some(p.deflection_scale),
        Scenario::RecoveryMismatch => Some(p.expansion_scale),
        Scenario::VaneBias => Some(p.vane_bias_deg),
        Scenario::LidarDropout => Some(p.dropout_probability),
        Scenario::Conditions | Scenario::DirectionDrift => None,
    }
}

/// A row's variant, family and parameter (`crosswind +0.50 m/s`).
pub fn variant_label(r: &Row) -> String {
    format!("{} {}", r.scenario.key(), parameter_label(r.scenario, r))
}

/// Writes `sweep.json`, `sweep.csv` and `sweep_<family>.png` for every family into `dir`.
pub fn write_outputs(dir: &Path, result: &SweepResult) -> Result<()> {
    let json =
        serde_json::to_string_pretty(result).map_err(|e| StudyError::NoData(e.to_string()))?;
    write_text(&dir.join("sweep.json"), &(json + "\n"))?;
    write_csv(&dir.join("sweep.csv"), &result.rows)?;
    let mut families: Vec<Scenario> = result.rows.iter().map(|r| r.scenario).collect();
    families.dedup();
    for family in families {
        gain_plot(
            &dir.join(format!("sweep_{}.png", family.key())),
            family,
            &result.rows,
        )?;
    }
    Ok(())
}

fn write_csv(path: &Path, rows: &[Row]) -> Result<()> {
    ensure_parent(path)?;
    let err = |e: csv::Error| StudyError::Report {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut w = csv::Writer::from_path(path).map_err(err)?;
    w.write_record([
        "scenario",
        "cross_wind_mps",
        "deflection_scale",
        "expansion_scale",
        "vane_bias_deg",
        "dropout_probability",
        "wind_speed_mps",
        "turbulence_intensity",
        "drift_kind",
        "drift_std_deg",
        "drift_time_scale_s",
        "drift_ramp_deg",
        "drift_ramp_s",
        "drift_start_time_s",
        "yaw_reference",
        "setpoints",
        "controller",
        "seeds",
        "energy_mwh_mean",
        "energy_mwh_std",
        "gain_pct_mean",
        "gain_pct_std",
        "gain_pct_sem",
        "oracle_fraction",
        "wake_bias_flow_m_mean",
        "wake_bias_reference_m_mean",
        "wake_error_rms_flow_m_mean",
        "wake_error_rms_reference_m_mean",
        "yaw_travel_deg_mean",
        "time_at_bound_pct",
    ])
    .map_err(err)?;
    let opt = |v: Option<f64>| v.map_or(String::new(), csv_cell);
    for r in rows {
        let p = &r.params;
        let d = p.drift;
        let drift = |f: fn(&super::DriftRow) -> Option<f64>| opt(d.as_ref().and_then(f));
        w.write_record([
            r.scenario.key().to_string(),
            csv_cell(p.cross_wind_mps),
            csv_cell(p.deflection_scale),
            csv_cell(p.expansion_scale),
            csv_cell(p.vane_bias_deg),
            csv_cell(p.dropout_probability),
            csv_cell(p.wind_speed_mps),
            csv_cell(p.turbulence_intensity),
            d.map_or(String::new(), |d| d.kind.to_string()),
            drift(|d| d.std_deg),
            drift(|d| d.time_scale_s),
            drift(|d| d.ramp_deg),
            drift(|d| d.ramp_s),
            drift(|d| d.start_time_s),
            p.yaw_reference.key().to_string(),
            r.setpoints.map_or("", Setpoints::key).to_string(),
            r.controller.key().to_string(),
            r.seeds.to_string(),
            csv_cell(r.energy_mwh_mean),
            csv_cell(r.energy_mwh_std),
            csv_cell(r.gain_pct_mean),
            csv_cell(r.gain_pct_std),
            csv_cell(r.gain_pct_sem),
            opt(r.oracle_fraction),
            opt(r.wake_bias_flow_m_mean),
            opt(r.wake_bias_reference_m_mean),
            opt(r.wake_error_rms_flow_m_mean),
            opt(r.wake_error_rms_reference_m_mean),
            csv_cell(r.yaw_travel_deg_mean),
            csv_cell(r.time_at_bound_pct),
        ])
        .map_err(err)?;
    }
    w.flush().map_err(|e| StudyError::Io {
        path: path.to_path_buf(),
        error: e,
    })?;
    Ok(())
}

/// A row's series in its family's plot: the controller, with its set-point source where
/// that is not the plant's own open-loop run.
fn series_name(r: &Row) -> String {
    match r.setpoints {
        Some(Setpoints::Model) => format!("{} (model set-points)", r.controller.key()),
        _ => r.controller.key().to_string(),
    }
}

/// Gain over BL (mean ± 1 standard error) for each variant of `family`, one series per
/// controller and set-point source; the study's own rows (cross-wind 0, no drift) stand
/// first as the family's neutral point when the sweep ran them.
fn gain_plot(path: &Path, family: Scenario, rows: &[Row]) -> Result<()> {
    ensure_parent(path)?;
    let err = |e: String| StudyError::Report {
        path: path.to_path_buf(),
        message: e,
    };
    #[allow(
        clippy::float_cmp,
        reason = "0 is the configured value for no cross-wind, copied unchanged"
    )]
    let neutral_variant = rows
        .iter()
        .find(|r| {
            family != Scenario::Crosswind
                && r.scenario == Scenario::Crosswind
                && r.params.cross_wind_mps == 0.0
        })
        .map(|r| r.variant);
    let members = |r: &&Row| {
        (r.scenario == family || Some(r.variant) == neutral_variant)
            && r.controller != super::SweepController::Bl
    };
    let shown: Vec<&Row> = rows.iter().filter(members).collect();
    // (variant, its value on the family's axis, its tick), in the axis' order.
    let mut categories: Vec<(usize, Option<f64>, String)> = Vec::new();
    let mut series: Vec<String> = Vec::new();
    for r in &shown {
        if !categories.iter().any(|c| c.0 == r.variant) {
            categories.push((
                r.variant,
                parameter_value(family, r),
                parameter_label(family, r),
            ));
        }
        let name = series_name(r);
        if !series.contains(&name) {
            series.push(name);
        }
    }
    categories.sort_by(|a, b| match (a.1, b.1) {
        (Some(x), Some(y)) => x.total_cmp(&y),
        _ => std::cmp::Ordering::Equal,
    });
    let variants: Vec<usize> = categories.iter().map(|c| c.0).collect();
    let ticks: Vec<String> = categories.into_iter().map(|c| c.2).collect();
    let Some((lo, hi)) = crate::report::finite_range(shown.iter().flat_map(|r| {
        [
            r.gain_pct_mean - r.gain_pct_sem,
            r.gain_pct_mean + r.gain_pct_sem,
        ]
    })) else {
        return Ok(());
    };
    let pad = 0.05 * (hi - lo);
    let n = variants.len() as f64;
    let root = BitMapBackend::new(path, (1100, 620)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "sweep, {}: energy gain over BL (paired runs), mean ± SEM",
                family.key()
            ),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..(n - 0.5), (lo - pad)..(hi + pad))
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_labels(variants.len())
        .x_label_formatter(&|x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                ticks.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .y_desc("gain over BL (%)")
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let colours = [
        BLUE,
        RED,
        GREEN,
        MAGENTA,
        BLACK,
        CYAN,
        RGBColor(230, 140, 0),
        RGBColor(120, 60, 160),
        RGBColor(120, 120, 120),
        RGBColor(0, 120, 90),
    ];
    let spread = 0.6 / series.len().max(1) as f64;
    for (i, name) in series.iter().enumerate() {
        let colour = colours[i % colours.len()];
        // A small horizontal offset per series keeps the error bars apart.
        let dx = (i as f64 - 0.5 * (series.len() as f64 - 1.0)) * spread;
        let pts: Vec<(f64, f64, f64)> = variants
            .iter()
            .enumerate()
            .filter_map(|(k, v)| {
                shown
                    .iter()
                    .find(|r| r.variant == *v && series_name(r) == *name)
                    .map(|r| (k as f64 + dx, r.gain_pct_mean, r.gain_pct_sem))
            })
            .collect();
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|p| (p.0, p.1)),
                colour.stroke_width(2),
            ))
            .map_err(|e| err(e.to_string()))?
            .label(name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(pts.iter().map(|p| {
                PathElement::new(
                    vec![(p.0, p.1 - p.2), (p.0, p.1 + p.2)],
                    colour.stroke_width(1),
                )
            }))
            .map_err(|e| err(e.to_string()))?;
        chart
            .draw_series(
                pts.iter()
                    .map(|p| Circle::new((p.0, p.1), 3, colour.filled())),
            )
            .map_err(|e| err(e.to_string()))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

fn opt_cell(v: Option<f64>, precision: usize) -> String {
    v.map_or("–".to_string(), |v| format!("{v:.precision$}"))
}

/// The rows as a Markdown table, then the targets' verdicts and what the antithetic pairs
/// bought.
pub fn table_text(result: &SweepResult) -> String {
    let mut t = String::from(
        "| variant | set-points | controller | energy (MWh) | gain over BL (%) | of oracle | \
         bias flow / ref. (m) | RMS flow / ref. (m) | yaw travel (deg) | at bound (%) |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in &result.rows {
        t += &format!(
            "| {} | {} | {} | {:.3} ± {:.3} | {:+.2} ± {:.2} | {} | {} / {} | {} / {} | {:.0} | {:.1} |\n",
            variant_label(r),
            r.setpoints.map_or("–", Setpoints::key),
            r.controller.key(),
            r.energy_mwh_mean,
            r.energy_mwh_std,
            r.gain_pct_mean,
            r.gain_pct_sem,
            opt_cell(r.oracle_fraction, 2),
            opt_cell(r.wake_bias_flow_m_mean, 1),
            opt_cell(r.wake_bias_reference_m_mean, 1),
            opt_cell(r.wake_error_rms_flow_m_mean, 1),
            opt_cell(r.wake_error_rms_reference_m_mean, 1),
            r.yaw_travel_deg_mean,
            r.time_at_bound_pct,
        );
    }
    t += "\ngain: mean ± standard error over the runs' pair means (± std over runs in \
          sweep.json's gain_pct_std)\n\ntargets (missed only beyond 2 SEM):\n";
    for v in &result.targets {
        t += &verdict_line(v);
        t.push('\n');
    }
    let met = result.targets.iter().filter(|v| v.met).count();
    t += &format!("{met} of {} targets met\n", result.targets.len());
    for v in &result.variance_reduction {
        t += &format!(
            "antithetic pairs, {}: the variance of a pair mean is {:.2} × two independent runs' \
             ({} rows)\n",
            v.scenario.map_or("all families", Scenario::key),
            v.variance_ratio,
            v.rows
        );
    }
    t
}

/// One verdict with its numbers.
pub fn verdict_line(v: &Verdict) -> String {
    let (what, unit) = match v.target {
        "best_vs_oracle" => (format!("≥ {} × oracle", stats::ORACLE_SHARE), "%"),
        "ffa_vs_feedforward" => (format!("≥ best FF − {} pp", stats::FFA_TOLERANCE_PP), "%"),
        "ffa_beyond_feedforward" => (format!("≥ best FF + {} pp", stats::FFA_MARGIN_PP), "%"),
        _ => ("< FF's bias".to_string(), " m"),
    };
    format!(
        "{} {}: {} {:+.2}{unit} {what} = {:+.2}{unit} (difference {:+.2} ± {:.2} SEM)",
        if v.met { "met   " } else { "MISSED" },
        v.variant,
        v.subject,
        v.value,
        v.threshold,
        v.value - v.threshold,
        v.sem,
    )
}
