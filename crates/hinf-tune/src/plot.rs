//! Bode plots (plotters; PNG or SVG by the file extension): magnitude (dB) and phase (deg) on a
//! log frequency axis in Hz or rad/s, for any set of named curves (rational models with delay,
//! FRD data, inverse weights), and the mixed-sensitivity picture of the paper's figures:
//! |S| with 1/|W_S|, |T| with 1/|W_T| (when given) and |U| with 1/|W_U|.
//!
//! Models are sampled on the caller's grid (rad/s, as everywhere in the crate); FRD data are
//! drawn at their own frequencies inside the grid, never extrapolated. Points where a response
//! is zero or not finite leave a gap in the line instead of a made-up value.
//!
//! ```
//! use hinf_tune::plot::{self, Curve, FrequencyUnit};
//! use hinf_tune::{Problem, Structure, Tf};
//!
//! let g = Tf::new(&[-1.4], &[30.0, 1.0], 5.0)?;
//! let k = Structure::pi().controller(&[0.01, 0.005])?;
//! let grid = Problem::grid(1e-4, 10.0, 300);
//! let path = std::env::temp_dir().join("hinf_tune_doc_bode.svg");
//! plot::bode(&path, "G and K", FrequencyUnit::Hz, &grid,
//!            &[Curve::model("G", &g), Curve::model("K", &k)])?;
//! assert!(std::fs::read_to_string(&path)?.contains("K"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::f64::consts::PI;
use std::path::Path;

use faer::c64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::PlotError;
use crate::frd::{Frd, validate_axis};
use crate::synth::{ControlLaw, Plant, Weights};
use crate::tf::{FrequencyResponse, Tf};

/// The unit of the frequency axis (the grid itself is always given in rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrequencyUnit {
    /// Hertz (the published Bode data's unit).
    Hz,
    /// Radians per second (the weights' unit).
    RadPerSecond,
}

impl FrequencyUnit {
    fn to_axis(self, omega_rad_s: f64) -> f64 {
        match self {
            FrequencyUnit::Hz => omega_rad_s / (2.0 * PI),
            FrequencyUnit::RadPerSecond => omega_rad_s,
        }
    }

    fn axis_label(self) -> &'static str {
        match self {
            FrequencyUnit::Hz => "frequency (Hz)",
            FrequencyUnit::RadPerSecond => "frequency (rad/s)",
        }
    }
}

/// Where a curve's values come from.
#[derive(Clone, Copy)]
pub enum Source<'a> {
    /// Any model, sampled on the plot grid.
    Model(&'a dyn FrequencyResponse),
    /// Frequency-response data, drawn at its own frequencies inside the grid.
    Data(&'a Frd),
}

/// What is drawn of a curve's response z(jω).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// |z| and its (unwrapped) phase.
    Response,
    /// The bound gain/|z| of an inverse weight: magnitude only, dashed. With gain = κ it is the
    /// bound the design guarantees, |S| ≤ κ/|W_S|.
    InverseWeight {
        /// Scale of the bound (1 for the plain inverse weight).
        gain: f64,
    },
}

/// One named curve of a plot.
#[derive(Clone, Copy)]
pub struct Curve<'a> {
    /// Legend label.
    pub label: &'a str,
    /// The response.
    pub source: Source<'a>,
    /// What is drawn of it.
    pub kind: Kind,
}

impl<'a> Curve<'a> {
    /// A model's magnitude and phase.
    pub fn model(label: &'a str, model: &'a dyn FrequencyResponse) -> Self {
        Self {
            label,
            source: Source::Model(model),
            kind: Kind::Response,
        }
    }

    /// FRD data's magnitude and phase at its own frequencies.
    pub fn data(label: &'a str, frd: &'a Frd) -> Self {
        Self {
            label,
            source: Source::Data(frd),
            kind: Kind::Response,
        }
    }

    /// gain/|W| of a weight W (dashed, magnitude only).
    pub fn inverse_weight(label: &'a str, weight: &'a dyn FrequencyResponse, gain: f64) -> Self {
        Self {
            label,
            source: Source::Model(weight),
            kind: Kind::InverseWeight { gain },
        }
    }
}

/// A magnitude panel: a title and its curves.
#[derive(Clone)]
pub struct Panel<'a> {
    /// Panel caption.
    pub title: String,
    /// Curves drawn in it.
    pub curves: Vec<Curve<'a>>,
}

/// A curve sampled for drawing: x in the plot's unit, NaN where there is a gap.
struct Sampled {
    label: String,
    x: Vec<f64>,
    mag_db: Vec<f64>,
    phase_deg: Option<Vec<f64>>,
    style: Style,
    colour: usize,
}

/// How a line is drawn: solid (models), dashed (bounds) or markers (data points).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Style {
    Solid,
    Dashed,
    Markers,
}

