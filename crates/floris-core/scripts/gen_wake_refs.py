"""FLORIS 4.7 reference set for the wake models beyond Gauss/GCH, for tests/model_refs_wake.rs.

The companion of gen_model_refs.py (same case format: a complete FLORIS input dict, a yaw matrix
[condition][turbine] and FLORIS's per-turbine outputs), kept in its own data file
(tests/data/model_refs_wake.json) so that each set can be regenerated alone.

Configurations (`--models`, comma-separated; velocity/deflection/combination/turbulence, grid):
  jensen            jensen/jimenez/sosfs/crespo_hernandez      turbine_grid 3 (FLORIS's jensen.yaml)
  jensen_fls        jensen/jimenez/fls/crespo_hernandez        turbine_grid 3
  jensen_max        jensen/gauss/max/crespo_hernandez          turbine_grid 3
  gauss_jimenez     gauss/jimenez/sosfs/crespo_hernandez       turbine_grid 3
  gauss_fls         gauss/gauss/fls/crespo_hernandez           turbine_grid 3
  gauss_cubature    gauss/gauss/sosfs/crespo_hernandez         turbine_cubature_grid 4
  turboparkgauss    turboparkgauss/none/sosfs/none             turbine_cubature_grid 4, zero yaw
  turboparkgauss_ch turboparkgauss/gauss/sosfs/crespo_hernandez turbine_grid 3, yawed
  turboparkgauss_nomirror  as turboparkgauss_ch without the ground image, cubature 5
  none              none/none/sosfs/none                       turbine_grid 3, zero yaw
  cc                cc/gauss/sosfs/crespo_hernandez            turbine_grid 3, GCH on (FLORIS's cc.yaml)
  cc_classic        cc/gauss/sosfs/crespo_hernandez            turbine_grid 3, GCH off, own cc parameters
  cc_cubature       cc/jimenez/sosfs/crespo_hernandez          turbine_cubature_grid 4, GCH on
  turbopark         turbopark/gauss/fls/crespo_hernandez       turbine_grid 3 (FLORIS's turbopark.yaml)
  turbopark_cubature turbopark/none/sosfs/none                 turbine_cubature_grid 4, zero yaw
  turbopark_params  turbopark/gauss/sosfs/crespo_hernandez     turbine_grid 1, A 0.06, sigma_max_rel 3

Usage (floris==4.7 and pyyaml in a venv outside the repo):
  <venv>/bin/python gen_wake_refs.py [--seed 21] [--out ../tests/data/model_refs_wake.json]
"""
import argparse, copy, datetime, json, os

import numpy as np
import yaml
import floris
from floris import FlorisModel

HERE = os.path.dirname(os.path.abspath(__file__))
LIBRARY = os.path.join(HERE, "..", "turbine_library")
FLORIS_LIBRARY = os.path.join(os.path.dirname(floris.__file__), "turbine_library")

ap = argparse.ArgumentParser()
ap.add_argument("--seed", type=int, default=21)
ap.add_argument("--models", default="jensen,jensen_fls,jensen_max,gauss_jimenez,gauss_fls,"
                "gauss_cubature,turboparkgauss,turboparkgauss_ch,turboparkgauss_nomirror,none,"
                "cc,cc_classic,cc_cubature,turbopark,turbopark_cubature,turbopark_params")
ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "data", "model_refs_wake.json"))
args = ap.parse_args()
rng = np.random.default_rng(args.seed)

