"""Scale-out over videos with Dask: a local cluster of worker processes, or a running
scheduler (``dataset build`` and ``estimate``, one video per task)."""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Iterator

from windcam.errors import ConfigError, WindcamError

__all__ = ["SCHEDULER_TIMEOUT_S", "dask_client", "local_workers"]

#: Seconds to wait for a Dask scheduler given by address.
SCHEDULER_TIMEOUT_S = 10.0

logger = logging.getLogger(__name__)


def local_workers(workers: int, *, tasks: int | None = None, cores: int | None = None) -> int:
    """The worker processes a local cluster starts for ``workers`` asked: at most one per
    task (a worker takes one video at a time, so more would idle) and one per core (each
    worker is one process of one thread: more only share the cores, a few hundred MB each)."""
    cores = cores or os.cpu_count() or 1
    return max(1, min(workers, cores, tasks if tasks is not None else workers))


@contextlib.contextmanager
def dask_client(workers: int | None, scheduler: str | None, *, error: type[WindcamError] = WindcamError,
                what: str = "run", tasks: int | None = None) -> Iterator[object | None]:
    """A Dask client (local cluster of ``workers``, at most :func:`local_workers` of them for
    ``tasks`` videos, or the scheduler at ``scheduler``), or None to ``what`` in this process.
    An unreachable scheduler raises ``error`` within :data:`SCHEDULER_TIMEOUT_S`."""
    if workers is not None and workers < 1:
        raise ConfigError(f"workers = {workers}: give at least 1 worker (workers), or none to {what} in one process",
                          settings=("workers",))
    if not workers and not scheduler:
        yield None
        return
    from dask.distributed import Client, LocalCluster

    quiet = logging.getLogger().getEffectiveLevel() > logging.INFO  # Dask's chatter only with -v
    if quiet:
        for name in ("distributed", "distributed.scheduler", "distributed.nanny", "distributed.worker",
                     "distributed.core", "distributed.http.proxy"):
            logging.getLogger(name).setLevel(logging.WARNING)
    cluster = None
    try:
        if scheduler:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
        else:
            asked = workers or 1  # not None here: no scheduler, so workers was given
            n = local_workers(asked, tasks=tasks)
            if n < asked:  # fewer videos than workers is ordinary; more workers than cores is worth a word
                by_tasks = tasks is not None and n == tasks
                logger.log(logging.INFO if by_tasks else logging.WARNING, "workers = %d: starting %d (one per %s)",
                           asked, n, "video" if by_tasks else "core")
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                   dashboard_address=None,
                                   # a worker's shutdown races (a heartbeat to a scheduler already closed, on
                                   # a loaded machine) log ERRORs; a task's own failure reaches us through its
                                   # future, so the workers' logs stay silent unless -v
                                   silence_logs=logging.CRITICAL if quiet else logging.INFO)
            client = Client(cluster)
    except (OSError, TimeoutError, ValueError) as exc:
        if cluster is not None:
            cluster.close()
        raise error(f"cannot reach the Dask scheduler at {scheduler} (scheduler; {type(exc).__name__}: {exc})",
                    settings=("scheduler",)) from None
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