/// A panel ready to draw.
struct PanelData {
    title: String,
    y_desc: &'static str,
    lines: Vec<Line>,
}

struct Line {
    label: String,
    points: Vec<(f64, f64)>,
    style: Style,
    colour: usize,
}

/// Colour-blind-safe line colours (Tableau 10), cycled per curve.
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(0, 0, 0),
];

fn db(z: c64) -> f64 {
    let m = z.norm();
    if m > 0.0 && m.is_finite() {
        20.0 * m.log10()
    } else {
        f64::NAN
    }
}

/// Unwraps phases (deg) in place across gaps, so a line never jumps by 360°.
fn unwrap_deg(phase_deg: &mut [f64]) {
    let mut prev: Option<f64> = None;
    for p in phase_deg.iter_mut().filter(|p| p.is_finite()) {
        if let Some(q) = prev {
            *p += 360.0 * ((q - *p) / 360.0).round();
        }
        prev = Some(*p);
    }
}

fn sample(
    curve: &Curve<'_>,
    omega_rad_s: &[f64],
    unit: FrequencyUnit,
    colour: usize,
) -> Result<Sampled, PlotError> {
    let (lo, hi) = (omega_rad_s[0], omega_rad_s[omega_rad_s.len() - 1]);
    let (omega, mut mag_db, mut phase_deg): (Vec<f64>, Vec<f64>, Vec<f64>) = match curve.source {
        Source::Model(m) => {
            let z: Vec<c64> = omega_rad_s.iter().map(|&w| m.response(w)).collect();
            let phase = z
                .iter()
                .map(|z| {
                    if z.re.is_finite() && z.im.is_finite() && z.norm() > 0.0 {
                        z.arg().to_degrees()
                    } else {
                        f64::NAN
                    }
                })
                .collect();
            (
                omega_rad_s.to_vec(),
                z.iter().map(|&z| db(z)).collect(),
                phase,
            )
        }
        Source::Data(frd) => {
            let inside: Vec<usize> = (0..frd.omega_rad_s().len())
                .filter(|&i| (lo..=hi).contains(&frd.omega_rad_s()[i]))
                .collect();
            (
                inside.iter().map(|&i| frd.omega_rad_s()[i]).collect(),
                inside.iter().map(|&i| frd.mag_db()[i]).collect(),
                inside.iter().map(|&i| frd.phase_deg()[i]).collect(),
            )
        }
    };
    let phase = match curve.kind {
        Kind::Response => {
            unwrap_deg(&mut phase_deg);
            Some(phase_deg)
        }
        Kind::InverseWeight { gain } => {
            let gain_db = db(c64::new(gain, 0.0));
            mag_db.iter_mut().for_each(|m| *m = gain_db - *m);
            None
        }
    };
    if !mag_db.iter().any(|m| m.is_finite()) {
        return Err(PlotError::NoFinitePoints {
            label: curve.label.to_string(),
        });
    }
    Ok(Sampled {
        label: curve.label.to_string(),
        x: omega.iter().map(|&w| unit.to_axis(w)).collect(),
        mag_db,
        phase_deg: phase,
        style: match (curve.kind, curve.source) {
            (Kind::InverseWeight { .. }, _) => Style::Dashed,
            (Kind::Response, Source::Data(_)) => Style::Markers,
            (Kind::Response, Source::Model(_)) => Style::Solid,
        },
        colour,
    })
}

fn line(s: &Sampled, y: &[f64]) -> Line {
    Line {
        label: s.label.clone(),
        points: s.x.iter().copied().zip(y.iter().copied()).collect(),
        style: s.style,
        colour: s.colour,
    }
}

fn magnitude_panel(title: String, sampled: &[Sampled]) -> PanelData {
    PanelData {
        title,
        y_desc: "magnitude (dB)",
        lines: sampled.iter().map(|s| line(s, &s.mag_db)).collect(),
    }
}

