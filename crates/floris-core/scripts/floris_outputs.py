"""What the FLORIS 4.7 reference generators record of a run, in one place.

Imported by gen_extra_cases.py, gen_model_refs.py, gen_turbine_refs.py, gen_wake_refs.py,
gen_gch_flow_refs.py and gen_cc_flow_refs.py (run from this folder).
"""
import datetime, json, os

import floris
import numpy as np


def turbine_outputs(fm):
    """The per-turbine results of a `FlorisModel` after `run()`, as lists (n_findex x n_turbines)."""
    return {
        "turbine_power_W": fm.get_turbine_powers().tolist(),
        "rotor_average_velocity_mps": fm.turbine_average_velocities.tolist(),
        "turbine_effective_ti": fm.get_turbine_TIs().tolist(),
        "turbine_thrust_coefficient": fm.get_turbine_thrust_coefficients().tolist(),
        "turbine_axial_induction": fm.get_turbine_ais().tolist(),
    }


def stable_order(fm, n_findex):
    """Per condition: whether FLORIS's turbine order (numpy's unstable, SIMD argsort of the
    rotated x') is the stable one floris-core uses. Where tied x' interact (GCH transverse
    velocities between turbines abreast) the order matters."""
    sorted_idx = fm.core.grid.sorted_coord_indices
    x_rot = np.take_along_axis(fm.core.grid.x_sorted[:, :, 0, 0],
                               fm.core.grid.unsorted_indices[:, :, 0, 0], axis=1)
    return [bool((sorted_idx[c] == np.argsort(x_rot[c], kind="stable")).all())
            for c in range(n_findex)]


def write_cases(path, generator, notes, cases):
    """Writes a reference set `{"meta", "cases"}` (compact JSON) with its generator, the time,
    FLORIS's version and `notes`, and prints one line per case and the file's size."""
    meta = {"generator": f"crates/floris-core/scripts/{generator}",
            "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "floris_version": floris.__version__,
            "notes": notes}
    with open(path, "w") as f:
        json.dump({"meta": meta, "cases": cases}, f, separators=(",", ":"))
    for c in cases:
        print(c["name"], len(c["yaw_deg"][0]), "turbines", len(c["yaw_deg"]), "conditions",
              "stable" if all(c["stable_sort"]) else "UNSTABLE SORT")
    print("wrote", path, os.path.getsize(path), "bytes")


def points_around(x, y, d, hub):
    """Sample points behind and beside every rotor (0.5 to 15 `d` downstream of the first,
    +-2.5 `d` across the layout), at three heights about `hub`, plus a few upstream: ground
    frame, as flat (x, y, z) arrays."""
    gx = np.concatenate([[min(x) - 2 * d], np.linspace(min(x) + 0.5 * d, max(x) + 15 * d, 10)])
    gy = np.linspace(min(y) - 2.5 * d, max(y) + 2.5 * d, 7)
    gz = [hub - 0.4 * d, hub, hub + 0.4 * d]
    return [a.ravel() for a in np.meshgrid(gx, gy, gz, indexing="ij")]
