"""wakesteer: FLORIS-compatible steady wake model, yaw optimisation and wake-steering tools.

The numbers come from wakesteer's Rust crates (floris-core reproduces FLORIS 4.7's classic
Gauss model to 1e-6); this package gives them FLORIS's Python API and array shapes:

>>> from wakesteer import FlorisModel                      # doctest: +SKIP
>>> fmodel = FlorisModel("gch.yaml")                        # doctest: +SKIP
>>> fmodel.set(wind_directions=[270.0], wind_speeds=[8.0], turbulence_intensities=[0.06])
>>> fmodel.run(); fmodel.get_turbine_powers()               # doctest: +SKIP

See ``docs/python.md`` for the supported subset of FLORIS and the Dask helpers
(``wakesteer.dask``).
"""

from __future__ import annotations

import os

from ._errors import (
    InputError,
    InternalError,
    NotRunError,
    SolveError,
    UnsupportedError,
    WakesteerError,
)
from ._wakesteer import _after_fork_in_child, get_num_threads, set_num_threads, solve_count
from . import optimization
from .optimization import YawOptimizationSR, brute_force, serial_refine, yaw_table
from .study import run_study
from .control import lidar_fit, tune

# A fork()ed child (multiprocessing workers) has none of the parent's Rust pool threads.
if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork_in_child)

# FLORIS's model classes import FLORIS when it is installed (they subclass it), so they load
# on first use rather than with the package.
_FLORIS_MODELS = {
    "FlorisModel": "floris_model",
    "CutPlane": "floris_model",
    "ParFlorisModel": "par_floris_model",
    "UncertainFlorisModel": "uncertain_floris_model",
    "ApproxFlorisModel": "uncertain_floris_model",
}


def __getattr__(name: str):
    module = _FLORIS_MODELS.get(name)
    if module is None:
        raise AttributeError(f"module 'wakesteer' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


__all__ = [
    "FlorisModel",
    "CutPlane",
    "ParFlorisModel",
    "UncertainFlorisModel",
    "ApproxFlorisModel",
    "solve_count",
    "WakesteerError",
    "InputError",
    "UnsupportedError",
    "SolveError",
    "NotRunError",
    "InternalError",
    "set_num_threads",
    "get_num_threads",
    "optimization",
    "YawOptimizationSR",
    "serial_refine",
    "brute_force",
    "yaw_table",
    "run_study",
    "lidar_fit",
    "tune",
]
