"""FLORIS 4.7 reference set for the turbine and flow-field options, for tests/turbine_refs.rs.

The same schema as gen_model_refs.py (a complete FLORIS input dict per case, read by
floris-core's FLORIS-YAML reader unchanged, and FLORIS's outputs [condition][turbine]), plus the
set-points beside yaw FLORIS takes: power_setpoints (W), awc_modes, awc_amplitudes (deg).
Written to its own file so it does not collide with the wake-model set.

Groups (`--groups`, comma-separated):
  operation   operation models simple, cosine-loss, simple-derating, mixed, awc, peak-shaving
  multidim    multi-dimensional Cp/Ct (FLORIS's iea_15MW multi-dim files, several Tp/Hs)
  tilt        floating tilt tables with correct_cp_ct_for_tilt (fixed and floating NREL 5 MW)
  veer        wind veer
  hetero      heterogeneous inflow, 2D and 3D maps, turbines inside and outside the hull

Usage (floris==4.7 and pyyaml in a venv outside the repo):
  $CARGO_TARGET_DIR/flvenv/bin/python gen_turbine_refs.py [--seed 7] [--out ../tests/data/model_refs_turbine.json]
"""
import argparse, copy, datetime, json, os

import numpy as np
import yaml
import floris
from floris import FlorisModel

from floris_outputs import turbine_outputs

HERE = os.path.dirname(os.path.abspath(__file__))
LIBRARY = os.path.join(HERE, "..", "turbine_library")
EXAMPLES = os.path.join(HERE, "..", "..", "..", "..", "shared", "refs", "floris", "examples")

ap = argparse.ArgumentParser()
ap.add_argument("--seed", type=int, default=7)
ap.add_argument("--groups", default="operation,multidim,tilt,veer,hetero")
ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "data", "model_refs_turbine.json"))
args = ap.parse_args()
rng = np.random.default_rng(args.seed)


def turbine_dict(name, **changes):
    """A turbine definition from floris-core's built-in library (FLORIS's files), or from the
    floating examples' turbine_files, with top-level keys changed."""
    for path in (os.path.join(LIBRARY, f"{name}.yaml"),
                 os.path.join(EXAMPLES, "inputs_floating", "turbine_files", f"{name}.yaml")):
        if os.path.exists(path):
            with open(path) as f:
                t = yaml.safe_load(f)
            t.update(changes)
            return t
    raise FileNotFoundError(name)


def config(turbine, x, y, ws, wd, ti, shear=0.12, veer=0.0, rho=1.225, gch=True, het=None,
           multidim=None, grid_points=3):
    cfg = copy.deepcopy(FlorisModel.get_defaults())
    cfg["name"] = "turbine/flow reference"
    cfg["logging"]["console"]["level"] = "ERROR"
    cfg["solver"] = {"type": "turbine_grid", "turbine_grid_points": grid_points}
    cfg["farm"] = {"layout_x": list(map(float, x)), "layout_y": list(map(float, y)),
                   "turbine_type": [turbine]}
    f = cfg["flow_field"]
    f.update({"wind_speeds": list(map(float, ws)), "wind_directions": list(map(float, wd)),
              "turbulence_intensities": list(map(float, ti)), "wind_shear": float(shear),
              "wind_veer": float(veer), "air_density": float(rho), "reference_wind_height": -1})
    if het is not None:
        f["heterogeneous_inflow_config"] = het
    if multidim is not None:
        f["multidim_conditions"] = multidim
    w = cfg["wake"]
    w["model_strings"] = {"combination_model": "sosfs", "deflection_model": "gauss",
                          "turbulence_model": "crespo_hernandez", "velocity_model": "gauss"}
    w["enable_secondary_steering"] = gch
    w["enable_yaw_added_recovery"] = gch
    w["enable_transverse_velocities"] = gch
    w["enable_active_wake_mixing"] = False
    return cfg


def run(group, name, cfg, yaw, power_setpoints=None, awc_modes=None, awc_amplitudes=None):
    fm = FlorisModel(copy.deepcopy(cfg))
    kw = {"yaw_angles": np.asarray(yaw, float)}
    if power_setpoints is not None:
        kw["power_setpoints"] = np.asarray(power_setpoints, float)
    if awc_modes is not None:
        kw["awc_modes"] = np.asarray(awc_modes)
        kw["awc_amplitudes"] = np.asarray(awc_amplitudes, float)
    fm.set(**kw)
    fm.run()
    out = turbine_outputs(fm)
    case = {"name": f"{group}/{name}", "group": group, "floris_input": cfg,
            "yaw_deg": np.asarray(yaw, float).tolist(), "outputs": out}
    if power_setpoints is not None:
        case["power_setpoint_w"] = np.asarray(power_setpoints, float).tolist()
    if awc_modes is not None:
        case["awc_modes"] = np.asarray(awc_modes).tolist()
        case["awc_amplitude_deg"] = np.asarray(awc_amplitudes, float).tolist()
    print(case["name"], len(x_of(cfg)), "turbines", len(yaw), "conditions")
    return case


