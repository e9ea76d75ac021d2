"""FLORIS 4.7 reference set for turbines abreast (equal downstream coordinate), for
tests/abreast.rs.

Regular grids at the wind directions that align them: turbines abreast are solved in the order
numpy's `argsort` gives (FLORIS's grid code), which is not stable for equal keys and depends on
the CPU (its SIMD sort). Under GCH and cc that order changes the result. So every case records,
per condition, FLORIS's own order (`solve_order[c]`, `fmodel.core.grid.sorted_coord_indices`;
checked equal to the rotor points' `sorted_indices` the solver used) and the test solves in that
order: the references hold on any machine, whatever order this one's numpy gave.

Cases (`--models`, comma-separated): every model on every grid, spacing and yaw setting:
  grids     3 x 3 and 6 x 6 nrel_5MW, 10 x 10 dtu_10MW
  spacings  7 D x 5 D and 5 D x 5 D (x, y; turbine k = row * columns + column, rows along y)
  yaw       zero; or every column but the last (largest x) yawed 20 deg
  models    gauss (gch.yaml with every GCH term off), gch (gch.yaml), jensen, turbopark, emgauss,
            cc (FLORIS's examples/inputs/<model>.yaml, the farm and turbine replaced)
Each case is one FLORIS run over the directions 0, 45, ..., 315 and the 1 deg neighbours 1, 89,
181, 271, at 8 m/s and TI 0.06. Stored per case: the FLORIS input dict (read by floris-core's
FLORIS-YAML reader unchanged), yaw [condition][turbine], FLORIS's turbine power, rotor-average
velocity and TI [condition][turbine], `solve_order` [condition][position] and `stable_sort`
[condition] (FLORIS's order equals the stable argsort, floris-core's default rule).

Serial-Refine (`--out-sr`): FLORIS's YawOptimizationSR (Ny_passes [5, 4], bounds -25..25 deg)
on the 3 x 3 and 6 x 6 grids, both spacings, under gch and cc, at 0, 45, 90, 180 and 270 deg.
It visits the turbines in the order of numpy's `argsort` of its own rotated coordinate
(`_get_turbine_orders`); stored per condition: that order (`visiting_order`), the grid's
`solve_order` as above, FLORIS's optimal yaw (`yaw_deg`), optimal and baseline farm power.

Usage (floris==4.7 and pyyaml in a venv, e.g. target/peer-venv):
  target/peer-venv/bin/python crates/floris-core/scripts/gen_abreast_refs.py \
      [--out crates/floris-core/tests/data/abreast_refs.json] \
      [--out-sr crates/floris-core/tests/data/abreast_sr_refs.json]
"""
import argparse, copy, os

import numpy as np
import yaml
from floris import FlorisModel
from floris.optimization.yaw_optimization.yaw_optimizer_sr import YawOptimizationSR

from floris_outputs import stable_order, write_cases

HERE = os.path.dirname(os.path.abspath(__file__))
LIBRARY = os.path.join(HERE, "..", "turbine_library")
INPUTS = os.path.join(HERE, "..", "..", "..", "..", "shared", "refs", "floris", "examples",
                      "inputs")

ap = argparse.ArgumentParser()
ap.add_argument("--models", default="gauss,gch,jensen,turbopark,emgauss,cc")
ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "data", "abreast_refs.json"))
ap.add_argument("--out-sr",
                default=os.path.join(HERE, "..", "tests", "data", "abreast_sr_refs.json"))
args = ap.parse_args()

MODEL_FILES = {"gauss": "gch.yaml", "gch": "gch.yaml", "jensen": "jensen.yaml",
               "turbopark": "turbopark.yaml", "emgauss": "emgauss.yaml", "cc": "cc.yaml"}
GRIDS = [(3, "nrel_5MW", 125.88), (6, "nrel_5MW", 125.88), (10, "dtu_10MW", 178.3)]
SPACINGS_D = [(7.0, 5.0), (5.0, 5.0)]
DIRECTIONS_DEG = [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0, 1.0, 89.0, 181.0, 271.0]
YAW_DEG = 20.0


def turbine_dict(name):
    with open(os.path.join(LIBRARY, f"{name}.yaml")) as f:
        return yaml.safe_load(f)


