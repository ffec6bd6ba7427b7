"""Executors: serial, local worker processes, Dask distributed.

Each takes an iterable of tasks (plain dicts) and a function of one task
(a study's point runner, a learning roll-out) and calls ``on_result(task,
result)`` in the parent as each finishes. At most ``workers`` (local
processes) or ``2 × workers`` (Dask) tasks are in flight, so the parent holds
a bounded number of tasks and results whatever the study's size.

* ``serial``: in this process.
* ``processes``: a :class:`WorkerPool` of processes started with the
  ``spawn`` start method, one task at a time each. pydrake is not fork-safe
  once imported (its threads and the Meshcat server do not survive a fork),
  and the parent has imported it to check the base scenario; ``spawn``
  starts clean interpreters, each of which imports pydrake once and then
  keeps its Diagram cache for all its points. A process that dies (killed,
  out of memory, a crash in C++) costs only the task it held
  (``on_lost``); an interruption (Ctrl-C, SIGTERM, an error) ends the
  processes at once.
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

import ctypes
import multiprocessing
import os
import pickle
import signal
import threading
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from multiprocessing import connection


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


class WorkerLost(ExecutorError):
    """A worker process died while it ran a task (killed, out of memory, a crash in C++)."""


def exit_reason(exitcode: int | None) -> str:
    """How a process ended, in words (``killed by SIGKILL ...``, ``exited with status 3``)."""
    if exitcode is None:
        return "stopped answering"
    if exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        hint = " (killed, or out of memory)" if -exitcode == signal.SIGKILL else ""
        return f"killed by {name}{hint}"
    return f"exited with status {exitcode}"


# --------------------------------------------------------------------------- signals


class Terminated(KeyboardInterrupt):
    """SIGTERM (a job scheduler's or ``kill``'s stop) raised in the main thread.

    A ``KeyboardInterrupt``, so that every path that ends a run cleanly on
    Ctrl-C (workers ended, finished results kept) does the same on SIGTERM;
    the command line tells the two apart for its exit status (130 or 143).
    """


def raise_on_sigterm(signum, _frame):
    """A SIGTERM handler: raise :class:`Terminated` in the main thread."""
    raise Terminated(f"received {signal.Signals(signum).name}")


@contextmanager
def deferred_signals():
    """Hold SIGINT and SIGTERM until the block ends (a table write that must be whole).

    In the main thread the two signals' handlers are replaced for the block
    by one that only notes the signal; at the end the previous handlers are
    restored and a noted signal is handed to its previous handler (raising
    ``KeyboardInterrupt`` / :class:`Terminated`, or ending the process for a
    default SIGTERM). Elsewhere (another thread) the block runs as is:
    signals are only ever delivered to the main thread in Python.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    noted: list[int] = []
    previous = {}
    for s in (signal.SIGINT, signal.SIGTERM):
        previous[s] = signal.signal(s, lambda signum, _f: noted.append(signum))
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        if noted:
            s = noted[0]
            h = previous[s]
            if callable(h):
                h(s, None)
            elif h == signal.SIG_DFL:
                signal.raise_signal(s)


# --------------------------------------------------------------------------- local processes


def _worker_main(conn) -> None:
    """A worker process: run ``(fn, task)`` messages until ``None`` or the parent goes away.

    Ctrl-C at a terminal reaches every process of the group: the worker
    ignores it and the parent, which handles it, ends the workers. On Linux
    the worker also asks to be sent SIGTERM when its parent dies, so that
    no worker outlives a parent killed outright.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    try:  # Linux's prctl(PR_SET_PDEATHSIG)
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(signal.SIGTERM))
        if os.getppid() == 1:
            return
    except (OSError, AttributeError):
        pass
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        fn, task = msg
        try:
            out = ("ok", fn(task))
        except Exception as e:  # noqa: BLE001 - handed to the parent, which raises it
            out = ("error", e)
        try:
            conn.send(out)
        except (TypeError, AttributeError, pickle.PicklingError) as e:
            conn.send(("error", RuntimeError(f"{type(e).__name__}: {e}")))
        except (BrokenPipeError, OSError):
            return


class _Worker:
    """One worker process and the parent's end of its pipe."""

    def __init__(self, ctx):
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child,), daemon=True)
        # Started with SIGINT blocked (the mask is inherited), so that a Ctrl-C
        # while it boots cannot end it with a traceback; it ignores SIGINT
        # once it runs. This thread blocks it for the moment of the start only.
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            self.proc.start()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
        child.close()

    def stop(self, kill: bool) -> None:
        if kill:
            self.proc.terminate()
        else:
            try:
                self.conn.send(None)
            except OSError:
                pass
        self.proc.join(5.0)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join(5.0)
        self.conn.close()


