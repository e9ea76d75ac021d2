"""FLORIS 4.7's Serial-Refine on the 100-turbine farm of `examples/bench_scale.rs` (issue 28's
peer): classic Gauss (gauss/gauss/sosfs/crespo_hernandez, no GCH terms), 3x3 rotor points,
DTU 10 MW, a 10 x 10 grid 7 D downwind x 5 D across, 8 m/s from 275 deg, TI 6 %, shear 0.12,
YawOptimizationSR with Ny_passes [5, 4] over -40..40 deg, in process, timed once.

Prints one JSON object: {"floris": version, "seconds": wall time, "yaw_deg": [...]} (input
order). `cargo xtask bench-scale` runs it in target/peer-venv and hands it to bench_scale.

Usage: python3 peer_scale.py > peer.json
"""
import json, os, sys, time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "..", "shared", "refs", "floris"))

import floris  # noqa: E402
from fsetup import grid_layout, make_model  # noqa: E402
from floris.optimization.yaw_optimization.yaw_optimizer_sr import YawOptimizationSR  # noqa: E402

xs, ys = grid_layout(10, 10)
fm = make_model("classic", xs, ys, ws=8.0, ti=0.06, wd=275.0)
t0 = time.perf_counter()
sr = YawOptimizationSR(fm, minimum_yaw_angle=-40.0, maximum_yaw_angle=40.0, Ny_passes=[5, 4])
df = sr.optimize(print_progress=False)
seconds = time.perf_counter() - t0
print(json.dumps({"floris": floris.__version__, "seconds": seconds,
                  "yaw_deg": [float(v) for v in df["yaw_angles_opt"].iloc[0]]}))
