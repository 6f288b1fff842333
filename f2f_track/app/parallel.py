"""Independent tasks (one log, one grid cell) run in this process or on Dask.

``scheduler``: ``"serial"`` runs the tasks here one after the other; ``None`` (the default)
starts a :class:`distributed.LocalCluster` of ``workers`` processes (one thread each: the tracker
is single-threaded, and one process per core keeps the timings comparable); an address
(``tcp://host:8786``) connects to a running Dask scheduler, whose workers must have f2f_track
installed and see the input files at the same paths (a shared filesystem).

Each task is a pure function of its arguments (seeded simulations, logs read from files), so
the results are the same however they are scheduled, and they come back in the order of the
inputs; only wall-clock timings differ. An error in a task is raised here, unchanged, with the
task named.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Sequence

from f2f_track.errors import DependencyError, F2FError

__all__ = ["SERIAL", "run_tasks"]

SERIAL = "serial"


def _client(scheduler: str | None, workers: int | None):
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise DependencyError("parallel runs need Dask: pip install 'f2f_track[parallel]' (or --scheduler serial)") \
            from None  # fmt: skip
    if scheduler is not None:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise F2FError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    n = workers or os.cpu_count() or 1
    for name in ("distributed", "bokeh", "tornado"):  # the cluster's own start-up chatter
        logging.getLogger(name).setLevel(logging.WARNING)
    # the scheduler's HTTP server on a free port: never the default 8787 another cluster may hold
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, silence_logs=logging.WARNING,
                           dashboard_address=":0")  # fmt: skip
    return Client(cluster), cluster


def run_tasks(fn: Callable, tasks: Sequence[tuple], names: Sequence[str], scheduler: str | None = None,
              workers: int | None = None, progress: Callable[[int], None] | None = None) -> list:  # fmt: skip
    """``[fn(*args) for args in tasks]``, on ``scheduler`` (module docstring).

    ``names`` name the tasks in errors; ``progress(done)`` is called as tasks finish.

    Raises
    ------
    F2FError
        A task's own error (its type kept, the task's name in front), or no connection to
        ``scheduler``.
    DependencyError
        Dask is not installed and the run is not serial.
    """
    if len(tasks) != len(names):
        raise ValueError(f"{len(tasks)} tasks but {len(names)} names")
    if workers is not None and workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    if scheduler == SERIAL or (scheduler is None and (workers == 1 or len(tasks) <= 1)):
        out = []
        for args, name in zip(tasks, names, strict=True):
            out.append(_named(fn, args, name))
            if progress is not None:
                progress(len(out))
        return out
    client, cluster = _client(scheduler, workers)  # DependencyError without Dask
    from distributed import as_completed
    from distributed.comm.core import CommClosedError
    from distributed.scheduler import KilledWorker

    try:
        futures = [client.submit(_named, fn, args, name, pure=False) for args, name in zip(tasks, names, strict=True)]
        for done, _ in enumerate(as_completed(futures), start=1):
            if progress is not None:
                progress(done)
        return client.gather(futures)
    except (KilledWorker, CommClosedError, OSError) as exc:  # the cluster failed, not the task's code
        raise F2FError(f"the Dask cluster lost a task ({type(exc).__name__}: {exc}); nothing was merged") from None
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _named(fn: Callable, args: tuple, name: str):
    """``fn(*args)``; an F2FError gets the task's name in front (a worker's traceback is far away)."""
    try:
        return fn(*args)
    except F2FError as exc:
        if name and name not in str(exc):
            exc.args = (f"{name}: {exc.args[0]}" if exc.args else name, *exc.args[1:])
        raise
