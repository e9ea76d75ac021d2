//! Reports: CSV time series and PNG line plots (plotters), written under `out/`.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::error::{Result, StudyError};

/// One named line of a plot.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// (x, y) points; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// Dashed (e.g. a weight bound) or solid.
    pub dashed: bool,
}

fn report_err(path: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Report {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Creates the parent directory of `path`.
pub fn ensure_parent(path: &Path) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|error| StudyError::Io {
            path: dir.to_path_buf(),
            error,
        })?;
    }
    Ok(())
}

/// A line plot to `path` (PNG, 1000×560); `log_x` puts x on a log scale.
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
    log_x: bool,
) -> Result<()> {
    ensure_parent(path)?;
    let finite = || {
        series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log_x || *x > 0.0))
    };
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in finite() {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 >= x1 {
        x1 = x0 + 1.0;
    }
    if y0 >= y1 {
        (y0, y1) = (y0 - 1.0, y0 + 1.0);
    }
    let pad = 0.05 * (y1 - y0);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let root = BitMapBackend::new(path, (1000, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| report_err(path, e))?;
    let colours = [BLUE, RED, GREEN, MAGENTA, BLACK, CYAN];
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .draw()
                .map_err(|e| report_err(path, e))?;
            for (i, s) in series.iter().enumerate() {
                let colour = colours[i % colours.len()];
                // Split at non-finite points so gaps stay gaps.
                let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
                for &(x, y) in &s.points {
                    if x.is_finite() && y.is_finite() && (!log_x || x > 0.0) {
                        runs.last_mut().expect("non-empty").push((x, y));
                    } else if !runs.last().expect("non-empty").is_empty() {
                        runs.push(Vec::new());
                    }
                }
                let mut first = true;
                for run in runs.into_iter().filter(|r| !r.is_empty()) {
                    let style = colour.stroke_width(2);
                    let drawn = if s.dashed {
                        chart.draw_series(DashedLineSeries::new(run, 6, 4, style))
                    } else {
                        chart.draw_series(LineSeries::new(run, style))
                    }
                    .map_err(|e| report_err(path, e))?;
                    if first {
                        drawn.label(s.label).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                        });
                        first = false;
                    }
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| report_err(path, e))?;
        }};
    }
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70);
    if log_x {
        draw!(
            builder
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(|e| report_err(path, e))?
        );
    } else {
        draw!(
            builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| report_err(path, e))?
        );
    }
    root.present().map_err(|e| report_err(path, e))?;
    Ok(())
}

/// A heat map of a scalar field on a regular grid (row-major, y slow) to `path` (PNG).
pub fn heat_map(path: &Path, title: &str, x_m: &[f64], y_m: &[f64], values: &[f64]) -> Result<()> {
    ensure_parent(path)?;
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let (nx, ny) = (x_m.len(), y_m.len());
    if nx < 2 || ny < 2 || values.len() != nx * ny {
        return Err(report_err(path, "grid and values do not match"));
    }
    let root = BitMapBackend::new(path, (1000, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| report_err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x_m[0]..x_m[nx - 1], y_m[0]..y_m[ny - 1])
        .map_err(|e| report_err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()
        .map_err(|e| report_err(path, e))?;
    let (dx, dy) = (x_m[1] - x_m[0], y_m[1] - y_m[0]);
    let span = (hi - lo).max(1e-9);
    chart
        .draw_series((0..ny).flat_map(|j| {
            (0..nx).map(move |i| {
                let v = ((values[j * nx + i] - lo) / span).clamp(0.0, 1.0);
                // Blue (slow) to yellow (fast).
                let colour = RGBColor(
                    (255.0 * v) as u8,
                    (255.0 * v.sqrt() * 0.9) as u8,
                    (255.0 * (1.0 - v)) as u8,
                );
                Rectangle::new(
                    [(x_m[i], y_m[j]), (x_m[i] + dx, y_m[j] + dy)],
                    colour.filled(),
                )
            })
        }))
        .map_err(|e| report_err(path, e))?;
    root.present().map_err(|e| report_err(path, e))?;
    Ok(())
}

/// Writes a CSV with a header and one row per index of the equally long `columns`.
pub fn write_csv(path: &Path, header: &[String], columns: &[&[f64]]) -> Result<()> {
    ensure_parent(path)?;
    let mut w = csv::Writer::from_path(path).map_err(|e| report_err(path, e))?;
    w.write_record(header).map_err(|e| report_err(path, e))?;
    let rows = columns.iter().map(|c| c.len()).min().unwrap_or(0);
    let mut row = Vec::with_capacity(columns.len());
    for i in 0..rows {
        row.clear();
        row.extend(columns.iter().map(|c| csv_cell(c[i])));
        w.write_record(&row).map_err(|e| report_err(path, e))?;
    }
    w.flush().map_err(|e| report_err(path, e))?;
    Ok(())
}

/// A CSV cell: the number, or empty where the value does not exist (NaN or infinite), so a
/// spreadsheet or pandas reads a missing value rather than the text `NaN` (issue 13).
pub fn csv_cell(v: f64) -> String {
    if v.is_finite() {
        v.to_string()
    } else {
        String::new()
    }
}

/// A printed-table cell: `v` with `precision` decimals right-aligned in `width`, or `-` where
/// the value does not exist (NaN or infinite).
pub fn table_cell(v: f64, width: usize, precision: usize) -> String {
    if v.is_finite() {
        format!("{v:>width$.precision$}")
    } else {
        format!("{:>width$}", "-")
    }
}

/// The finite range (min, max) of `values`, widened to ±1 around a single value; `None` when
/// no value is finite (a plot axis to infinity never finishes drawing its mesh).
pub fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        None
    } else if lo < hi {
        Some((lo, hi))
    } else {
        Some((lo - 1.0, lo + 1.0))
    }
}

/// Writes `text` to `path`, creating its directory.
pub fn write_text(path: &Path, text: &str) -> Result<PathBuf> {
    ensure_parent(path)?;
    std::fs::write(path, text).map_err(|error| StudyError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    Ok(path.to_path_buf())
}

#[cfg(test)]
mod missing_value_tests {
    use super::{csv_cell, finite_range, table_cell};

    #[test]
    fn a_missing_value_is_empty_in_csv_and_a_dash_in_a_table() {
        assert_eq!(csv_cell(1.5), "1.5");
        assert_eq!(csv_cell(f64::NAN), "");
        assert_eq!(table_cell(1.5, 6, 2), "  1.50");
        assert_eq!(table_cell(f64::NAN, 6, 2), "     -");
    }

    #[test]
    fn the_range_of_no_finite_value_is_none() {
        assert_eq!(finite_range([f64::NAN, f64::INFINITY]), None);
        assert_eq!(finite_range([2.0, f64::NAN]), Some((1.0, 3.0)));
        assert_eq!(finite_range([2.0, 5.0]), Some((2.0, 5.0)));
    }
}