def grid_layout(side, d, spacing):
    """Turbine k = row * side + column: x = column * sx * d, y = row * sy * d."""
    k = np.arange(side * side)
    return (k % side) * spacing[0] * d, (k // side) * spacing[1] * d


def config(model, turbine, x, y, directions=DIRECTIONS_DEG):
    with open(os.path.join(INPUTS, MODEL_FILES[model])) as f:
        cfg = yaml.safe_load(f)
    cfg["name"] = f"abreast {model}"
    cfg["logging"]["console"]["level"] = "ERROR"
    cfg["farm"] = {"layout_x": list(map(float, x)), "layout_y": list(map(float, y)),
                   "turbine_type": [turbine_dict(turbine)]}
    n = len(directions)
    cfg["flow_field"].update({"wind_directions": list(directions), "wind_speeds": [8.0] * n,
                              "turbulence_intensities": [0.06] * n,
                              "reference_wind_height": -1})
    cfg["flow_field"].pop("multidim_conditions", None)
    if model == "gauss":
        for key in ("enable_secondary_steering", "enable_yaw_added_recovery",
                    "enable_transverse_velocities"):
            cfg["wake"][key] = False
    return cfg


def floris_order(fm):
    """FLORIS's turbine order per condition, [condition][position]: `sorted_coord_indices`,
    checked equal to the order of every rotor point (`sorted_indices`, which sorts the solver's
    arrays) so that one order per condition is what FLORIS solved in."""
    grid = fm.core.grid
    order = grid.sorted_coord_indices
    points = grid.sorted_indices.reshape(order.shape + (-1,))
    assert (points == order[:, :, None]).all(), "rotor points sorted differently"
    return order.tolist()


def run(model, side, turbine, d, spacing, yawed):
    sx, sy = spacing
    k = np.arange(side * side)
    x, y = grid_layout(side, d, spacing)
    yaw = np.where(k % side < side - 1, YAW_DEG, 0.0) if yawed else np.zeros(side * side)
    yaw = np.tile(yaw, (len(DIRECTIONS_DEG), 1))
    cfg = config(model, turbine, x, y)
    fm = FlorisModel(copy.deepcopy(cfg))
    fm.set(yaw_angles=yaw)
    fm.run()
    cfg["farm"]["turbine_type"] = [turbine]
    name = f"{model}/{side}x{side}_{sx:g}x{sy:g}D_{'yaw' if yawed else 'zero'}"
    return {"name": name, "model": model, "floris_input": cfg, "yaw_deg": yaw.tolist(),
            "solve_order": floris_order(fm),
            "stable_sort": stable_order(fm, len(DIRECTIONS_DEG)),
            "outputs": {
                "turbine_power_W": fm.get_turbine_powers().tolist(),
                "rotor_average_velocity_mps": fm.turbine_average_velocities.tolist(),
                "turbine_effective_ti": fm.get_turbine_TIs().tolist(),
            }}


SR_DIRECTIONS_DEG = [0.0, 45.0, 90.0, 180.0, 270.0]


def run_serial_refine(model, side, turbine, d, spacing):
    x, y = grid_layout(side, d, spacing)
    cfg = config(model, turbine, x, y, SR_DIRECTIONS_DEG)
    fm = FlorisModel(copy.deepcopy(cfg))
    fm.run()
    solve_order = floris_order(fm)
    sr = YawOptimizationSR(fm, minimum_yaw_angle=-25.0, maximum_yaw_angle=25.0,
                           Ny_passes=[5, 4])
    df = sr.optimize(print_progress=False)
    cfg["farm"]["turbine_type"] = [turbine]
    return {"name": f"sr_{model}/{side}x{side}_{spacing[0]:g}x{spacing[1]:g}D", "model": model,
            "floris_input": cfg, "bounds_deg": [-25.0, 25.0], "ny_passes": [5, 4],
            "solve_order": solve_order, "stable_sort": stable_order(fm, len(SR_DIRECTIONS_DEG)),
            "visiting_order": sr.turbines_ordered_array_subset.tolist(),
            "yaw_deg": np.vstack(df["yaw_angles_opt"].to_numpy()).tolist(),
            "farm_power_w": df["farm_power_opt"].tolist(),
            "baseline_farm_power_w": df["farm_power_baseline"].tolist()}


sr_cases = [run_serial_refine(model, side, turbine, d, spacing)
            for model in ("gch", "cc")
            for side, turbine, d in GRIDS[:2]
            for spacing in SPACINGS_D]
write_cases(args.out_sr, "gen_abreast_refs.py",
            "Serial-Refine: yaw_deg is FLORIS's optimum [condition][turbine]; visiting_order[c] is "
            "YawOptimizationSR's turbines_ordered_array_subset[c]; solve_order[c] is the grid's "
            "sorted_coord_indices[c]; stable_sort[c]: that equals the stable argsort", sr_cases)

cases = [run(model, side, turbine, d, spacing, yawed)
         for model in args.models.split(",")
         for side, turbine, d in GRIDS
         for spacing in SPACINGS_D
         for yawed in (False, True)]
write_cases(args.out, "gen_abreast_refs.py",
            "outputs are [condition][turbine]; yaw_deg is [condition][turbine]; floris_input is "
            "the dict given to FlorisModel; solve_order[c] is FLORIS's sorted_coord_indices[c] "
            "(input indices, upstream first); stable_sort[c]: it equals the stable argsort",
            cases)
