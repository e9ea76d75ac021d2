//! One update of the model-adaptive feedforward (`ffa`, issue 24 item 4) on floris-core: the
//! estimator's observation of every wake (three farm solves for δ and dδ/dγ) and the
//! re-optimisation (FF's optimiser with the estimated gain at the estimated true direction)
//! with its hysteresis pricing. Targets: ≤ 0.2 s for the 3×3, ≤ 1 s for 100 turbines.
//!
//! `cargo bench -p wakesteer --bench adaptive_update -- --warm-up-time 1 --measurement-time 5`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use wakesteer::adaptive::{AdaptiveLoop, TurbineView};
use wakesteer::config::StudyConfig;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");

/// The study's farm replaced by a `rows` × `columns` grid (7 D × 5 D, the 3×3's spacing).
fn farm(rows: usize, columns: usize) -> StudyConfig {
    let text = std::fs::read_to_string(STUDY).expect("study");
    let grid = "grid = { rows = 3, columns = 3, spacing_x_d = 7.0, spacing_y_d = 5.0 }";
    assert!(text.contains(grid));
    let text = text.replace(
        grid,
        &format!(
            "grid = {{ rows = {rows}, columns = {columns}, spacing_x_d = 7.0, spacing_y_d = 5.0 }}"
        ),
    );
    StudyConfig::from_toml_str(&text, std::path::Path::new(STUDY).parent().unwrap()).expect("study")
}

/// Every call one full update: the time steps by the update period.
fn bench_update(c: &mut Criterion, name: &str, study: &StudyConfig, direction_deg: f64) {
    let n = study.case.farm.len();
    let mut ffa = AdaptiveLoop::new(study).expect("ffa");
    let views: Vec<TurbineView> = (0..n)
        .map(|k| TurbineView {
            flow_axis_deg: direction_deg,
            nacelle_direction_deg: direction_deg - if k % 3 == 2 { 0.0 } else { 20.0 },
            wake_centre_m: Some(if k % 3 == 2 { 0.0 } else { -30.0 }),
        })
        .collect();
    let period_s = study.feedforward.adaptive.update_period_s;
    let flow = *study.flow();
    let mut time_s = 0.0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let u = ffa.step(
                time_s,
                black_box(&views),
                direction_deg,
                flow.wind_speed_mps,
                flow.turbulence_intensity,
            );
            time_s += period_s;
            assert!(u.is_some(), "{:?}", ffa.log().last());
        })
    });
}

fn bench(c: &mut Criterion) {
    let small = farm(3, 3);
    // Off the rows' axis: Serial-Refine to FF's step; at 270° the rows are abreast and the
    // brute force with tied rows runs (FF's own optimiser).
    bench_update(
        c,
        "ffa update 3x3 at 272 deg (Serial-Refine)",
        &small,
        272.0,
    );
    bench_update(
        c,
        "ffa update 3x3 at 270 deg (brute force, tied rows)",
        &small,
        270.0,
    );
    let large = farm(10, 10);
    bench_update(
        c,
        "ffa update 10x10 at 272 deg (Serial-Refine)",
        &large,
        272.0,
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
