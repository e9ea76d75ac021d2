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
  emgauss           empirical_gauss/empirical_gauss/sosfs/wake_induced_mixing  turbine_grid 3
                    (FLORIS's empirical_gauss_solver; defaults, yawed, the turbines' ref_tilt)
  emgauss_mixing    as emgauss with yaw-added mixing on (gain 0.3), mixing-damped deflection
                    (0.6), a vertical gain of 2 D, three expansion rates, fls, cubature 4
  emgauss_veer      as emgauss, max combination, wind veer 6 deg, atmospheric_ti_gain 0.2
  (emgauss and emgauss_mixing also record sample_flow_at_points on a grid over the layout)
  emgauss_awc       as emgauss with enable_active_wake_mixing: each condition draws per-turbine
                    awc_modes (baseline/helix) and awc_amplitudes (0..4 deg); cosine-loss turbines

The empirical Gauss configurations also run `mixed_types_row` (NREL 5 MW and IEA 15 MW in one
row, reference height the first hub's): FLORIS measures a wake's mixing distance in the target's
rotor diameters. They come last and only they draw from the RNG after the
scenarios, so adding them left every earlier case as it was.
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

from floris_outputs import turbine_outputs

HERE = os.path.dirname(os.path.abspath(__file__))
LIBRARY = os.path.join(HERE, "..", "turbine_library")
FLORIS_LIBRARY = os.path.join(os.path.dirname(floris.__file__), "turbine_library")

ap = argparse.ArgumentParser()
ap.add_argument("--seed", type=int, default=21)
ap.add_argument("--models", default="jensen,jensen_fls,jensen_max,gauss_jimenez,gauss_fls,"
                "gauss_cubature,turboparkgauss,turboparkgauss_ch,turboparkgauss_nomirror,none,"
                "cc,cc_classic,cc_cubature,turbopark,turbopark_cubature,turbopark_params,"
                "emgauss,emgauss_mixing,emgauss_veer,emgauss_awc")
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
    "emgauss": ("empirical_gauss", "empirical_gauss", "sosfs", "wake_induced_mixing",
                "turbine_grid", 3, True, {}),
    "emgauss_mixing": ("empirical_gauss", "empirical_gauss", "fls", "wake_induced_mixing",
                       "turbine_cubature_grid", 4, True,
                       {"wake_velocity_parameters": {"empirical_gauss": {
                           "wake_expansion_rates": [0.025, 0.012, 0.006],
                           "breakpoints_D": [5.0, 12.0], "smoothing_length_D": 3.0,
                           "mixing_gain_velocity": 2.5, "sigma_0_D": 0.3}},
                        "wake_deflection_parameters": {"empirical_gauss": {
                            "vertical_deflection_gain_D": 2.0, "mixing_gain_deflection": 0.6,
                            "yaw_added_mixing_gain": 0.3, "deflection_rate": 18.0}},
                        "_enable": {"enable_yaw_added_recovery": True}}),
    "emgauss_veer": ("empirical_gauss", "empirical_gauss", "max", "wake_induced_mixing",
                     "turbine_grid", 3, True,
                     {"wake_turbulence_parameters": {"wake_induced_mixing": {
                         "atmospheric_ti_gain": 0.2}},
                      "_flow": {"wind_veer": 6.0}}),
    "emgauss_awc": ("empirical_gauss", "empirical_gauss", "sosfs", "wake_induced_mixing",
                    "turbine_grid", 3, True,
                    {"wake_velocity_parameters": {"empirical_gauss": {
                        "awc_wake_exp": 1.3, "awc_wake_denominator": 300.0}},
                     "_enable": {"enable_active_wake_mixing": True}}),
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
EMGAUSS = ["emgauss", "emgauss_mixing", "emgauss_veer", "emgauss_awc"]
# Configurations whose cases also record FLORIS's flow sampling (`sampled_*` outputs).
SAMPLED = ["emgauss", "emgauss_mixing"]


def turbine_dict(name):
    for folder in (LIBRARY, FLORIS_LIBRARY):
        path = os.path.join(folder, f"{name}.yaml")
        if os.path.exists(path):
            with open(path) as f:
                return yaml.safe_load(f)
    raise FileNotFoundError(name)


def config(model, turbine, x, y, ws, wd, ti, shear):
    vel, defl, comb, turb, solver, points, _, params = MODELS[model]
    # One definition object per type name (FLORIS refuses two definitions under one name).
    loaded = {t: turbine_dict(t) for t in set(types(turbine))}
    cfg = copy.deepcopy(FlorisModel.get_defaults())
    cfg["name"] = f"{model} reference"
    cfg["logging"]["console"]["level"] = "ERROR"
    cfg["solver"] = {"type": solver, "turbine_grid_points": points}
    cfg["farm"] = {"layout_x": list(map(float, x)), "layout_y": list(map(float, y)),
                   "turbine_type": [loaded[t] for t in types(turbine)]}
    cfg["flow_field"].update({
        "wind_speeds": list(map(float, ws)), "wind_directions": list(map(float, wd)),
        "turbulence_intensities": list(map(float, ti)), "wind_shear": float(shear),
        "wind_veer": 0.0, "air_density": 1.225, "reference_wind_height": -1})
    if len(loaded) > 1:
        # FLORIS's -1 (the hub height) needs one hub height: the first turbine's.
        cfg["flow_field"]["reference_wind_height"] = float(loaded[types(turbine)[0]]["hub_height"])
    w = cfg["wake"]
    w["model_strings"] = {"combination_model": comb, "deflection_model": defl,
                          "turbulence_model": turb, "velocity_model": vel}
    gch = bool(params.get("gch", False))
    w["enable_secondary_steering"] = gch
    w["enable_yaw_added_recovery"] = gch
    w["enable_transverse_velocities"] = gch
    w["enable_active_wake_mixing"] = False
    for section, blocks in params.items():
        if section == "gch":
            continue
        if section == "_enable":
            w.update(blocks)
            continue
        if section == "_flow":
            cfg["flow_field"].update(blocks)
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
    awc = {}
    if model == "emgauss_awc":
        helix = rng.uniform(0, 1, yaw.shape) < 0.6
        awc = {"awc_modes": np.where(helix, "helix", "baseline").tolist(),
               "awc_amplitudes_deg": np.round(rng.uniform(0, 4, yaw.shape), 3).tolist()}
        fm.set(awc_modes=np.array(awc["awc_modes"]),
               awc_amplitudes=np.array(awc["awc_amplitudes_deg"]))
    fm.run()
    out = turbine_outputs(fm)
    if model in SAMPLED:
        # FLORIS's flow-field solver (its own mixing rule for the empirical Gauss family): the
        # speed on a fixed grid of points over the layout at three heights, first condition.
        hub = float(np.ravel(fm.core.farm.hub_heights)[0])
        d = float(np.ravel(fm.core.farm.rotor_diameters)[0])
        gx = np.linspace(min(x) - d, max(x) + 8 * d, 9)
        gy = np.linspace(min(y) - d, max(y) + d, 7)
        px, py, pz = [a.ravel() for a in np.meshgrid(gx, gy, [hub - 0.3 * d, hub, hub + 0.3 * d],
                                                        indexing="ij")]
        u = fm.sample_flow_at_points(px, py, pz)[0]
        out["sampled_points_m"] = np.stack([px, py, pz], axis=1).tolist()
        out["sampled_u_mps"] = u.tolist()
    cfg["farm"]["turbine_type"] = types(turbine)
    return {"name": f"{model}/{name}", "model": model, "floris_input": cfg,
            "yaw_deg": yaw.tolist(), **awc, "outputs": out}


def types(turbine):
    """One turbine type for every turbine (a name), or one per turbine (a list of names)."""
    return list(turbine) if isinstance(turbine, (list, tuple)) else [turbine]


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


def mixed_types():
    """The empirical Gauss configurations' extra scenario: two rotor sizes in one farm, where
    FLORIS's mixing distance (in the *target's* diameters) differs from the source's."""
    small, large = DIAM["nrel_5MW"], DIAM["iea_15MW"]
    names = ["nrel_5MW", "iea_15MW", "nrel_5MW", "iea_15MW", "nrel_5MW"]
    x = [0.0, 5.5 * small, 5.5 * small + 4.0 * large, 10.0 * small + 4.0 * large,
         10.0 * small + 8.0 * large]
    y = [0.0, 0.3 * small, -0.2 * large, 0.1 * large, 0.0]
    yaw = np.array([[0, 0, 0, 0, 0], [20, -15, 10, 5, 0], [-25, 20, 0, -10, 0]], float)
    return ("mixed_types_row", names, x, y, yaw, [8.0, 10.0, 7.0], [270.0, 266.0, 273.0],
            [0.06, 0.09, 0.05], 0.12)


cases = []
SCENARIOS = scenarios()
for model in args.models.split(","):
    for s in SCENARIOS + ([mixed_types()] if model in EMGAUSS else []):
        cases.append(run(model, *s))
meta = {"generator": "crates/floris-core/scripts/gen_wake_refs.py", "seed": args.seed,
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "floris_version": floris.__version__,
        "notes": "outputs are [condition][turbine]; yaw_deg (and awc_modes, awc_amplitudes_deg "
                 "where given) are [condition][turbine]; floris_input is the dict given to "
                 "FlorisModel"}
with open(args.out, "w") as f:
    # allow_nan=False: a NaN from FLORIS is a case to fix, not a reference.
    json.dump({"meta": meta, "cases": cases}, f, separators=(",", ":"), allow_nan=False)
for c in cases:
    print(c["name"], len(c["yaw_deg"][0]), "turbines", len(c["yaw_deg"]), "conditions")
print("wrote", args.out, os.path.getsize(args.out), "bytes")
