"""Side-by-side timing of yaw optimisation: wakesteer vs FLORIS 4.7 (and PyWake 2.6 if installed).

Workloads (issue 2), classic Gauss (gauss/gauss/sosfs/crespo_hernandez, no GCH terms), 3x3
rotor points, DTU 10 MW, 8 m/s, TI 6 %, 270 deg, shear 0.12, one process:
  1. brute force over the 81^3 tied-row yaw combinations (-40..40 deg, 1 deg) of the paper's
     3x3 farm (7 D x 5 D);
  2. Serial-Refine (Ny_passes [5, 4], bounds -25..25 deg) on a 10x10 farm (7 D x 5 D).

Ours: `wakesteer optimize <case> --json` (brute force both with `--enumerate-all`, every
combination solved as FLORIS does, and by default, the back row optimised from its operating
points; its `elapsed_s`, the optimisation's wall time; median of
--repeat runs) with the release binary, built if missing. FLORIS: the same searches, in process,
timed once (the brute force evaluates its 531441 farms in chunks of 6561 conditions, as a FLORIS
user would vectorise it). PyWake 2.6 has no yaw optimiser of either kind, so its column is "-".
The script also checks both tools reach the same optimum.

With `--eval`, instead: the evaluation workload per model (`--models`: classic Gauss; GCH, every
GCH term on; jensen, turboparkgauss, gauss_fls, gauss_cubature as FLORIS's example files set them
up): 100 turbines (10x10, 7 D x 5 D) x 72 wind directions at zero yaw, FLORIS in process (one
run() over the 72 conditions, median of --repeat) against ours in process
(`examples/issue2_workload rose100 <runs> <model>`, release build, default rayon threads).

Usage: python3 peer_timing.py [--repeat 3] [--skip-floris-brute] [--eval [--models a,b]]
(`--skip-floris-brute` skips FLORIS's brute force, which takes 2-3 minutes.)
Needs floris==4.7; the crate's criterion bench `cargo bench -p floris-core --bench optimize`
measures the same two workloads on our side.
"""
import argparse, itertools, json, os, statistics, subprocess, sys, tempfile, time
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
SHARED = os.path.join(ROOT, "..", "shared", "refs", "floris")
sys.path.insert(0, SHARED)

ap = argparse.ArgumentParser()
ap.add_argument("--repeat", type=int, default=3)
ap.add_argument("--skip-floris-brute", action="store_true")
ap.add_argument("--eval", action="store_true", help="time the 100 x 72 evaluation per model only")
ap.add_argument("--models", default="classic,gch,jensen,turboparkgauss,gauss_fls,gauss_cubature,"
                "cc,turbopark",
                help="with --eval: the models to time (comma-separated)")
args = ap.parse_args()


# The configurations of floris-core's `benches/common::wake_model_configurations` (FLORIS's
# example files' settings): (velocity, deflection, combination, turbulence, solver, points).
WAKE_MODELS = {
    "jensen": ("jensen", "jimenez", "sosfs", "crespo_hernandez", "turbine_grid", 3),
    "turboparkgauss": ("turboparkgauss", "none", "sosfs", "none", "turbine_cubature_grid", 4),
    "gauss_fls": ("gauss", "gauss", "fls", "crespo_hernandez", "turbine_grid", 3),
    "gauss_cubature": ("gauss", "gauss", "sosfs", "crespo_hernandez", "turbine_cubature_grid", 4),
    "empirical_gauss": ("empirical_gauss", "empirical_gauss", "sosfs", "wake_induced_mixing",
                        "turbine_grid", 3),
    "cc": ("cc", "gauss", "sosfs", "crespo_hernandez", "turbine_grid", 3),
    "turbopark": ("turbopark", "gauss", "fls", "crespo_hernandez", "turbine_grid", 1),
}


def wake_model(name, xs, ys, wd):
    from fsetup import base_config
    from floris import FlorisModel
    vel, defl, comb, turb, solver, points = WAKE_MODELS[name]
    cfg = base_config("classic")
    cfg["solver"] = {"type": solver, "turbine_grid_points": points}
    cfg["wake"]["model_strings"] = {"velocity_model": vel, "deflection_model": defl,
                                    "combination_model": comb, "turbulence_model": turb}
    fm = FlorisModel(cfg)
    fm.set(layout_x=list(map(float, xs)), layout_y=list(map(float, ys)),
           wind_speeds=np.full(72, 8.0), wind_directions=wd, turbulence_intensities=np.full(72, 0.06))
    return fm


