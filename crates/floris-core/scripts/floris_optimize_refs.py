"""FLORIS 4.7 reference results for floris-core's yaw-optimisation tests.

Writes tests/data/optimize_refs.json with
- "paper": the paper's 3x3 case (DTU 10 MW, 7D x 5D, 8 m/s, TI 6 %, 270 deg, shear 0.12),
  rows tied, brute force over -40..40 deg in 1 deg steps (81^3 combinations), then a 0.1 deg
  grid over +-1 deg around that optimum; farm powers, gain and FLORIS's own gauss-deflection
  wake centres 3 D downstream at both optima.
- "paper_gch" (`--gch-only`: added to the existing file, the rest kept): the same brute force
  with FLORIS's default GCH terms on (secondary steering, yaw-added recovery, transverse
  velocities); farm powers and gain (no wake centres: GCH's deflection takes the effective yaw).
- "serial_refine": FLORIS's YawOptimizationSR (Ny_passes [5, 4], bounds -25..25 deg) on a
  random 25-turbine layout, for two conditions.

Usage: python3 floris_optimize_refs.py [--seed 7] [--out ../tests/data/optimize_refs.json]
Needs floris==4.7. The brute force takes a few minutes (FLORIS evaluates 531441 farms).
Same classic configuration as the shared cases (shared/refs/floris/fsetup.py).
"""
import argparse, datetime, itertools, json, os, sys, time
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.join(HERE, "..", "..", "..", "..", "shared", "refs", "floris")
sys.path.insert(0, SHARED)
import floris  # noqa: E402
from floris.core.wake_deflection.gauss import GaussVelocityDeflection  # noqa: E402
from floris.optimization.yaw_optimization.yaw_optimizer_sr import YawOptimizationSR  # noqa: E402
from fsetup import D, HH, grid_layout, make_model  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--seed", type=int, default=7)
ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "data", "optimize_refs.json"))
ap.add_argument("--gch-only", action="store_true",
                help="only (re)compute the paper case with GCH and add it to the existing --out file")
args = ap.parse_args()
MODE = "gch" if args.gch_only else "classic"

ROWS = [[0, 1, 2], [3, 4, 5], [6, 7, 8]]
xs, ys = grid_layout(3, 3)


def tied(row_yaws):
    """Per-turbine yaw (n, 9) from per-row yaw (n, 3)."""
    row_yaws = np.atleast_2d(row_yaws)
    out = np.zeros((row_yaws.shape[0], 9))
    for r, members in enumerate(ROWS):
        out[:, members] = row_yaws[:, [r]]
    return out


def farm_powers(row_combos, chunk=6561):
    """FLORIS farm power of every tied-row combination (n, 3), in chunks of conditions."""
    out = np.empty(len(row_combos))
    for s in range(0, len(row_combos), chunk):
        c = row_combos[s:s + chunk]
        fm = make_model(MODE, xs, ys, ws=np.full(len(c), 8.0), ti=0.06, wd=270.0)
        fm.set(yaw_angles=tied(c))
        fm.run()
        out[s:s + chunk] = fm.get_farm_power()
    return out


def brute(values_per_row):
    combos = np.array(list(itertools.product(*values_per_row)), dtype=float)
    p = farm_powers(combos)
    i = int(np.argmax(p))  # first maximum in lexicographic order, row 0 most significant
    return combos[i], float(p[i]), len(combos)


def wake_centres(row_yaw, distance):
    """FLORIS's gauss deflection of every turbine `distance` downstream, at its operating point."""
    fm = make_model("classic", xs, ys, ws=8.0, ti=0.06, wd=270.0)
    fm.set(yaw_angles=tied(row_yaw))
    fm.run()
    ct = fm.get_turbine_thrust_coefficients()[0]
    ti = fm.get_turbine_TIs()[0]
    yaw = tied(row_yaw)[0]
    model = GaussVelocityDeflection()
    out = []
    for k in range(9):
        a = lambda v: np.array([[[[float(v)]]]])
        d = model.function(a(0.0), a(0.0), a(yaw[k]), a(ti[k]), a(ct[k]), D,
                           x=a(distance), y=a(0.0), z=a(HH), freestream_velocity=a(8.0),
                           wind_veer=0.0)
        out.append(float(np.squeeze(d)))
    return out


def baseline_power():
    return float(farm_powers(np.zeros((1, 3)))[0])


