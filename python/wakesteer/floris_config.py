"""FLORIS's configuration helpers of ``FlorisModel``: its default input, ``get_param`` /
``set_param`` on the input dict, ``show_config``, ``set_for_viz`` and ``merge_floris_models``,
as FLORIS 4.7 defines them, over the wakesteer model's input document (``_as_dict()``)."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from . import _wakesteer
from ._floris import MARKER

__all__ = ["ConfigHelpers", "defaults"]


def _print_nested(d: dict, indent: int = 0) -> None:
    """FLORIS's ``print_nested_dict``: one key per line, nested dicts indented."""
    for key, value in d.items():
        print(" " * indent + str(key))
        if isinstance(value, dict):
            _print_nested(value, indent + 4)
        else:
            print(" " * (indent + 4) + str(value))


def defaults() -> dict:
    """FLORIS's default input (``FlorisModel("defaults")``, FLORIS's ``default_inputs.yaml``):
    one ``nrel_5MW`` at the origin, no conditions yet, the Gauss-Curl hybrid model with every
    GCH term on; the wake parameter blocks are floris-core's defaults (FLORIS's), the
    empirical Gauss ones left to the reader's defaults."""
    config = {
        "name": "GCH",
        "description": "Default initialization: Gauss-Curl hybrid model (GCH)",
        "floris_version": "v4",
        "logging": {"console": {"enable": True, "level": "WARNING"},
                    "file": {"enable": False, "level": "WARNING"}},
        "solver": {"type": "turbine_grid", "turbine_grid_points": 3},
        "farm": {"layout_x": [0.0], "layout_y": [0.0], "turbine_type": ["nrel_5MW"]},
        "flow_field": {"air_density": 1.225, "reference_wind_height": -1, "turbulence_intensities": [],
                       "wind_directions": [], "wind_shear": 0.12, "wind_speeds": [], "wind_veer": 0.0},
        "wake": {
            "model_strings": {"combination_model": "sosfs", "deflection_model": "gauss",
                              "turbulence_model": "crespo_hernandez", "velocity_model": "gauss"},
            "enable_secondary_steering": True,
            "enable_yaw_added_recovery": True,
            "enable_transverse_velocities": True,
            "enable_active_wake_mixing": False,
        },
    }
    config["wake"].update(json.loads(_wakesteer.default_wake_parameters()))
    return config


class ConfigHelpers:
    """The helpers, mixed into :class:`wakesteer.FlorisModel`."""

    @staticmethod
    def get_defaults() -> dict:
        """FLORIS's default input as a dict (see :func:`defaults`)."""
        return defaults()

    @property
    def secondary_init_kwargs(self) -> dict:
        """Constructor arguments after ``configuration`` (none; subclasses add theirs)."""
        return {}

    def get_param(self, param: list[str], param_idx: int | None = None) -> Any:
        """A value of the input dict by its key path (FLORIS's ``get_param``), e.g.
        ``["wake", "wake_velocity_parameters", "gauss", "alpha"]``."""
        value = self._as_dict()
        for key in param:
            value = value[key]
        return value if param_idx is None else value[param_idx]

    def set_param(self, param: list[str], value: Any, param_idx: int | None = None) -> None:
        """Sets a value of the input dict by its key path and rebuilds the model from it, as
        FLORIS's ``set_param`` (set-points back to their defaults)."""
        config = self._as_dict()
        node = config
        for key in param[:-1]:
            node = node[key]
        if param_idx is None:
            node[param[-1]] = value
        else:
            node[param[-1]][param_idx] = value
        self.__init__(config, **self.secondary_init_kwargs)

    def show_config(self, full: bool = False) -> None:
        """Prints the input dict (FLORIS's ``show_config``; without ``full`` the logging, the
        GCH switches and the parameter blocks are left out)."""
        config = self._as_dict()
        config.pop(MARKER, None)
        if not full:
            config.pop("logging", None)
            for key in ("enable_secondary_steering", "enable_yaw_added_recovery",
                        "enable_transverse_velocities", "enable_active_wake_mixing",
                        "wake_deflection_parameters", "wake_velocity_parameters", "wake_turbulence_parameters"):
                config["wake"].pop(key, None)
        _print_nested(config)

    def print_dict(self) -> None:
        """FLORIS's deprecated ``print_dict``: ``show_config(full=True)``."""
        self.show_config(full=True)

    def set_for_viz(self, findex: int, solver_settings: dict | None) -> None:
        """Reduces the model to condition ``findex`` with its set-points and heterogeneous row,
        as FLORIS's ``set_for_viz`` (wakesteer's planes need no flow-field solver settings)."""
        het = self._config["flow_field"].get("heterogeneous_inflow_config")
        if het is not None:
            het = dict(het)
            # The speed multipliers and wakesteer's direction offsets: one row per findex or one.
            for key in ("speed_multipliers", "wind_direction_offsets"):
                if het.get(key) is not None:
                    rows = np.atleast_2d(het[key])
                    het[key] = rows[findex:findex + 1] if len(rows) > 1 else rows
        self.set(
            wind_speeds=self._ws[findex:findex + 1],
            wind_directions=self._wd[findex:findex + 1],
            turbulence_intensities=self._ti[findex:findex + 1],
            yaw_angles=self._yaw[findex:findex + 1, :],
            power_setpoints=self._power_setpoints[findex:findex + 1, :],
            awc_modes=self._awc_modes[findex:findex + 1, :],
            awc_amplitudes=self._awc_amplitudes[findex:findex + 1, :],
            heterogeneous_inflow_config=het,
            solver_settings=solver_settings,
        )

    @staticmethod
    def merge_floris_models(fmodel_list, reference_wind_height=None):
        """One model of the turbines of several (FLORIS's ``merge_floris_models``): layouts and
        turbine types joined in order, the first model's wake model and conditions."""
        from .floris_model import FlorisModel

        if not all(isinstance(fm, FlorisModel) for fm in fmodel_list):
            raise TypeError("Incompatible input specified. fmodel_list must be a list of FlorisModel objects.")
        x, y, types, heights = [], [], [], []
        for fm in fmodel_list:
            fm.reset_operation()
            x.extend(fm.layout_x)
            y.extend(fm.layout_y)
            t = fm._config["farm"]["turbine_type"]
            if len(t) == 1:
                t = t * fm.n_turbines
            elif len(t) != fm.n_turbines:
                raise ValueError("Incompatible format of turbine_type in fmodel.")
            types.extend(t)
            heights.append(fm.reference_wind_height)
        if reference_wind_height is None:
            reference_wind_height = np.mean(heights)
            if np.any(np.abs(np.array(heights) - reference_wind_height) > 1.0e-3):
                raise ValueError(
                    "Cannot automatically derive a fitting reference_wind_height since they "
                    "substantially differ between FlorisModel objects. "
                    "Please specify 'reference_wind_height' manually."
                )
        merged = fmodel_list[0].copy()
        merged.set(layout_x=x, layout_y=y, turbine_type=types, reference_wind_height=reference_wind_height)
        return merged