class WorkerPool:
    """``workers`` spawned interpreters that run tasks one at a time (see the module docstring).

    Unlike ``concurrent.futures.ProcessPoolExecutor``, the pool knows which
    task each process holds: a process that dies (SIGKILL, out of memory, a
    segfault) costs only its task (:meth:`run`'s ``on_lost``) and is
    replaced; and an interruption (Ctrl-C, SIGTERM, an error) ends the
    processes running tasks at once instead of letting them finish.
    """

    def __init__(self, workers: int):
        self.size = max(1, int(workers))
        self._ctx = multiprocessing.get_context("spawn")
        self._idle: list[_Worker] = []
        self._closed = False

    def _spawn(self) -> _Worker:
        return _Worker(self._ctx)

    def _take(self) -> _Worker:
        """An idle live worker, or a new one (an idle one that died is replaced)."""
        while self._idle:
            w = self._idle.pop()
            if w.proc.is_alive():
                return w
            w.stop(kill=True)
        return self._spawn()

    def run(
        self,
        tasks: Iterable[dict],
        fn: Callable,
        on_result: Callable,
        on_start: Callable | None = None,
        on_lost: Callable | None = None,
    ) -> None:
        """Run ``fn`` on every task; ``on_result(task, result)`` as each finishes.

        A task whose process dies calls ``on_lost(task, reason)`` (default:
        raise :class:`WorkerLost`); an exception ``fn`` raises is raised here.
        """
        if self._closed:
            raise ExecutorError("the worker pool is closed")
        busy: dict[_Worker, dict] = {}
        tasks = iter(tasks)
        exhausted = False
        try:
            while True:
                while not exhausted and len(busy) < self.size:
                    try:
                        task = next(tasks)
                    except StopIteration:
                        exhausted = True
                        break
                    w = self._take()
                    try:
                        w.conn.send((fn, task))
                    except OSError:  # it died between the check and the send
                        w.stop(kill=True)
                        w = self._spawn()
                        w.conn.send((fn, task))
                    busy[w] = task
                    if on_start:
                        on_start(task)
                if not busy:
                    return
                by_handle = {}
                for w in busy:
                    by_handle[w.conn] = w
                    by_handle[w.proc.sentinel] = w
                ready = connection.wait(list(by_handle))
                for w in dict.fromkeys(by_handle[h] for h in ready):
                    self._collect(w, busy, on_result, on_lost)
        except BaseException:
            # Abandoned tasks: end their processes now (an interruption, an error).
            for w in busy:
                w.stop(kill=True)
            raise

    def _collect(self, w: _Worker, busy: dict, on_result, on_lost) -> None:
        task = busy[w]
        msg = None
        try:
            if w.conn.poll():
                msg = w.conn.recv()
        except (EOFError, OSError):
            msg = None
        if msg is None:
            if w.proc.is_alive() and not w.conn.closed:
                w.proc.join(5.0)  # its pipe closed: the process is ending
            del busy[w]
            w.stop(kill=True)
            reason = f"worker process {exit_reason(w.proc.exitcode)}"
            if on_lost is None:
                raise WorkerLost(f"{reason} while it ran a task")
            on_lost(task, reason)
            return
        del busy[w]
        self._idle.append(w)
        status, value = msg
        if status == "error":
            raise value
        on_result(task, value)

    def shutdown(self, wait: bool = True, cancel_futures: bool = False) -> None:
        """End the worker processes (``concurrent.futures``-style signature)."""
        self._closed = True
        while self._idle:
            self._idle.pop().stop(kill=not wait)

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, *exc) -> None:
        self.shutdown(wait=exc[0] is None)


def _bounded(
    submit,
    wait_first,
    tasks: Iterator[dict],
    limit: int,
    on_result,
    on_start,
    lost=(),
    on_lost=None,
):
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
            try:
                result = fut.result()
            except lost as e:
                if on_lost is None:
                    raise WorkerLost(f"Dask lost the workers of a task: {e}") from None
                on_lost(task, f"{type(e).__name__}: {' '.join(str(e).split())}")
                continue
            on_result(task, result)


def process_pool(workers: int) -> WorkerPool:
    """A :class:`WorkerPool` of ``workers`` spawned interpreters (see the module docstring)."""
    return WorkerPool(workers)


def run_processes(
    tasks: Iterable[dict],
    workers: int,
    on_result: Callable,
    on_start: Callable | None = None,
    *,
    fn: Callable,
    pool: WorkerPool | None = None,
    on_lost: Callable | None = None,
):
    """Run ``tasks`` in ``workers`` processes; in ``pool`` (left open) when given.

    ``on_lost(task, reason)``: a task whose process died (default: raise
    :class:`WorkerLost`).
    """
    own = pool is None
    if own:
        pool = process_pool(workers)
    try:
        pool.run(tasks, fn, on_result, on_start, on_lost)
    except BaseException:
        if own:
            pool.shutdown(wait=False)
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
    on_lost: Callable | None = None,
):
    """Run ``tasks`` on Dask; on ``client`` (left open) when given.

    Dask re-runs a task whose worker died on another worker; a task that
    kills workers again and again (``KilledWorker``) calls
    ``on_lost(task, reason)`` (default: raise :class:`WorkerLost`).
    """
    if client is None:
        with dask_client(dask_local, scheduler) as own:
            run_dask(
                tasks,
                on_result,
                on_start,
                dask_local=dask_local,
                fn=fn,
                client=own,
                on_lost=on_lost,
            )
        return
    from distributed import KilledWorker, wait

    n = max(1, len(client.scheduler_info().get("workers", {})) or dask_local or 1)
    _bounded(
        lambda t: client.submit(fn, t, pure=False),
        lambda fs: wait(fs, return_when="FIRST_COMPLETED").done,
        tasks,
        2 * n,
        on_result,
        on_start,
        (KilledWorker,),
        on_lost,
    )
