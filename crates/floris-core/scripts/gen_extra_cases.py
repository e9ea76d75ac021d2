"""Extra FLORIS 4.7 reference cases for floris-core's parity tests.

Extends shared/refs/floris/gen_cases.py: other wind directions (the farm is rotated about its
layout centre), other turbines from FLORIS's own library (nrel_5MW, iea_15MW), several
conditions in one run, and flow sampling (sample_flow_at_points, calculate_horizontal_plane).

Usage: python3 gen_extra_cases.py [--seed 2024] [--out ../tests/data/extra_cases.json]
Needs floris==4.7 (pip). Same classic configuration as the shared cases:
gauss/gauss/sosfs/crespo_hernandez (constant 0.5 from the default input file), no secondary
steering, no yaw-added recovery, no transverse velocities, 3x3 turbine grid.
"""
import argparse, copy, datetime, json, os, sys
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.join(HERE, "..", "..", "..", "..", "shared", "refs", "floris")
sys.path.insert(0, SHARED)
import floris  # noqa: E402
from floris import FlorisModel  # noqa: E402
from fsetup import base_config, grid_layout  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--seed", type=int, default=2024)
ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "data", "extra_cases.json"))
args = ap.parse_args()
rng = np.random.default_rng(args.seed)

HUB = {"nrel_5MW": 90.0, "iea_15MW": 150.0, "dtu_10MW": 119.0}
DIAM = {"nrel_5MW": 125.88, "iea_15MW": 242.24, "dtu_10MW": 178.3}


def model(turbine, x, y, ws, wd, ti, shear):
    cfg = base_config("classic", wind_shear=shear)
    if turbine != "dtu_10MW":
        cfg["farm"]["turbine_type"] = [turbine]
    cfg["flow_field"]["reference_wind_height"] = HUB[turbine]
    fm = FlorisModel(cfg)
    fm.set(layout_x=list(map(float, x)), layout_y=list(map(float, y)),
           wind_speeds=np.atleast_1d(np.asarray(ws, float)),
           wind_directions=np.atleast_1d(np.asarray(wd, float)),
           turbulence_intensities=np.atleast_1d(np.asarray(ti, float)))
    return fm


def random_layout(n, d):
    side = max(6.0, 4.0 * np.sqrt(n)) * d
    pts = []
    while len(pts) < n:
        p = rng.uniform(0, side, 2)
        if all(np.hypot(*(p - q)) >= 3.0 * d for q in pts):
            pts.append(p)
    a = np.array(pts)
    return np.round(a[:, 0], 3), np.round(a[:, 1], 3)


def run(name, turbine, x, y, yaw, ws, wd, ti, shear, samples=False):
    """ws, wd, ti: equal-length lists (several conditions); yaw: one per turbine, all conditions."""
    fm = model(turbine, x, y, ws, wd, ti, shear)
    n_cond = len(ws)
    yaw_all = np.tile(np.asarray(yaw, float)[None, :], (n_cond, 1))
    fm.set(yaw_angles=yaw_all)
    fm.run()
    out = {
        "rotor_average_velocity_mps": fm.turbine_average_velocities.tolist(),
        "turbine_power_W": fm.get_turbine_powers().tolist(),
        "turbine_effective_ti": fm.get_turbine_TIs().tolist(),
        "turbine_thrust_coefficient": fm.get_turbine_thrust_coefficients().tolist(),
        "turbine_axial_induction": fm.get_turbine_ais().tolist(),
    }
    case = {"name": name, "inputs": {
        "turbine_type": turbine, "layout_x_m": list(map(float, x)), "layout_y_m": list(map(float, y)),
        "yaw_deg": list(map(float, yaw)), "wind_speeds_mps": list(map(float, ws)),
        "wind_directions_deg": list(map(float, wd)), "turbulence_intensities": list(map(float, ti)),
        "wind_shear": float(shear), "air_density": 1.225, "reference_wind_height_m": HUB[turbine]},
        "outputs": out}
    if samples:
        # points in the ground frame, first condition only
        d = DIAM[turbine]
        px = rng.uniform(min(x) - 2 * d, max(x) + 8 * d, 40)
        py = rng.uniform(min(y) - 2 * d, max(y) + 2 * d, 40)
        pz = rng.uniform(0.3 * HUB[turbine], 1.7 * HUB[turbine], 40)
        fm1 = model(turbine, x, y, ws[:1], wd[:1], ti[:1], shear)
        fm1.set(yaw_angles=np.asarray(yaw, float)[None, :])
        fm1.run()
        u = fm1.sample_flow_at_points(px, py, pz)[0]
        case["points"] = {"x_m": px.tolist(), "y_m": py.tolist(), "z_m": pz.tolist(), "u_mps": u.tolist()}
        plane = fm1.calculate_horizontal_plane(height=HUB[turbine], x_resolution=24, y_resolution=13)
        df = plane.df
        case["horizontal_plane"] = {"height_m": HUB[turbine], "x_resolution": 24, "y_resolution": 13,
                                    "x1_m": df.x1.tolist(), "x2_m": df.x2.tolist(), "u_mps": df.u.tolist()}
    return case


cases = []
# the paper 3x3 layout from other directions and a wind rose of several conditions
X, Y = grid_layout(3, 3)
ROW = np.arange(9) // 3
opt = np.array([26.6, 24.0, 0.0])[ROW]
cases.append(run("paper_3x3_opt_wd_rose", "dtu_10MW", X, Y, opt,
                 [8.0] * 6, [270.0, 275.0, 262.5, 300.0, 0.0, 180.0], [0.06] * 6, 0.12, samples=True))
cases.append(run("paper_3x3_yaw0_wd_rose_ws_ti", "dtu_10MW", X, Y, np.zeros(9),
                 [6.0, 9.5, 11.0, 14.0], [268.0, 271.0, 90.0, 225.0], [0.05, 0.08, 0.1, 0.12], 0.12))
# random layouts, random directions, FLORIS-library turbines
for c, turbine in enumerate(["nrel_5MW", "iea_15MW", "nrel_5MW", "iea_15MW", "dtu_10MW", "nrel_5MW"]):
    n = int(rng.integers(4, 26))
    x, y = random_layout(n, DIAM[turbine])
    yaw = np.round(rng.uniform(-25, 25, n), 3)
    k = 3
    ws = np.round(rng.uniform(5, 13, k), 4)
    wd = np.round(rng.uniform(0, 360, k), 3)
    ti = np.round(rng.uniform(0.05, 0.12, k), 5)
    shear = 0.0 if c == 3 else 0.12
    cases.append(run(f"random_{turbine}_n{n}_{c}", turbine, x, y, yaw, ws, wd, ti, shear, samples=(c < 2)))

meta = {"generator": "crates/floris-core/scripts/gen_extra_cases.py", "seed": args.seed,
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "floris_version": floris.__version__, "wake": base_config("classic")["wake"]["model_strings"],
        "crespo_hernandez_constant": base_config("classic")["wake"]["wake_turbulence_parameters"]["crespo_hernandez"]["constant"],
        "notes": "outputs are [condition][turbine]; yaw is the same for all conditions; "
                 "points/horizontal_plane use the first condition; horizontal_plane x1/x2 are FLORIS's "
                 "CutPlane coordinates (ground frame, reverse-rotated from the wind-frame grid)"}
with open(args.out, "w") as f:
    json.dump({"meta": meta, "cases": cases}, f, indent=0)
for c in cases:
    print(c["name"], len(c["inputs"]["yaw_deg"]), "turbines", len(c["inputs"]["wind_speeds_mps"]), "conditions")
print("wrote", args.out)