def x_of(cfg):
    return cfg["farm"]["layout_x"]


def random_layout(n, d):
    side = max(6.0, 4.0 * np.sqrt(n)) * d
    pts = []
    while len(pts) < n:
        p = rng.uniform(0, side, 2)
        if all(np.hypot(*(p - q)) >= 3.0 * d for q in pts):
            pts.append(p)
    a = np.array(pts)
    return np.round(a[:, 0], 3), np.round(a[:, 1], 3)


def conditions(k, ws=(4.5, 14.0), ti=(0.04, 0.14)):
    return (np.round(rng.uniform(*ws, k), 4), np.round(rng.uniform(0, 360, k), 3),
            np.round(rng.uniform(*ti, k), 5))


D5 = 125.88
ROW = ([0.0, 5 * D5, 10 * D5, 15 * D5], [0.0, 0.0, 0.0, 0.0])


def operation_cases():
    out = []
    x, y = random_layout(9, D5)
    n, k = len(x), 5
    ws, wd, ti = conditions(k)
    yaw = np.round(rng.uniform(-25, 25, (k, n)), 3)
    for model in ("simple", "cosine-loss"):
        for gch in (False, True):
            cfg = config(turbine_dict("nrel_5MW", operation_model=model), x, y, ws, wd, ti,
                         rho=1.18, gch=gch)
            out.append(run("operation", f"{model}_{'gch' if gch else 'gauss'}", cfg, yaw))
    # simple-derating: set-points from 0.5 MW up, some none (1e12); yaw deflects the wakes.
    sp = np.round(rng.uniform(0.5e6, 5.5e6, (k, n)), 1)
    sp[rng.uniform(size=(k, n)) < 0.3] = 1e12
    cfg = config(turbine_dict("nrel_5MW", operation_model="simple-derating"), x, y, ws, wd, ti)
    out.append(run("operation", "simple-derating", cfg, yaw, power_setpoints=sp))
    # A row at 270 deg, where derating the front turbines raises the power behind them.
    wsr, wdr, tir = [8.0, 10.0, 12.0], [270.0, 270.0, 268.0], [0.06, 0.08, 0.06]
    spr = np.array([[1.0e6, 2.0e6, 1e12, 1e12], [3.0e6, 1e12, 2.5e6, 1e12],
                    [1e12, 1e12, 1e12, 1e12]])
    cfg = config(turbine_dict("nrel_5MW", operation_model="simple-derating"), *ROW, wsr, wdr, tir)
    out.append(run("operation", "simple-derating_row", cfg, np.zeros((3, 4)), power_setpoints=spr))
    # mixed: each turbine yawed (no set-point) or derated (no yaw) or neither.
    choice = rng.integers(0, 3, (k, n))
    yaw_m = np.where(choice == 0, yaw, 0.0)
    sp_m = np.where(choice == 1, np.round(rng.uniform(0.5e6, 4e6, (k, n)), 1), 1e12)
    cfg = config(turbine_dict("nrel_5MW", operation_model="mixed"), x, y, ws, wd, ti)
    out.append(run("operation", "mixed", cfg, yaw_m, power_setpoints=sp_m))
    # awc: helix on some turbines, below rated (FLORIS refuses helix at rated).
    ws_b, wd_b, ti_b = conditions(k, ws=(5.0, 9.5))
    modes = np.where(rng.uniform(size=(k, n)) < 0.6, "helix", "baseline")
    amps = np.round(rng.uniform(0.0, 4.0, (k, n)), 3)
    for turbine in ("nrel_5MW", "iea_15MW"):
        d = {"nrel_5MW": D5, "iea_15MW": 242.24}[turbine]
        xa, ya = x * d / D5, y * d / D5
        cfg = config(turbine_dict(turbine, operation_model="awc"), xa, ya, ws_b, wd_b, ti_b)
        out.append(run("operation", f"awc_{turbine}", cfg, yaw, awc_modes=modes,
                       awc_amplitudes=amps))
    # peak-shaving: TIs either side of the 0.1 threshold, speeds over the thrust peak.
    ws_p, wd_p, _ = conditions(k, ws=(6.0, 13.0))
    ti_p = np.array([0.06, 0.09, 0.11, 0.14, 0.1])
    cfg = config(turbine_dict("nrel_5MW", operation_model="peak-shaving"), x, y, ws_p, wd_p, ti_p)
    out.append(run("operation", "peak-shaving", cfg, yaw))
    cfg = config(turbine_dict("nrel_5MW", operation_model="peak-shaving"), *ROW,
                 [8.0, 11.0, 9.0], [270.0, 270.0, 271.0], [0.06, 0.095, 0.12])
    out.append(run("operation", "peak-shaving_row", cfg, np.zeros((3, 4))))
    return out


