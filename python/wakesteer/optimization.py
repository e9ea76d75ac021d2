"""Yaw optimisation on a ``wakesteer.FlorisModel``: floris-core's Serial-Refine (FLORIS's
``YawOptimizationSR`` arguments) and brute force, one optimum per condition in parallel, and
yaw tables over directions × speeds × TIs (docs/yaw-table-format.md).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from . import _wakesteer
from ._errors import UnsupportedError

__all__ = [
    "YawOptimizationSR",
    "brute_force",
    "serial_refine",
    "yaw_table",
    "OptimizationResult",
    "floris_visiting_order",
]


def floris_visiting_order(layout_x, layout_y, wind_directions) -> np.ndarray:
    """The order FLORIS 4.7's ``YawOptimizationSR`` visits the turbines in, per wind direction
    (its ``turbines_ordered_array_subset``, n_findex × n_turbines): ``np.argsort`` of the
    rotated x, computed as its ``_get_turbine_orders`` computes it, in this process. numpy's
    argsort is not stable for the ties of turbines abreast and depends on the CPU, so this is
    FLORIS's order on this machine (docs/case-format.md, "Turbines abreast")."""
    layout_x = np.asarray(layout_x, dtype=np.float64)
    layout_y = np.asarray(layout_y, dtype=np.float64)
    turbines_ordered_array = []
    for wd in np.asarray(wind_directions, dtype=np.float64):
        layout_x_rot = (
            np.cos((wd - 270.0) * np.pi / 180.0) * layout_x
            - np.sin((wd - 270.0) * np.pi / 180.0) * layout_y
        )
        turbines_ordered_array.append(np.argsort(layout_x_rot))
    return np.ascontiguousarray(np.vstack(turbines_ordered_array), dtype=np.int64)


def _bounds(value, name: str) -> np.ndarray:
    a = np.asarray(value, dtype=np.float64)
    if a.ndim == 2:
        # FLORIS accepts n_findex × n_turbines bounds; floris-core takes one pair per turbine.
        if not (a == a[0]).all():
            raise UnsupportedError(f"`{name}` varying over findex is not supported (give one value per turbine)")
        a = a[0]
    return np.ascontiguousarray(a.reshape(-1))


class OptimizationResult(dict):
    """The optimum of every condition, as arrays: ``wind_direction``, ``wind_speed``,
    ``turbulence_intensity`` (n_findex), ``yaw_angles_opt`` and ``wake_centre_m``
    (n_findex × n_turbines), ``farm_power_opt``, ``farm_power_baseline``, ``evaluations``
    (n_findex). ``to_dataframe()`` gives FLORIS's ``YawOptimizationSR.optimize()`` frame."""

    def to_dataframe(self):
        """FLORIS's frame (needs pandas): one row per condition, ``yaw_angles_opt`` an array."""
        import pandas as pd

        return pd.DataFrame(
            {
                "wind_direction": self["wind_direction"],
                "wind_speed": self["wind_speed"],
                "turbulence_intensity": self["turbulence_intensity"],
                "yaw_angles_opt": list(self["yaw_angles_opt"]),
                "farm_power_opt": self["farm_power_opt"],
                "farm_power_baseline": self["farm_power_baseline"],
            }
        )


def _yaw_only(fmodel, what: str) -> None:
    """floris-core's optimisers and tables vary yaw with every other set-point at its default."""
    active = fmodel._active_setpoints() if hasattr(fmodel, "_active_setpoints") else None
    if active is not None:
        raise UnsupportedError(f"{what} with {active} set is not supported by wakesteer (yaw set-points only)")


def _optimize(fmodel, method: str, minimum_yaw_angle, maximum_yaw_angle, **settings) -> OptimizationResult:
    """floris-core's optimum of every condition, every solve with turbines abreast in FLORIS's
    order and Serial-Refine visiting them in FLORIS's order (both from this process's numpy)."""
    _yaw_only(fmodel, "yaw optimisation")
    if method == "serial-refine":
        settings["visiting_order"] = floris_visiting_order(
            fmodel.layout_x, fmodel.layout_y, fmodel.wind_directions)
    yaw, p_opt, p_base, centres, evaluations = _wakesteer.optimize_yaw(
        fmodel._core,
        fmodel.wind_directions,
        fmodel.wind_speeds,
        fmodel.turbulence_intensities,
        method,
        _bounds(minimum_yaw_angle, "minimum_yaw_angle"),
        _bounds(maximum_yaw_angle, "maximum_yaw_angle"),
        solve_order=fmodel._solve_order(),
        **settings,
    )
    return OptimizationResult(
        wind_direction=fmodel.wind_directions.copy(),
        wind_speed=fmodel.wind_speeds.copy(),
        turbulence_intensity=fmodel.turbulence_intensities.copy(),
        yaw_angles_opt=yaw,
        farm_power_opt=p_opt,
        farm_power_baseline=p_base,
        wake_centre_m=centres,
        evaluations=evaluations,
    )


