"""FLORIS 4.7 reference set for flow sampling under the Gauss-Curl Hybrid terms, for
tests/gch_flow.rs.

FLORIS samples the flow (`sample_flow_at_points`, `calculate_horizontal_plane`) with its
`full_flow_sequential_solver`, which applies the GCH terms its own way (the wake-added yaw from
the turbine grid's final transverse velocities, no yaw-added mixing of its own); this set pins
that down. Same case format as gen_wake_refs.py: a complete FLORIS input dict (FLORIS's default
gch input, gauss/gauss/sosfs/crespo_hernandez, turbine_grid 3) with the GCH switches of the
configuration, a yaw matrix [condition][turbine], FLORIS's per-turbine outputs, and

  sampled_points_m / sampled_u_mps   sample_flow_at_points on points behind, beside, above and
                                     below the rotors, every condition ([condition][point])
  horizontal_plane                   calculate_horizontal_plane at hub height (16 x 9, FLORIS's
                                     default bounds), conditions 0 and 1 (`planes[c]`): the
                                     FlowFieldPlanarGrid path; x1/x2 are ground-frame CutPlane
                                     coordinates; u, v, w
  vertical_planes                    calculate_y_plane at y' = 0 and 0.4 D (14 x 8) and
                                     calculate_cross_plane 5 D behind the first rotor (12 x 8),
                                     FLORIS's default bounds, condition 0: x1, x2, x3 in
                                     the wind frame as FLORIS reports them; u, v, w

Configurations (`gch` switches: secondary steering, yaw-added recovery, transverse velocities):
  gch           all three on (FLORIS's gch.yaml)
  steering      enable_secondary_steering alone
  recovery      enable_yaw_added_recovery alone
  transverse    enable_transverse_velocities alone
  steering_transverse, steering_recovery, recovery_transverse   the pairs (the terms interact:
                the wake-added yaw reads the transverse velocities, the mixing reads both)
  classic       all off (the classic Gauss model; a check of the test itself)

Scenarios (each run under every configuration):
  row_3         gch.yaml's 3-turbine row (nrel_5MW, 630 m apart), yawed, three conditions
                (270/275/262 deg, 8/10/7 m/s, TI 0.06/0.10/0.08), shear 0.12
  grid_2x3      a 2-across, 3-deep grid with turbines abreast (equal x' at 270 deg: the
                transverse velocities of one reach the other), yawed, shear 0.2
  hetero_row    the row under a 2D heterogeneous map (FLORIS's gch_heterogeneous_inflow.yaml
                style: four corners), shear 0.0 and 0.12
  row_3_grid2   the row on a 2x2 turbine grid (FLORIS's flow solver re-solves on 3x3), one
                condition

Usage (floris==4.7 and pyyaml in a venv outside the repo):
  $CARGO_TARGET_DIR/flvenv/bin/python gen_gch_flow_refs.py [--out ../tests/data/gch_flow_refs.json]
"""
import argparse, copy, os

import numpy as np
import floris
from floris import FlorisModel

from floris_outputs import points_around, stable_order, turbine_outputs, write_cases

HERE = os.path.dirname(os.path.abspath(__file__))

ap = argparse.ArgumentParser()
ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "data", "gch_flow_refs.json"))
args = ap.parse_args()

MODELS = {
    "gch": (True, True, True),
    "steering": (True, False, False),
    "recovery": (False, True, False),
    "transverse": (False, False, True),
    "steering_transverse": (True, False, True),
    "steering_recovery": (True, True, False),
    "recovery_transverse": (False, True, True),
    "classic": (False, False, False),
}
D = 125.88  # nrel_5MW
HUB = 90.0


def config(model, x, y, ws, wd, ti, shear, het=None, grid_points=3):
    cfg = copy.deepcopy(FlorisModel.get_defaults())
    cfg["name"] = f"{model} flow reference"
    cfg["logging"]["console"]["level"] = "ERROR"
    cfg["solver"] = {"type": "turbine_grid", "turbine_grid_points": grid_points}
    cfg["farm"] = {"layout_x": list(map(float, x)), "layout_y": list(map(float, y)),
                   "turbine_type": ["nrel_5MW"]}
    f = cfg["flow_field"]
    f.update({"wind_speeds": list(map(float, ws)), "wind_directions": list(map(float, wd)),
              "turbulence_intensities": list(map(float, ti)), "wind_shear": float(shear),
              "wind_veer": 0.0, "air_density": 1.225, "reference_wind_height": -1})
    if het is not None:
        f["heterogeneous_inflow_config"] = het
    w = cfg["wake"]
    w["model_strings"] = {"combination_model": "sosfs", "deflection_model": "gauss",
                          "turbulence_model": "crespo_hernandez", "velocity_model": "gauss"}
    steering, recovery, transverse = MODELS[model]
    w["enable_secondary_steering"] = steering
    w["enable_yaw_added_recovery"] = recovery
    w["enable_transverse_velocities"] = transverse
    w["enable_active_wake_mixing"] = False
    return cfg


