"""Wake-centre estimation from lidar scans (lidar-fit) and PI tuning by fixed-structure H∞
(hinf-tune, with wakesteer's design weights)."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from . import _wakesteer

__all__ = ["lidar_fit", "tune"]


def lidar_fit(values, rotor_diameter: float, y=None, points=None, wind_angle_deg: float = 0.0,
              **settings: Any) -> dict:
    """Fits ``u(y') = U∞ − Σ A_j exp(−(y' − μ_j)²/(2σ_j²))`` (N = 1 or 2 Gaussians).

    Either ``y`` (lateral positions, m) with ``values`` the speeds ``u`` there (a profile), or
    ``points`` (n × 3 lidar-frame focus points, m) with ``values`` the line-of-sight speeds
    and ``wind_angle_deg`` the wind's angle in the lidar frame (``−yaw``). ``settings``
    override lidar-fit's ``FitConfig`` defaults for the rotor (``gaussians``, ``loss``,
    ``sigma_min_m``, ...). Returns the fit: ``wake_centre_m``, ``weighted_centre_m``,
    ``profile``, ``rmse_mps``, ``r_squared``, ``std_errors``, ... A scan without a detectable
    wake raises :class:`wakesteer.SolveError`."""
    as_list = lambda a: np.asarray(a, dtype=np.float64).tolist()  # noqa: E731
    text = _wakesteer.fit_wake(
        as_list(values),
        float(rotor_diameter),
        json.dumps(settings),
        y=None if y is None else as_list(y),
        points=None if points is None else [list(map(float, p)) for p in np.asarray(points, dtype=np.float64)],
        wind_angle_deg=float(wind_angle_deg),
    )
    return json.loads(text)


def tune(time_s, input, output, design: str | None = None, model: str = "fopdt") -> dict:
    """Identifies a step model (``fopdt`` or ``sopdt``) from a step experiment and tunes a PI
    for it by fixed-structure H∞ with the weights of ``design`` (wakesteer's design TOML,
    e.g. ``configs/design.toml`` text; default: the paper's weights). Returns ``kp`` (deg/m),
    ``ki`` (deg/(m·s)), ``kappa``, the fitted ``plant`` and the full ``design``."""
    as_list = lambda a: np.asarray(a, dtype=np.float64).tolist()  # noqa: E731
    out = json.loads(_wakesteer.tune(as_list(time_s), as_list(input), as_list(output), design or "", model))
    params = dict(zip(out["design"]["param_names"], out["design"]["params"]))
    out.update(kp=params.get("kp"), ki=params.get("ki"), kappa=out["design"]["kappa"])
    return out
