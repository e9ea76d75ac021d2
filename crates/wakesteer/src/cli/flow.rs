//! `wakesteer flow`: the hub-height horizontal plane as a PNG, like the paper's FLORIS figure.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args as ClapArgs;
use floris_core::FarmEvaluator;
use plotters::prelude::*;

use super::parse_list;

/// `wakesteer flow` arguments.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// A wakesteer TOML case or a FLORIS v4 input YAML file (its first condition is drawn).
    pub case: PathBuf,
    /// Yaw per turbine, `a,b,...` (degrees, FLORIS sign); default: the case's yaw.
    #[arg(long, allow_hyphen_values = true)]
    pub yaw_deg: Option<String>,
    /// Output PNG.
    #[arg(long)]
    pub png: PathBuf,
    /// Plane resolution, points along x' and y'.
    #[arg(long, default_value = "400,200")]
    pub resolution: String,
}

/// A blue → yellow colour map for speeds normalised to [0, 1] (viridis-like).
fn colour(t: f64) -> RGBColor {
    let stops = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let s = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let i = (s.floor() as usize).min(stops.len() - 2);
    let f = s - i as f64;
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    RGBColor(
        mix(stops[i].0, stops[i + 1].0),
        mix(stops[i].1, stops[i + 1].1),
        mix(stops[i].2, stops[i + 1].2),
    )
}

/// Runs `wakesteer flow`.
pub fn run(args: Args) -> Result<()> {
    let case = crate::config::load_case(&args.case)
        .with_context(|| format!("reading {}", args.case.display()))?;
    let cond = case
        .conditions
        .first()
        .copied()
        .context("the case has no condition")?;
    let yaw_deg = super::yaw_deg_or_case(args.yaw_deg.as_deref(), &case)?;
    let res = parse_list(&args.resolution, "--resolution")?;
    if res.len() != 2
        || res
            .iter()
            .any(|&r| !(2.0..=4000.0).contains(&r) || r.fract() != 0.0)
    {
        bail!(
            "--resolution takes NX,NY, whole numbers in 2..=4000, got `{}`",
            args.resolution
        );
    }
    let (nx, ny) = (res[0] as usize, res[1] as usize);

    let mut ev = FarmEvaluator::new(&case.farm, &case.model)?;
    case.set_condition(&mut ev, 0)?;
    let hub_m = case.farm.mean_hub_height_m();
    let plane = ev.horizontal_plane(&yaw_deg, hub_m, (nx, ny), None)?;

    let (x0, x1) = (plane.x_wind_m[0], plane.x_wind_m[nx - 1]);
    let (y0, y1) = (plane.y_wind_m[0], plane.y_wind_m[ny - 1]);
    let u_max = plane.u_mps.iter().copied().fold(0.0, f64::max);
    let u_min = plane.u_mps.iter().copied().fold(f64::INFINITY, f64::min);
    let width = 1000u32;
    let height = ((width as f64 - 140.0) * (y1 - y0) / (x1 - x0)) as u32 + 100;
    let root = BitMapBackend::new(&args.png, (width, height.clamp(200, 2000))).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: hub-height speed (m/s, {:.1}–{:.1}), wind {:.0}°, {:.1} m/s",
                case.name, u_min, u_max, cond.wind_direction_deg, cond.wind_speed_mps
            ),
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x' downwind (m)")
        .y_desc("y' (m)")
        .draw()?;
    let (dx, dy) = ((x1 - x0) / (nx - 1) as f64, (y1 - y0) / (ny - 1) as f64);
    chart.draw_series((0..nx).flat_map(|i| {
        let plane = &plane;
        (0..ny).map(move |j| {
            let (x, y) = (plane.x_wind_m[i], plane.y_wind_m[j]);
            let t = (plane.u_mps[i * ny + j] - u_min) / (u_max - u_min).max(1e-12);
            Rectangle::new(
                [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)],
                colour(t).filled(),
            )
        })
    }))?;
    // Each rotor as a line across the flow, turned by its yaw: the rotor normal is
    // (cos γ, −sin γ), so positive yaw pushes the wake toward −y' (docs/conventions.md).
    // (horizontal_plane has checked there is one yaw per turbine.)
    for (k, yaw) in yaw_deg.iter().enumerate() {
        let (xw, yw) = ev.to_wind_frame(case.farm.layout_x_m()[k], case.farm.layout_y_m()[k]);
        let r = case.farm.turbine(k).rotor_diameter_m / 2.0;
        let (s, c) = yaw.to_radians().sin_cos();
        chart.draw_series(LineSeries::new(
            [(xw - r * s, yw - r * c), (xw + r * s, yw + r * c)],
            BLACK.stroke_width(3),
        ))?;
    }
    root.present()
        .with_context(|| format!("writing {}", args.png.display()))?;
    println!("wrote {}", args.png.display());
    Ok(())
}
