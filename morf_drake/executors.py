"""Executors: serial, local worker processes, Dask distributed.

Each takes an iterable of tasks (plain dicts) and a function of one task
(a study's point runner, a learning roll-out) and calls ``on_result(task,
result)`` in the parent as each finishes. At most ``2 × workers`` tasks are
in flight, so the parent holds a bounded number of tasks and results
whatever the study's size.

* ``serial``: in this process.
* ``processes``: ``concurrent.futures.ProcessPoolExecutor`` with the
  ``spawn`` start method. pydrake is not fork-safe once imported (its
  threads and the Meshcat server do not survive a fork), and the parent has
  imported it to check the base scenario; ``spawn`` starts clean
  interpreters, each of which imports pydrake once and then keeps its
  Diagram cache for all its points.
* ``dask``: ``distributed`` (optional extra ``morf-drake[dask]``):
  ``dask_local=N`` starts a ``LocalCluster`` of N single-threaded worker
  processes on 127.0.0.1 (no dashboard); ``scheduler=ADDRESS`` joins a
  running cluster, whose workers must have morf-drake installed.

Results do not depend on the executor: a point's scenario, seed and Diagram
Context are set from the task alone.

Every executor runs ``fn`` (any picklable top-level function of one task
dict); this module knows nothing of what a task is. A caller that runs many
batches one after another (PIBB iterations) opens the pool once with
:func:`process_pool` or :func:`dask_client` and passes it in, so that the
worker processes, and the Diagrams they cache, live across batches.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager


class ExecutorError(ValueError):
    """A bad executor choice (e.g. Dask asked for but not installed)."""


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def run_serial(
    tasks: Iterable[dict],
    on_result: Callable,
    on_start: Callable | None = None,
    *,
    fn: Callable,
):
    for task in tasks:
        if on_start:
            on_start(task)
        on_result(task, fn(task))


def _bounded(submit, wait_first, tasks: Iterator[dict], limit: int, on_result, on_start):
    """Keep ``limit`` tasks in flight; hand results over as they finish."""
    pending: dict = {}
    tasks = iter(tasks)
    exhausted = False
    while True:
        while not exhausted and len(pending) < limit:
            try:
                task = next(tasks)
            except StopIteration:
                exhausted = True
                break
            pending[submit(task)] = task
            if on_start:
                on_start(task)
        if not pending:
            return
        for fut in wait_first(list(pending)):
            task = pending.pop(fut)
            on_result(task, fut.result())


def process_pool(workers: int):
    """A ``ProcessPoolExecutor`` of ``workers`` spawned interpreters (see the module docstring)."""
    from concurrent.futures import ProcessPoolExecutor

    ctx = multiprocessing.get_context("spawn")
    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx)


def run_processes(
    tasks: Iterable[dict],
    workers: int,
    on_result: Callable,
    on_start: Callable | None = None,
    *,
    fn: Callable,
    pool=None,
):
    """Run ``tasks`` in ``workers`` processes; in ``pool`` (left open) when given."""
    from concurrent.futures import FIRST_COMPLETED, wait

    own = pool is None
    if own:
        pool = process_pool(workers)
    try:
        _bounded(
            lambda t: pool.submit(fn, t),
            lambda fs: wait(fs, return_when=FIRST_COMPLETED).done,
            tasks,
            2 * workers,
            on_result,
            on_start,
        )
    except BaseException:
        if own:
            pool.shutdown(wait=False, cancel_futures=True)
        raise
    if own:
        pool.shutdown(wait=True)


#: Dask settings of the LocalCluster's workers (``--dask-local``). A point is
#: one long, pure-Python-heavy task holding the GIL; the worker's own
#: housekeeping threads and callbacks take the GIL from it: the statistical
#: profiler samples every stack each 10 ms, the event loop ticks every 20 ms,
#: the memory and system monitors poll every 100 and 500 ms. None of that
#: serves a study (no dashboard is served; the memory limit is not used), so
#: the profiler is off and the rest poll at seconds. Measured on 8-point
#: MORF sweeps, CPU seconds of the whole worker process per point (not the
#: first): 0.75-0.79 s with Dask's defaults, 0.59-0.65 s with these, 0.51-0.73 s
#: in a local process (``benchmarks/sweep_scaling.py``, loaded machine).
#: Workers of a cluster joined with ``--scheduler`` keep their own settings.
QUIET_WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "5s",
}


def dask_available() -> bool:
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


@contextmanager
def dask_client(dask_local: int = 0, scheduler: str = ""):
    """A Dask ``Client``: on a LocalCluster of ``dask_local`` workers, or joining ``scheduler``."""
    if not dask_available():
        raise ExecutorError('--dask-local/--scheduler need Dask: pip install "morf-drake[dask]"')
    from distributed import Client, LocalCluster

    cluster = None
    if dask_local:
        import dask

        with dask.config.set(QUIET_WORKER_CONFIG):
            cluster = LocalCluster(
                n_workers=dask_local,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
            )
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_dask(
    tasks: Iterable[dict],
    on_result: Callable,
    on_start: Callable | None = None,
    *,
    dask_local: int = 0,
    scheduler: str = "",
    fn: Callable,
    client=None,
):
    """Run ``tasks`` on Dask; on ``client`` (left open) when given."""
    if client is None:
        with dask_client(dask_local, scheduler) as own:
            run_dask(tasks, on_result, on_start, dask_local=dask_local, fn=fn, client=own)
        return
    from distributed import wait

    n = max(1, len(client.scheduler_info().get("workers", {})) or dask_local or 1)
    _bounded(
        lambda t: client.submit(fn, t, pure=False),
        lambda fs: wait(fs, return_when="FIRST_COMPLETED").done,
        tasks,
        2 * n,
        on_result,
        on_start,
    )