def serial_refine(fmodel, minimum_yaw_angle=0.0, maximum_yaw_angle=25.0, Ny_passes=(5, 4),
                  wake_centre_distance=None) -> OptimizationResult:
    """Serial-Refine (FLORIS 4.7's ``YawOptimizationSR``) for every condition of ``fmodel``.
    Bounds are scalars or one value per turbine (deg)."""
    return _optimize(fmodel, "serial-refine", minimum_yaw_angle, maximum_yaw_angle,
                     ny_passes=[int(n) for n in Ny_passes], wake_centre_distance=wake_centre_distance)


def brute_force(fmodel, minimum_yaw_angle=-40.0, maximum_yaw_angle=40.0, step=1.0, tie_rows=False,
                refine_step=None, wake_centre_distance=None) -> OptimizationResult:
    """Exhaustive search over a ``step``-degree yaw grid for every condition of ``fmodel``
    (``tie_rows``: one yaw per row of a regular layout, as the paper optimises its 3×3 farm)."""
    return _optimize(fmodel, "brute-force", minimum_yaw_angle, maximum_yaw_angle, step=float(step),
                     tie_rows=bool(tie_rows), refine_step=refine_step,
                     wake_centre_distance=wake_centre_distance)


class YawOptimizationSR:
    """FLORIS 4.7's ``YawOptimizationSR`` on wakesteer.

    ``optimize()`` returns FLORIS's DataFrame when pandas is installed (else the
    :class:`OptimizationResult` arrays) and sets ``yaw_angles_opt``, ``farm_power_opt``,
    ``farm_power_baseline``. ``exclude_downstream_turbines`` is accepted either way: turbines
    that wake no other turbine end at 0 yaw in both cases (yawing them only loses power).
    ``yaw_angles_baseline``, ``x0``, ``turbine_weights`` and ``verify_convergence`` other than
    their defaults raise :class:`UnsupportedError`.
    """

    def __init__(self, fmodel, minimum_yaw_angle=0.0, maximum_yaw_angle=25.0, yaw_angles_baseline=None,
                 x0=None, Ny_passes=[5, 4], turbine_weights=None, exclude_downstream_turbines=True,
                 verify_convergence=False):
        for name, value in [("yaw_angles_baseline", yaw_angles_baseline), ("x0", x0),
                            ("turbine_weights", turbine_weights)]:
            if value is not None:
                raise UnsupportedError(f"YawOptimizationSR({name}=...) is not supported by wakesteer")
        if verify_convergence:
            raise UnsupportedError("YawOptimizationSR(verify_convergence=True) is not supported by wakesteer")
        self.fmodel = fmodel
        self.minimum_yaw_angle = minimum_yaw_angle
        self.maximum_yaw_angle = maximum_yaw_angle
        self.Ny_passes = list(Ny_passes)
        self.exclude_downstream_turbines = exclude_downstream_turbines
        self.result: OptimizationResult | None = None

    def optimize(self) -> Any:
        """Optimises every condition of the model."""
        self.result = serial_refine(self.fmodel, self.minimum_yaw_angle, self.maximum_yaw_angle, self.Ny_passes)
        self.yaw_angles_opt = self.result["yaw_angles_opt"]
        self.farm_power_opt = self.result["farm_power_opt"]
        self.farm_power_baseline = self.result["farm_power_baseline"]
        try:
            return self.result.to_dataframe()
        except ImportError:
            return self.result


def yaw_table(fmodel, wind_directions, wind_speeds, turbulence_intensities, method="serial-refine",
              minimum_yaw_angle=-25.0, maximum_yaw_angle=25.0, Ny_passes=(5, 4), step=1.0, tie_rows=False,
              refine_step=None, wake_centre_distance=None) -> dict:
    """A yaw table over the axes (each strictly increasing) for ``fmodel``'s farm and model:
    the document of docs/yaw-table-format.md as a dict (``yaw_deg[i_wd][i_ws][i_ti][k]``,
    ``farm_power_w``, ``baseline_farm_power_w``, ``wake_centre_m``, ...). ``method`` is
    ``"serial-refine"`` or ``"brute-force"``. Write it with ``json.dump`` for farm-controller."""
    _yaw_only(fmodel, "yaw_table")
    text = _wakesteer.yaw_table(
        fmodel._core,
        np.ascontiguousarray(np.asarray(wind_directions, dtype=np.float64).reshape(-1)),
        np.ascontiguousarray(np.asarray(wind_speeds, dtype=np.float64).reshape(-1)),
        np.ascontiguousarray(np.asarray(turbulence_intensities, dtype=np.float64).reshape(-1)),
        method,
        _bounds(minimum_yaw_angle, "minimum_yaw_angle"),
        _bounds(maximum_yaw_angle, "maximum_yaw_angle"),
        ny_passes=[int(n) for n in Ny_passes],
        step=float(step),
        tie_rows=bool(tie_rows),
        refine_step=refine_step,
        wake_centre_distance=wake_centre_distance,
    )
    return json.loads(text)