# name: (velocity, deflection, combination, turbulence, solver type, grid points, yawable, params)
MODELS = {
    "jensen": ("jensen", "jimenez", "sosfs", "crespo_hernandez", "turbine_grid", 3, True, {}),
    "jensen_fls": ("jensen", "jimenez", "fls", "crespo_hernandez", "turbine_grid", 3, True,
                   {"wake_velocity_parameters": {"jensen": {"we": 0.06}},
                    "wake_deflection_parameters": {"jimenez": {"kd": 0.04, "ad": 1.5, "bd": 0.002}}}),
    "jensen_max": ("jensen", "gauss", "max", "crespo_hernandez", "turbine_grid", 3, True, {}),
    "gauss_jimenez": ("gauss", "jimenez", "sosfs", "crespo_hernandez", "turbine_grid", 3, True, {}),
    "gauss_fls": ("gauss", "gauss", "fls", "crespo_hernandez", "turbine_grid", 3, True, {}),
    "gauss_cubature": ("gauss", "gauss", "sosfs", "crespo_hernandez", "turbine_cubature_grid", 4,
                       True, {}),
    "turboparkgauss": ("turboparkgauss", "none", "sosfs", "none", "turbine_cubature_grid", 4,
                       False, {}),
    "turboparkgauss_ch": ("turboparkgauss", "gauss", "sosfs", "crespo_hernandez", "turbine_grid",
                          3, True, {"wake_velocity_parameters": {"turboparkgauss": {"A": 0.05}}}),
    "turboparkgauss_nomirror": ("turboparkgauss", "gauss", "sosfs", "crespo_hernandez",
                                "turbine_cubature_grid", 5, True,
                                {"wake_velocity_parameters": {"turboparkgauss": {
                                    "A": 0.04, "include_mirror_wake": False}}}),
    "none": ("none", "none", "sosfs", "none", "turbine_grid", 3, False, {}),
    # "gch": the three GCH switches on (the other configurations have them off).
    "cc": ("cc", "gauss", "sosfs", "crespo_hernandez", "turbine_grid", 3, True, {"gch": True}),
    "cc_classic": ("cc", "gauss", "sosfs", "crespo_hernandez", "turbine_grid", 3, True,
                   {"wake_velocity_parameters": {"cc": {
                       "a_s": 0.2, "b_s": 0.01, "c_s1": 0.06, "c_s2": 0.12, "a_f": 3.0,
                       "b_f": -0.7, "c_f": 2.3}}}),
    "cc_cubature": ("cc", "jimenez", "sosfs", "crespo_hernandez", "turbine_cubature_grid", 4,
                    True, {"gch": True}),
    "turbopark": ("turbopark", "gauss", "fls", "crespo_hernandez", "turbine_grid", 3, True, {}),
    "turbopark_cubature": ("turbopark", "none", "sosfs", "none", "turbine_cubature_grid", 4,
                           False, {}),
    "turbopark_params": ("turbopark", "gauss", "sosfs", "crespo_hernandez", "turbine_grid", 1,
                         True, {"wake_velocity_parameters": {"turbopark": {
                             "A": 0.06, "sigma_max_rel": 3.0}}}),
}


def turbine_dict(name):
    for folder in (LIBRARY, FLORIS_LIBRARY):
        path = os.path.join(folder, f"{name}.yaml")
        if os.path.exists(path):
            with open(path) as f:
                return yaml.safe_load(f)
    raise FileNotFoundError(name)


def config(model, turbine, x, y, ws, wd, ti, shear):
    vel, defl, comb, turb, solver, points, _, params = MODELS[model]
    cfg = copy.deepcopy(FlorisModel.get_defaults())
    cfg["name"] = f"{model} reference"
    cfg["logging"]["console"]["level"] = "ERROR"
    cfg["solver"] = {"type": solver, "turbine_grid_points": points}
    cfg["farm"] = {"layout_x": list(map(float, x)), "layout_y": list(map(float, y)),
                   "turbine_type": [turbine_dict(turbine)]}
    cfg["flow_field"].update({
        "wind_speeds": list(map(float, ws)), "wind_directions": list(map(float, wd)),
        "turbulence_intensities": list(map(float, ti)), "wind_shear": float(shear),
        "wind_veer": 0.0, "air_density": 1.225, "reference_wind_height": -1})
    w = cfg["wake"]
    w["model_strings"] = {"combination_model": comb, "deflection_model": defl,
                          "turbulence_model": turb, "velocity_model": vel}
    gch = bool(params.get("gch", False))
    w["enable_secondary_steering"] = gch
    w["enable_yaw_added_recovery"] = gch
    w["enable_transverse_velocities"] = gch
    for section, blocks in params.items():
        if section == "gch":
            continue
        for name, values in blocks.items():
            w.setdefault(section, {}).setdefault(name, {}).update(values)
    return cfg