def run(model, name, x, y, yaw, ws, wd, ti, shear, het=None, grid_points=3):
    yaw = np.asarray(yaw, float)
    cfg = config(model, x, y, ws, wd, ti, shear, het, grid_points)
    fm = FlorisModel(copy.deepcopy(cfg))
    fm.set(yaw_angles=yaw)
    fm.run()
    out = turbine_outputs(fm)
    stable = stable_order(fm, len(ws))
    px, py, pz = points_around(x, y, D, HUB)
    u = fm.sample_flow_at_points(px, py, pz)
    out["sampled_points_m"] = np.stack([px, py, pz], axis=1).tolist()
    out["sampled_u_mps"] = u.tolist()
    planes = []
    for c in range(min(2, len(ws))):
        fp = FlorisModel(copy.deepcopy(cfg))
        fp.set(yaw_angles=yaw)
        plane = fp.calculate_horizontal_plane(height=HUB, x_resolution=16, y_resolution=9,
                                              findex_for_viz=c)
        df = plane.df
        planes.append({"condition": c, "height_m": HUB, "x_resolution": 16, "y_resolution": 9,
                       "x1_m": df.x1.tolist(), "x2_m": df.x2.tolist(), "u_mps": df.u.tolist(),
                       "v_mps": df.v.tolist(), "w_mps": df.w.tolist()})
    out["horizontal_plane"] = planes
    vertical = []
    for c in range(1):
        for normal, coordinate in (("y", 0.0), ("y", 0.4 * D), ("x", min(x) + 5 * D)):
            fp = FlorisModel(copy.deepcopy(cfg))
            fp.set(yaw_angles=yaw)
            if normal == "y":
                p = fp.calculate_y_plane(coordinate, x_resolution=14, z_resolution=8,
                                         findex_for_viz=c)
            else:
                p = fp.calculate_cross_plane(coordinate, y_resolution=12, z_resolution=8,
                                             findex_for_viz=c)
            df = p.df
            vertical.append({"condition": c, "normal": normal, "coordinate_m": coordinate,
                             "resolution": list(p.resolution),
                             **{f"{k}": df[k].tolist() for k in ("x1", "x2", "x3")},
                             "u_mps": df.u.tolist(), "v_mps": df.v.tolist(),
                             "w_mps": df.w.tolist()})
    out["vertical_planes"] = vertical
    cfg["farm"]["turbine_type"] = ["nrel_5MW"]
    return {"name": f"{model}/{name}", "model": model, "floris_input": cfg,
            "yaw_deg": yaw.tolist(), "stable_sort": stable, "outputs": out}


def scenarios():
    s = 630.0
    row_x, row_y = [0.0, s, 2 * s], [0.0, 0.0, 0.0]
    out = [("row_3", row_x, row_y, [[25.0, 15.0, 0.0], [-20.0, 10.0, 0.0], [20.0, -15.0, 5.0]],
            [8.0, 10.0, 7.0], [270.0, 275.0, 262.0], [0.06, 0.10, 0.08], 0.12, None, 3),
           ("row_3_grid2", row_x, row_y, [[25.0, 15.0, 0.0]], [8.0], [271.0], [0.06], 0.12, None,
            2)]
    gx = np.repeat(np.arange(3) * 6.0 * D, 2)
    gy = np.tile(np.arange(2) * 3.0 * D, 3)
    out.append(("grid_2x3", gx, gy, [[25.0, 25.0, 20.0, 15.0, 0.0, 0.0],
                                     [-15.0, 20.0, 10.0, -10.0, 0.0, 5.0]],
                [9.0, 8.0], [270.0, 268.0], [0.07, 0.06], 0.2, None, 3))
    # Rows linear in x and y: the rectangle's two Delaunay triangulations (its corners are
    # cocircular, Qhull's choice is arbitrary) then interpolate alike.
    het = {"speed_multipliers": [[2.0, 1.0, 2.0, 1.0], [1.5, 1.0, 1.2, 0.7]],
           "x": [-300.0, -300.0, 2600.0, 2600.0], "y": [-300.0, 300.0, -300.0, 300.0]}
    for shear in (0.0, 0.12):
        out.append((f"hetero_row_shear{shear}", row_x, row_y,
                    [[25.0, 15.0, 0.0], [-20.0, 10.0, 0.0]], [8.0, 9.0], [270.0, 272.0],
                    [0.06, 0.08], shear, het, 3))
    return out


cases = []
for model in MODELS:
    for name, x, y, yaw, ws, wd, ti, shear, het, grid_points in scenarios():
        cases.append(run(model, name, x, y, yaw, ws, wd, ti, shear, het, grid_points))

write_cases(args.out, "gen_gch_flow_refs.py",
            "outputs are [condition][turbine]; sampled_u_mps is [condition][point]; yaw_deg is "
            "[condition][turbine]; horizontal_plane[k] is calculate_horizontal_plane at "
            "findex_for_viz = its condition; floris_input is the dict given to FlorisModel; "
            "stable_sort[c]: FLORIS's argsort equals the stable one",
            cases)
