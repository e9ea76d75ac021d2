//! Over which steady wind-direction turns does the fixed feedforward beat the baseline?
//! (issue 11 item 4; docs/validation.md, "What decides the outcome").
//!
//! floris-core, steady, the study's farm and inflow (`configs/3x3.toml`), the direction
//! scanned over 260…280° in 0.5° steps. The fixed feedforward (FF) is the study's optimum for
//! 270° (brute force, tied rows: 27/24/0° by row) with the nacelles held where it put them
//! (yaw = FF + (θ − 270°), FLORIS sign: yaw = wind − nacelle), as the study's FF holds them
//! when the cross-wind turns the flow. Baselines: BL held (nacelles at 270°, yaw = θ − 270°,
//! the study's BL under a cross-wind) and BL aligned (yaw 0 to the new wind, a baseline whose
//! yaw controller has followed the turn). Re-optimised: the brute force, rows tied, at θ — the
//! best a feedforward scheduled on the true direction can do. A cross-wind v on U turns the
//! flow by atan(v/U): at 8 m/s, +1 m/s (toward +y, north) is θ = 262.9°, −1 m/s 277.1°.
//!
//! ```text
//! cargo run -p wakesteer --release --example direction_scan [-- path/to/study.toml]
//! ```

use floris_core::optimize::{BruteForce, YawBounds, brute_force};
use floris_core::{FarmEvaluator, FarmResult, FlowConditions};
use wakesteer::config::StudyConfig;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");
/// Scanned directions: 260…280° in 0.5° steps.
const FIRST_DEG: f64 = 260.0;
const STEP_DEG: f64 = 0.5;
const COUNT: usize = 41;

fn main() -> anyhow::Result<()> {
    let path = std::env::args().nth(1).unwrap_or(STUDY.into());
    let study = StudyConfig::from_path(&path)?;
    let reference = *study.flow();
    let ff = wakesteer::feedforward::optimum(&study)?;
    let farm = &study.case.farm;
    let n = farm.len();
    let mut ev = FarmEvaluator::new(farm, &study.case.model)?;
    let mut out = FarmResult::default();
    // Rows tied by the layout's rows also when the flow is turned: their downstream
    // coordinates then differ by up to 2 · 5 D · sin 10° ≈ 1.7 D, the rows are 7 D apart.
    let d = farm.turbine(0).rotor_diameter_m;
    let settings = BruteForce {
        bounds_deg: YawBounds::Uniform(study.feedforward.bounds_deg),
        step_deg: study.feedforward.step_deg,
        tie_rows: true,
        row_tolerance_m: 3.5 * d,
        ..BruteForce::default()
    };
    println!(
        "fixed FF from {:.1}°: yaw {:?} deg, steady gain {:+.2} %",
        reference.wind_direction_deg, ff.yaw_deg, ff.gain_pct
    );
    println!();
    println!(
        "| θ (deg) | turn (deg) | BL held (MW) | BL aligned (MW) | FF held (MW) | re-optimised (MW) | re-opt. yaw by row (deg) | FF held vs BL held (%) | FF held vs BL aligned (%) | re-opt. vs BL aligned (%) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut rows = Vec::with_capacity(COUNT);
    for i in 0..COUNT {
        let theta = FIRST_DEG + i as f64 * STEP_DEG;
        let turn = theta - reference.wind_direction_deg;
        ev.set_conditions(&FlowConditions {
            wind_direction_deg: theta,
            ..reference
        })?;
        let mut power = |yaw: &[f64]| -> anyhow::Result<f64> {
            ev.evaluate(yaw, &mut out)?;
            Ok(out.farm_power_w)
        };
        let bl_held = power(&vec![turn; n])?;
        let bl_aligned = power(&vec![0.0; n])?;
        let ff_yaw: Vec<f64> = ff.yaw_deg.iter().map(|y| y + turn).collect();
        let ff_held = power(&ff_yaw)?;
        let opt = brute_force(&mut ev, &settings)?;
        let pct = |a: f64, b: f64| 100.0 * (a / b - 1.0);
        println!(
            "| {theta:.1} | {turn:+.1} | {:.3} | {:.3} | {:.3} | {:.3} | {:.0}/{:.0}/{:.0} | {:+.2} | {:+.2} | {:+.2} |",
            bl_held / 1e6,
            bl_aligned / 1e6,
            ff_held / 1e6,
            opt.farm_power_w / 1e6,
            opt.yaw_deg[0],
            opt.yaw_deg[3],
            opt.yaw_deg[6],
            pct(ff_held, bl_held),
            pct(ff_held, bl_aligned),
            pct(opt.farm_power_w, bl_aligned),
        );
        rows.push((turn, pct(ff_held, bl_held), pct(ff_held, bl_aligned)));
    }
    // The contiguous range of turns around 0 over which the fixed FF beats each baseline.
    let range = |pick: fn(&(f64, f64, f64)) -> f64| {
        let zero = rows
            .iter()
            .position(|r| r.0.abs() < 1e-9)
            .expect("0° turn scanned");
        let (mut lo, mut hi) = (zero, zero);
        while lo > 0 && pick(&rows[lo - 1]) > 0.0 {
            lo -= 1;
        }
        while hi + 1 < rows.len() && pick(&rows[hi + 1]) > 0.0 {
            hi += 1;
        }
        (rows[lo].0, rows[hi].0)
    };
    println!();
    let (a, b) = range(|r| r.1);
    println!("fixed FF beats BL held over turns {a:+.1}…{b:+.1}° (scan step {STEP_DEG}°)");
    let (a, b) = range(|r| r.2);
    println!("fixed FF beats BL aligned over turns {a:+.1}…{b:+.1}°");
    Ok(())
}
