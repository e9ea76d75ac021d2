"""FLORIS 4.7 reference set for the flow field's turbulence intensity at points
(`FlorisModel.sample_ti_at_points`), for tests/ti_points.rs.

FLORIS's flow solvers raise the ambient TI at a flow point by each upstream wake's added TI
(the turbulence model's, e.g. Crespo-Hernandez) where that wake's deficit there exceeds
0.05 m/s (in `full_flow_cc_solver`: the running cumulative deficit), within 2 D across and
15 D downstream, keeping the largest `sqrt(TI+^2 + TI_inf^2)`; the empirical Gauss flow solver
leaves the ambient TI everywhere.

Each case is one of FLORIS's example input files (`../shared/refs/floris/examples/inputs/`)
with the scenario's farm and conditions: gch.yaml (GCH), gch.yaml with every GCH term off
(classic Gauss), jensen.yaml, turboparkgauss.yaml (unyawed: its deflection model is `none`),
cc.yaml and emgauss.yaml. Scenarios:

  row_3     three nrel_5MW 630 m apart, yawed, three conditions (270, 274, 263 deg)
  grid_2x3  6 D x 3 D, yawed, two conditions (turbines abreast)

The points of each condition start with the turbines' hubs in FLORIS's sorted order (so that
`cc`'s flow solver, which takes source m's position from the m-th flow point, sees the hubs,
as floris-core does; see gen_cc_flow_refs.py), then `points_around` the rotors (moved 0.37 m,
0.23 m off its round positions: one of its columns lies exactly on the reach limit 15 D behind
the last turbine, where the side a point falls on depends on the last bit of the coordinate
rotation) and a line along each wake at hub height (the points where the added TI switches on
and off).

Case format as gen_cc_flow_refs.py; outputs add `sampled_ti[c]` per condition.

Usage (floris==4.7 and pyyaml in a venv outside the repo):
  $CARGO_TARGET_DIR/flvenv/bin/python gen_ti_points_refs.py [--out ../tests/data/ti_points_refs.json]
"""
import argparse, copy, os

import numpy as np
import yaml
from floris import FlorisModel

from floris_outputs import points_around, stable_order, turbine_outputs, write_cases

HERE = os.path.dirname(os.path.abspath(__file__))
INPUTS = os.path.join(HERE, "..", "..", "..", "..", "shared", "refs", "floris", "examples",
                      "inputs")

ap = argparse.ArgumentParser()
ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "data", "ti_points_refs.json"))
args = ap.parse_args()

D = 125.88  # nrel_5MW
HUB = 90.0
# (configuration, example file, GCH terms on)
MODELS = [("gch", "gch.yaml", True), ("classic", "gch.yaml", False),
          ("jensen", "jensen.yaml", False), ("turboparkgauss", "turboparkgauss.yaml", False),
          ("cc", "cc.yaml", True), ("empirical_gauss", "emgauss.yaml", False)]


def config(file, gch, x, y, ws, wd, ti):
    with open(os.path.join(INPUTS, file)) as f:
        cfg = yaml.safe_load(f)
    cfg["name"] = f"{file} TI-at-points reference"
    cfg["logging"]["console"]["level"] = "ERROR"
    cfg["farm"] = {"layout_x": list(map(float, x)), "layout_y": list(map(float, y)),
                   "turbine_type": ["nrel_5MW"]}
    cfg["flow_field"].update({"wind_speeds": list(map(float, ws)),
                              "wind_directions": list(map(float, wd)),
                              "turbulence_intensities": list(map(float, ti))})
    w = cfg["wake"]
    if "enable_secondary_steering" in w:
        w["enable_secondary_steering"] = gch
        w["enable_yaw_added_recovery"] = gch
        w["enable_transverse_velocities"] = gch
    return cfg


