"""FLORIS 4.7 reference set per wake-model configuration, for floris-core's tests/model_refs.rs.

Each case is a complete FLORIS input (the dict FlorisModel takes, stored as JSON: the test
feeds it to floris-core's FLORIS-YAML reader unchanged) plus a yaw matrix per condition, and
FLORIS's per-turbine outputs [condition][turbine]: power, rotor-average velocity, TI, Ct, axial
induction. Layouts (random, the paper's 3x3, a row), directions, yaw, shear, TI and turbines
vary from case to case.

Configurations (`--models`, comma-separated):
  gauss  classic Gauss: gauss/gauss/sosfs/crespo_hernandez, every GCH term off
  gch    FLORIS's default: the same models, secondary steering + yaw-added recovery +
         transverse velocities on
  gch_ss / gch_yar / gch_tv   one GCH term alone (to localise a disagreement)

Usage (floris==4.7 and pyyaml in a venv outside the repo):
  /work/venv-floris/bin/python gen_model_refs.py [--seed 12] [--out ../tests/data/model_refs.json]
"""
import argparse, copy, datetime, json, os

import numpy as np
import yaml
import floris
from floris import FlorisModel

from floris_outputs import stable_order, turbine_outputs

HERE = os.path.dirname(os.path.abspath(__file__))
LIBRARY = os.path.join(HERE, "..", "turbine_library")
FLORIS_LIBRARY = os.path.join(os.path.dirname(floris.__file__), "turbine_library")

ap = argparse.ArgumentParser()
ap.add_argument("--seed", type=int, default=12)
ap.add_argument("--models", default="gauss,gch,gch_ss,gch_yar,gch_tv")
ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "data", "model_refs.json"))
args = ap.parse_args()
rng = np.random.default_rng(args.seed)


def turbine_dict(name):
    """The turbine definition, from floris-core's built-in library (FLORIS's files and dtu_10MW)."""
    for folder in (LIBRARY, FLORIS_LIBRARY):
        path = os.path.join(folder, f"{name}.yaml")
        if os.path.exists(path):
            with open(path) as f:
                return yaml.safe_load(f)
    raise FileNotFoundError(name)


GCH_FLAGS = {
    "gauss": (False, False, False),
    "gch": (True, True, True),
    "gch_ss": (True, False, False),
    "gch_yar": (False, True, False),
    "gch_tv": (False, False, True),
}


def config(model, turbine, x, y, ws, wd, ti, shear, grid_points=3):
    cfg = copy.deepcopy(FlorisModel.get_defaults())
    cfg["name"] = f"{model} reference"
    cfg["logging"]["console"]["level"] = "ERROR"
    cfg["solver"] = {"type": "turbine_grid", "turbine_grid_points": grid_points}
    cfg["farm"] = {"layout_x": list(map(float, x)), "layout_y": list(map(float, y)),
                   "turbine_type": [turbine_dict(turbine)]}
    f = cfg["flow_field"]
    f.update({"wind_speeds": list(map(float, ws)), "wind_directions": list(map(float, wd)),
              "turbulence_intensities": list(map(float, ti)), "wind_shear": float(shear),
              "wind_veer": 0.0, "air_density": 1.225, "reference_wind_height": -1})
    w = cfg["wake"]
    w["model_strings"] = {"combination_model": "sosfs", "deflection_model": "gauss",
                          "turbulence_model": "crespo_hernandez", "velocity_model": "gauss"}
    ss, yar, tv = GCH_FLAGS[model]
    w["enable_secondary_steering"] = ss
    w["enable_yaw_added_recovery"] = yar
    w["enable_transverse_velocities"] = tv
    return cfg


