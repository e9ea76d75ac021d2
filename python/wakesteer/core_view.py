"""``FlorisModel.core``: a read-only view with FLORIS 4.7's attribute names, shapes and dtypes.

FLORIS's tools and example scripts read ``fmodel.core.farm.rotor_diameters``,
``fmodel.core.flow_field.n_findex``, ``fmodel.core.grid.sorted_indices``, ``fmodel.core.state``,
``fmodel.core.as_dict()`` and more. These views answer from the wakesteer model (its input
document, its conditions and set-points, floris-core's turbines and grid, the results of its
last solve); nothing here runs FLORIS. Shapes follow FLORIS's life cycle: the per-turbine
arrays (``rotor_diameters``, ``hub_heights``, ``TSRs``, ``ref_tilts``, ``turbine_type_map``) are
one value per turbine until ``run()`` and n_findex × n_turbines after it, as FLORIS expands them.

Arrays are returned read-only (numpy raises on an in-place write, which in FLORIS would change
the model). Attributes cannot be assigned (``UnsupportedError``: use ``set()``). The one live
part is ``flow_field.heterogeneous_inflow_config``: FLORIS's yaw optimisers write expanded
``speed_multipliers`` into it before calling ``set()``, so it is the model's own dict and the
model takes it up at its next ``set()`` or ``run()``. What FLORIS computes inside its Core
(``solve_for_viz``, ``steady_state_atmospheric_condition``, ``flow_field.v``…) raises
:class:`UnsupportedError` naming it.
"""

from __future__ import annotations

import copy as _copy
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from . import _wakesteer
from ._errors import NotRunError, UnsupportedError
from ._floris import State

__all__ = ["CoreView", "FarmView", "FlowFieldView", "GridView", "TurbineView"]


def _frozen(a) -> np.ndarray:
    """A read-only copy."""
    out = np.array(a, copy=True)
    out.flags.writeable = False
    return out


def _missing(what: str) -> UnsupportedError:
    return UnsupportedError(f"FLORIS's `core.{what}` is not supported by wakesteer (see docs/python.md)")


