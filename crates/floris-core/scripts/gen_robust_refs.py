"""FLORIS 4.7 reference results for floris-core's robust (direction-uncertain) yaw optimisation,
for tests/robust.rs.

Each case wraps the classic model (shared/refs/floris/fsetup.py: gauss/gauss/sosfs/
crespo_hernandez, no GCH terms, 3x3 rotor grid, DTU 10 MW, shear 0.12, reference height = hub,
air density 1.225) in an UncertainFlorisModel with
  wd_std = sigma, its default wd_sample_points (-2 sigma, -sigma, 0, sigma, 2 sigma) and
  normalised Gaussian weights, fix_yaw_to_nominal_direction = True,
and runs YawOptimizationSR on it (Ny_passes and bounds per case). It records
  - the optimiser's yaw angles, expected farm power at them and at zero yaw (its baseline);
  - the expected farm power (get_expected_farm_power) at fixed yaw vectors: zero, the optimum,
    and a hand-picked set-point on the resolution grid, to check the objective itself.

The UncertainFlorisModel rounds the nominal direction, speed, TI and every yaw to its
resolutions before sampling. The resolutions are chosen so that this rounding changes nothing:
wd_resolution = yaw_resolution = 0.0625 deg (a power of two: the nominal directions and every
candidate Serial-Refine visits with these bounds and passes are multiples of it, and the
division is exact), ws_resolution = the case's speed and ti_resolution = the case's TI (each
rounds to itself). floris-core does no rounding, so it computes the same definition.

Usage: python3 gen_robust_refs.py [--seed 11] [--out ../tests/data/robust_refs.json]
Needs floris==4.7 and pyyaml (e.g. in target/peer-venv).
"""
import argparse, datetime, json, os, sys, time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.join(HERE, "..", "..", "..", "..", "shared", "refs", "floris")
sys.path.insert(0, SHARED)
import floris  # noqa: E402
from floris import UncertainFlorisModel  # noqa: E402
from floris.optimization.yaw_optimization.yaw_optimizer_sr import YawOptimizationSR  # noqa: E402
from fsetup import D, grid_layout, make_model  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--seed", type=int, default=11)
ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "data", "robust_refs.json"))
args = ap.parse_args()

RESOLUTION_DEG = 0.0625

xs3, ys3 = grid_layout(3, 3)
rng = np.random.default_rng(args.seed)
# A random 6-turbine layout: a jittered 3 x 2 grid (6 D x 4 D), min spacing well above 1 D.
gx, gy = np.meshgrid(np.arange(3) * 6.0 * D, np.arange(2) * 4.0 * D, indexing="ij")
xs6 = gx.ravel() + rng.uniform(-1.0 * D, 1.0 * D, 6)
ys6 = gy.ravel() + rng.uniform(-0.7 * D, 0.7 * D, 6)

CASES = [
    # name, layout, wd, ws, ti, sigma, bounds, Ny_passes, hand-picked yaw (on the 0.0625 grid)
    ("paper_270_sigma1", (xs3, ys3), 270.0, 8.0, 0.06, 1.0, (-40.0, 40.0), [5, 4],
     [20.0, 20.0, 20.0, 15.0, 15.0, 15.0, 0.0, 0.0, 0.0]),
    ("paper_270_sigma3", (xs3, ys3), 270.0, 8.0, 0.06, 3.0, (-40.0, 40.0), [5, 4],
     [20.0, 20.0, 20.0, 15.0, 15.0, 15.0, 0.0, 0.0, 0.0]),
    ("paper_273_sigma3", (xs3, ys3), 273.0, 8.0, 0.06, 3.0, (-40.0, 40.0), [5, 4],
     [25.0, 22.5, 20.0, -10.0, 17.5, 15.0, 2.5, 0.0, -5.0]),
    ("paper_265_sigma5", (xs3, ys3), 265.0, 8.0, 0.06, 5.0, (-40.0, 40.0), [5, 4, 4],
     [-25.0, -25.0, -25.0, -20.0, -20.0, -20.0, 0.0, 0.0, 0.0]),
    ("random6_280_sigma2p5", (xs6, ys6), 280.0, 9.0, 0.08, 2.5, (-25.0, 25.0), [5, 4],
     [12.5, -6.25, 3.125, 0.0, 18.75, -25.0]),
]