/// Magnitude (top) and phase (bottom) of `curves` on `omega_rad_s` (rad/s, strictly increasing,
/// positive), to `path` (`.png` or `.svg`). Inverse-weight curves appear in the magnitude only.
pub fn bode(
    path: &Path,
    title: &str,
    unit: FrequencyUnit,
    omega_rad_s: &[f64],
    curves: &[Curve<'_>],
) -> Result<(), PlotError> {
    validate_axis("omega_rad_s", omega_rad_s)?;
    if curves.is_empty() {
        return Err(PlotError::NoCurves {
            what: title.to_string(),
        });
    }
    let sampled = curves
        .iter()
        .enumerate()
        .map(|(i, c)| sample(c, omega_rad_s, unit, i))
        .collect::<Result<Vec<_>, _>>()?;
    let phase = PanelData {
        title: "phase".into(),
        y_desc: "phase (deg)",
        lines: sampled
            .iter()
            .filter_map(|s| s.phase_deg.as_ref().map(|p| line(s, p)))
            .collect(),
    };
    let mut panels = vec![magnitude_panel("magnitude".into(), &sampled)];
    if !phase.lines.is_empty() {
        panels.push(phase);
    }
    render(path, title, unit, omega_rad_s, &panels, 380)
}

/// Magnitude-only panels stacked top to bottom, one per [`Panel`], to `path` (`.png`/`.svg`).
pub fn magnitude(
    path: &Path,
    title: &str,
    unit: FrequencyUnit,
    omega_rad_s: &[f64],
    panels: &[Panel<'_>],
) -> Result<(), PlotError> {
    validate_axis("omega_rad_s", omega_rad_s)?;
    if panels.is_empty() {
        return Err(PlotError::NoCurves {
            what: title.to_string(),
        });
    }
    let mut data = Vec::with_capacity(panels.len());
    for p in panels {
        if p.curves.is_empty() {
            return Err(PlotError::NoCurves {
                what: p.title.clone(),
            });
        }
        let sampled = p
            .curves
            .iter()
            .enumerate()
            .map(|(i, c)| sample(c, omega_rad_s, unit, i))
            .collect::<Result<Vec<_>, _>>()?;
        data.push(magnitude_panel(p.title.clone(), &sampled));
    }
    render(path, title, unit, omega_rad_s, &data, 300)
}

/// Which closed-loop map of the loop −/+G K.
#[derive(Clone, Copy)]
enum Channel {
    S,
    T,
    U,
}

/// S, T or U = K S of the negative-feedback loop L = sign·G·K (the crate's [`ControlLaw`]).
struct ClosedLoop<'a> {
    plant: &'a Plant,
    sign: f64,
    k: &'a Tf,
    channel: Channel,
}

impl FrequencyResponse for ClosedLoop<'_> {
    fn response(&self, omega_rad_s: f64) -> c64 {
        let k = self.k.response(omega_rad_s);
        let l = self.plant.response(omega_rad_s) * k * self.sign;
        let s = c64::new(1.0, 0.0) / (l + 1.0);
        match self.channel {
            Channel::S => s,
            Channel::T => l * s,
            Channel::U => k * s,
        }
    }
}

/// The mixed-sensitivity picture of a design: |S| with 1/|W_S|, |T| with 1/|W_T| (only when
/// W_T is given) and |U| with 1/|W_U|, one panel each, with the loop closed as `law` says.
/// With `kappa` (the design's κ) the guaranteed bounds κ/|W| are drawn as well. For an FRD
/// plant the grid is clipped to the data's range, so nothing is extrapolated.
#[allow(clippy::too_many_arguments)]
pub fn mixed_sensitivity(
    path: &Path,
    unit: FrequencyUnit,
    omega_rad_s: &[f64],
    plant: &Plant,
    law: ControlLaw,
    k: &Tf,
    weights: &Weights,
    kappa: Option<f64>,
) -> Result<(), PlotError> {
    validate_axis("omega_rad_s", omega_rad_s)?;
    let grid: Vec<f64> = match plant {
        Plant::Tf(_) => omega_rad_s.to_vec(),
        Plant::Frd { frd, .. } => {
            let w = frd.omega_rad_s();
            let range = w[0]..=w[w.len() - 1];
            omega_rad_s
                .iter()
                .copied()
                .filter(|x| range.contains(x))
                .collect()
        }
    };
    validate_axis("omega_rad_s", &grid)?;
    let cl = |channel| ClosedLoop {
        plant,
        sign: law.sign(),
        k,
        channel,
    };
    let (s, t, u) = (cl(Channel::S), cl(Channel::T), cl(Channel::U));
    let labels = [
        ("|S|", "1/|W_S|", "κ/|W_S|", "sensitivity S = 1/(1 + L)"),
        (
            "|T|",
            "1/|W_T|",
            "κ/|W_T|",
            "complementary sensitivity T = L/(1 + L)",
        ),
        (
            "|U|",
            "1/|W_U|",
            "κ/|W_U|",
            "control sensitivity U = K/(1 + L)",
        ),
    ];
    let channels: [(&dyn FrequencyResponse, Option<&Tf>, bool); 3] = [
        (&s, weights.ws.as_ref(), true),
        (&t, weights.wt.as_ref(), weights.wt.is_some()),
        (&u, weights.wu.as_ref(), true),
    ];
    let mut panels = Vec::new();
    for ((map, w, show), (name, inv, bound, title)) in channels.into_iter().zip(labels) {
        if !show {
            continue;
        }
        let mut curves = vec![Curve::model(name, map)];
        if let Some(w) = w {
            curves.push(Curve::inverse_weight(inv, w, 1.0));
            if let Some(kappa) = kappa {
                curves.push(Curve::inverse_weight(bound, w, kappa));
            }
        }
        panels.push(Panel {
            title: title.into(),
            curves,
        });
    }
    let title = match kappa {
        Some(kappa) => format!("mixed sensitivity, κ = {kappa:.4}"),
        None => "mixed sensitivity".into(),
    };
    magnitude(path, &title, unit, &grid, &panels)
}

