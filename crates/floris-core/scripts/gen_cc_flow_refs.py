"""FLORIS 4.7 reference set for flow sampling of the cumulative Gauss-curl model (`cc`), for
tests/cc_flow.rs.

FLORIS samples the `cc` flow with `full_flow_cc_solver`. In its cumulative term Λ that solver
takes upstream source m's position from the *flow grid's* row m (the m-th sample point; on a
plane the m-th column at the plane's mid y), not from turbine m's rotor as `cc_solver` does
(see docs/validation.md). floris-core takes the turbines' hubs. So that FLORIS's numbers are the
physical ones, every point set here starts with the turbines' hubs **in FLORIS's sorted order
for the condition** (one `sample_flow_at_points` call per condition); the points after them are
behind, beside, above and below the rotors. Planes are recorded for

  pair_2     a two-turbine farm (Λ sums over m < i - 1: empty for two sources, so FLORIS's
             plane has no row quirk and must match), and
  row_5      the five-turbine row, where it has: recorded to measure the difference, not to
             match.

Case format as gen_gch_flow_refs.py: a complete FLORIS input dict (FLORIS's examples/inputs/cc.yaml
with the scenario's farm, conditions and GCH switches), yaw [condition][turbine], FLORIS's
per-turbine outputs, `sampled_points_m[c]` / `sampled_u_mps[c]` per condition, `hub_points[c]`
(how many leading points are hubs), `horizontal_plane` (16 x 9 at hub height, condition 0).

Configurations: `gch` (cc.yaml: all three GCH terms on) and `classic` (all off). Scenarios:
  row_5       five nrel_5MW 630 m apart, yawed, two conditions (270/273 deg)
  grid_3x3    7 D x 5 D, yawed, 270 and 266 deg (turbines abreast; other sort orders)
  row_5_peak  the row with the peak-shaving operation model at ambient TI 0.095, under its 0.1 threshold (its thrust depends on
              the rotor-mean TI, which the flow solver takes after the solve: above the
              threshold where the yaw-added mixing or the wake-added TI raise it)
  pair_2      two turbines, yawed (the plane check)

Usage (floris==4.7 and pyyaml in a venv outside the repo):
  $CARGO_TARGET_DIR/flvenv/bin/python gen_cc_flow_refs.py [--out ../tests/data/cc_flow_refs.json]
"""
import argparse, copy, os

import numpy as np
import yaml
import floris
from floris import FlorisModel

from floris_outputs import points_around, stable_order, turbine_outputs, write_cases

HERE = os.path.dirname(os.path.abspath(__file__))
LIBRARY = os.path.join(HERE, "..", "turbine_library")
CC_YAML = os.path.join(HERE, "..", "..", "..", "..", "shared", "refs", "floris", "examples",
                       "inputs", "cc.yaml")

ap = argparse.ArgumentParser()
ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "data", "cc_flow_refs.json"))
args = ap.parse_args()

D = 125.88  # nrel_5MW
HUB = 90.0
with open(CC_YAML) as f:
    BASE = yaml.safe_load(f)


def config(model, x, y, ws, wd, ti, shear, operation_model=None):
    cfg = copy.deepcopy(BASE)
    cfg["name"] = f"cc {model} flow reference"
    cfg["logging"]["console"]["level"] = "ERROR"
    cfg["farm"] = {"layout_x": list(map(float, x)), "layout_y": list(map(float, y)),
                   "turbine_type": ["nrel_5MW"]}
    f = cfg["flow_field"]
    f.update({"wind_speeds": list(map(float, ws)), "wind_directions": list(map(float, wd)),
              "turbulence_intensities": list(map(float, ti)), "wind_shear": float(shear)})
    on = model == "gch"
    w = cfg["wake"]
    w["enable_secondary_steering"] = on
    w["enable_yaw_added_recovery"] = on
    w["enable_transverse_velocities"] = on
    if operation_model is not None:
        with open(os.path.join(LIBRARY, "nrel_5MW.yaml")) as f:
            turbine = yaml.safe_load(f)
        turbine["operation_model"] = operation_model
        cfg["farm"]["turbine_type"] = [turbine]
    return cfg