class _View:
    """Attributes are computed from the model; assigning one is refused."""

    _prefix = ""

    def __init__(self, model):
        object.__setattr__(self, "_model", model)

    def __setattr__(self, name: str, value: Any) -> None:
        raise UnsupportedError(
            f"writing FLORIS's `core.{self._prefix}{name}` is not supported by wakesteer: "
            "`core` is a read-only view; change the model with set()"
        )

    def __getattr__(self, name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        raise _missing(self._prefix + name)

    def __repr__(self) -> str:
        return f"<wakesteer read-only view core.{self._prefix.rstrip('.') or 'core'}>"


class TurbineView(_View):
    """One entry of ``core.farm.turbine_map``: FLORIS's ``Turbine`` fields, from the turbine's
    definition (``power_thrust_table`` as written in it, ``floating_tilt_table`` as arrays)."""

    _prefix = "farm.turbine_map[k]."

    def __init__(self, model, definition: dict):
        super().__init__(model)
        object.__setattr__(self, "_definition", definition)

    def __getattr__(self, name: str):
        d = self._definition
        if name in ("turbine_type", "rotor_diameter", "hub_height", "TSR", "power_thrust_table",
                    "turbine_library_path", "power_thrust_data_file"):
            return _copy.deepcopy(d.get(name))
        if name == "operation_model":
            return d.get("operation_model", "cosine-loss")
        if name == "correct_cp_ct_for_tilt":
            return bool(d.get("correct_cp_ct_for_tilt", False))
        if name == "multi_dimensional_cp_ct":
            return bool(d.get("multi_dimensional_cp_ct", False))
        if name == "floating_tilt_table":
            table = d.get("floating_tilt_table")
            return None if table is None else {k: np.asarray(v, dtype=float) for k, v in table.items()}
        if name == "rotor_radius":
            return d["rotor_diameter"] / 2.0
        if name == "rotor_area":
            return np.pi * (d["rotor_diameter"] / 2.0) ** 2
        return super().__getattr__(name)

    def as_dict(self) -> dict:
        return _copy.deepcopy(self._definition)


class FarmView(_View):
    """``core.farm``."""

    _prefix = "farm."

    @property
    def n_turbines(self) -> int:
        return self._model.n_turbines

    @property
    def layout_x(self) -> np.ndarray:
        return _frozen(self._model.layout_x)

    @property
    def layout_y(self) -> np.ndarray:
        return _frozen(self._model.layout_y)

    @property
    def coordinates(self) -> np.ndarray:
        m = self._model
        return _frozen(np.column_stack([m.layout_x, m.layout_y, m._core.hub_heights]))

    @property
    def turbine_type(self) -> list:
        return _copy.deepcopy(self._model._config["farm"]["turbine_type"])

    @property
    def turbine_library_path(self) -> Path:
        farm = self._model._config["farm"]
        return Path(self._model._dir) / farm.get("turbine_library_path", ".")

    @property
    def internal_turbine_library(self) -> Path:
        """A folder holding floris-core's built-in turbines as FLORIS turbine files (the names
        ``set(turbine_type=[name])`` takes), written to the temporary folder when first asked."""
        return builtin_library_folder()

    @property
    def turbine_definitions(self) -> list[dict]:
        return [_copy.deepcopy(d) for d in self._model._turbine_definitions()]

    @property
    def turbine_map(self) -> list[TurbineView]:
        return [TurbineView(self._model, d) for d in self._model._turbine_definitions()]

    # Per turbine until run(), then n_findex × n_turbines (FLORIS's expand_farm_properties).
    def _per_turbine(self, values) -> np.ndarray:
        values = np.asarray(values, dtype=float)
        if self._model._results is None:
            return _frozen(values)
        return _frozen(np.tile(values, (self._model.n_findex, 1)))

    def _sorted(self, values) -> np.ndarray:
        order = self._model._grid().sorted_coord_indices
        return _frozen(np.take_along_axis(np.tile(np.asarray(values), (len(order), 1)), order, axis=1))

    @property
    def rotor_diameters(self) -> np.ndarray:
        return self._per_turbine(self._model._core.rotor_diameters)

    @property
    def hub_heights(self) -> np.ndarray:
        return self._per_turbine(self._model._core.hub_heights)

    @property
    def TSRs(self) -> np.ndarray:
        return self._per_turbine([d.get("TSR", 8.0) for d in self._model._turbine_definitions()])

    @property
    def ref_tilts(self) -> np.ndarray:
        return self._per_turbine(self._model._ref_tilts())

    @property
    def rotor_diameters_sorted(self) -> np.ndarray:
        return self._sorted(self._model._core.rotor_diameters)

    @property
    def hub_heights_sorted(self) -> np.ndarray:
        return self._sorted(self._model._core.hub_heights)

    @property
    def turbine_type_map(self):
        if self._model._results is None:
            return []  # FLORIS fills it when it runs
        names = [d.get("turbine_type") for d in self._model._turbine_definitions()]
        return _frozen(np.tile(np.array(names), (self._model.n_findex, 1)))

    @property
    def correct_cp_ct_for_tilt(self) -> np.ndarray:
        flags = np.array([bool(d.get("correct_cp_ct_for_tilt", False)) for d in self._model._turbine_definitions()])
        if self._model._results is None:
            return _frozen(flags)
        # FLORIS's expanded form is an integer array.
        return _frozen(np.tile(flags, (self._model.n_findex, 1)).astype(np.int64))

    @property
    def tilt_angles(self) -> np.ndarray:
        return _frozen(np.tile(self._model._ref_tilts(), (self._model.n_findex, 1)))

    @property
    def yaw_angles(self) -> np.ndarray:
        return _frozen(self._model._yaw)

    @property
    def power_setpoints(self) -> np.ndarray:
        return _frozen(self._model._power_setpoints)

    @property
    def awc_modes(self) -> np.ndarray:
        return _frozen(self._model._awc_modes)

    @property
    def awc_amplitudes(self) -> np.ndarray:
        return _frozen(self._model._awc_amplitudes)

    @property
    def awc_frequencies(self) -> np.ndarray:
        return _frozen(self._model._awc_frequencies)

    @property
    def yaw_angles_sorted(self) -> np.ndarray:
        return self._sorted_rows(self._model._yaw)

    @property
    def power_setpoints_sorted(self) -> np.ndarray:
        return self._sorted_rows(self._model._power_setpoints)

    def _sorted_rows(self, values: np.ndarray) -> np.ndarray:
        # FLORIS sorts the set-points when it runs; until then they hold its defaults.
        if self._model._results is None:
            default = 1e12 if values is self._model._power_setpoints else 0.0
            return _frozen(np.full(values.shape, default))
        return _frozen(np.take_along_axis(values, self._model._grid().sorted_coord_indices, axis=1))

    def calculate_tilt_for_eff_velocities(self, rotor_effective_velocities) -> np.ndarray:
        """Each turbine's tilt (deg) at these rotor speeds (n_findex × n_turbines): its floating
        tilt table, else its reference tilt (floris-core's tilt correction)."""
        v = np.ascontiguousarray(np.asarray(rotor_effective_velocities, dtype=np.float64))
        if v.ndim != 2:
            v = v.reshape(-1, self.n_turbines)
        return _wakesteer.tilt_deg(self._model._core, v)


def builtin_library_folder() -> Path:
    """floris-core's built-in turbine library as files (``<turbine_type>.yaml`` and their
    data files) in a folder of the temporary directory; files are rewritten if they differ."""
    folder = Path(tempfile.gettempdir()) / f"wakesteer-turbine-library-{os.getuid() if hasattr(os, 'getuid') else 0}"
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in _wakesteer.builtin_library_files():
        path = folder / name
        if not path.is_file() or path.read_text() != text:
            path.write_text(text)
    return folder


class FlowFieldView(_View):
    """``core.flow_field``."""

    _prefix = "flow_field."

    @property
    def n_findex(self) -> int:
        return self._model.n_findex

    @property
    def wind_directions(self) -> np.ndarray:
        return _frozen(self._model._wd)

    @property
    def wind_speeds(self) -> np.ndarray:
        return _frozen(self._model._ws)

    @property
    def turbulence_intensities(self) -> np.ndarray:
        return _frozen(self._model._ti)

    @property
    def air_density(self) -> float:
        return self._model._core.air_density

    @property
    def reference_wind_height(self) -> float:
        return self._model.reference_wind_height

    @property
    def wind_shear(self) -> float:
        return self._model._core.wind_shear

    @property
    def wind_veer(self) -> float:
        return self._model._core.wind_veer

    @property
    def heterogeneous_inflow_config(self) -> dict | None:
        # Live: FLORIS's optimisers write `speed_multipliers` here before set().
        return self._model._config["flow_field"].get("heterogeneous_inflow_config")

    @property
    def multidim_conditions(self) -> dict | None:
        return _copy.deepcopy(self._model._config["flow_field"].get("multidim_conditions"))

    @property
    def turbulence_intensity_field(self) -> np.ndarray:
        if self._model._results is None:
            return _frozen(np.zeros(0))
        return _frozen(self._model.get_turbine_TIs())

    @property
    def u(self) -> np.ndarray:
        if self._model._results is None:
            return _frozen(np.zeros(0))
        return _frozen(self._model._rotor_point_speeds())


class GridView(_View):
    """``core.grid``: FLORIS's ``TurbineGrid`` (or ``TurbineCubatureGrid``) arrays, from the
    turbines' rotated hubs (floris-core's wind frame) and rotor-point offsets; the order is
    ``numpy.argsort`` of the rotated x, as FLORIS takes it."""

    _prefix = "grid."

    def __init__(self, model, arrays: dict):
        super().__init__(model)
        object.__setattr__(self, "_arrays", arrays)

    def __getattr__(self, name: str):
        arrays = self._arrays
        if name in arrays:
            value = arrays[name]
            return value if value is None or isinstance(value, (int, float, str)) else _frozen(value)
        return super().__getattr__(name)


def grid_arrays(model) -> dict:
    """The grid of ``model``'s conditions, as FLORIS's ``TurbineGrid.set_grid`` (n × n points
    per rotor) or ``TurbineCubatureGrid.set_grid`` (n² × 1) builds it."""
    core = model._core
    wd = np.ascontiguousarray(model._wd, dtype=np.float64)
    n_findex, nt, n = len(wd), core.n_turbines, core.turbine_grid_points
    x, y = _wakesteer.wind_frame(core, wd)
    dy, dz, weights = _wakesteer.rotor_offsets(core)
    cubature = weights is not None
    shape = (nt, n * n, 1) if cubature else (nt, n, n)
    dy, dz = dy.reshape(shape), dz.reshape(shape)
    template = np.ones((n_findex,) + shape)
    gx = x[:, :, None, None] * template
    gy = y[:, :, None, None] + template * dy[None]
    gz = core.hub_heights[None, :, None, None] + template * dz[None]
    sorted_indices = gx.argsort(axis=1)
    return {
        "n_findex": n_findex,
        "n_turbines": nt,
        "grid_resolution": n,
        "wind_directions": wd,
        "turbine_diameters": core.rotor_diameters,
        "sorted_indices": sorted_indices,
        # The order wakesteer solves in: numpy's argsort of FLORIS's x', computed as FLORIS does.
        "sorted_coord_indices": model._solve_order(),
        "unsorted_indices": sorted_indices.argsort(axis=1),
        "x_sorted": np.take_along_axis(gx, sorted_indices, axis=1),
        "y_sorted": np.take_along_axis(gy, sorted_indices, axis=1),
        "z_sorted": np.take_along_axis(gz, sorted_indices, axis=1),
        "x_center_of_rotation": (np.min(model.layout_x) + np.max(model.layout_x)) / 2,
        "y_center_of_rotation": (np.min(model.layout_y) + np.max(model.layout_y)) / 2,
        "average_method": "simple-cubature" if cubature else "cubic-mean",
        # FLORIS's raw weights (sum 1), floris-core's are normalised to sum n².
        "cubature_weights": (weights / (n * n)).reshape(1, n * n) if cubature else None,
    }


class WakeView(_View):
    """``core.wake``: the model strings, the GCH switches and the parameter blocks as read."""

    _prefix = "wake."

    def __getattr__(self, name: str):
        wake = self._model._config["wake"]
        if name in ("model_strings", "wake_deflection_parameters", "wake_velocity_parameters",
                    "wake_turbulence_parameters"):
            return _copy.deepcopy(wake.get(name, {}))
        if name.startswith("enable_"):
            return bool(wake.get(name, False))
        return super().__getattr__(name)


class CoreView(_View):
    """``fmodel.core``: ``farm``, ``flow_field``, ``grid``, ``wake``, ``solver``, ``state``,
    ``as_dict()``, all read from the wakesteer model."""

    _prefix = ""

    @property
    def farm(self) -> FarmView:
        return FarmView(self._model)

    @property
    def flow_field(self) -> FlowFieldView:
        return FlowFieldView(self._model)

    @property
    def grid(self) -> GridView:
        return GridView(self._model, self._model._grid_arrays())

    @property
    def wake(self) -> WakeView:
        return WakeView(self._model)

    @property
    def solver(self) -> dict:
        return _copy.deepcopy(self._model._config["solver"])

    @property
    def state(self) -> State:
        return State.USED if self._model._results is not None else State.UNINITIALIZED

    @property
    def name(self) -> str:
        return self._model._config.get("name", "")

    @property
    def description(self) -> str:
        return self._model._config.get("description", "")

    @property
    def floris_version(self) -> str:
        return self._model._config.get("floris_version", "v4")

    @property
    def logging(self) -> dict:
        return _copy.deepcopy(self._model._config.get("logging", {}))

    def as_dict(self) -> dict:
        """The model as a FLORIS input dict (its current conditions, layout and models) with
        the key ``wakesteer``: ``floris.FlorisModel`` given it builds a wakesteer model."""
        return self._model._as_dict()


def not_run(what: str) -> NotRunError:
    return NotRunError(f"Can't compute {what} without first running `FlorisModel.run()`.")