/// Writes the panels with the backend the extension asks for.
fn render(
    path: &Path,
    title: &str,
    unit: FrequencyUnit,
    omega_rad_s: &[f64],
    panels: &[PanelData],
    panel_height_px: u32,
) -> Result<(), PlotError> {
    let size = (1000, 60 + panel_height_px * panels.len() as u32);
    let x = (
        unit.to_axis(omega_rad_s[0]),
        unit.to_axis(omega_rad_s[omega_rad_s.len() - 1]),
    );
    let render_err = |reason: String| PlotError::Render {
        path: path.display().to_string(),
        reason,
    };
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw(&root, title, unit, x, panels).map_err(render_err)
        }
        Some("svg") => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            draw(&root, title, unit, x, panels).map_err(render_err)
        }
        _ => Err(PlotError::UnsupportedFormat {
            path: path.display().to_string(),
        }),
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    unit: FrequencyUnit,
    (x0, x1): (f64, f64),
    panels: &[PanelData],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let body = root.titled(title, ("sans-serif", 24)).map_err(e)?;
    // A degenerate one-point grid still gets a visible axis.
    let x1 = if x1 > x0 { x1 } else { x0 * 10.0 };
    for (area, panel) in body.split_evenly((panels.len(), 1)).iter().zip(panels) {
        let (y0, y1) = y_range(panel);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(unit.axis_label())
            .y_desc(panel.y_desc)
            .x_label_formatter(&|v| format!("{v:e}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .label_style(("sans-serif", 14))
            .bold_line_style(RGBColor(190, 190, 190))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(e)?;
        for l in &panel.lines {
            let colour = COLOURS[l.colour % COLOURS.len()];
            let style = colour.stroke_width(2);
            let mut first = true;
            // Non-finite points split the line into runs, so gaps stay gaps.
            for run in l
                .points
                .split(|(_, y)| !y.is_finite())
                .filter(|r| !r.is_empty())
            {
                let run = run.to_vec();
                let drawn = match l.style {
                    Style::Solid => chart.draw_series(LineSeries::new(run, style)),
                    Style::Dashed => chart.draw_series(DashedLineSeries::new(run, 8, 5, style)),
                    Style::Markers => chart.draw_series(
                        run.into_iter()
                            .map(|p| Circle::new(p, 2, colour.filled()).into_dyn()),
                    ),
                }
                .map_err(e)?;
                if first {
                    let line_style = l.style;
                    drawn.label(l.label.as_str()).legend(move |(x, y)| {
                        let end = match line_style {
                            Style::Dashed => x + 10,
                            _ => x + 22,
                        };
                        if line_style == Style::Markers {
                            Circle::new((x + 11, y), 3, colour.filled()).into_dyn()
                        } else {
                            PathElement::new(vec![(x, y), (end, y)], colour.stroke_width(2))
                                .into_dyn()
                        }
                    });
                    first = false;
                }
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// The finite data range, padded by 5 %, and at least 2 units tall.
fn y_range(panel: &PanelData) -> (f64, f64) {
    let (lo, hi) = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .filter(|y| y.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
    let (lo, hi) = if hi - lo < 2.0 {
        let mid = 0.5 * (lo + hi);
        (mid - 1.0, mid + 1.0)
    } else {
        (lo, hi)
    };
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrap_removes_jumps_across_gaps() {
        let mut p = [170.0, -175.0, f64::NAN, -160.0];
        unwrap_deg(&mut p);
        assert_eq!(p[0], 170.0);
        assert!((p[1] - 185.0).abs() < 1e-12);
        assert!(p[2].is_nan());
        assert!((p[3] - 200.0).abs() < 1e-12);
    }

    #[test]
    fn inverse_weight_is_gain_over_magnitude() {
        let w = Tf::gain(10.0).unwrap();
        let c = Curve::inverse_weight("2/|W|", &w, 2.0);
        let s = sample(&c, &[1.0, 2.0], FrequencyUnit::Hz, 0).unwrap();
        for m in &s.mag_db {
            assert!((m - 20.0 * 0.2f64.log10()).abs() < 1e-12);
        }
        assert!(s.phase_deg.is_none() && s.style == Style::Dashed);
        assert!((s.x[1] - 2.0 / (2.0 * PI)).abs() < 1e-15);
    }
}