def uncertain(layout, wd, ws, ti, sigma):
    fm = make_model("classic", layout[0], layout[1], ws=ws, ti=ti, wd=wd)
    return UncertainFlorisModel(
        fm, wd_std=sigma, fix_yaw_to_nominal_direction=True,
        wd_resolution=RESOLUTION_DEG, yaw_resolution=RESOLUTION_DEG,
        ws_resolution=ws, ti_resolution=ti,
    )


def expected_power(ufm, yaw):
    ufm.set(yaw_angles=np.atleast_2d(np.asarray(yaw, float)))
    ufm.run()
    return float(ufm.get_expected_farm_power())


out_cases = []
for name, layout, wd, ws, ti, sigma, (lo, hi), ny, picked in CASES:
    ufm = uncertain(layout, wd, ws, ti, sigma)
    t0 = time.perf_counter()
    sr = YawOptimizationSR(ufm, minimum_yaw_angle=lo, maximum_yaw_angle=hi, Ny_passes=ny)
    df = sr.optimize(print_progress=False)
    seconds = time.perf_counter() - t0
    yaw_opt = [float(v) for v in df["yaw_angles_opt"].iloc[0]]
    on_grid = all(abs(v / RESOLUTION_DEG - round(v / RESOLUTION_DEG)) == 0.0
                  for v in yaw_opt + picked)
    assert on_grid, f"{name}: a yaw is off the {RESOLUTION_DEG} grid; rounding would change it"
    n = len(layout[0])
    checks = []
    for label, yaw in [("zero", [0.0] * n), ("optimum", yaw_opt), ("picked", picked)]:
        checks.append({"label": label, "yaw_deg": [float(v) for v in yaw],
                       "expected_farm_power_w": expected_power(uncertain(layout, wd, ws, ti, sigma), yaw)})
    out_cases.append({
        "name": name,
        "layout_x_m": [float(v) for v in layout[0]], "layout_y_m": [float(v) for v in layout[1]],
        "wind_direction_deg": wd, "wind_speed_mps": ws, "turbulence_intensity": ti,
        "direction_std_deg": sigma, "wd_sample_points_deg": [float(v) for v in ufm.wd_sample_points],
        "weights": [float(v) for v in ufm.weights],
        "bounds_deg": [lo, hi], "ny_passes": ny,
        "serial_refine": {
            "yaw_deg": yaw_opt,
            "expected_farm_power_w": float(df["farm_power_opt"].iloc[0]),
            "expected_baseline_farm_power_w": float(df["farm_power_baseline"].iloc[0]),
            "floris_seconds": seconds,
        },
        "expected_power_checks": checks,
    })
    print(name, yaw_opt, out_cases[-1]["serial_refine"]["expected_farm_power_w"])

doc = {
    "meta": {
        "generator": "crates/floris-core/scripts/gen_robust_refs.py", "seed": args.seed,
        "floris_version": floris.__version__, "numpy_version": np.__version__,
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "model": "gauss/gauss/sosfs/crespo_hernandez, classic (no GCH terms), 3x3 turbine grid, "
                 "DTU 10 MW, shear 0.12, reference height = hub (119 m), air density 1.225",
        "uncertain_model": "UncertainFlorisModel(wd_std=sigma, default wd_sample_points, "
                           "fix_yaw_to_nominal_direction=True, wd_resolution=yaw_resolution="
                           f"{RESOLUTION_DEG}, ws_resolution=ws, ti_resolution=ti)",
        "optimizer": "YawOptimizationSR(minimum_yaw_angle=lo, maximum_yaw_angle=hi, Ny_passes), "
                     "defaults otherwise (zero baseline)",
    },
    "cases": out_cases,
}
with open(args.out, "w") as f:
    json.dump(doc, f, indent=1)
print("wrote", args.out)
