//! One-shot and parallel evaluation: one condition, or many conditions over rayon with one
//! evaluator per worker.

use rayon::prelude::*;

use super::{FarmEvaluator, FarmModel, FarmResult};
use crate::error::Result;
use crate::farm::Farm;
use crate::flow::FlowConditions;

/// One-shot evaluation: `farm` under `model` and `conditions` at `yaw_deg`.
pub fn evaluate(
    farm: &Farm,
    model: &FarmModel,
    conditions: &FlowConditions,
    yaw_deg: &[f64],
) -> Result<FarmResult> {
    let mut ev = FarmEvaluator::new(farm, model)?;
    ev.set_conditions(conditions)?;
    let mut out = FarmResult::default();
    ev.evaluate(yaw_deg, &mut out)?;
    Ok(out)
}

/// Evaluates many conditions in parallel (rayon), the same yaw set-points for all. Results
/// in the order of `conditions`.
pub fn evaluate_many(
    farm: &Farm,
    model: &FarmModel,
    conditions: &[FlowConditions],
    yaw_deg: &[f64],
) -> Result<Vec<FarmResult>> {
    par_over_conditions(farm, model, conditions, |ev| {
        let mut out = FarmResult::default();
        ev.evaluate(yaw_deg, &mut out)?;
        Ok(out)
    })
}

/// Farm power (W) for many conditions in parallel, the same yaw set-points for all:
/// the allocation-light path for sweeps over wind roses.
pub fn farm_power_many(
    farm: &Farm,
    model: &FarmModel,
    conditions: &[FlowConditions],
    yaw_deg: &[f64],
) -> Result<Vec<f64>> {
    par_over_conditions(farm, model, conditions, |ev| ev.farm_power_w(yaw_deg))
}

/// Runs `work` on an evaluator set to each condition, in parallel (one evaluator clone per
/// rayon worker), results in the order of `conditions`.
fn par_over_conditions<T: Send>(
    farm: &Farm,
    model: &FarmModel,
    conditions: &[FlowConditions],
    work: impl Fn(&mut FarmEvaluator) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let template = FarmEvaluator::new(farm, model)?;
    conditions
        .par_iter()
        .map_init(
            || template.clone(),
            |ev, c| {
                ev.set_conditions(c)?;
                work(ev)
            },
        )
        .collect()
}