def wake_lines(fm, c, x, y):
    """Hub-height points along each turbine's wake axis (before deflection), 0.5 to 16 D
    downstream, and 1.9 to 2.1 D to its side (the added TI's lateral reach), ground frame."""
    wd = np.radians(fm.core.flow_field.wind_directions[c] - 270.0)
    along = np.array([np.cos(wd), np.sin(wd)]) * -1.0  # downwind, as FLORIS rotates
    across = np.array([-along[1], along[0]])
    pts = []
    for xi, yi in zip(x, y):
        for s in np.linspace(0.5, 16.0, 12):
            for a in (0.0, 1.9, 2.1, -0.6):
                p = np.array([xi, yi]) + s * D * along + a * D * across
                pts.append([p[0], p[1], HUB])
    return pts


def run(model, file, gch, name, x, y, yaw, ws, wd, ti):
    yaw = np.asarray(yaw, float)
    if model == "turboparkgauss":
        yaw = 0.0 * yaw  # its example file's deflection model is `none`
    cfg = config(file, gch, x, y, ws, wd, ti)
    fm = FlorisModel(copy.deepcopy(cfg))
    fm.set(yaw_angles=yaw)
    fm.run()
    out = turbine_outputs(fm)
    stable = stable_order(fm, len(ws))
    px, py, pz = points_around(x, y, D, HUB)
    # Off the added TI's reach limits: points_around puts a column at exactly 15 D behind the
    # last turbine, where the side a point falls depends on the last bit of the rotation.
    around = np.stack([px + 0.37, py + 0.23, pz], axis=1).tolist()
    points, tis, us = [], [], []
    for c in range(len(ws)):
        one = FlorisModel(copy.deepcopy(cfg))
        one.set(wind_speeds=[ws[c]], wind_directions=[wd[c]], turbulence_intensities=[ti[c]],
                yaw_angles=yaw[c:c + 1])
        one.run()
        order = one.core.grid.sorted_coord_indices[0]
        hubs = [[float(x[t]), float(y[t]), HUB] for t in order]
        pts = np.array(hubs + around + wake_lines(one, 0, x, y))
        tis.append(one.sample_ti_at_points(pts[:, 0], pts[:, 1], pts[:, 2])[0].tolist())
        us.append(one.sample_flow_at_points(pts[:, 0], pts[:, 1], pts[:, 2])[0].tolist())
        points.append(pts.tolist())
    out["sampled_points_m"] = points
    out["sampled_ti"] = tis
    out["sampled_u_mps"] = us
    cfg["farm"]["turbine_type"] = ["nrel_5MW"]
    return {"name": f"{model}/{name}", "model": model, "floris_input": cfg,
            "yaw_deg": yaw.tolist(), "stable_sort": stable, "outputs": out}


def scenarios():
    s = 630.0
    out = [("row_3", [0.0, s, 2 * s], [0.0, 0.0, 0.0],
            [[25.0, 15.0, 0.0], [-20.0, 10.0, 0.0], [20.0, -15.0, 5.0]],
            [8.0, 10.0, 7.0], [270.0, 274.0, 263.0], [0.06, 0.10, 0.08])]
    gx = np.repeat(np.arange(3) * 6.0 * D, 2)
    gy = np.tile(np.arange(2) * 3.0 * D, 3)
    out.append(("grid_2x3", gx, gy, [[25.0, 25.0, 20.0, 15.0, 0.0, 0.0],
                                     [-15.0, 20.0, 10.0, -10.0, 0.0, 5.0]],
                [9.0, 8.0], [270.0, 268.0], [0.07, 0.06]))
    return out


cases = []
for model, file, gch in MODELS:
    for name, x, y, yaw, ws, wd, ti in scenarios():
        cases.append(run(model, file, gch, name, x, y, yaw, ws, wd, ti))

write_cases(args.out, "gen_ti_points_refs.py",
            "outputs are [condition][turbine]; sampled_points_m, sampled_ti and sampled_u_mps "
            "are [condition][point] (each condition sampled on its own, its hubs first in "
            "FLORIS's sorted order); yaw_deg is [condition][turbine]; floris_input is the dict "
            "given to FlorisModel; stable_sort[c]: FLORIS's argsort equals the stable one",
            cases)
