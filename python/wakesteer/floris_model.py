"""``FlorisModel``: FLORIS 4.7's ``FlorisModel`` API on wakesteer's Rust wake model.

The input is read by floris-core's FLORIS v4 YAML reader; every computation is floris-core's,
in parallel over the conditions (FLORIS's *findex* axis) with the GIL released. This module only
keeps FLORIS's state rules (what ``set()`` keeps, when results are valid) and its array shapes.
What is supported, and how it differs from FLORIS, is listed in ``docs/python.md``; any other
FLORIS method or argument raises :class:`wakesteer.UnsupportedError` (a ``NotImplementedError``)
naming it.
"""

from __future__ import annotations

import copy as _copy
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from . import _wakesteer
from ._errors import InputError, NotRunError, UnsupportedError
from ._floris import MARKER, FlorisBase, install_rebuild_hook, register_counterpart
from .core_view import CoreView, grid_arrays
from .floris_config import ConfigHelpers, defaults

__all__ = ["FlorisModel", "CutPlane", "defaults", "floris_solve_order"]

def _unsupported(name: str, why: str = "") -> UnsupportedError:
    text = f"FLORIS's `{name}` is not supported by wakesteer"
    return UnsupportedError(f"{text}: {why}" if why else f"{text} (see docs/python.md)")


