"""lidar_fit and tune from Python: known answers recovered, failures typed."""

from __future__ import annotations

import numpy as np
import pytest

import wakesteer

D = 178.3


def test_lidar_fit_recovers_a_gaussian_wake_centre():
    y = np.linspace(-1.5 * D, 1.5 * D, 41)
    u = 8.0 - 3.0 * np.exp(-0.5 * ((y + 40.0) / 50.0) ** 2)
    fit = wakesteer.lidar_fit(u, D, y=y, gaussians=1)
    assert abs(fit["wake_centre_m"] + 40.0) < 1e-6
    assert fit["r_squared"] > 0.999


def test_lidar_fit_on_line_of_sight_speeds():
    # Beams in the horizontal plane 3 D ahead; the wind along the lidar axis (angle 0).
    y = np.linspace(-1.5 * D, 1.5 * D, 41)
    pts = np.column_stack([np.full_like(y, 3 * D), y, np.zeros_like(y)])
    u = 8.0 - 2.5 * np.exp(-0.5 * ((y - 30.0) / 60.0) ** 2)
    vlos = u * pts[:, 0] / np.linalg.norm(pts, axis=1)  # v = w = 0
    fit = wakesteer.lidar_fit(vlos, D, points=pts, wind_angle_deg=0.0, gaussians=1)
    assert abs(fit["wake_centre_m"] - 30.0) < 1e-6


def test_lidar_fit_errors_are_typed():
    y = np.linspace(-200.0, 200.0, 41)
    with pytest.raises(wakesteer.SolveError):
        wakesteer.lidar_fit(np.full(41, 8.0), D, y=y)  # no wake in the scan
    with pytest.raises(wakesteer.InputError, match="gaussians"):
        wakesteer.lidar_fit(np.full(41, 8.0), D, y=y, gaussians=3)
    with pytest.raises(wakesteer.InputError, match="unknown key `gausians`"):
        wakesteer.lidar_fit(np.full(41, 8.0), D, y=y, gausians=1)


def test_tune_identifies_the_plant_and_gives_a_stabilising_pi():
    t = np.arange(0.0, 600.0, 1.0)
    step = (t >= 50.0).astype(float)
    k, tau, delay = -1.4, 60.0, 20.0
    tt = np.clip(t - 50.0 - delay, 0.0, None)
    out = k * (1.0 - np.exp(-tt / tau))
    r = wakesteer.tune(t, step, out)
    assert abs(r["plant"]["gain"] - k) < 1e-3 * abs(k)
    assert abs(r["plant"]["delay_s"] - delay) < 1.5
    assert r["kp"] > 0.0 and r["ki"] > 0.0  # the loop -G K with -G positive
    assert np.isfinite(r["kappa"])
    with pytest.raises(wakesteer.InputError, match="model"):
        wakesteer.tune(t, step, out, model="arx")
