"""``UncertainFlorisModel`` and ``ApproxFlorisModel``: FLORIS 4.7's models of wind-direction
uncertainty, with FLORIS's definition and constructor arguments, on wakesteer's solves.

FLORIS's definition: each condition's inputs (direction, speed, TI, yaw angles, power
set-points, AWC amplitudes) are rounded to the resolutions; the direction is expanded to the
sample points (default 0, ±σ, ±2σ with σ = ``wd_std``), the yaw angles following the sampled
direction when ``fix_yaw_to_nominal_direction``; only the unique expanded rows are solved (one
wakesteer ``run()`` over them, in parallel); each turbine's value is the sum over the sample
points of its value there times the normalised Gaussian weight exp(−s²/2σ²)/Σ. The arithmetic
is FLORIS's, step for step, so the expected powers are FLORIS's for the same solves.
``ApproxFlorisModel`` is the one-sample case (``wd_sample_points = [0]``): rounding only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ._floris import floris
from .floris_model import FlorisModel

__all__ = ["UncertainFlorisModel", "ApproxFlorisModel", "map_turbine_values_uncertain"]


def _wrap_180(x):
    return ((x + 180.0) % 360.0) - 180.0


def map_turbine_values_uncertain(unique_turbine_values, map_to_expanded_inputs, weights, n_unexpanded,
                                 n_sample_points, n_turbines) -> np.ndarray:
    """The weighted sum over the sample points of each turbine's value (FLORIS's function of
    the same name): ``unique_turbine_values[map]`` in blocks of n_unexpanded rows per sample."""
    expanded = unique_turbine_values[map_to_expanded_inputs]
    blocks = np.reshape(expanded, (n_unexpanded, n_sample_points, n_turbines), order="F")
    return np.sum(blocks * weights[:, np.newaxis], axis=1)


def _nominal(name: str) -> property:
    """A property read from the nominal model (``fmodel_unexpanded``)."""
    return property(lambda self: getattr(self.fmodel_unexpanded, name), doc=f"The nominal model's ``{name}``.")


# The constructor arguments after `configuration`, as FLORIS's `secondary_init_kwargs` lists them.
_RESOLUTIONS = ("wd_resolution", "ws_resolution", "ti_resolution", "yaw_resolution", "power_setpoint_resolution",
                "awc_amplitude_resolution")


class UncertainFlorisModel:
    """FLORIS's ``UncertainFlorisModel`` (same arguments, attributes ``fmodel_unexpanded`` and
    ``fmodel_expanded``, same results) over a wakesteer :class:`FlorisModel`.

    ``configuration`` is an input file, dict, or a FlorisModel / ParFlorisModel (wakesteer's,
    or FLORIS's through its ``core.as_dict()``), whose set-points and wind data are taken
    over, as FLORIS does.
    """

    def __init__(self, configuration: dict | str | Path | Any, wd_resolution=1.0, ws_resolution=1.0,
                 ti_resolution=0.01, yaw_resolution=1.0, power_setpoint_resolution=100,
                 awc_amplitude_resolution=0.1, wd_std=3.0, wd_sample_points=None,
                 fix_yaw_to_nominal_direction=False, verbose=False):
        if wd_std <= 0:
            raise ValueError("wd_std must be strictly greater than 0.")
        self.wd_resolution = wd_resolution
        self.ws_resolution = ws_resolution
        self.ti_resolution = ti_resolution
        self.yaw_resolution = yaw_resolution
        self.power_setpoint_resolution = power_setpoint_resolution
        self.awc_amplitude_resolution = awc_amplitude_resolution
        self.wd_std = wd_std
        self.fix_yaw_to_nominal_direction = fix_yaw_to_nominal_direction
        self.verbose = verbose
        if wd_sample_points is None:
            wd_sample_points = [-2 * wd_std, -1 * wd_std, 0, wd_std, 2 * wd_std]
        self.wd_sample_points = wd_sample_points
        self.n_sample_points = len(self.wd_sample_points)
        self.weights = self._get_weights(self.wd_std, self.wd_sample_points)

        if isinstance(configuration, FlorisModel):
            self.fmodel_unexpanded = configuration.copy()
            source = configuration
        elif floris is not None and isinstance(configuration, floris.FlorisModel):
            self.fmodel_unexpanded = FlorisModel(configuration.core.as_dict())
            source = configuration
        elif isinstance(configuration, (dict, str, Path)):
            self.fmodel_unexpanded = FlorisModel(configuration)
            source = None
        else:
            raise ValueError("configuration must be a FlorisModel, ParFlorisModel, dict, str, or Path")
        if source is not None:
            self.fmodel_unexpanded._take_operation(source)
        self.set()

    # ---- setting ----

    def set(self, **kwargs) -> None:
        """``FlorisModel.set(**kwargs)`` on the nominal model, then the expanded conditions."""
        self.fmodel_unexpanded.set(**kwargs)
        self._set_uncertain()

    def _set_uncertain(self) -> None:
        u = self.fmodel_unexpanded
        nt = u.n_turbines
        self.wind_directions_unexpanded = u.wind_directions
        self.wind_speeds_unexpanded = u.wind_speeds
        self.turbulence_intensities_unexpanded = u.turbulence_intensities
        self.yaw_angles_unexpanded = u.yaw_angles
        self.power_setpoints_unexpanded = u.power_setpoints
        self.awc_amplitudes_unexpanded = u.awc_amplitudes
        self.n_unexpanded = len(self.wind_directions_unexpanded)
        self.unexpanded_inputs = np.hstack((
            self.wind_directions_unexpanded[:, np.newaxis],
            self.wind_speeds_unexpanded[:, np.newaxis],
            self.turbulence_intensities_unexpanded[:, np.newaxis],
            self.yaw_angles_unexpanded,
            self.power_setpoints_unexpanded,
            self.awc_amplitudes_unexpanded,
        ))
        self.rounded_inputs = self._get_rounded_inputs(
            self.unexpanded_inputs, self.wd_resolution, self.ws_resolution, self.ti_resolution,
            self.yaw_resolution, self.power_setpoint_resolution, self.awc_amplitude_resolution,
        )
        self._expanded_wind_directions = self._expand_wind_directions(
            self.rounded_inputs, self.wd_sample_points, self.fix_yaw_to_nominal_direction, nt,
        )
        self.n_expanded = self._expanded_wind_directions.shape[0]
        self.unique_inputs, self.map_to_expanded_inputs = self._get_unique_inputs(self._expanded_wind_directions)
        self.n_unique = self.unique_inputs.shape[0]
        if self.verbose:
            print(f"Original num rows: {self.n_unexpanded}")
            print(f"Expanded num rows: {self.n_expanded}")
            print(f"Unique num rows: {self.n_unique}")
        self.fmodel_expanded = u.copy()
        self.fmodel_expanded.set(
            wind_directions=self.unique_inputs[:, 0],
            wind_speeds=self.unique_inputs[:, 1],
            turbulence_intensities=self.unique_inputs[:, 2],
            yaw_angles=self.unique_inputs[:, 3:3 + nt],
            power_setpoints=self.unique_inputs[:, 3 + nt:3 + 2 * nt],
            awc_amplitudes=self.unique_inputs[:, 3 + 2 * nt:3 + 3 * nt],
        )

    def _get_rounded_inputs(self, input_array, wd_resolution=1.0, ws_resolution=1.0, ti_resolution=0.025,
                            yaw_resolution=1.0, power_setpoint_resolution=100, awc_amplitude_resolution=0.1):
        """Each column rounded to its resolution (FLORIS's rule, resolutions as FLORIS applies them)."""
        nt = self.fmodel_unexpanded.n_turbines
        out = np.copy(input_array)
        for columns, resolution in [
            (slice(0, 1), wd_resolution),
            (slice(1, 2), ws_resolution),
            (slice(2, 3), ti_resolution),
            (slice(3, 3 + nt), yaw_resolution),
            (slice(3 + nt, 3 + 2 * nt), power_setpoint_resolution),
            (slice(3 + 2 * nt, 3 + 3 * nt), awc_amplitude_resolution),
        ]:
            out[:, columns] = np.round(out[:, columns] / resolution) * resolution
        return out

    def _expand_wind_directions(self, input_array, wd_sample_points, fix_yaw_to_nominal_direction=False,
                                n_turbines=None):
        """The rows repeated once per sample point, the direction moved by it (mod 360), and
        with ``fix_yaw_to_nominal_direction`` the yaw angles too (wrapped to (−180, 180])."""
        if len(wd_sample_points) % 2 != 1:
            raise ValueError("wd_sample_points must have an odd length.")
        if wd_sample_points[len(wd_sample_points) // 2] != 0:
            raise ValueError("The middle element of wd_sample_points must be 0.")
        if fix_yaw_to_nominal_direction and n_turbines is None:
            raise ValueError("The number of turbines in the wind farm must be supplied")
        rows = input_array.shape[0]
        out = np.zeros((rows * len(wd_sample_points), input_array.shape[1]))
        for i, sample in enumerate(wd_sample_points):
            block = slice(i * rows, (i + 1) * rows)
            out[block, :] = input_array.copy()
            out[block, 0] = (out[block, 0] + sample) % 360
            if fix_yaw_to_nominal_direction:
                out[block, 3:3 + n_turbines] = _wrap_180(out[block, 3:3 + n_turbines] + sample)
        return out

    def _get_unique_inputs(self, input_array):
        """The unique rows and the map back to the expanded rows (every row when the
        multi-dimensional conditions are not all scalars, as FLORIS)."""
        multidim = self.fmodel_unexpanded._config["flow_field"].get("multidim_conditions")
        if multidim is not None and not all(np.isscalar(v) for v in multidim.values()):
            return input_array, np.arange(len(input_array))
        unique_inputs, _, inverse = np.unique(input_array, axis=0, return_index=True, return_inverse=True)
        return unique_inputs, inverse

    @staticmethod
    def _get_weights(wd_std, wd_sample_points) -> np.ndarray:
        gaussian = np.exp(-(np.array(wd_sample_points) ** 2) / (2 * wd_std**2))
        return gaussian / np.sum(gaussian)

    def reset_operation(self) -> None:
        """The nominal model's set-points back to their defaults."""
        self.fmodel_unexpanded.set(
            wind_directions=self.wind_directions_unexpanded,
            wind_speeds=self.wind_speeds_unexpanded,
            turbulence_intensities=self.turbulence_intensities_unexpanded,
        )
        self.fmodel_unexpanded.reset_operation()
        self._set_uncertain()

    # ---- running and results ----

    def run(self) -> None:
        """Solves the unique expanded conditions."""
        self.fmodel_expanded.run()

    def run_no_wake(self) -> None:
        self.fmodel_expanded.run_no_wake()

    def _map(self, unique_values: np.ndarray) -> np.ndarray:
        return map_turbine_values_uncertain(
            unique_turbine_values=unique_values,
            map_to_expanded_inputs=self.map_to_expanded_inputs,
            weights=self.weights,
            n_unexpanded=self.n_unexpanded,
            n_sample_points=self.n_sample_points,
            n_turbines=self.fmodel_unexpanded.n_turbines,
        )

    def _get_turbine_powers(self) -> np.ndarray:
        return self._map(self.fmodel_expanded._get_turbine_powers())

    def _rose_shape(self, flat: np.ndarray) -> np.ndarray:
        # The nominal model's wind data gives the shape, as FLORIS.
        return self.fmodel_unexpanded._rose_shape(flat)

    def get_turbine_powers(self) -> np.ndarray:
        """Expected turbine powers (W) under the direction uncertainty: n_findex × n_turbines,
        or the wind rose's shape."""
        return self._rose_shape(self._get_turbine_powers())

    def _freq(self, freq):
        u = self.fmodel_unexpanded
        if freq is not None:
            return np.asarray(freq, dtype=np.float64)
        if u.wind_data is None:
            return np.array([1.0 / u.n_findex])
        return np.asarray(u.wind_data.unpack_freq(), dtype=np.float64)

    def get_expected_turbine_powers(self, freq=None) -> np.ndarray:
        powers = self._get_turbine_powers()
        f = self._freq(freq)
        if f.ndim == 2:
            return np.nansum(f * powers, axis=0)
        return np.nansum(f.reshape(-1, 1) * powers, axis=0)

    def _get_weighted_turbine_powers(self, turbine_weights=None, use_turbulence_correction=False):
        if use_turbulence_correction:
            raise NotImplementedError("Turbulence correction is not yet implemented in the power calculation.")
        powers = self._get_turbine_powers()
        if turbine_weights is None:
            return powers
        w = np.asarray(turbine_weights, dtype=np.float64)
        if w.ndim == 1:
            w = np.tile(w, (self.fmodel_unexpanded.n_findex, 1))
        return powers * w

    def _get_farm_power(self, turbine_weights=None, use_turbulence_correction=False) -> np.ndarray:
        return np.sum(self._get_weighted_turbine_powers(turbine_weights, use_turbulence_correction), axis=1)

    def get_farm_power(self, turbine_weights=None, use_turbulence_correction=False) -> np.ndarray:
        """Expected farm power (W) per condition, or the wind rose's shape."""
        return self._rose_shape(self._get_farm_power(turbine_weights, use_turbulence_correction))

    def get_expected_farm_power(self, freq=None, turbine_weights=None) -> float:
        f = self._freq(freq)
        if f.ndim == 1:
            return np.nansum(f * self._get_farm_power(turbine_weights=turbine_weights))
        return np.nansum(f * self._get_weighted_turbine_powers(turbine_weights=turbine_weights))

    def get_farm_AEP(self, freq=None, turbine_weights=None, hours_per_year=8760) -> float:
        return self.get_expected_farm_power(freq=freq, turbine_weights=turbine_weights) * hours_per_year

    def get_expected_farm_value(self, freq=None, values=None, turbine_weights=None) -> float:
        f = self._freq(freq)
        if f.ndim == 1:
            farm_power = f * self._get_farm_power(turbine_weights=turbine_weights)
        else:
            farm_power = np.nansum(f * self._get_weighted_turbine_powers(turbine_weights=turbine_weights), axis=1)
        if values is None:
            wind_data = self.fmodel_unexpanded.wind_data
            values = np.array([1.0]) if wind_data is None else wind_data.unpack_value()
        return np.nansum(np.multiply(values, farm_power))

    def get_farm_AVP(self, freq=None, values=None, turbine_weights=None, hours_per_year=8760) -> float:
        return self.get_expected_farm_value(freq=freq, values=values, turbine_weights=turbine_weights) * hours_per_year

    @property
    def turbine_average_velocities(self) -> np.ndarray:
        return self._map(self.fmodel_expanded.turbine_average_velocities)

    # ---- the nominal model's properties ----

    def get_operation_model(self):
        return self.fmodel_unexpanded.get_operation_model()

    def set_operation_model(self, operation_model) -> None:
        self.fmodel_unexpanded.set_operation_model(operation_model)
        self._set_uncertain()

    def copy(self) -> "UncertainFlorisModel":
        return type(self)(self.fmodel_unexpanded.copy(), **self.secondary_init_kwargs)

    def get_param(self, param, param_idx=None):
        return self.fmodel_unexpanded.get_param(param, param_idx)

    def set_param(self, param, value, param_idx=None) -> None:
        self.fmodel_unexpanded.set_param(param, value, param_idx)
        self.set()

    @property
    def secondary_init_kwargs(self) -> dict:
        names = _RESOLUTIONS + ("wd_std", "wd_sample_points", "fix_yaw_to_nominal_direction", "verbose")
        return {name: getattr(self, name) for name in names}

    # The nominal model's properties, as FLORIS's.
    layout_x = _nominal("layout_x")
    layout_y = _nominal("layout_y")
    wind_directions = _nominal("wind_directions")
    wind_speeds = _nominal("wind_speeds")
    turbulence_intensities = _nominal("turbulence_intensities")
    n_findex = _nominal("n_findex")
    n_turbines = _nominal("n_turbines")
    reference_wind_height = _nominal("reference_wind_height")
    wind_data = _nominal("wind_data")

    @property
    def core(self):
        """The nominal model's ``core`` view, as FLORIS's."""
        return self.fmodel_unexpanded.core


class ApproxFlorisModel(UncertainFlorisModel):
    """FLORIS's ``ApproxFlorisModel``: the conditions rounded to the resolutions and only the
    unique ones solved (one sample point, no direction uncertainty)."""

    def __init__(self, configuration, wd_resolution=1.0, ws_resolution=1.0, ti_resolution=0.01,
                 yaw_resolution=1.0, power_setpoint_resolution=100, awc_amplitude_resolution=0.1,
                 verbose=False):
        super().__init__(configuration, wd_resolution, ws_resolution, ti_resolution, yaw_resolution,
                         power_setpoint_resolution, awc_amplitude_resolution, wd_std=1.0, wd_sample_points=[0],
                         fix_yaw_to_nominal_direction=False, verbose=verbose)

    @property
    def secondary_init_kwargs(self) -> dict:
        return {name: getattr(self, name) for name in _RESOLUTIONS + ("verbose",)}