def run(model, name, turbine, x, y, yaw, ws, wd, ti, shear):
    yaw = np.asarray(yaw, float)
    if not MODELS[model][6]:
        yaw = np.zeros_like(yaw)  # FLORIS's `none` deflection refuses yaw
    cfg = config(model, turbine, x, y, ws, wd, ti, shear)
    fm = FlorisModel(copy.deepcopy(cfg))
    fm.set(yaw_angles=yaw)
    fm.run()
    out = {
        "turbine_power_W": fm.get_turbine_powers().tolist(),
        "rotor_average_velocity_mps": fm.turbine_average_velocities.tolist(),
        "turbine_effective_ti": fm.get_turbine_TIs().tolist(),
        "turbine_thrust_coefficient": fm.get_turbine_thrust_coefficients().tolist(),
        "turbine_axial_induction": fm.get_turbine_ais().tolist(),
    }
    cfg["farm"]["turbine_type"] = [turbine]
    return {"name": f"{model}/{name}", "model": model, "floris_input": cfg,
            "yaw_deg": yaw.tolist(), "outputs": out}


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
    yaws = [np.zeros(9), np.array([25.0, 20.0, 0.0])[rows], np.array([-20.0, 15.0, 0.0])[rows]]
    out.append(("paper_3x3_270", "dtu_10MW", x, y, np.array(yaws), [8.0] * 3, [270.0] * 3,
                [0.06] * 3, 0.12))
    d = DIAM["nrel_5MW"]
    # A row, slightly off-axis: partial top-hat overlaps and wakes reaching 2-3 rotors. Not
    # 5 D apart: FLORIS evaluates Jiménez's deflection upstream too, and 10 D upstream
    # (1 + 2·kd·dx/D = 0 at kd 0.05) it divides by zero, which makes the upstream rotor's
    # power NaN through the Gauss deficit's mask (0 × inf).
    s = 5.3 * d
    out.append(("row_4_nrel", "nrel_5MW", [0.0, s, 2 * s, 3 * s], [0.0, 0.2 * d, -0.1 * d, 0.0],
                np.array([[0, 0, 0, 0], [20, 10, 5, 0], [-15, 15, -5, 0], [25, 0, 10, 0]], float),
                [8.0, 9.0, 7.0, 11.0], [270.0, 272.0, 265.0, 268.5], [0.06, 0.08, 0.1, 0.06], 0.12))
    for c, turbine in enumerate(["nrel_5MW", "iea_15MW", "dtu_10MW", "iea_10MW"]):
        n = int(rng.integers(4, 20))
        x, y = random_layout(n, DIAM[turbine])
        k = 4
        yaw = np.round(rng.uniform(-25, 25, (k, n)), 3)
        ws = np.round(rng.uniform(4.5, 14, k), 4)
        wd = np.round(rng.uniform(0, 360, k), 3)
        ti = np.round(rng.uniform(0.04, 0.14, k), 5)
        shear = [0.12, 0.0, 0.2, 0.08][c]
        out.append((f"random_{turbine}_n{n}_{c}", turbine, x, y, yaw, ws, wd, ti, shear))
    return out


cases = []
SCENARIOS = scenarios()
for model in args.models.split(","):
    for s in SCENARIOS:
        cases.append(run(model, *s))
meta = {"generator": "crates/floris-core/scripts/gen_wake_refs.py", "seed": args.seed,
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "floris_version": floris.__version__,
        "notes": "outputs are [condition][turbine]; yaw_deg is [condition][turbine]; floris_input "
                 "is the dict given to FlorisModel"}
with open(args.out, "w") as f:
    # allow_nan=False: a NaN from FLORIS is a case to fix, not a reference.
    json.dump({"meta": meta, "cases": cases}, f, separators=(",", ":"), allow_nan=False)
for c in cases:
    print(c["name"], len(c["yaw_deg"][0]), "turbines", len(c["yaw_deg"]), "conditions")
print("wrote", args.out, os.path.getsize(args.out), "bytes")
