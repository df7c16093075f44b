"""The local Dask cluster: never more worker processes than videos or cores, however many
are asked for (a huge count once started hundreds of processes and ran the machine out of
memory)."""

from __future__ import annotations

import logging
import os

import dask.distributed
import pytest

from windcam._dask import dask_client, local_workers


@pytest.mark.parametrize(("asked", "tasks", "cores", "started"),
                         [(4, 10, 8, 4), (10**12, 3, 8, 3), (10**12, None, 8, 8), (16, 40, 2, 2), (5, 0, 8, 1)])
def test_local_workers_are_capped_by_tasks_and_cores(asked, tasks, cores, started):
    assert local_workers(asked, tasks=tasks, cores=cores) == started


def test_a_huge_worker_count_starts_one_worker_per_video(monkeypatch, caplog):
    started = {}

    class Cluster:
        def __init__(self, *, n_workers, **kwargs):
            started["n"] = n_workers

        def close(self):
            pass

    class Client:
        def __init__(self, cluster, **kwargs):
            pass

        def close(self):
            pass

    monkeypatch.setattr(dask.distributed, "LocalCluster", Cluster)
    monkeypatch.setattr(dask.distributed, "Client", Client)
    with caplog.at_level(logging.INFO), dask_client(10**12, None, what="estimate", tasks=2) as client:
        assert client is not None
    assert started["n"] == min(2, os.cpu_count() or 1)
    assert f"workers = {10**12}: starting {started['n']}" in caplog.text