def run(model, name, x, y, yaw, ws, wd, ti, shear, operation_model=None, plane=False):
    yaw = np.asarray(yaw, float)
    cfg = config(model, x, y, ws, wd, ti, shear, operation_model)
    fm = FlorisModel(copy.deepcopy(cfg))
    fm.set(yaw_angles=yaw)
    fm.run()
    out = turbine_outputs(fm)
    stable = stable_order(fm, len(ws))
    points, u, hubs = [], [], []
    gx, gy, gz = points_around(x, y, D, HUB)
    for c in range(len(ws)):
        one = copy.deepcopy(cfg)
        f = one["flow_field"]
        for key in ("wind_speeds", "wind_directions", "turbulence_intensities"):
            f[key] = [f[key][c]]
        fc = FlorisModel(one)
        fc.set(yaw_angles=yaw[c:c + 1])
        order = fc.core.grid.sorted_coord_indices[0]
        px = np.concatenate([np.asarray(x, float)[order], gx])
        py = np.concatenate([np.asarray(y, float)[order], gy])
        pz = np.concatenate([np.full(len(x), HUB), gz])
        u.append(fc.sample_flow_at_points(px, py, pz)[0].tolist())
        points.append(np.stack([px, py, pz], axis=1).tolist())
        hubs.append(len(x))
    out["sampled_points_m"] = points
    out["sampled_u_mps"] = u
    out["hub_points"] = hubs
    planes = []
    if plane:
        fp = FlorisModel(copy.deepcopy(cfg))
        fp.set(yaw_angles=yaw)
        p = fp.calculate_horizontal_plane(height=HUB, x_resolution=16, y_resolution=9,
                                          findex_for_viz=0)
        df = p.df
        planes.append({"condition": 0, "height_m": HUB, "x_resolution": 16, "y_resolution": 9,
                       "x1_m": df.x1.tolist(), "x2_m": df.x2.tolist(), "u_mps": df.u.tolist()})
    out["horizontal_plane"] = planes
    return {"name": f"{model}/{name}", "model": model, "floris_input": cfg,
            "yaw_deg": yaw.tolist(), "stable_sort": stable, "outputs": out}


def scenarios():
    s = 630.0
    row_x, row_y = [s * k for k in range(5)], [0.0] * 5
    gx = np.repeat(np.arange(3) * 7.0 * D, 3).tolist()
    gy = np.tile(np.arange(3) * 5.0 * D, 3).tolist()
    return [
        ("row_5", row_x, row_y, [[20.0, 15.0, -10.0, 5.0, 0.0], [-15.0, 10.0, 20.0, 0.0, 0.0]],
         [8.0, 10.0], [270.0, 273.0], [0.06, 0.08], 0.12, None, True),
        ("grid_3x3", gx, gy, [[25.0, 25.0, 25.0, 15.0, 15.0, 15.0, 0.0, 0.0, 0.0],
                              [-20.0, 10.0, 20.0, 5.0, -10.0, 15.0, 0.0, 5.0, 0.0]],
         [8.0, 9.0], [270.0, 266.0], [0.06, 0.07], 0.12, None, False),
        ("row_5_peak", row_x, row_y, [[20.0, 15.0, -10.0, 5.0, 0.0]], [10.5], [271.0], [0.095],
         0.12, "peak-shaving", False),
        ("pair_2", [0.0, 630.0], [0.0, 60.0], [[25.0, 0.0]], [8.0], [270.0], [0.06], 0.12, None,
         True),
    ]


cases = []
for model in ("gch", "classic"):
    for name, x, y, yaw, ws, wd, ti, shear, op, plane in scenarios():
        cases.append(run(model, name, x, y, yaw, ws, wd, ti, shear, op, plane))

write_cases(args.out, "gen_cc_flow_refs.py",
            "outputs are [condition][turbine]; sampled_points_m and sampled_u_mps are "
            "[condition][point], the first hub_points[condition] points the hubs in FLORIS's "
            "sorted order; horizontal_plane[k] is calculate_horizontal_plane at findex_for_viz "
            "= its condition; floris_input is the dict given to FlorisModel; stable_sort[c]: "
            "FLORIS's argsort equals the stable one",
            cases)
