"""Large yaw tables and study sweeps on a ``dask.distributed`` cluster.

Both functions cut the work into chunks, map them over the client's workers and assemble the
same result as the one-machine call, bit for bit: every condition (table) and every seed
(sweep) is computed independently and deterministically, so where it runs does not matter.
Before mapping, each worker process gets a Rust thread pool of ``cores / workers on its host``
threads (``wakesteer.set_num_threads``), so workers × threads does not oversubscribe a machine.

The same code runs on a real cluster: pass a client of a ``dask_jobqueue.SLURMCluster`` or a
``dask_kubernetes`` cluster instead of a ``LocalCluster`` (docs/python.md).
"""

from __future__ import annotations

import os
from collections import Counter
from typing import Any, Sequence
from urllib.parse import urlparse

import numpy as np

__all__ = ["table", "sweep", "size_thread_pools"]


def _set_threads(n: int) -> int:
    from . import _wakesteer

    if _wakesteer.get_num_threads() != n:
        _wakesteer.set_num_threads(n)
    return _wakesteer.get_num_threads()


def size_thread_pools(client, threads_per_worker: int | None = None) -> dict[str, int]:
    """Sets each worker's Rust thread pool: ``threads_per_worker``, or the worker host's cores
    divided by the number of worker processes on that host (at least 1). Returns the threads
    per worker address."""
    cores = client.run(os.cpu_count)
    hosts = {w: urlparse(w).hostname for w in cores}
    per_host = Counter(hosts.values())
    out = {}
    for worker, n_cores in cores.items():
        n = threads_per_worker or max(1, (n_cores or 1) // per_host[hosts[worker]])
        out.update(client.run(_set_threads, int(n), workers=[worker]))
    return out


def _chunks(n: int, n_chunks: int) -> list[slice]:
    n_chunks = max(1, min(n, n_chunks))
    edges = np.linspace(0, n, n_chunks + 1).round().astype(int)
    return [slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def _table_chunk(model, directions, speeds, tis, kwargs):
    from .optimization import yaw_table

    return yaw_table(model, directions, speeds, tis, **kwargs)


def table(client, model, directions, speeds, tis, chunks: int | None = None,
          threads_per_worker: int | None = None, **kwargs: Any) -> dict:
    """``wakesteer.yaw_table(model, directions, speeds, tis, **kwargs)`` on the cluster of
    ``client``: the directions are cut into ``chunks`` pieces (default: 2 per worker), each
    a table on one worker; the pieces are joined along the direction axis. The result equals
    the one-machine table exactly."""
    directions = np.asarray(directions, dtype=np.float64).reshape(-1)
    n_workers = max(1, len(client.scheduler_info()["workers"]))
    size_thread_pools(client, threads_per_worker)
    pieces = _chunks(len(directions), chunks or 2 * n_workers)
    futures = [
        client.submit(_table_chunk, model, directions[s], speeds, tis, kwargs, pure=False)
        for s in pieces
    ]
    parts = client.gather(futures)
    out = dict(parts[0])
    along_directions = ("wind_directions_deg", "yaw_deg", "wake_centre_m", "farm_power_w",
                        "baseline_farm_power_w", "node_method")
    for key in along_directions:
        out[key] = [v for p in parts for v in p[key]]
    return out


def _study_run(text: str, base: str, seed: int, kp, ki) -> dict:
    import json

    from . import _wakesteer

    return json.loads(_wakesteer.run_study(text, base, kp, ki, int(seed)))


def sweep(client, study, seeds: Sequence[int], kp: float | None = None, ki: float | None = None,
          threads_per_worker: int | None = None) -> list[dict]:
    """``[wakesteer.run_study(study, kp, ki, seed=s) for s in seeds]`` on the cluster of
    ``client``, one seed per task; results in the order of ``seeds``. The study file is read
    here (the client), so workers need no access to it (turbine files it names excepted)."""
    from .study import read_study

    text, base = read_study(study)
    size_thread_pools(client, threads_per_worker)
    futures = [client.submit(_study_run, text, base, int(s), kp, ki, pure=False) for s in seeds]
    return client.gather(futures)
