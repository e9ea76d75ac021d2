//! `wakesteer flow`: a plane of the steady flow as a PNG (by default the hub-height horizontal
//! plane, like the paper's FLORIS figure) and/or a CSV: FLORIS's `calculate_horizontal_plane`,
//! `calculate_y_plane` and `calculate_cross_plane` (floris-core's `FarmEvaluator::flow_plane`).

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args as ClapArgs, ValueEnum};
use floris_core::{FarmEvaluator, FlowPlane, PlaneNormal};
use plotters::prelude::*;

use crate::parse_list;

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
    pub png: Option<PathBuf>,
    /// Output CSV of the plane (wind frame): `x1_m,x2_m,u_mps,v_mps,w_mps`.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// The plane: `z` horizontal (x', y'), `y` vertical along the wind (x', z), `x` across the
    /// wind (y', z); FLORIS's default bounds for each.
    #[arg(long, value_enum, default_value_t = Plane::Z)]
    pub plane: Plane,
    /// Where the plane cuts its normal axis (m, wind frame): the height for `z` (default: the
    /// mean hub height), y' for `y` (default: the first turbine's), x' for `x` (default: 5 D
    /// behind the first turbine downstream).
    #[arg(long, allow_hyphen_values = true)]
    pub at_m: Option<f64>,
    /// Plane resolution, points along its two axes.
    #[arg(long, default_value = "400,200")]
    pub resolution: String,
}

/// `--plane`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Plane {
    /// Horizontal, normal to z.
    Z,
    /// Vertical along the wind, normal to y'.
    Y,
    /// Vertical across the wind, normal to x'.
    X,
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
    let case = wakesteer::config::load_case(&args.case)
        .with_context(|| format!("reading {}", args.case.display()))?;
    let cond = case
        .conditions
        .first()
        .copied()
        .context("the case has no condition")?;
    let yaw_deg = crate::yaw_deg_or_case(args.yaw_deg.as_deref(), &case)?;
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

    if args.png.is_none() && args.csv.is_none() {
        bail!("nothing to write: give --png, --csv or both");
    }
    if let Some(at) = args.at_m
        && !at.is_finite()
    {
        bail!("--at-m must be finite, got {at}");
    }

    let mut ev = FarmEvaluator::new(&case.farm, &case.model)?;
    case.set_condition(&mut ev, 0)?;
    // The first turbine downstream (least x') and its diameter, for the defaults.
    let rotated: Vec<(f64, f64)> = (0..case.farm.len())
        .map(|k| ev.to_wind_frame(case.farm.layout_x_m()[k], case.farm.layout_y_m()[k]))
        .collect();
    let first = (0..case.farm.len())
        .min_by(|&a, &b| rotated[a].0.total_cmp(&rotated[b].0))
        .context("the farm has no turbine")?;
    let (normal, default_at) = match args.plane {
        Plane::Z => (PlaneNormal::Z, case.farm.mean_hub_height_m()),
        Plane::Y => (PlaneNormal::Y, rotated[first].1),
        Plane::X => (
            PlaneNormal::X,
            rotated[first].0 + 5.0 * case.farm.turbine(first).rotor_diameter_m,
        ),
    };
    let at = args.at_m.unwrap_or(default_at);
    let plane = ev.flow_plane(&yaw_deg, normal, at, (nx, ny), (None, None))?;
    if let Some(csv) = &args.csv {
        write_csv(csv, &plane).with_context(|| format!("writing {}", csv.display()))?;
        println!("wrote {}", csv.display());
    }
    let Some(png) = &args.png else {
        return Ok(());
    };

    let (x0, x1) = (plane.x1_m[0], plane.x1_m[nx - 1]);
    let (y0, y1) = (plane.x2_m[0], plane.x2_m[ny - 1]);
    let u_max = plane.u_mps.iter().copied().fold(0.0, f64::max);
    let u_min = plane.u_mps.iter().copied().fold(f64::INFINITY, f64::min);
    let width = 1000u32;
    let height = ((width as f64 - 140.0) * (y1 - y0) / (x1 - x0)) as u32 + 100;
    let root = BitMapBackend::new(png, (width, height.clamp(200, 2000))).into_drawing_area();
    root.fill(&WHITE)?;
    let (what, x_desc, y_desc) = match normal {
        PlaneNormal::Z => (
            format!("speed at {at:.0} m height"),
            "x' downwind (m)",
            "y' (m)",
        ),
        PlaneNormal::Y => (
            format!("speed at y' = {at:.0} m"),
            "x' downwind (m)",
            "z (m)",
        ),
        PlaneNormal::X => (format!("speed at x' = {at:.0} m"), "y' (m)", "z (m)"),
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: {what} (m/s, {:.1}–{:.1}), wind {:.0}°, {:.1} m/s",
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
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()?;
    let (dx, dy) = ((x1 - x0) / (nx - 1) as f64, (y1 - y0) / (ny - 1) as f64);
    chart.draw_series((0..nx).flat_map(|i| {
        let plane = &plane;
        (0..ny).map(move |j| {
            let (x, y) = (plane.x1_m[i], plane.x2_m[j]);
            let t = (plane.u_mps[i * ny + j] - u_min) / (u_max - u_min).max(1e-12);
            Rectangle::new(
                [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)],
                colour(t).filled(),
            )
        })
    }))?;
    // Each rotor as a line across the flow, turned by its yaw: the rotor normal is
    // (cos γ, −sin γ), so positive yaw pushes the wake toward −y' (docs/conventions.md).
    // On a vertical plane along the wind, the rotors it cuts, as vertical lines.
    // (flow_plane has checked there is one yaw per turbine.)
    for (k, yaw) in yaw_deg.iter().enumerate() {
        let (xw, yw) = rotated[k];
        let t = case.farm.turbine(k);
        let r = t.rotor_diameter_m / 2.0;
        let segment = match normal {
            PlaneNormal::Z => {
                let (s, c) = yaw.to_radians().sin_cos();
                Some([(xw - r * s, yw - r * c), (xw + r * s, yw + r * c)])
            }
            PlaneNormal::Y if (yw - at).abs() < r => {
                let half = (r * r - (yw - at) * (yw - at)).sqrt();
                Some([(xw, t.hub_height_m - half), (xw, t.hub_height_m + half)])
            }
            _ => None,
        };
        if let Some(segment) = segment {
            chart.draw_series(LineSeries::new(segment, BLACK.stroke_width(3)))?;
        }
    }
    root.present()
        .with_context(|| format!("writing {}", png.display()))?;
    println!("wrote {}", png.display());
    Ok(())
}

/// The plane as CSV rows `x1_m,x2_m,u_mps,v_mps,w_mps` (wind frame).
fn write_csv(path: &std::path::Path, plane: &FlowPlane) -> Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record(["x1_m", "x2_m", "u_mps", "v_mps", "w_mps"])?;
    let n2 = plane.x2_m.len();
    for (k, ((u, v), wv)) in plane
        .u_mps
        .iter()
        .zip(&plane.v_mps)
        .zip(&plane.w_mps)
        .enumerate()
    {
        let row = [plane.x1_m[k / n2], plane.x2_m[k % n2], *u, *v, *wv];
        w.write_record(row.iter().map(|x| x.to_string()))?;
    }
    w.flush()?;
    Ok(())
}
