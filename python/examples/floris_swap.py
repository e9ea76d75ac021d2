# %% [markdown]
# # From FLORIS to wakesteer in one import
#
# A notebook-style script (cells marked `# %%`, so it opens as a notebook in Jupyter/VS Code).
# It takes FLORIS's own example input, switches the GCH terms off (wakesteer implements the
# classic Gauss model), and does what a FLORIS user does: a wind rose, the AEP, yawed
# turbines, a flow plane. Run it with `python python/examples/floris_swap.py [shared folder]`.

# %%
import sys
from pathlib import Path

import numpy as np

from wakesteer import FlorisModel  # was: from floris import FlorisModel

shared = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[2].parent / "shared"
example = shared / "refs" / "floris" / "examples" / "inputs" / "gch.yaml"

# %% The classic Gauss model from FLORIS's example file
import json

from wakesteer import _wakesteer

config = json.loads(_wakesteer.yaml_to_json(example.read_text(), str(example.parent)))
for term in ("enable_secondary_steering", "enable_yaw_added_recovery", "enable_transverse_velocities"):
    config["wake"][term] = False
fmodel = FlorisModel(config)
fmodel.set(layout_x=[0.0, 630.0, 1260.0, 0.0, 630.0, 1260.0], layout_y=[0.0, 0.0, 0.0, 630.0, 630.0, 630.0])
print(f"{fmodel.n_turbines} turbines, model {fmodel.wake_model}")

# %% A wind rose (FLORIS's WindRose when floris is installed, else plain arrays)
directions = np.arange(0.0, 360.0, 10.0)
speeds = np.array([6.0, 8.0, 10.0, 12.0])
try:
    from floris import WindRose

    rose = WindRose(wind_directions=directions, wind_speeds=speeds, ti_table=0.06)
    fmodel.set(wind_data=rose)
except ImportError:
    wd, ws = np.meshgrid(directions, speeds, indexing="ij")
    fmodel.set(wind_directions=wd.ravel(), wind_speeds=ws.ravel(), turbulence_intensities=np.full(wd.size, 0.06))
fmodel.run()
aep_gwh = fmodel.get_farm_AEP() / 1e9
print(f"farm power array {fmodel.get_farm_power().shape}, AEP {aep_gwh:.2f} GWh")

# %% Yawing the front row at 270 deg, 8 m/s
fmodel.set(wind_directions=[270.0], wind_speeds=[8.0], turbulence_intensities=[0.06])
fmodel.run()
base_w = fmodel.get_farm_power()[0]
fmodel.set(yaw_angles=[[25.0, 15.0, 0.0, 25.0, 15.0, 0.0]])
fmodel.run()
yawed_w = fmodel.get_farm_power()[0]
gain_pct = 100.0 * (yawed_w / base_w - 1.0)
print(f"farm power {base_w / 1e6:.3f} MW -> {yawed_w / 1e6:.3f} MW with yaw ({gain_pct:+.2f} %)")

# %% The hub-height flow (a CutPlane with FLORIS's df columns)
plane = fmodel.calculate_horizontal_plane(height=90.0, x_resolution=100, y_resolution=60)
u = plane.columns["u"]
print(f"plane {plane.resolution}: u from {u.min():.2f} to {u.max():.2f} m/s")

# %% What the tests check
results = {"aep_gwh": aep_gwh, "gain_pct": gain_pct, "u_min": float(u.min()), "u_max": float(u.max())}
