"""The Dask helpers on a LocalCluster with 2 worker processes equal the one-machine results."""

from __future__ import annotations

import os

import numpy as np
import pytest

import wakesteer
import wakesteer.dask
from test_study import GAINS, TINY_STUDY

distributed = pytest.importorskip("dask.distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_each_worker_gets_its_share_of_the_cores(client):
    threads = wakesteer.dask.size_thread_pools(client)
    assert len(threads) == 2
    assert all(n == max(1, os.cpu_count() // 2) for n in threads.values())


def test_dask_table_equals_the_local_table_bit_for_bit(client, classic_config):
    model = wakesteer.FlorisModel(classic_config)
    model.set(layout_y=[0.0, 20.0, -20.0])  # state that must travel with the model
    directions = np.arange(250.0, 291.0, 5.0)
    speeds, tis = [7.0, 10.0], [0.06, 0.1]
    kwargs = dict(minimum_yaw_angle=-25.0, maximum_yaw_angle=25.0)
    local = wakesteer.yaw_table(model, directions, speeds, tis, **kwargs)
    remote = wakesteer.dask.table(client, model, directions, speeds, tis, chunks=4, **kwargs)
    assert remote == local
    assert np.array(remote["yaw_deg"]).shape == (9, 2, 2, 3)
    assert np.abs(np.array(remote["yaw_deg"])).max() > 5.0


def test_dask_sweep_equals_local_runs_in_seed_order(client):
    seeds = [1, 2]
    remote = wakesteer.dask.sweep(client, TINY_STUDY, seeds, **GAINS)
    local = [wakesteer.run_study(TINY_STUDY, seed=s, **GAINS) for s in seeds]
    assert remote == local
    assert remote[0] != remote[1]