def eval_workload():
    from fsetup import grid_layout, make_model
    import floris
    xs, ys = grid_layout(10, 10)
    wd = np.arange(72) * 5.0
    exe = os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")),
                       "release", "examples", "issue2_workload")
    subprocess.run(["cargo", "build", "--release", "-p", "floris-core", "--example",
                    "issue2_workload"], cwd=ROOT, check=True)
    print(f"FLORIS {floris.__version__}, {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}; "
          f"medians of {args.repeat}")
    print("| model | FLORIS 4.7 in-process | wakesteer in-process | speed-up |")
    print("|---|---|---|---|")
    for mode in args.models.split(","):
        ours_name = mode
        times = []
        for _ in range(args.repeat):
            fm = wake_model(mode, xs, ys, wd) if mode in WAKE_MODELS else \
                make_model(mode, xs, ys, ws=np.full(72, 8.0), ti=0.06, wd=wd)
            t0 = time.perf_counter()
            fm.run()
            times.append(time.perf_counter() - t0)
        t_fl = statistics.median(times)
        out = subprocess.run([exe, "rose100", str(5 * args.repeat), ours_name], check=True,
                             capture_output=True, text=True).stdout
        t_ours = float(out.split(":")[1].split("s per run")[0])
        print(f"| {mode} | {t_fl:.3f} s | {t_ours * 1e3:.1f} ms | {t_fl / t_ours:.0f}x |")


if args.eval:
    eval_workload()
    sys.exit(0)

CASE = """name = "{name}"
[farm]
turbine_type = "dtu_10MW"
grid = {{ rows = {n}, columns = {n}, spacing_x_d = 7.0, spacing_y_d = 5.0 }}
[flow]
wind_speed_mps = 8.0
wind_direction_deg = 270.0
turbulence_intensity = 0.06
wind_shear = 0.12
"""


def ours(n, flags):
    exe = os.path.join(ROOT, "target", "release", "wakesteer")
    if not os.path.exists(exe):
        subprocess.run(["cargo", "build", "--release", "-p", "wakesteer"], cwd=ROOT, check=True)
    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
        f.write(CASE.format(name=f"{n}x{n}", n=n))
    runs = []
    for _ in range(args.repeat):
        out = subprocess.run([exe, "optimize", f.name, "--json", *flags], check=True,
                             capture_output=True, text=True).stdout
        runs.append(json.loads(out))
    os.unlink(f.name)
    return statistics.median(r["elapsed_s"] for r in runs), runs[0]


def floris_brute():
    from fsetup import grid_layout, make_model
    xs, ys = grid_layout(3, 3)
    combos = np.array(list(itertools.product(np.arange(-40.0, 40.5, 1.0), repeat=3)))
    t0 = time.perf_counter()
    powers = np.empty(len(combos))
    for s in range(0, len(combos), 6561):
        c = combos[s:s + 6561]
        fm = make_model("classic", xs, ys, ws=np.full(len(c), 8.0), ti=0.06, wd=270.0)
        fm.set(yaw_angles=np.repeat(c, 3, axis=1))
        fm.run()
        powers[s:s + 6561] = fm.get_farm_power()
    best = combos[int(np.argmax(powers))]
    return time.perf_counter() - t0, np.repeat(best, 3)


def floris_sr():
    from fsetup import grid_layout, make_model
    from floris.optimization.yaw_optimization.yaw_optimizer_sr import YawOptimizationSR
    xs, ys = grid_layout(10, 10)
    fm = make_model("classic", xs, ys, ws=8.0, ti=0.06, wd=270.0)
    t0 = time.perf_counter()
    sr = YawOptimizationSR(fm, minimum_yaw_angle=-25.0, maximum_yaw_angle=25.0, Ny_passes=[5, 4])
    df = sr.optimize(print_progress=False)
    return time.perf_counter() - t0, np.array(df["yaw_angles_opt"].iloc[0])


try:
    import py_wake  # noqa: F401
    pywake = f"- (PyWake {py_wake.__version__}: no such optimiser)"
except ImportError:
    pywake = "- (not installed)"

rows = []
brute_flags = ["--tie-rows", "--step-deg", "1", "--bounds-deg", "-40,40"]
t_all, r_all = ours(3, brute_flags + ["--enumerate-all"])
t_sep, r_sep = ours(3, brute_flags)
if args.skip_floris_brute:
    t_fl, y = float("nan"), None
else:
    t_fl, y = floris_brute()
for name, t, r in [("3x3 brute force, 81^3 tied-row combos, all solved", t_all, r_all),
                   ("3x3 brute force, 81^3 combos, back row separated (81^2 solves)", t_sep, r_sep)]:
    same = "not run" if y is None else \
        "yes" if np.allclose(y, r["yaw_deg"], atol=1e-9) else f"NO: FLORIS {y.tolist()}"
    rows.append((name, t_fl, t, same))

t_ours, r = ours(10, ["--method", "serial-refine", "--bounds-deg", "-25,25", "--ny-passes", "5,4"])
t_fl, y = floris_sr()
same = "yes" if np.allclose(y, r["yaw_deg"], atol=1e-9) else \
    f"max |dyaw| {np.max(np.abs(y - np.array(r['yaw_deg']))):.3g} deg"
rows.append(("Serial-Refine, 100 turbines", t_fl, t_ours, same))

import floris
print(f"FLORIS {floris.__version__}, {os.cpu_count()} CPUs; ours = median of {args.repeat} runs")
print(f"| work | FLORIS 4.7 | PyWake 2.6 | wakesteer | speed-up | same optimum |")
print(f"|---|---|---|---|---|---|")
for name, tf, to, same in rows:
    print(f"| {name} | {tf:.2f} s | {pywake} | {to * 1e3:.1f} ms | {tf / to:.0f}x | {same} |")
