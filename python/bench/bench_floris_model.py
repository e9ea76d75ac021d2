"""Speed of the Python package (the figures in docs/python.md):

1. ``FlorisModel.run()`` on 100 turbines × 72 directions: wakesteer from Python, the same
   solves timed inside Rust, and FLORIS 4.7 in the same process.
2. A Serial-Refine yaw table over 72 directions × 10 speeds × 3 TIs for a 3×3 farm: one
   process vs ``wakesteer.dask.table`` on a 2-worker LocalCluster.

Run: ``python python/bench/bench_floris_model.py [shared folder] [--quick]`` in the venv of
``cargo xtask test`` (``target/py-venv``). Medians; say the machine's load with the figures.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import wakesteer
import wakesteer.dask
from wakesteer import _wakesteer


def classic_config(shared: Path) -> dict:
    import json

    path = shared / "refs" / "floris" / "examples" / "inputs" / "gch.yaml"
    cfg = json.loads(_wakesteer.yaml_to_json(path.read_text(), str(path.parent)))
    for k in ("enable_secondary_steering", "enable_yaw_added_recovery", "enable_transverse_velocities"):
        cfg["wake"][k] = False
    return cfg


def grid(n_side: int, spacing_m: float):
    x, y = np.meshgrid(np.arange(n_side) * spacing_m, np.arange(n_side) * spacing_m)
    return x.ravel(), y.ravel()


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    quick = "--quick" in sys.argv
    shared = Path(args[0]) if args else Path(__file__).resolve().parents[2].parent / "shared"
    cfg = classic_config(shared)
    print(f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} cores, wakesteer threads {wakesteer.get_num_threads()}")

    # 1. 100 turbines × 72 directions.
    x, y = grid(10, 5 * 126.0)
    wd = np.arange(0.0, 360.0, 5.0)
    ws, ti = np.full(72, 8.0), np.full(72, 0.06)
    model = wakesteer.FlorisModel(cfg)
    model.set(layout_x=x, layout_y=y, wind_directions=wd, wind_speeds=ws, turbulence_intensities=ti)
    repeats = 3 if quick else 10
    t_py = median_time(model.run, repeats)
    t_rust = statistics.median(_wakesteer._time_run(model._core, wd, ws, ti, repeats))
    print(f"100 turbines x 72 directions: FlorisModel.run() {t_py * 1e3:.1f} ms, Rust call {t_rust * 1e3:.1f} ms, ratio {t_py / t_rust:.2f}")
    try:
        import floris

        fmodel = floris.FlorisModel(cfg)
        fmodel.set(layout_x=x, layout_y=y, wind_directions=wd, wind_speeds=ws, turbulence_intensities=ti)
        t_floris = median_time(fmodel.run, 1 if quick else 3)
        np.testing.assert_allclose(model.get_turbine_powers(), (fmodel.get_turbine_powers()), rtol=1e-6, atol=1.0)
        print(f"FLORIS 4.7 run() {t_floris * 1e3:.0f} ms: wakesteer is {t_floris / t_py:.0f}x faster (same powers to 1e-6)")
    except ImportError:
        print("floris not installed: FLORIS comparison skipped")

    # 2. The 72 × 10 × 3 table on a 3×3 farm.
    x, y = grid(3, 7 * 126.0)
    farm = wakesteer.FlorisModel(cfg)
    farm.set(layout_x=x, layout_y=y)
    dirs = np.arange(0.0, 360.0, 5.0)
    speeds = np.linspace(5.0, 14.0, 10)
    tis = np.array([0.04, 0.07, 0.1])
    if quick:
        dirs, speeds = dirs[::6], speeds[::5]
    kw = dict(minimum_yaw_angle=-25.0, maximum_yaw_angle=25.0)
    t = time.perf_counter()
    local = wakesteer.yaw_table(farm, dirs, speeds, tis, **kw)
    t_local = time.perf_counter() - t
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        wakesteer.dask.table(client, farm, dirs[:2], speeds[:1], tis[:1], **kw)  # warm the workers
        t = time.perf_counter()
        remote = wakesteer.dask.table(client, farm, dirs, speeds, tis, **kw)
        t_dask = time.perf_counter() - t
    assert remote == local, "the Dask table differs from the local one"
    n = len(dirs) * len(speeds) * len(tis)
    print(f"yaw table {len(dirs)}x{len(speeds)}x{len(tis)} = {n} conditions (3x3 farm, Serial-Refine): "
          f"one process {t_local:.2f} s, 2-worker LocalCluster {t_dask:.2f} s (equal bit for bit)")


if __name__ == "__main__":
    main()