if args.gch_only:
    t0 = time.perf_counter()
    coarse, p_coarse, n_coarse = brute([np.arange(-40.0, 40.0 + 1e-9, 1.0)] * 3)
    t_coarse = time.perf_counter() - t0
    p0 = baseline_power()
    with open(args.out) as f:
        doc = json.load(f)
    doc["paper_gch"] = {
        "description": "3x3 paper case, GCH terms on (FLORIS defaults), tied rows, brute force -40..40 deg",
        "floris_version": floris.__version__,
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "baseline_farm_power_w": p0,
        "step_1deg": {"row_yaw_deg": coarse.tolist(), "farm_power_w": p_coarse,
                      "gain_pct": 100.0 * (p_coarse / p0 - 1.0), "evaluations": n_coarse,
                      "floris_seconds": t_coarse},
    }
    print("paper_gch:", json.dumps(doc["paper_gch"], indent=1))
    with open(args.out, "w") as f:
        json.dump(doc, f, indent=1)
    print("wrote", args.out)
    sys.exit(0)

t0 = time.perf_counter()
grid1 = [np.arange(-40.0, 40.0 + 1e-9, 1.0)] * 3
coarse, p_coarse, n_coarse = brute(grid1)
t_coarse = time.perf_counter() - t0
fine_grids = [np.round(np.arange(max(-40.0, c - 1.0), min(40.0, c + 1.0) + 1e-9, 0.1), 10)
              for c in coarse]
fine, p_fine, n_fine = brute(fine_grids)
p0 = baseline_power()
paper = {
    "description": "3x3 paper case, tied rows, brute force -40..40 deg",
    "baseline_farm_power_w": p0,
    "step_1deg": {"row_yaw_deg": coarse.tolist(), "farm_power_w": p_coarse,
                  "gain_pct": 100.0 * (p_coarse / p0 - 1.0), "evaluations": n_coarse,
                  "floris_seconds": t_coarse,
                  "wake_centre_3d_m": wake_centres(coarse, 3.0 * D)},
    "refine_0p1deg": {"row_yaw_deg": fine.tolist(), "farm_power_w": p_fine,
                      "gain_pct": 100.0 * (p_fine / p0 - 1.0), "evaluations": n_fine,
                      "wake_centre_3d_m": wake_centres(fine, 3.0 * D)},
}
print("paper:", json.dumps(paper, indent=1))

# Serial-Refine on a random layout: a jittered 5x5 grid (min spacing well above 1 D).
rng = np.random.default_rng(args.seed)
gx, gy = np.meshgrid(np.arange(5) * 6.0 * D, np.arange(5) * 4.0 * D, indexing="ij")
lx = (gx.ravel() + rng.uniform(-1.5 * D, 1.5 * D, 25)).tolist()
ly = (gy.ravel() + rng.uniform(-1.0 * D, 1.0 * D, 25)).tolist()
conds = [(270.0, 8.0, 0.06), (255.0, 9.0, 0.08)]
fm = make_model("classic", lx, ly, ws=[c[1] for c in conds], ti=[c[2] for c in conds],
                wd=[c[0] for c in conds])
t0 = time.perf_counter()
sr = YawOptimizationSR(fm, minimum_yaw_angle=-25.0, maximum_yaw_angle=25.0, Ny_passes=[5, 4])
df = sr.optimize(print_progress=False)
t_sr = time.perf_counter() - t0
serial_refine = {
    "description": "random 25-turbine layout, YawOptimizationSR Ny_passes [5, 4], bounds -25..25",
    "layout_x_m": lx, "layout_y_m": ly, "bounds_deg": [-25.0, 25.0], "ny_passes": [5, 4],
    "floris_seconds": t_sr,
    "conditions": [
        {"wind_direction_deg": c[0], "wind_speed_mps": c[1], "turbulence_intensity": c[2],
         "yaw_deg": [float(v) for v in df["yaw_angles_opt"].iloc[i]],
         "farm_power_w": float(df["farm_power_opt"].iloc[i]),
         "baseline_farm_power_w": float(df["farm_power_baseline"].iloc[i])}
        for i, c in enumerate(conds)
    ],
}
print("serial_refine:", json.dumps(serial_refine)[:400])

doc = {
    "meta": {"generator": "crates/floris-core/scripts/floris_optimize_refs.py", "seed": args.seed,
             "floris_version": floris.__version__, "numpy_version": np.__version__,
             "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
             "model": "gauss/gauss/sosfs/crespo_hernandez, classic (no GCH terms), 3x3 turbine grid, "
                      "crespo_hernandez constant 0.5 (default input file), DTU 10 MW, shear 0.12, "
                      "reference height = hub (119 m), air density 1.225"},
    "paper": paper,
    "serial_refine": serial_refine,
}
with open(args.out, "w") as f:
    json.dump(doc, f, indent=1)
print("wrote", args.out)