def multidim_cases():
    out = []
    d = 242.24
    x, y = random_layout(7, d)
    n, k = len(x), 4
    ws, wd, ti = conditions(k, ws=(3.5, 22.0))
    yaw = np.round(rng.uniform(-25, 25, (k, n)), 3)
    for name in ("iea_15MW_multi_dim_cp_ct", "iea_15MW_floating_multi_dim_cp_ct"):
        for tp, hs in ((2.5, 3.01), (4.0, 1.0), (7.6, 5.3), (3.2, 2.0)):
            cfg = config(name, x, y, ws, wd, ti, multidim={"Tp": tp, "Hs": hs})
            out.append(run("multidim", f"{name}_Tp{tp}_Hs{hs}", cfg, yaw))
    return out


def tilt_cases():
    out = []
    x, y = random_layout(8, D5)
    n, k = len(x), 6
    ws, wd, ti = conditions(k, ws=(2.0, 26.0))
    ws[0], ws[1] = 3.5, 24.0  # below and above the tilt table (its fill values)
    yaw = np.round(rng.uniform(-25, 25, (k, n)), 3)
    for name in ("nrel_5MW_fixed", "nrel_5MW_floating", "nrel_5MW_floating_fixedtilt15"):
        for gch in (False, True):
            t = turbine_dict(name)
            cfg = config(t, x, y, ws, wd, ti, gch=gch, rho=1.2)
            out.append(run("tilt", f"{name}_{'gch' if gch else 'gauss'}", cfg, yaw))
    return out


def veer_cases():
    out = []
    x, y = random_layout(10, D5)
    n, k = len(x), 4
    ws, wd, ti = conditions(k)
    yaw = np.round(rng.uniform(-25, 25, (k, n)), 3)
    for veer in (5.0, -12.0, 30.0):
        for gch in (False, True):
            cfg = config("nrel_5MW", x, y, ws, wd, ti, veer=veer, gch=gch)
            out.append(run("veer", f"veer{veer}_{'gch' if gch else 'gauss'}", cfg, yaw))
    return out


def hetero_cases():
    out = []
    x, y = random_layout(9, D5)
    n, k = len(x), 4
    ws, wd, ti = conditions(k)
    yaw = np.round(rng.uniform(-25, 25, (k, n)), 3)
    lo, hi = min(x.min(), y.min()) - 300.0, max(x.max(), y.max()) + 300.0
    # 2D: random points in general position over most of the farm (some rotors fall outside
    # the hull: multiplier 1 there), one row of multipliers per condition.
    m = 14
    px = np.round(rng.uniform(lo, hi, m), 3)
    py = np.round(rng.uniform(lo, hi, m), 3)
    mult = np.round(rng.uniform(0.8, 1.3, (k, m)), 4)
    for gch in (False, True):
        het = {"speed_multipliers": mult.tolist(), "x": px.tolist(), "y": py.tolist()}
        cfg = config("nrel_5MW", x, y, ws, wd, ti, het=het, gch=gch)
        out.append(run("hetero", f"2d_{'gch' if gch else 'gauss'}", cfg, yaw))
    # FLORIS's own example map (a rectangle, multipliers linear in y), several conditions.
    het = {"speed_multipliers": [[2.0, 1.0, 2.0, 1.0]] * k, "x": [-300.0, -300.0, 2600.0, 2600.0],
           "y": [-300.0, 300.0, -300.0, 300.0]}
    cfg = config("nrel_5MW", [0.0, 630.0, 1260.0], [0.0, 0.0, 0.0], ws, [270.0, 265.0, 280.0, 272.0],
                 ti, het=het)
    out.append(run("hetero", "example_rectangle", cfg, np.round(rng.uniform(-25, 25, (k, 3)), 3)))
    # 3D: random points in general position, heights spanning the rotors.
    m = 16
    het = {"speed_multipliers": np.round(rng.uniform(0.8, 1.3, (k, m)), 4).tolist(),
           "x": np.round(rng.uniform(lo, hi, m), 3).tolist(),
           "y": np.round(rng.uniform(lo, hi, m), 3).tolist(),
           "z": np.round(rng.uniform(10.0, 170.0, m), 3).tolist()}
    cfg = config("nrel_5MW", x, y, ws, wd, ti, het=het)
    out.append(run("hetero", "3d_gch", cfg, yaw))
    # nearest-neighbour interpolation.
    het = {"speed_multipliers": mult.tolist(), "x": px.tolist(), "y": py.tolist(),
           "interp_method": "nearest"}
    cfg = config("nrel_5MW", x, y, ws, wd, ti, het=het)
    out.append(run("hetero", "2d_nearest", cfg, yaw))
    return out


GROUPS = {"operation": operation_cases, "multidim": multidim_cases, "tilt": tilt_cases,
          "veer": veer_cases, "hetero": hetero_cases}
cases = []
for g in args.groups.split(","):
    cases += GROUPS[g]()
meta = {"generator": "crates/floris-core/scripts/gen_turbine_refs.py", "seed": args.seed,
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "floris_version": floris.__version__,
        "notes": "outputs, yaw_deg, power_setpoint_w, awc_modes, awc_amplitude_deg are "
                 "[condition][turbine]; floris_input is the dict given to FlorisModel"}
with open(args.out, "w") as f:
    json.dump({"meta": meta, "cases": cases}, f, separators=(",", ":"))
print("wrote", args.out, os.path.getsize(args.out), "bytes")
