"""The closed-loop study from Python: deterministic given the seed, the seed matters."""

from __future__ import annotations

import pytest

import wakesteer

# Two turbines in a row, turbulent inflow, 700 s (the Rust CLI tests' tiny study).
TINY_STUDY = """
name = "tiny 2x1"
seed = 3
[farm]
turbine_type = "dtu_10MW"
grid = { rows = 2, columns = 1, spacing_x_d = 7.0, spacing_y_d = 5.0 }
[flow]
wind_speed_mps = 8.0
wind_direction_deg = 270.0
turbulence_intensity = 0.06
[disturbance]
start_time_s = 400.0
[feedforward]
table_directions_deg = [265.0, 275.0, 5.0]
[simulation]
spin_up_s = 250.0
setpoint_window_s = 100.0
end_time_s = 700.0
error_window_s = 200.0
"""
GAINS = dict(kp=0.5, ki=0.01)


def test_run_study_is_deterministic_and_seeded():
    a = wakesteer.run_study(TINY_STUDY, seed=1, **GAINS)
    b = wakesteer.run_study(TINY_STUDY, seed=1, **GAINS)
    c = wakesteer.run_study(TINY_STUDY, seed=2, **GAINS)
    assert a == b
    assert a["energy_mwh"] != c["energy_mwh"]  # turbulence follows the seed
    assert set(a["energy_mwh"]) >= {"bl", "ff", "ff_fb"}
    assert len(a["ff_yaw_deg"]) == 2 and a["ff_yaw_deg"][0] != 0.0
    assert a["kp"] == GAINS["kp"]


def test_run_study_errors_name_the_key(tmp_path):
    with pytest.raises(wakesteer.InputError, match="simulaton"):
        wakesteer.run_study(TINY_STUDY + "\n[simulaton]\nend_time_s = 1.0\n", **GAINS)
    with pytest.raises(wakesteer.InputError, match="kp and ki"):
        wakesteer.run_study(TINY_STUDY, kp=1.0)
    with pytest.raises(FileNotFoundError):
        wakesteer.run_study(tmp_path / "missing.toml")
