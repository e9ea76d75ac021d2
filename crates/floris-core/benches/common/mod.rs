//! The inputs of issue 2's peer-timing workloads, shared by `benches/floris.rs`,
//! `benches/optimize.rs` and `examples/issue2_workload.rs` (so callgrind counts and criterion
//! timings measure the same work). `scripts/peer_timing.py` builds the same for FLORIS.

#![allow(dead_code)] // each target uses a subset

use floris_core::optimize::{BruteForce, YawBounds};
use floris_core::{Farm, FarmEvaluator, FarmModel, FlowConditions, library};

/// A `rows × columns` grid of DTU 10 MW turbines, 7 D downwind × 5 D across.
pub fn grid(rows: usize, columns: usize) -> Farm {
    Farm::grid(
        rows,
        columns,
        7.0,
        5.0,
        library::turbine("dtu_10MW").unwrap(),
    )
    .unwrap()
}

/// `farm` prepared for the default conditions (8 m/s from 270°, TI 6 %).
pub fn evaluator(farm: &Farm) -> FarmEvaluator {
    evaluator_with(farm, &FarmModel::default())
}

/// [`evaluator`] under another model.
pub fn evaluator_with(farm: &Farm, model: &FarmModel) -> FarmEvaluator {
    let mut ev = FarmEvaluator::new(farm, model).unwrap();
    ev.set_conditions(&FlowConditions::default()).unwrap();
    ev
}

/// 72 wind directions, every 5°, 8 m/s, TI 6 %.
pub fn wind_rose() -> Vec<FlowConditions> {
    (0..72)
        .map(|k| FlowConditions {
            wind_direction_deg: 5.0 * k as f64,
            ..FlowConditions::default()
        })
        .collect()
}

/// The paper's search: tied rows, −40…40° in 1° steps (back row separated, the default).
pub fn paper_brute_force() -> BruteForce {
    BruteForce {
        bounds_deg: YawBounds::Uniform([-40.0, 40.0]),
        step_deg: 1.0,
        tie_rows: true,
        ..BruteForce::default()
    }
}

/// The wake-model configurations of `benches/wake_models.rs`, named as
/// `scripts/peer_timing.py --model` names them (FLORIS's example files' settings).
pub fn wake_model_configurations() -> Vec<(&'static str, FarmModel)> {
    use floris_core::grid::RotorGrid;
    use floris_core::wake::combination::CombinationModel;
    use floris_core::wake::deflection::{
        DeflectionModel, empirical_gauss::EmpiricalGaussDeflection, jimenez::JimenezDeflection,
        none::NoDeflection,
    };
    use floris_core::wake::turbulence::{
        TurbulenceModel, none::NoAddedTurbulence, wake_induced_mixing::WakeInducedMixing,
    };
    use floris_core::wake::velocity::{
        VelocityModel, cc::CumulativeGaussCurlVelocityDeficit,
        empirical_gauss::EmpiricalGaussVelocityDeficit, jensen::JensenVelocityDeficit,
        turbopark::TurbOParkVelocityDeficit, turboparkgauss::TurboparkGaussVelocityDeficit,
    };
    let classic = FarmModel::default();
    let mut jensen = classic;
    jensen.wake.velocity = VelocityModel::Jensen(JensenVelocityDeficit::default());
    jensen.wake.deflection = DeflectionModel::Jimenez(JimenezDeflection::default());
    let mut tpg = classic;
    tpg.wake.velocity = VelocityModel::TurboparkGauss(TurboparkGaussVelocityDeficit::default());
    tpg.wake.deflection = DeflectionModel::None(NoDeflection);
    tpg.wake.turbulence = TurbulenceModel::None(NoAddedTurbulence);
    tpg.grid = RotorGrid::Cubature;
    tpg.turbine_grid_points = 4;
    let mut fls = classic;
    fls.wake.combination = CombinationModel::Fls;
    let mut cubature = classic;
    cubature.grid = RotorGrid::Cubature;
    cubature.turbine_grid_points = 4;
    // FLORIS's defaults for the family, on its own solver.
    let mut emgauss = classic;
    emgauss.wake.velocity = VelocityModel::EmpiricalGauss(EmpiricalGaussVelocityDeficit::default());
    emgauss.wake.deflection = DeflectionModel::EmpiricalGauss(EmpiricalGaussDeflection::default());
    emgauss.wake.turbulence = TurbulenceModel::WakeInducedMixing(WakeInducedMixing::default());
    // cc on its own solver (FLORIS's cc.yaml, without its GCH terms as every case here).
    let mut cc = classic;
    cc.wake.velocity = VelocityModel::Cc(CumulativeGaussCurlVelocityDeficit::default());
    // turbopark on its own solver as FLORIS's turbopark.yaml: one rotor point, fls.
    let mut turbopark = classic;
    turbopark.wake.velocity = VelocityModel::Turbopark(TurbOParkVelocityDeficit::default());
    turbopark.wake.combination = CombinationModel::Fls;
    turbopark.turbine_grid_points = 1;
    vec![
        ("jensen", jensen),
        ("turboparkgauss", tpg),
        ("gauss_fls", fls),
        ("gauss_cubature", cubature),
        ("empirical_gauss", emgauss),
        ("cc", cc),
        ("turbopark", turbopark),
    ]
}
