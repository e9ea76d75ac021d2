//! The simulator's cost per step on the bench cases (benches/simulate.rs), as a plain binary
//! for instruction counts that do not depend on the machine's load:
//!
//! ```text
//! cargo build --release -p wake-dyn-sim --example step_cost
//! valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*timed_steps*' \
//!     target/release/examples/step_cost 10x10 250 20
//! ```
//!
//! Arguments: `3x3`, `10x10` or `10x10_no_lidar`, warm-up steps (not collected), timed steps
//! (1 s each); turbulence, the cross-wind event at 1000 s and (but for `_no_lidar`) a lidar per
//! turbine are on, as in the bench. Prints the wall time of the timed steps and the farm power
//! (a checksum of the result).
//!
//! The bench's warm 10×10 cases warm up for 1800 steps, which instrumented take far too long.
//! With `STEP_COST_PAUSE` set, the example stops after the warm-up until a line arrives on
//! stdin, so callgrind can run uninstrumented until then (`--instr-atstart=no`, about 9× slower
//! than native instead of 25×) and be switched on from outside:
//!
//! ```text
//! mkfifo go; STEP_COST_PAUSE=1 valgrind --tool=callgrind --instr-atstart=no \
//!     --collect-atstart=no --toggle-collect='*timed_steps*' \
//!     target/release/examples/step_cost 10x10 1800 20 < go 2> log &
//! exec 3> go; until grep -q warm log; do sleep 5; done
//! callgrind_control -i on; echo >&3
//! ```

use std::time::Instant;

use floris_core::{Farm, FlowConditions, Turbine};
use wake_dyn_sim::{InflowEvent, LidarConfig, SimConfig, Simulation, TurbulenceConfig};

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: step_cost 3x3|10x10|10x10_no_lidar WARMUP_STEPS TIMED_STEPS";
    let (case, warm, timed) = match args.as_slice() {
        [c, w, t] => (c.as_str(), w.parse::<usize>()?, t.parse::<usize>()?),
        _ => return Err(usage.into()),
    };
    let (side, lidars) = match case {
        "3x3" => (3, true),
        "10x10" => (10, true),
        "10x10_no_lidar" => (10, false),
        _ => return Err(usage.into()),
    };
    let t = Turbine::from_floris_yaml_file(format!("{SHARED}/refs/floris/dtu10mw_floris.yaml"))?;
    let farm = Farm::grid(side, side, 7.0, 5.0, t)?;
    let flow = FlowConditions {
        wind_speed_mps: 8.0,
        wind_direction_deg: 270.0,
        turbulence_intensity: 0.06,
        wind_shear: 0.12,
        ..FlowConditions::default()
    };
    let mut c = SimConfig::new(farm, &flow)?;
    c.turbulence = Some(TurbulenceConfig::default());
    c.events = vec![InflowEvent::cross_wind(1000.0, 1.0)];
    if lidars {
        c.lidar = Some(LidarConfig::default());
    }
    let n = c.farm.len();
    let mut sim = Simulation::new(c, 7)?;
    // Yawed front rows, so the deflection is exercised as in the study.
    let yaw: Vec<f64> = (0..n)
        .map(|k| if k % side < side - 1 { 25.0 } else { 0.0 })
        .collect();
    for _ in 0..warm {
        sim.step(1.0, &yaw)?;
    }
    if std::env::var_os("STEP_COST_PAUSE").is_some() {
        eprintln!("warm after {warm} steps: waiting for a line on stdin");
        std::io::stdin().read_line(&mut String::new())?;
    }
    let start = Instant::now();
    let power = timed_steps(&mut sim, &yaw, timed)?;
    println!(
        "{case}: {timed} steps after {warm} in {:.3} s; mean farm power {:.6} MW",
        start.elapsed().as_secs_f64(),
        power / 1e6
    );
    Ok(())
}

/// The collected part (callgrind's `--toggle-collect='*timed_steps*'`).
#[inline(never)]
fn timed_steps(
    sim: &mut Simulation,
    yaw: &[f64],
    steps: usize,
) -> Result<f64, wake_dyn_sim::SimError> {
    let mut sum = 0.0;
    for _ in 0..steps {
        sum += sim.step(1.0, yaw)?.farm_power_w;
    }
    Ok(sum / steps.max(1) as f64)
}