def run(model, name, turbine, x, y, yaw, ws, wd, ti, shear):
    cfg = config(model, turbine, x, y, ws, wd, ti, shear)
    fm = FlorisModel(copy.deepcopy(cfg))
    fm.set(yaw_angles=np.asarray(yaw, float))
    fm.run()
    out = turbine_outputs(fm)
    stable = stable_order(fm, len(ws))
    # Stored with the turbine by name (floris-core has FLORIS's library and dtu_10MW built in).
    cfg["farm"]["turbine_type"] = [turbine]
    return {"name": f"{model}/{name}", "model": model, "floris_input": cfg,
            "yaw_deg": np.asarray(yaw, float).tolist(), "stable_sort": stable, "outputs": out}


def random_layout(n, d):
    side = max(6.0, 4.0 * np.sqrt(n)) * d
    pts = []
    while len(pts) < n:
        p = rng.uniform(0, side, 2)
        if all(np.hypot(*(p - q)) >= 3.0 * d for q in pts):
            pts.append(p)
    a = np.array(pts)
    return np.round(a[:, 0], 3), np.round(a[:, 1], 3)


DIAM = {"nrel_5MW": 125.88, "iea_15MW": 242.24, "dtu_10MW": 178.3, "iea_10MW": 198.0}


def scenarios():
    """(name, turbine, x, y, yaw[cond][turbine], ws, wd, ti, shear), drawn once for every model."""
    out = []
    d = DIAM["dtu_10MW"]
    x = np.repeat(np.arange(3) * 7.0 * d, 3)
    y = np.tile(np.arange(3) * 5.0 * d, 3)
    rows = np.arange(9) // 3
    yaws = [np.zeros(9), np.array([25.0, 20.0, 0.0])[rows], np.array([-20.0, 15.0, 0.0])[rows],
            np.array([30.0, 25.0, 0.0])[rows]]
    out.append(("paper_3x3_270", "dtu_10MW", x, y, np.array(yaws), [8.0] * 4, [270.0] * 4,
                [0.06] * 4, 0.12))
    d = DIAM["nrel_5MW"]
    out.append(("row_3_nrel", "nrel_5MW", [0.0, 5 * d, 10 * d], [0.0] * 3,
                np.array([[0, 0, 0], [20, 10, 0], [-15, 15, 0], [25, 0, 0]], float),
                [8.0, 9.0, 7.0, 11.0], [270.0, 272.0, 265.0, 270.0], [0.06, 0.08, 0.1, 0.06], 0.12))
    turbines = ["nrel_5MW", "iea_15MW", "dtu_10MW", "nrel_5MW", "iea_10MW", "nrel_5MW"]
    for c, turbine in enumerate(turbines):
        n = int(rng.integers(3, 24))
        x, y = random_layout(n, DIAM[turbine])
        k = 4
        yaw = np.round(rng.uniform(-25, 25, (k, n)), 3)
        ws = np.round(rng.uniform(4.5, 14, k), 4)
        wd = np.round(rng.uniform(0, 360, k), 3)
        ti = np.round(rng.uniform(0.04, 0.14, k), 5)
        shear = [0.12, 0.0, 0.2, 0.12, 0.08, 0.3][c]
        out.append((f"random_{turbine}_n{n}_{c}", turbine, x, y, yaw, ws, wd, ti, shear))
    return out


cases = []
SCENARIOS = scenarios()
for model in args.models.split(","):
    for s in SCENARIOS:
        cases.append(run(model, *s))
meta = {"generator": "crates/floris-core/scripts/gen_model_refs.py", "seed": args.seed,
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "floris_version": floris.__version__,
        "notes": "outputs are [condition][turbine]; yaw_deg is [condition][turbine]; floris_input "
                 "is the dict given to FlorisModel; stable_sort[c]: FLORIS's argsort equals the stable one"}
with open(args.out, "w") as f:
    json.dump({"meta": meta, "cases": cases}, f, separators=(",", ":"))
for c in cases:
    print(c["name"], len(c["yaw_deg"][0]), "turbines", len(c["yaw_deg"]), "conditions",
          "stable" if all(c["stable_sort"]) else "UNSTABLE SORT")
print("wrote", args.out, os.path.getsize(args.out), "bytes")
