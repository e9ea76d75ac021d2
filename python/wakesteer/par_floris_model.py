"""``ParFlorisModel``: FLORIS 4.7's parallel ``FlorisModel``, with its constructor arguments.

FLORIS's ``ParFlorisModel`` splits the conditions over a pool of processes, each rebuilding a
FLORIS model from ``core.as_dict()``. wakesteer's ``FlorisModel.run()`` is already parallel
over the conditions (floris-core's solves on the Rust thread pool, the GIL released), so this
class checks and keeps FLORIS's arguments and computes in the calling process: no process pool
is started and nothing is rebuilt with FLORIS. The threads are the pool's
(:func:`wakesteer.set_num_threads`); ``max_workers`` and ``n_wind_condition_splits`` are kept
as FLORIS keeps them (``secondary_init_kwargs``) but do not change the solve.
"""

from __future__ import annotations

import os
from time import perf_counter
from typing import Any

from ._floris import ParFlorisBase, floris, register_counterpart
from .floris_model import FlorisModel

__all__ = ["ParFlorisModel"]

_INTERFACES = ("multiprocessing", "pathos", "concurrent")


class ParFlorisModel(FlorisModel, ParFlorisBase):
    """FLORIS's ``ParFlorisModel(configuration, interface, max_workers, n_wind_condition_splits,
    return_turbine_powers_only, print_timings)`` on wakesteer (a ``floris.ParFlorisModel``
    when FLORIS is installed). ``configuration`` may also be a FlorisModel, whose set-points
    and wind data are taken over, as FLORIS does. As FLORIS's, asking for turbine powers
    before ``run()`` runs the model first."""

    def __init__(self, configuration: Any, interface: str | None = "multiprocessing", max_workers: int = -1,
                 n_wind_condition_splits: int = -1, return_turbine_powers_only: bool = False,
                 print_timings: bool = False):
        if isinstance(configuration, FlorisModel) or (floris is not None and isinstance(configuration, floris.FlorisModel)):
            # As FLORIS: the model's input dict, then its set-points and wind data.
            source = configuration
            super().__init__(source.core.as_dict())
            if isinstance(source, FlorisModel):
                self._dir = source._dir
            self._take_operation(source)
        else:
            super().__init__(configuration)
        if interface in ("mpi4py",):
            raise NotImplementedError(f"Parallelization interface {interface} not yet supported.")
        if interface is not None and interface not in _INTERFACES:
            raise ValueError(
                f"Invalid parallelization interface {interface}. "
                "Options are 'multiprocessing', 'pathos', or 'concurrent'."
            )
        if max_workers == -1:
            max_workers = os.cpu_count() or 1
        self._interface = interface
        self.max_workers = max_workers
        self.n_wind_condition_splits = max_workers if n_wind_condition_splits == -1 else n_wind_condition_splits
        self.return_turbine_powers_only = return_turbine_powers_only
        self.print_timings = print_timings

    @property
    def interface(self) -> str | None:
        """The parallelisation interface given (kept, as FLORIS keeps it)."""
        return self._interface

    @interface.setter
    def interface(self, value) -> None:
        raise AttributeError("The parallelization interface cannot be changed after instantiation.")

    @property
    def secondary_init_kwargs(self) -> dict:
        return {
            "interface": self.interface,
            "max_workers": self.max_workers,
            "n_wind_condition_splits": self.n_wind_condition_splits,
            "return_turbine_powers_only": self.return_turbine_powers_only,
            "print_timings": self.print_timings,
        }

    def run(self) -> None:
        """Solves every condition (the Rust pool's threads); prints FLORIS's timing lines
        with ``print_timings``."""
        t0 = perf_counter()
        super().run()
        t1 = perf_counter()
        if self.print_timings:
            print("===============================================================================")
            if self.interface is None:
                print(f"Total time spent for serial calculation (interface=None): {t1 - t0:.3f} s")
            else:
                print(f"Total time spent for parallel calculation ({self.max_workers} workers): {t1 - t0:.3f} s")
                print("  Time spent in parallel preprocessing: 0.000 s")
                print(f"  Time spent in parallel loop execution: {t1 - t0:.3f} s.")
                print("  Time spent in parallel postprocessing: 0.000 s")

    def _get_turbine_powers(self):
        if self._results is None:
            self.run()  # FLORIS's ParFlorisModel runs first (with a warning)
        return super()._get_turbine_powers()

    def get_turbine_powers(self):
        if self._results is None:
            self.run()
        return super().get_turbine_powers()

    def _weighted_turbine_powers(self, turbine_weights):
        if self._results is None:
            self.run()
        return super()._weighted_turbine_powers(turbine_weights)

    @property
    def fmodel(self):
        """FLORIS's deprecated attribute: the model itself."""
        return self


if floris is not None:
    register_counterpart(floris.ParFlorisModel, ParFlorisModel)
