"""The notebook-style example runs and its numbers make sense (and equal FLORIS's AEP)."""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

import numpy as np

from conftest import SHARED

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "floris_swap.py"


def test_the_floris_swap_example_runs(monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", [str(EXAMPLE), str(SHARED)])
    ns = runpy.run_path(str(EXAMPLE), run_name="__main__")
    r = ns["results"]
    assert 10.0 < r["aep_gwh"] < 6 * 5e6 * 8760 / 1e9  # between a token output and 6 turbines at rated
    assert r["gain_pct"] > 0.0  # steering the front rows' wakes pays at 270 deg
    assert r["u_min"] < 0.7 * r["u_max"]  # the plane shows wakes
    assert "AEP" in capsys.readouterr().out

    # The same AEP as FLORIS itself for the same model and rose.
    import floris

    ff = floris.FlorisModel(ns["config"])
    ff.set(layout_x=ns["fmodel"].layout_x, layout_y=ns["fmodel"].layout_y, wind_data=ns["rose"])
    ff.run()
    assert abs(ff.get_farm_AEP() / 1e9 - r["aep_gwh"]) <= 1e-6 * r["aep_gwh"]
    assert np.isfinite(r["u_min"])