def _plain(value: Any) -> Any:
    """The configuration as JSON-serialisable Python values (numpy arrays become lists)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    return value


def _floats1(name: str, value: Any) -> np.ndarray:
    a = np.ascontiguousarray(np.asarray(value, dtype=np.float64).reshape(-1))
    return a


# FLORIS 4.7's `POWER_SETPOINT_DEFAULT` (no derating) and `POWER_SETPOINT_DISABLED` (off), W.
POWER_SETPOINT_DEFAULT = 1e12
POWER_SETPOINT_DISABLED = 0.001
_AWC_MODES = ("baseline", "helix")
# The operation models that take a power set-point (floris-core's, as FLORIS's).
_DERATING_MODELS = ("simple-derating", "mixed")


def _turbine_columns(name: str, a: np.ndarray, nt: int) -> None:
    if a.ndim != 2 or a.shape[1] != nt:
        raise InputError(f"{name} has shape {a.shape}, must be (n_findex, n_turbines) with n_turbines={nt}")


def _setpoint_floats(name: str, value: Any, nt: int, default: float | None = None) -> np.ndarray:
    """An n_findex × n_turbines float set-point array; ``None`` entries become ``default``
    (FLORIS's rule for ``power_setpoints``). Every entry finite and >= 0."""
    raw = np.asarray(value, dtype=object if default is not None else None)
    if default is not None:
        raw = np.where(np.equal(raw, None), default, raw)
    try:
        a = np.array(raw, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InputError(f"{name} must be numbers: {e}") from None
    _turbine_columns(name, a, nt)
    bad = ~(np.isfinite(a) & (a >= 0.0))
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise InputError(f"{name}[{i}, {j}] = {a[i, j]}: must be finite and >= 0")
    return np.ascontiguousarray(a)


def _awc_modes(value: Any, nt: int) -> np.ndarray:
    """An n_findex × n_turbines array of FLORIS's AWC modes (None is ``baseline``)."""
    a = np.asarray(value, dtype=object)
    _turbine_columns("awc_modes", a, nt)
    a = np.where(np.equal(a, None), "baseline", a)
    for (i, j), mode in np.ndenumerate(a):
        if mode not in _AWC_MODES:
            raise InputError(f"awc_modes[{i}, {j}] = {mode!r}: FLORIS's modes are 'baseline' and 'helix'")
    return a.astype(str)


def _awc_defaults(n: int, nt: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.full((n, nt), "baseline"), np.zeros((n, nt)), np.zeros((n, nt))


def floris_solve_order(layout_x, layout_y, hub_heights, wind_directions) -> np.ndarray:
    """FLORIS 4.7's order of the turbines for each wind direction: ``sorted_coord_indices`` of
    its grid (n_findex × n_turbines input indices, upstream first), computed here as FLORIS
    computes it — the same numpy calls on the same arrays (``rotate_coordinates_rel_west`` of
    the farm's coordinates, then ``x.argsort(axis=1)``).

    Turbines abreast (equal x′) are tied, and numpy's argsort is not stable for equal keys: its
    SIMD sort depends on the CPU. Under GCH, cc and yawed turbopark the order among them
    changes the result, so the order of *this* process's numpy is what makes wakesteer give
    the numbers FLORIS gives on this machine (docs/case-format.md, "Turbines abreast")."""
    coordinates = np.array([np.array([x, y, z]) for x, y, z in zip(layout_x, layout_y, hub_heights)])
    wind_directions = np.asarray(wind_directions, dtype=np.float64)
    # FLORIS's `wind_delta`, `cosd`, `sind` and `rotate_coordinates_rel_west` (x only), op by op.
    deviation = (wind_directions - 270) % 360
    deviation = np.reshape(deviation, (len(wind_directions), 1))
    x_coordinates, y_coordinates, _ = coordinates.T
    x_center = (np.min(x_coordinates) + np.max(x_coordinates)) / 2
    y_center = (np.min(y_coordinates) + np.max(y_coordinates)) / 2
    x_offset = x_coordinates - x_center
    y_offset = y_coordinates - y_center
    x = (x_offset * np.cos(np.radians(deviation)) - y_offset * np.sin(np.radians(deviation))
         + x_center)
    return np.ascontiguousarray(x.argsort(axis=1), dtype=np.int64)


def _wind_data_kind(wind_data: Any) -> str:
    """FLORIS's wind-data class, by name (floris need not be importable to hold one)."""
    names = [c.__name__ for c in type(wind_data).__mro__]
    if type(wind_data).__name__ == "WindTIRose":
        return "WindTIRose"
    if "WindRoseWRG" in names:
        return "WindRoseWRG"
    if "WindRose" in names:
        return "WindRose"
    if "TimeSeries" in names:
        return "TimeSeries"
    return type(wind_data).__name__


class CutPlane:
    """A plane of the flow, with the fields of FLORIS's ``CutPlane``.

    ``df`` is a pandas DataFrame with columns ``x1, x2, x3, u, v, w`` (for a horizontal plane
    ground-frame x, y and the height; for ``calculate_y_plane`` and ``calculate_cross_plane``
    FLORIS's wind-frame coordinates; sorted by ``x2`` then ``x1`` as FLORIS sorts them);
    ``resolution`` is the two in-plane resolutions and ``normal_vector`` is ``"z"``, ``"y"`` or
    ``"x"``. ``v`` and ``w`` are 0 unless the GCH transverse velocities are on. Without
    pandas, the same columns are available as numpy arrays in ``columns``.
    """

    def __init__(self, columns: dict[str, np.ndarray], x1_resolution: int, x2_resolution: int, normal_vector: str):
        self.columns = columns
        self.resolution = (int(x1_resolution), int(x2_resolution))
        self.normal_vector = normal_vector
        self._df = None

    @property
    def df(self):
        """The plane as a pandas DataFrame (``x1, x2, x3, u, v, w``)."""
        if self._df is None:
            try:
                import pandas as pd
            except ImportError as e:  # pragma: no cover - pandas is in the test venv
                raise ImportError("CutPlane.df needs pandas; the arrays are in CutPlane.columns") from e
            self._df = pd.DataFrame(self.columns)
        return self._df

    def __repr__(self) -> str:
        return f"CutPlane(normal_vector={self.normal_vector!r}, resolution={self.resolution})"


# Conditions the Rust core is built with while the input has none yet (FLORIS's defaults
# have empty lists until set() gives some); never solved.
_PLACEHOLDER_CONDITIONS = {"wind_directions": [270.0], "wind_speeds": [8.0], "turbulence_intensities": [0.06]}


class FlorisModel(ConfigHelpers, FlorisBase):
    """FLORIS 4.7's ``FlorisModel`` for the models floris-core implements.

    ``configuration`` is the path of a FLORIS v4 input YAML file, the same content as a dict,
    ``"defaults"`` (FLORIS's default input), or a wakesteer model's ``core.as_dict()``.
    Turbine types are floris-core's built-in names, ``<turbine_library_path>/<name>.yaml``
    files (relative to the input file, or to the working directory for a dict), or inline
    definitions. Options floris-core does not implement raise :class:`UnsupportedError`
    naming the option.

    With FLORIS installed this is a subclass of ``floris.FlorisModel`` (every method that
    computes or reads state is overridden), so FLORIS's tools accept it; ``core`` is a
    read-only view with FLORIS's names (``wakesteer.core_view``). Swapping
    ``from floris import FlorisModel`` for ``from wakesteer import FlorisModel`` runs a script
    unchanged within the supported subset (``docs/python.md``), with the same numbers (to
    1e-6) and array shapes.
    """

    def __init__(self, configuration: dict | str | os.PathLike):
        if isinstance(configuration, str) and configuration == "defaults":
            configuration = defaults()
        if isinstance(configuration, (str, os.PathLike)):
            path = Path(configuration)
            if not path.is_file():
                raise FileNotFoundError(f"FLORIS input file `{path}` does not exist")
            config = json.loads(_wakesteer.yaml_to_json(path.read_text(), str(path.resolve().parent)))
            if not isinstance(config, dict):
                raise InputError(f"FLORIS input file `{path}` is not a mapping")
            self._dir = str(path.resolve().parent)
        elif isinstance(configuration, dict):
            config = _plain(_copy.deepcopy(configuration))
            # A wakesteer model's as_dict() names the folder its turbine files are read from.
            marker = config.pop(MARKER, None)
            self._dir = marker["dir"] if isinstance(marker, dict) and "dir" in marker else os.getcwd()
        else:
            raise TypeError("The Floris `configuration` must be of type 'dict', 'str', or 'Path'.")
        self.configuration = configuration
        self._commit(config, self._build_core(config))
        flow = config.get("flow_field", {})
        if all(len(flow.get(k) or []) == 0 for k in _PLACEHOLDER_CONDITIONS):
            wd = ws = ti = np.zeros(0)
        else:
            wd, ws, ti = self._core.initial_conditions()
        self._wd, self._ws, self._ti = wd, ws, ti
        nt = self._core.n_turbines
        self._yaw = np.zeros((len(ws), nt))
        self._power_setpoints = np.full((len(ws), nt), POWER_SETPOINT_DEFAULT)
        self._awc_modes, self._awc_amplitudes, self._awc_frequencies = _awc_defaults(len(ws), nt)
        self._wind_data = None
        self._results: tuple[np.ndarray, ...] | None = None

    def _build_core(self, config: dict) -> "_wakesteer.Core":
        """floris-core's model of ``config`` (with placeholder conditions while it has none)."""
        flow = config.get("flow_field", {})
        if all(len(flow.get(k) or []) == 0 for k in _PLACEHOLDER_CONDITIONS):
            config = dict(config, flow_field=dict(flow, **_PLACEHOLDER_CONDITIONS))
        return _wakesteer.Core(json.dumps(config), self._dir)

    def _commit(self, config: dict, core: "_wakesteer.Core") -> None:
        """Makes ``config`` and its ``core`` the model's; remembers the heterogeneous map they
        were built with (``core.flow_field`` hands FLORIS's tools the live dict, which they may
        edit before ``set()``)."""
        self._config, self._core = config, core
        het = config["flow_field"].get("heterogeneous_inflow_config")
        self._built_het = _copy.deepcopy(_plain(het))
        self._grid_cache = None

    # ---- FLORIS's view of the model ----

    @property
    def core(self) -> CoreView:
        """A read-only view with FLORIS's ``core`` names: ``farm``, ``flow_field``, ``grid``,
        ``wake``, ``solver``, ``state``, ``as_dict()`` (``wakesteer.core_view``)."""
        return CoreView(self)

    def _as_dict(self) -> dict:
        """The model as a FLORIS input dict: the input document with the current conditions
        and the resolved reference height, plus the ``wakesteer`` key (the class and the folder
        turbine files are read from)."""
        config = _copy.deepcopy(self._config)
        flow = config["flow_field"]
        flow["wind_directions"], flow["wind_speeds"], flow["turbulence_intensities"] = (
            self._wd.tolist(), self._ws.tolist(), self._ti.tolist())
        flow["reference_wind_height"] = float(self.reference_wind_height)
        config[MARKER] = {"class": type(self).__name__, "dir": self._dir}
        return config

    def _grid_arrays(self) -> dict:
        if self._grid_cache is None:
            self._grid_cache = grid_arrays(self)
        return self._grid_cache

    def _grid(self):
        return self.core.grid

    def _turbine_definitions(self) -> list[dict]:
        """One definition dict per turbine (FLORIS's ``farm.turbine_definitions``)."""
        types = self._config["farm"]["turbine_type"]
        if len(types) == 1:
            types = types * self.n_turbines
        cache = getattr(self, "_definitions_cache", None)
        if cache is None or cache[0] is not self._config:
            cache = (self._config, [self._turbine_definition(t) for t in types])
            self._definitions_cache = cache
        return cache[1]

    def _ref_tilts(self) -> np.ndarray:
        return np.array([float(d.get("power_thrust_table", {}).get("ref_tilt", 0.0))
                         for d in self._turbine_definitions()])

    def _rotor_point_speeds(self) -> np.ndarray:
        raise _unsupported(
            "core.flow_field.u",
            "the speeds at each rotor point are not exposed by floris-core's solver (its "
            "FarmResult holds rotor averages: turbine_average_velocities)",
        )

    def _edited_heterogeneous(self) -> dict | None:
        """The heterogeneous map if FLORIS's tools edited ``core.flow_field.heterogeneous_inflow_config``
        (the live dict) since the model was built, else None."""
        het = self._config["flow_field"].get("heterogeneous_inflow_config")
        return het if _plain(het) != self._built_het else None

    def _sync_heterogeneous(self) -> None:
        """Takes up an edit of the live heterogeneous map before a solve (via ``set()``)."""
        if self._edited_heterogeneous() is not None:
            self.set()

    # ---- pickling (for Dask): the input document and the state, not the Rust object ----

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        for key in ("_core", "_grid_cache", "_definitions_cache"):
            state.pop(key, None)
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._core = self._build_core(self._config)
        self._grid_cache = None

    def copy(self) -> "FlorisModel":
        """A new model of the same farm, models and conditions with FLORIS's default
        set-points and no wind data, as FLORIS's ``copy()`` (which rebuilds from
        ``core.as_dict()``); ``copy.deepcopy`` keeps everything."""
        return type(self)(self._as_dict(), **self.secondary_init_kwargs)

    def __deepcopy__(self, memo):
        other = type(self).__new__(type(self))
        state = _copy.deepcopy(self.__getstate__(), memo)
        other.__dict__.update(state)
        other._core = self._core  # immutable: shared
        other._grid_cache = self._grid_cache
        return other

    # ---- setting ----

    def set(
        self,
        wind_speeds=None,
        wind_directions=None,
        wind_shear=None,
        wind_veer=None,
        reference_wind_height=None,
        turbulence_intensities=None,
        air_density=None,
        layout_x=None,
        layout_y=None,
        turbine_type=None,
        turbine_library_path=None,
        solver_settings=None,
        heterogeneous_inflow_config=None,
        wind_data=None,
        yaw_angles=None,
        power_setpoints=None,
        awc_modes=None,
        awc_amplitudes=None,
        awc_frequencies=None,
        disable_turbines=None,
        multidim_conditions=None,
    ) -> None:
        """Sets conditions, layout, model settings and operation set-points, as FLORIS's ``set()``.

        Settings not passed keep their values. As in FLORIS, non-zero yaw angles and non-default
        power set-points are kept across calls (they must then still match n_findex when
        ``run()`` is called), while ``awc_modes``, ``awc_amplitudes`` and ``awc_frequencies``
        return to ``baseline``/0 unless passed again. ``heterogeneous_inflow_config`` and
        ``multidim_conditions`` are kept until replaced. ``wind_data`` is a FLORIS
        ``TimeSeries``, ``WindRose`` or ``WindTIRose``; it may not be combined with
        ``wind_directions``/``wind_speeds``/``turbulence_intensities``/``heterogeneous_inflow_config``.
        Set-point arrays are n_findex × n_turbines; ``disable_turbines`` (booleans) sets the
        power set-point of a disabled turbine to FLORIS's 0.001 W and its yaw to 0, which needs
        an operation model that takes power set-points (``simple-derating`` or ``mixed``).
        """
        if heterogeneous_inflow_config is None:
            # An edit FLORIS's tools made to core.flow_field.heterogeneous_inflow_config.
            heterogeneous_inflow_config = self._edited_heterogeneous()
            het_edited = heterogeneous_inflow_config is not None
        else:
            het_edited = False
        wind_given = any(v is not None for v in (wind_directions, wind_speeds, turbulence_intensities))
        if (wind_given or (heterogeneous_inflow_config is not None and not het_edited)) and wind_data is not None:
            raise ValueError(
                "If wind_data is passed to reinitialize, then do not pass wind_directions, "
                "wind_speeds, turbulence_intensities or heterogeneous_inflow_config as this is redundant"
            )
        wd, ws, ti = self._wd, self._ws, self._ti
        new_wind_data = self._wind_data
        if (layout_x is not None or layout_y is not None) and self._wind_data is not None:
            # FLORIS tells the stored wind data (a WindRoseWRG's roses follow the turbines).
            self._wind_data.set_layout(self.layout_x if layout_x is None else layout_x,
                                       self.layout_y if layout_y is None else layout_y)
        if wind_data is not None:
            wind_data.set_layout(self.layout_x if layout_x is None else layout_x,
                                 self.layout_y if layout_y is None else layout_y)
            wd, ws, ti, heterogeneous, multidim = self._unpack_wind_data(wind_data)
            if heterogeneous is not None:
                heterogeneous_inflow_config = heterogeneous
            if multidim is not None:
                multidim_conditions = multidim  # FLORIS: the wind data's conditions win
            new_wind_data = wind_data
        elif wind_given or (heterogeneous_inflow_config is not None and not het_edited):
            new_wind_data = None
        if wind_directions is not None:
            wd = _floats1("wind_directions", wind_directions)
        if wind_speeds is not None:
            ws = _floats1("wind_speeds", wind_speeds)
        if turbulence_intensities is not None:
            ti = _floats1("turbulence_intensities", turbulence_intensities)

        # Everything but the conditions goes through floris-core's reader again, as FLORIS
        # rebuilds its Core from the edited dict.
        config = _copy.deepcopy(self._config)
        farm, flow = config["farm"], config["flow_field"]
        rebuild = False
        for section, key, value in [
            (farm, "layout_x", layout_x),
            (farm, "layout_y", layout_y),
            (farm, "turbine_type", turbine_type),
            (farm, "turbine_library_path", turbine_library_path),
            (flow, "wind_shear", wind_shear),
            (flow, "wind_veer", wind_veer),
            (flow, "reference_wind_height", reference_wind_height),
            (flow, "air_density", air_density),
            (flow, "multidim_conditions", multidim_conditions),
        ]:
            if value is not None:
                section[key] = _plain(value)
                rebuild = True
        if heterogeneous_inflow_config is not None:
            het = _plain(dict(heterogeneous_inflow_config))
            if het.get("z") is not None and flow.get("wind_shear", 0.12) != 0.0:
                raise ValueError(
                    "Heterogeneous inflow configuration contains a z term, and "
                    "flow_field_dict['wind_shear'] is not 0.0. Combining both options "
                    "is not currently allowed in FLORIS.  If using a z term in the "
                    " heterogeneous inflow configuration, set flow_field_dict['wind_shear'] "
                    "to 0.0."
                )
            flow["heterogeneous_inflow_config"] = het
            rebuild = True
        if solver_settings is not None:
            config["solver"] = _plain(dict(solver_settings))
            rebuild = True
        if rebuild:
            # The reader checks the map's rows against these conditions.
            flow["wind_directions"], flow["wind_speeds"], flow["turbulence_intensities"] = (
                wd.tolist(), ws.tolist(), ti.tolist())
        core = self._build_core(config) if rebuild else self._core
        if len(ws):
            core.check_conditions(wd, ws, ti)

        # FLORIS keeps non-default yaw angles and power set-points across set(); the AWC
        # settings go back to their defaults unless given (its set_operation resets them).
        n, nt = len(ws), core.n_turbines
        yaw = self._yaw if np.any(self._yaw != 0.0) else np.zeros((n, nt))
        power = (self._power_setpoints if np.any(self._power_setpoints != POWER_SETPOINT_DEFAULT)
                 else np.full((n, nt), POWER_SETPOINT_DEFAULT))
        modes, amplitudes, frequencies = _awc_defaults(n, nt)
        if yaw_angles is not None:
            yaw = np.ascontiguousarray(np.asarray(yaw_angles, dtype=np.float64))
            _turbine_columns("yaw_angles", yaw, nt)
        if power_setpoints is not None:
            power = _setpoint_floats("power_setpoints", power_setpoints, nt, POWER_SETPOINT_DEFAULT)
        if awc_modes is not None:
            modes = _awc_modes(awc_modes, nt)
        if awc_amplitudes is not None:
            amplitudes = _setpoint_floats("awc_amplitudes", awc_amplitudes, nt)
        if awc_frequencies is not None:
            # Kept as FLORIS keeps them; its steady models (and floris-core) do not use them.
            frequencies = _setpoint_floats("awc_frequencies", awc_frequencies, nt)
        if disable_turbines is not None:
            off = np.asarray(disable_turbines)
            if off.dtype != np.bool_:
                raise InputError(f"disable_turbines must be booleans (True = disabled), got dtype {off.dtype}")
            if off.ndim != 2 or off.shape[0] != n:
                raise InputError(
                    f"disable_turbines has a size of {off.shape[0] if off.ndim else 0} in the 0th dimension, "
                    f"must be equal to n_findex={n}"
                )
            if off.shape[1] != nt:
                raise InputError(
                    f"disable_turbines has a size of {off.shape[1]} in the 1th dimension, "
                    f"must be equal to n_turbines={nt}"
                )
            for name, a in (("yaw_angles", yaw), ("power_setpoints", power)):
                if a.shape != off.shape:
                    raise InputError(f"{name} has shape {a.shape}, disable_turbines {off.shape}: they must match")
            yaw, power = yaw.copy(), power.copy()
            yaw[off] = 0.0
            power[off] = POWER_SETPOINT_DISABLED

        if rebuild:
            self._commit(config, core)
        self._grid_cache = None
        self._wd, self._ws, self._ti = wd, ws, ti
        self._wind_data = new_wind_data
        self._yaw = yaw
        self._power_setpoints = power
        self._awc_modes, self._awc_amplitudes, self._awc_frequencies = modes, amplitudes, frequencies
        self._results = None

    def set_operation(self, yaw_angles=None, power_setpoints=None, awc_modes=None,
                      awc_amplitudes=None, awc_frequencies=None, disable_turbines=None) -> None:
        """Sets operation set-points only (FLORIS's ``set_operation``), with ``set()``'s rules."""
        self.set(yaw_angles=yaw_angles, power_setpoints=power_setpoints, awc_modes=awc_modes,
                 awc_amplitudes=awc_amplitudes, awc_frequencies=awc_frequencies,
                 disable_turbines=disable_turbines)

    def _take_operation(self, source) -> None:
        """Takes over the set-points and wind data of ``source`` (a FLORIS or wakesteer model),
        as FLORIS's ParFlorisModel and UncertainFlorisModel do with the model they are given."""
        farm = source.core.farm
        self.set(yaw_angles=farm.yaw_angles, power_setpoints=farm.power_setpoints, awc_modes=farm.awc_modes,
                 awc_amplitudes=farm.awc_amplitudes, awc_frequencies=farm.awc_frequencies,
                 wind_data=source.wind_data)

    def reset_operation(self) -> None:
        """Every set-point back to FLORIS's defaults: yaw 0, no derating, AWC ``baseline``."""
        n, nt = len(self._ws), self._core.n_turbines
        self._yaw = np.zeros((n, nt))
        self._power_setpoints = np.full((n, nt), POWER_SETPOINT_DEFAULT)
        self._awc_modes, self._awc_amplitudes, self._awc_frequencies = _awc_defaults(n, nt)
        self._results = None

    def _active_setpoints(self) -> str | None:
        """The name of a set-point besides yaw that is not at its default, or None."""
        if np.any(self._power_setpoints != POWER_SETPOINT_DEFAULT):
            return "power_setpoints (or disable_turbines)"
        if np.any(self._awc_modes == "helix"):
            return "awc_modes"
        return None

    def _check_derating(self) -> None:
        """A derated turbine must have an operation model that takes power set-points: FLORIS
        ignores the set-point otherwise (a disabled turbine keeps producing); we say so."""
        models = self._core.operation_models
        if self._power_setpoints.shape[1] != len(models):
            return  # a stale shape: run() names it
        derated = self._power_setpoints < POWER_SETPOINT_DEFAULT
        for j, model in enumerate(models):
            if model in _DERATING_MODELS or not derated[:, j].any():
                continue
            i = int(np.argmax(derated[:, j]))
            value = self._power_setpoints[i, j]
            what = "disable_turbines" if value == POWER_SETPOINT_DISABLED else f"power_setpoints[{i}, {j}] = {value} W"
            raise InputError(
                f"{what} derates turbine {j} (findex {i}), whose operation_model `{model}` ignores "
                "power set-points; use set_operation_model('simple-derating') or ('mixed')"
            )

    def set_operation_model(self, operation_model) -> None:
        """Sets the turbines' operation model (FLORIS's strings: ``simple``, ``cosine-loss``,
        ``simple-derating``, ``mixed``, ``awc``, ``peak-shaving``): one for all, or one per
        turbine, by editing the turbine definitions as FLORIS does."""
        farm = self._config["farm"]
        types = farm["turbine_type"]
        if isinstance(operation_model, str):
            if len(types) == 1:
                definition = self._turbine_definition(types[0])
                definition["operation_model"] = operation_model
                self.set(turbine_type=[definition], reference_wind_height=self.reference_wind_height)
                return
            operation_model = [operation_model] * self.n_turbines
        operation_model = list(operation_model)
        if len(operation_model) != self.n_turbines:
            raise ValueError("The length of the operation_model list must be equal to the number of turbines.")
        if len(types) == 1:
            types = types * self.n_turbines
        definitions = []
        for t, model in zip(types, operation_model):
            definition = self._turbine_definition(t)
            definition["turbine_type"] = f"{definition.get('turbine_type', 'turbine')}_{model}"
            definition["operation_model"] = model
            definitions.append(definition)
        self.set(turbine_type=definitions, reference_wind_height=self.reference_wind_height)

    def _turbine_definition(self, entry) -> dict:
        """A ``turbine_type`` entry as a definition dict: inline, built in, or
        ``<turbine_library_path>/<name>.yaml``, as floris-core resolves it."""
        if isinstance(entry, dict):
            return _copy.deepcopy(entry)
        name = str(entry)
        text = _wakesteer.builtin_turbine_yaml(name)
        if text is not None:
            return json.loads(_wakesteer.yaml_to_json(text, self._dir))
        lib = Path(self._dir) / self._config["farm"].get("turbine_library_path", ".")
        path = lib / f"{name}.yaml"
        if not path.is_file():
            raise InputError(f"turbine_type `{name}` is neither built in nor a file {path}")
        return json.loads(_wakesteer.yaml_to_json(path.read_text(), str(path.parent)))

    def assign_hub_height_to_ref_height(self) -> float:
        """Sets the reference wind height to the (single) hub height, as FLORIS does."""
        heights = np.unique(np.round(self._core.hub_heights, 6))
        if len(heights) > 1:
            raise ValueError(
                "To assign hub heights to reference height, can not have more than one specified height. "
                f"Current length is {len(heights)}."
            )
        self.set(reference_wind_height=float(heights[0]))
        return float(heights[0])

    def _unpack_wind_data(self, wind_data) -> tuple:
        kind = _wind_data_kind(wind_data)
        if kind not in ("TimeSeries", "WindRose", "WindTIRose", "WindRoseWRG"):
            raise _unsupported(f"set(wind_data={kind})",
                               "TimeSeries, WindRose, WindTIRose and WindRoseWRG are supported")
        wd, ws, ti, heterogeneous = wind_data.unpack_for_reinitialize()
        unpack_multidim = getattr(wind_data, "unpack_multidim_conditions", None)
        multidim = unpack_multidim() if unpack_multidim is not None else None
        return (_floats1("wind_directions", wd), _floats1("wind_speeds", ws),
                _floats1("turbulence_intensities", ti), heterogeneous, multidim)

    # ---- running ----

    def run(self) -> None:
        """Solves every condition (in parallel, the GIL released) at its set-points, turbines
        abreast in FLORIS's order (:func:`floris_solve_order`)."""
        self._sync_heterogeneous()
        self._results = self._core.run(
            self._wd, self._ws, self._ti, np.ascontiguousarray(self._yaw), *self._setpoint_arrays(),
            solve_order=self._solve_order(),
        )

    def _solve_order(self, wind_directions=None) -> np.ndarray:
        """FLORIS's turbine order for ``wind_directions`` (default: the model's conditions)."""
        wd = self._wd if wind_directions is None else wind_directions
        return floris_solve_order(self.layout_x, self.layout_y, self._core.hub_heights, wd)

    def _setpoint_arrays(self) -> tuple:
        """(power set-points, helix flags, AWC amplitudes) for the Rust core, each None at
        FLORIS's defaults (the yaw-only fast path)."""
        self._check_derating()
        power = helix = amplitudes = None
        if np.any(self._power_setpoints != POWER_SETPOINT_DEFAULT):
            power = np.ascontiguousarray(self._power_setpoints, dtype=np.float64)
        if np.any(self._awc_modes == "helix"):
            # A baseline turbine ignores its amplitude, so without helix none is passed.
            helix = np.ascontiguousarray(self._awc_modes == "helix")
            amplitudes = np.ascontiguousarray(self._awc_amplitudes, dtype=np.float64)
        return power, helix, amplitudes

    def _result(self, i: int, what: str) -> np.ndarray:
        if self._results is None:
            raise NotRunError(f"Can't compute {what} without first running `FlorisModel.run()`.")
        return self._results[i]

    def _rose_shape(self, flat: np.ndarray) -> np.ndarray:
        """FLORIS's wind-rose shapes: n_wd × n_ws (× n_ti) [× n_turbines], NaN where freq = 0."""
        kind = _wind_data_kind(self._wind_data) if self._wind_data is not None else None
        if kind not in ("WindRose", "WindTIRose", "WindRoseWRG"):
            return flat
        wdata = self._wind_data
        tail = flat.shape[1:]
        full = np.full((len(wdata.wd_flat),) + tail, np.nan)
        full[wdata.non_zero_freq_mask] = flat
        axes = [len(wdata.wind_directions), len(wdata.wind_speeds)]
        if kind == "WindTIRose":
            axes.append(len(wdata.turbulence_intensities))
        return full.reshape(tuple(axes) + tail)

    def get_turbine_powers(self) -> np.ndarray:
        """Turbine powers (W): n_findex × n_turbines, or the wind rose's shape."""
        return self._rose_shape(self._result(0, "turbine powers"))

    def _weighted_turbine_powers(self, turbine_weights) -> np.ndarray:
        powers = self._result(0, "turbine powers")
        if turbine_weights is None:
            return powers
        w = np.asarray(turbine_weights, dtype=np.float64)
        if w.ndim == 1:
            w = np.tile(w, (powers.shape[0], 1))
        return powers * w

    def get_farm_power(self, turbine_weights=None, use_turbulence_correction=False) -> np.ndarray:
        """Farm power (W) per condition: n_findex, or the wind rose's shape."""
        if use_turbulence_correction:
            raise NotImplementedError("Turbulence correction is not yet implemented in the power calculation.")
        return self._rose_shape(np.sum(self._weighted_turbine_powers(turbine_weights), axis=1))

    def _freq(self, freq) -> np.ndarray:
        if freq is not None:
            return np.asarray(freq, dtype=np.float64)
        if self._wind_data is None:
            return np.array([1.0 / len(self._ws)])
        return np.asarray(self._wind_data.unpack_freq(), dtype=np.float64)

    def get_expected_turbine_powers(self, freq=None) -> np.ndarray:
        """Frequency-weighted mean power of each turbine (W)."""
        powers = self._result(0, "turbine powers")
        f = self._freq(freq)
        if f.ndim == 2:
            return np.nansum(f * powers, axis=0)
        return np.nansum(f.reshape(-1, 1) * powers, axis=0)

    def get_expected_farm_power(self, freq=None, turbine_weights=None) -> float:
        """Frequency-weighted mean farm power (W)."""
        f = self._freq(freq)
        weighted = self._weighted_turbine_powers(turbine_weights)
        if f.ndim == 1:
            return np.nansum(f * np.sum(weighted, axis=1))
        return np.nansum(f * weighted)

    def get_farm_AEP(self, freq=None, turbine_weights=None, hours_per_year=8760) -> float:
        """Annual energy production (Wh): the expected farm power × ``hours_per_year``;
        frequencies from ``freq``, else from the wind data, else uniform."""
        return self.get_expected_farm_power(freq=freq, turbine_weights=turbine_weights) * hours_per_year

    # FLORIS's private helpers, which its UncertainFlorisModel and ParFlorisModel call.

    def _get_turbine_powers(self) -> np.ndarray:
        """Turbine powers (W), n_findex × n_turbines whatever the wind data."""
        return self._result(0, "turbine powers")

    def _get_weighted_turbine_powers(self, turbine_weights=None, use_turbulence_correction=False):
        if use_turbulence_correction:
            raise NotImplementedError("Turbulence correction is not yet implemented in the power calculation.")
        return self._weighted_turbine_powers(turbine_weights)

    def _get_farm_power(self, turbine_weights=None, use_turbulence_correction=False) -> np.ndarray:
        return np.sum(self._get_weighted_turbine_powers(turbine_weights, use_turbulence_correction), axis=1)

    def get_expected_farm_value(self, freq=None, values=None, turbine_weights=None) -> float:
        """Frequency- and value-weighted mean farm power (FLORIS's ``get_expected_farm_value``):
        values from ``values``, else the wind data's ``unpack_value()``, else 1."""
        f = self._freq(freq)
        if f.ndim == 1:
            farm_power = f * np.sum(self._weighted_turbine_powers(turbine_weights), axis=1)
        else:
            farm_power = np.nansum(f * self._weighted_turbine_powers(turbine_weights), axis=1)
        if values is None:
            values = np.array([1.0]) if self._wind_data is None else self._wind_data.unpack_value()
        return np.nansum(np.multiply(values, farm_power))

    def get_farm_AVP(self, freq=None, values=None, turbine_weights=None, hours_per_year=8760) -> float:
        """Annual value production: the expected farm value × ``hours_per_year``."""
        return self.get_expected_farm_value(freq=freq, values=values, turbine_weights=turbine_weights) * hours_per_year

    @property
    def turbine_average_velocities(self) -> np.ndarray:
        """Cubic-mean rotor velocity (m/s): n_findex × n_turbines."""
        return self._result(1, "turbine average velocities")

    def get_turbine_TIs(self) -> np.ndarray:
        """Turbulence intensity at each turbine: n_findex × n_turbines."""
        return self._result(2, "turbine TIs")

    def get_turbine_thrust_coefficients(self) -> np.ndarray:
        """Thrust coefficient Ct·cos(yaw) of each turbine: n_findex × n_turbines."""
        return self._result(3, "thrust coefficients")

    def get_turbine_ais(self) -> np.ndarray:
        """Axial induction of each turbine: n_findex × n_turbines."""
        return self._result(4, "axial inductions")

    # ---- flow sampling ----

    def sample_flow_at_points(self, x, y, z) -> np.ndarray:
        """Streamwise speed (m/s) at ground-frame points: n_findex × n_points."""
        if not len(x) == len(y) == len(z):
            raise ValueError("x, y, and z must be the same size")
        return self._core.sample_points(
            self._wd, self._ws, self._ti, np.ascontiguousarray(self._yaw),
            _floats1("x", x), _floats1("y", y), _floats1("z", z), *self._setpoint_arrays(),
            solve_order=self._solve_order(),
        )

    def sample_ti_at_points(self, x, y, z) -> np.ndarray:
        """Turbulence intensity of the flow field at ground-frame points: n_findex × n_points
        (FLORIS's flow solvers' TI field: the ambient TI raised by the wakes' added TI where a
        wake's deficit exceeds 0.05 m/s, within 2 D across and 15 D downstream)."""
        if not len(x) == len(y) == len(z):
            raise ValueError("x, y, and z must be the same size")
        return self._core.sample_points(
            self._wd, self._ws, self._ti, np.ascontiguousarray(self._yaw),
            _floats1("x", x), _floats1("y", y), _floats1("z", z), *self._setpoint_arrays(),
            turbulence_intensity=True, solve_order=self._solve_order(),
        )

    def sample_velocity_deficit_profiles(self, direction="cross-stream", downstream_dists=None,
                                         profile_range=None, resolution=100, wind_direction=None,
                                         homogeneous_wind_speed=None, ref_rotor_diameter=None,
                                         x_start=0.0, y_start=0.0, reference_height=None):
        """Velocity deficit profiles as FLORIS's: for each downstream distance (m, along the
        wind from ``(x_start, y_start, reference_height)``) a line of ``resolution`` points
        across the wind (``"cross-stream"``) or vertically (``"vertical"``) over
        ``profile_range`` (m), sampled in one wind direction and speed with ``wind_shear`` 0 (so
        the inflow is homogeneous); the deficit is ``(U − u)/U``. A list of DataFrames with
        ``x, y, z`` (ground frame), ``x1/D, x2/D, x3/D`` and ``velocity_deficit``. The
        conditions and shear are set back afterwards, as FLORIS does."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - pandas is in the test venv
            raise ImportError("sample_velocity_deficit_profiles returns pandas DataFrames") from e

        if direction not in ["cross-stream", "vertical"]:
            raise ValueError("`direction` must be either `cross-stream` or `vertical`.")
        if ref_rotor_diameter is None:
            unique = np.unique(self._core.rotor_diameters)
            if len(unique) != 1:
                raise ValueError(
                    "Please provide a `ref_rotor_diameter`: the layout has the rotor diameters "
                    f"{unique}, not one."
                )
            ref_rotor_diameter = unique[0]
        if downstream_dists is None:
            downstream_dists = ref_rotor_diameter * np.array([3, 5, 7, 9])
        if profile_range is None:
            profile_range = ref_rotor_diameter * np.array([-2, 2])
        wind_directions, wind_speeds = np.array(self._wd, copy=True), np.array(self._ws, copy=True)
        wind_shear = self._config["flow_field"].get("wind_shear", 0.12)
        if wind_direction is None:
            if len(wind_directions) != 1:
                raise ValueError(
                    "Could not determine a wind direction for the velocity profiles: give one "
                    "`wind_direction` or a model with a single wind direction."
                )
            wind_direction = wind_directions[0]
        if homogeneous_wind_speed is None:
            if len(wind_speeds) != 1:
                raise ValueError(
                    "Could not determine a wind speed for the velocity profiles: give one "
                    "`homogeneous_wind_speed`."
                )
            homogeneous_wind_speed = wind_speeds[0]
        if reference_height is None:
            reference_height = self.reference_wind_height

        # FLORIS's lines: x1 along the wind, x2 across, x3 up, turned back into the ground
        # frame about (0, 0) (`reverse_rotate_coordinates_rel_west`), then moved to the start.
        n_lines = len(downstream_dists)
        x1 = np.atleast_2d(downstream_dists).T * np.ones((n_lines, resolution))
        line = [0.0] if resolution == 1 else np.linspace(profile_range[0], profile_range[1], resolution)
        along = line * np.ones((n_lines, resolution))
        x2, x3 = (along, np.zeros_like(along)) if direction == "cross-stream" else (np.zeros_like(along), along)
        angle = np.radians(-1.0 * ((wind_direction - 270.0) % 360.0))
        x = x1 * np.cos(angle) - x2 * np.sin(angle) + x_start
        y = x1 * np.sin(angle) + x2 * np.cos(angle) + y_start
        z = x3 + reference_height
        if z.min() < 0.0:
            # FLORIS samples below ground (with a warning); floris-core's flow has no ground there.
            raise _unsupported(
                "sample_velocity_deficit_profiles below ground",
                f"the vertical profiles reach z = {z.min():g} m (reference_height {reference_height:g} m, "
                f"profile_range {profile_range[0]:g}..{profile_range[1]:g} m); give a profile_range that stays above ground",
            )
        self.set(wind_directions=[wind_direction], wind_speeds=[homogeneous_wind_speed], wind_shear=0.0)
        try:
            u = self.sample_flow_at_points(x.flatten(), y.flatten(), z.flatten())
        finally:
            self.set(wind_directions=wind_directions, wind_speeds=wind_speeds, wind_shear=wind_shear)
        u = np.reshape(u[0, :], (n_lines, resolution))
        deficit = (homogeneous_wind_speed - u) / homogeneous_wind_speed
        profiles = [
            pd.DataFrame({"x": x[i], "y": y[i], "z": z[i], "x1/D": x1[i] / ref_rotor_diameter,
                          "x2/D": x2[i] / ref_rotor_diameter, "x3/D": x3[i] / ref_rotor_diameter,
                          "velocity_deficit": deficit[i]})
            for i in range(n_lines)
        ]
        return profiles

    def calculate_horizontal_plane(self, height, x_resolution=200, y_resolution=200,
                                   x_bounds=None, y_bounds=None, findex_for_viz=None) -> CutPlane:
        """The flow in a horizontal plane at ``height`` for one condition (``findex_for_viz``,
        default 0), on FLORIS's grid: regular in the wind frame, bounds by FLORIS's rules of
        thumb unless given (in the wind frame), ``df`` coordinates in the ground frame."""
        return self._plane("z", height, x_resolution, y_resolution, x_bounds, y_bounds, findex_for_viz)

    def calculate_cross_plane(self, downstream_dist, y_resolution=200, z_resolution=200,
                              y_bounds=None, z_bounds=None, findex_for_viz=None) -> CutPlane:
        """The flow in the cross plane at ``downstream_dist`` (x in the wind frame, FLORIS's
        rotated coordinates) for one condition: ``df`` has ``x1`` = y′, ``x2`` = z, ``x3`` = x′,
        as FLORIS's (wind-frame coordinates)."""
        return self._plane("x", downstream_dist, y_resolution, z_resolution, y_bounds, z_bounds,
                           findex_for_viz)

    def calculate_y_plane(self, crossstream_dist, x_resolution=200, z_resolution=200,
                          x_bounds=None, z_bounds=None, findex_for_viz=None) -> CutPlane:
        """The flow in the vertical plane along the wind at ``crossstream_dist`` (y′ in the wind
        frame) for one condition: ``df`` has ``x1`` = x′, ``x2`` = z, ``x3`` = y′, as FLORIS's."""
        return self._plane("y", crossstream_dist, x_resolution, z_resolution, x_bounds, z_bounds,
                           findex_for_viz)

    def _plane(self, normal, coordinate, res1, res2, bounds1, bounds2, findex_for_viz) -> CutPlane:
        k = 0 if findex_for_viz is None else int(findex_for_viz)
        if not 0 <= k < len(self._ws):
            raise InputError(f"findex_for_viz = {k} is outside 0..{len(self._ws) - 1}")
        if self._yaw.shape[0] != len(self._ws):
            raise InputError(f"yaw_angles has {self._yaw.shape[0]} rows, expected n_findex = {len(self._ws)}")
        power, helix, amplitudes = self._setpoint_arrays()
        if power is not None and power.shape[0] != len(self._ws):
            raise InputError(f"power_setpoints has {power.shape[0]} rows, expected n_findex = {len(self._ws)}")
        bounds = [None if b is None else (float(b[0]), float(b[1])) for b in (bounds1, bounds2)]
        xg, yg, x1, x2, u, v, w = self._core.flow_plane(
            float(self._wd[k]), float(self._ws[k]), float(self._ti[k]),
            np.ascontiguousarray(self._yaw[k]), normal, float(coordinate), int(res1), int(res2),
            bounds[0], bounds[1], k, len(self._ws),
            None if power is None else np.ascontiguousarray(power[k]),
            None if helix is None else np.ascontiguousarray(helix[k]),
            None if amplitudes is None else np.ascontiguousarray(amplitudes[k]),
            # FLORIS solves a plane on a copy holding findex k alone (`set_for_viz`).
            solve_order=self._solve_order(self._wd[k:k + 1])[0].tolist(),
        )
        c = np.full(len(u), float(coordinate))
        if normal == "z":
            # Ground-frame x, y (FLORIS's inertial frame), sorted by x2 then x1.
            first, second, third = xg, yg, c
        else:
            # FLORIS reports these planes in the wind frame.
            first, second, third = x1, x2, c
        order = np.lexsort((first, second))
        columns = {
            "x1": first[order],
            "x2": second[order],
            "x3": third[order],
            "u": u[order],
            "v": v[order],
            "w": w[order],
        }
        return CutPlane(columns, res1, res2, normal)

    def run_no_wake(self) -> None:
        """Solves every condition with no wakes (FLORIS's ``run_no_wake``): each turbine in the
        free stream at its rotor, with its set-points; the results replace ``run()``'s."""
        config = _copy.deepcopy(self._config)
        wake = config.setdefault("wake", {})
        # No deficit and no added TI; the deflection is then never used (FLORIS's `none`
        # deflection refuses yaw, so the default Gauss one stands in).
        wake["model_strings"] = {
            "combination_model": "sosfs",
            "deflection_model": "gauss",
            "turbulence_model": "none",
            "velocity_model": "none",
        }
        for key in ("enable_secondary_steering", "enable_yaw_added_recovery",
                    "enable_transverse_velocities", "enable_active_wake_mixing"):
            wake[key] = False
        no_wake = _wakesteer.Core(json.dumps(config), self._dir)
        self._results = no_wake.run(
            self._wd, self._ws, self._ti, np.ascontiguousarray(self._yaw), *self._setpoint_arrays(),
            solve_order=self._solve_order(),
        )

    # FLORIS methods wakesteer does not have, named.

    def get_turbine_grid_TIs(self):
        raise _unsupported("get_turbine_grid_TIs", "enable_turbine_turbulence_grid is not implemented")

    def get_turbine_sector_average_wind_speed(self):
        raise _unsupported("get_turbine_sector_average_wind_speed",
                           "enable_turbine_turbulence_grid is not implemented")

    def get_turbine_sector_average_TI(self):
        raise _unsupported("get_turbine_sector_average_TI", "enable_turbine_turbulence_grid is not implemented")

    def get_plane_of_points(self, normal_vector="z", planar_coordinate=None):
        raise _unsupported("get_plane_of_points", "use calculate_horizontal_plane, calculate_y_plane "
                           "or calculate_cross_plane")

    def _reinitialize(self, **kwargs):
        raise _unsupported("_reinitialize", "use set()")

    def calculate_wake(self, **_):
        raise NotImplementedError(
            "The calculate_wake method has been removed. Please use the run method. "
            "See https://natlabrockies.github.io/floris/v3_to_v4.html for more information."
        )

    def reinitialize(self, **_):
        raise NotImplementedError(
            "The reinitialize method has been removed. Please use the set method. "
            "See https://natlabrockies.github.io/floris/v3_to_v4.html for more information."
        )

    # ---- properties ----

    def get_turbine_layout(self, z=False):
        """(x, y) or (x, y, z) of the turbines (m)."""
        if z:
            return self.layout_x, self.layout_y, self._core.hub_heights
        return self.layout_x, self.layout_y

    def get_operation_model(self) -> str | list[str]:
        """The turbines' operation model (FLORIS's string), or one per turbine if they differ."""
        models = list(self._core.operation_models)
        return models[0] if len(set(models)) == 1 else models

    @property
    def layout_x(self) -> np.ndarray:
        """Turbine x (m)."""
        return self._core.layout_x

    @property
    def layout_y(self) -> np.ndarray:
        """Turbine y (m)."""
        return self._core.layout_y

    @property
    def wind_directions(self) -> np.ndarray:
        """Wind direction of each condition (deg)."""
        return self._wd

    @property
    def wind_speeds(self) -> np.ndarray:
        """Wind speed of each condition (m/s)."""
        return self._ws

    @property
    def turbulence_intensities(self) -> np.ndarray:
        """Ambient TI of each condition."""
        return self._ti

    @property
    def n_findex(self) -> int:
        """Number of conditions."""
        return len(self._ws)

    @property
    def n_turbines(self) -> int:
        """Number of turbines."""
        return self._core.n_turbines

    @property
    def reference_wind_height(self) -> float:
        """Reference wind height (m); the hub height when the input says −1."""
        return self._core.reference_wind_height

    @property
    def wind_data(self):
        """The wind-data object last set, or None."""
        return self._wind_data

    @property
    def yaw_angles(self) -> np.ndarray:
        """The yaw angles (deg, FLORIS sign): n_findex × n_turbines (wakesteer's accessor for
        FLORIS's ``core.farm.yaw_angles``)."""
        return self._yaw

    @property
    def power_setpoints(self) -> np.ndarray:
        """Power set-points (W; FLORIS's 1e12 = none, 0.001 = disabled): n_findex × n_turbines
        (FLORIS's ``core.farm.power_setpoints``)."""
        return self._power_setpoints

    @property
    def awc_modes(self) -> np.ndarray:
        """AWC modes (``baseline``/``helix``): n_findex × n_turbines."""
        return self._awc_modes

    @property
    def awc_amplitudes(self) -> np.ndarray:
        """AWC amplitudes (deg): n_findex × n_turbines."""
        return self._awc_amplitudes

    @property
    def awc_frequencies(self) -> np.ndarray:
        """AWC frequencies (Hz), kept as FLORIS keeps them (no steady model uses them)."""
        return self._awc_frequencies

    @property
    def wake_model(self) -> str:
        """The wake model in use, e.g. ``gauss/gauss/crespo_hernandez/sosfs``."""
        return self._core.model_name


install_rebuild_hook(FlorisModel)
if FlorisBase is not object:
    register_counterpart(FlorisBase, FlorisModel)

# floris.ParFlorisModel given a wakesteer model builds wakesteer's (registered there).
from . import par_floris_model as _par  # noqa: E402,F401
