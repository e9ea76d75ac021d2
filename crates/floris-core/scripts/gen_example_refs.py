"""FLORIS 4.7 results for FLORIS's own example input files, for floris-core's tests/floris_examples.rs.

For every file in shared/refs/floris/examples/{inputs,inputs_floating}/*.yaml (NREL/floris's
examples, read unchanged), FLORIS runs it at three wind conditions (direction, speed, TI), each
at two yaw settings (all zero; a set drawn from -25..25 deg per turbine), keeping every other
setting of the file (shear, veer, density, reference height, turbines, models; a heterogeneous
inflow map's one row of multipliers is repeated for every condition). Writes
tests/data/example_refs.json: per file the conditions, yaw matrix and FLORIS's turbine powers
[condition][turbine], or the error FLORIS raised.

Usage (floris==4.7 in a venv outside the repo):
  /work/venv-floris/bin/python gen_example_refs.py [--seed 3] [--out ../tests/data/example_refs.json]
"""
import argparse, datetime, glob, json, os

import numpy as np
import floris
from floris import FlorisModel

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLES = os.path.join(HERE, "..", "..", "..", "..", "shared", "refs", "floris", "examples")

ap = argparse.ArgumentParser()
ap.add_argument("--seed", type=int, default=3)
ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "data", "example_refs.json"))
args = ap.parse_args()
rng = np.random.default_rng(args.seed)

CONDITIONS = [(270.0, 8.0, 0.06), (255.0, 10.5, 0.09), (300.0, 6.5, 0.05)]

files = []
for path in sorted(glob.glob(os.path.join(EXAMPLES, "inputs*", "*.yaml"))):
    rel = os.path.relpath(path, EXAMPLES)
    entry = {"file": rel}
    try:
        fm = FlorisModel(path)
        n = fm.n_turbines
        yaw_set = np.round(rng.uniform(-25.0, 25.0, n), 3)
        # A file whose deflection model is `none` refuses yaw (FLORIS raises): zero yaw only.
        yawable = fm.core.wake.model_strings["deflection_model"] != "none"
        conds, yaws = [], []
        for c in CONDITIONS:
            for yaw in (np.zeros(n), yaw_set) if yawable else (np.zeros(n),):
                conds.append(c)
                yaws.append(yaw)
        # A heterogeneous map needs one multiplier row per condition: the file's row, repeated.
        het = fm.core.flow_field.heterogeneous_inflow_config
        extra = {}
        if het is not None:
            het = dict(het)
            het["speed_multipliers"] = [het["speed_multipliers"][0]] * len(conds)
            extra["heterogeneous_inflow_config"] = het
        fm.set(wind_directions=[c[0] for c in conds], wind_speeds=[c[1] for c in conds],
               turbulence_intensities=[c[2] for c in conds], **extra)
        fm.set(yaw_angles=np.array(yaws))
        fm.run()
        entry.update({
            "conditions": [{"wind_direction_deg": c[0], "wind_speed_mps": c[1],
                            "turbulence_intensity": c[2]} for c in conds],
            "yaw_deg": np.array(yaws).tolist(),
            "turbine_power_W": fm.get_turbine_powers().tolist(),
        })
    except Exception as e:  # noqa: BLE001 - recorded, the test reads it
        entry["floris_error"] = f"{type(e).__name__}: {e}"[:300]
    files.append(entry)
    print(rel, "ok" if "turbine_power_W" in entry else entry["floris_error"][:100])

meta = {"generator": "crates/floris-core/scripts/gen_example_refs.py", "seed": args.seed,
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "floris_version": floris.__version__,
        "notes": "conditions[k] pairs with yaw_deg[k] and turbine_power_W[k]; files relative to "
                 "shared/refs/floris/examples"}
with open(args.out, "w") as f:
    json.dump({"meta": meta, "files": files}, f, separators=(",", ":"))
print("wrote", args.out, os.path.getsize(args.out), "bytes")
