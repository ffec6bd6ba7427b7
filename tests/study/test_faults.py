"""Faults and signals: a killed worker costs only its point; SIGTERM ends the workers and keeps
the table; the table is written whole whenever the run stops."""

import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from morf_drake import executors
from morf_drake.cli import main
from morf_drake.study.engine import run_study
from morf_drake.study.spec import load_study
from morf_drake.study.store import LOST_WORKER, ResultStore

#: 16 cheap points (0.2 s simulated each).
STUDY = """
description: "fault tests"
base: {scenario: sled_light_none, duration: 0.2, perturbations: {current: []}}
axes:
  - {key: controller.phi0, values: "linspace(0.1, 0.4, 16)"}
"""


def _rows(folder):
    """results.csv rows without the wall time."""
    with open(folder / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r.pop("wall_time")
    return rows


def _wait_for(predicate, timeout: float = 90.0, what: str = "") -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.02)


def _data_rows(path) -> list[list[str]]:
    try:
        with open(path, newline="") as f:
            return list(csv.reader(f))[1:]
    except OSError:
        return []


@pytest.fixture(scope="module")
def study_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("faults") / "faults.yaml"
    p.write_text(STUDY)
    return p


@pytest.fixture(scope="module")
def reference(study_file, tmp_path_factory):
    """The uninterrupted run's table (serial, in this process)."""
    out = tmp_path_factory.mktemp("reference")
    assert run_study(load_study(study_file), out, workers=1, report=False).ok == 16
    return _rows(out)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc (Linux)")
def test_killed_worker_then_sigterm_keep_the_table_and_resume_completes_it(
    study_file, reference, tmp_path, capsys, processes
):
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "morf_drake.cli", "study", str(study_file), "--out", str(out)]
    cmd += ["--workers", "2", "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    results = out / "results.csv"
    try:
        _wait_for(lambda: len(_data_rows(results)) >= 1, what="the first point")
        workers = processes.children(proc.pid)
        assert len(workers) == 2, workers
        os.kill(workers[0], signal.SIGKILL)
        # The parent records the lost point as failed, with the reason, and goes on.
        _wait_for(
            lambda: any(LOST_WORKER in ",".join(r) for r in _data_rows(results)),
            what="the lost point's row",
        )
        workers = processes.children(proc.pid)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    ended = time.monotonic()
    assert proc.returncode == 143, err
    # No worker outlives its parent by more than 5 s.
    _wait_for(
        lambda: not any(processes.alive(p) for p in workers), timeout=5.0, what="the workers"
    )
    assert time.monotonic() - ended < 5.0
    # The table is whole: no temporary file, every row finished, the message says so.
    assert not list(out.rglob("*.tmp"))
    rows = _rows(out)
    assert 2 <= len(rows) < 16, "the study finished before SIGTERM: make it longer"
    lost = [r for r in rows if r["status"] == "failed"]
    assert len(lost) == 1 and lost[0]["error"].startswith(LOST_WORKER), lost
    assert "SIGKILL" in lost[0]["error"]
    assert all(r["status"] == "ok" for r in rows if r is not lost[0])
    assert err.strip().splitlines()[-1] == (
        f"morf-drake: terminated (SIGTERM); {results} holds the {len(rows)} point(s) "
        "finished so far (complete it with --resume)"
    )
    # --resume runs the rest and retries the lost point: the uninterrupted table.
    held = ResultStore(out, ["controller.phi0"]).done_ids()
    assert lost[0]["point_id"] not in held
    capsys.readouterr()
    assert main(cmd[3:-3] + ["--workers", "1", "--no-progress", "--resume"]) == 0
    assert f"{16 - len(rows) + 1} run now" in capsys.readouterr().out
    assert _rows(out) == reference


def test_the_pool_loses_only_the_task_of_a_dead_worker(processes):
    """The pool tells which task died with its process; the learning loop re-runs it."""
    # Tasks are Python expressions and the function eval (a builtin): the
    # workers need not import this test module (and pydrake with it).
    die = "__import__('os').kill(__import__('os').getpid(), 9)"
    got: dict = {}
    lost: list = []
    with executors.process_pool(2) as pool:
        pool.run(
            ["2 * 2", die, "3 * 3"],
            eval,
            got.__setitem__,
            on_lost=lambda t, why: lost.append((t, why)),
        )
        assert got == {"2 * 2": 4, "3 * 3": 9}
        assert lost == [(die, "worker process killed by SIGKILL (killed, or out of memory)")]
        # The pool replaced the dead process and goes on.
        pool.run(["5 * 5"], eval, got.__setitem__)
        assert got["5 * 5"] == 25
        with pytest.raises(executors.WorkerLost, match="SIGKILL"):
            pool.run([die], eval, got.__setitem__)
        # An idle worker that dies between batches is replaced, not sent a task.
        pool.run(["__import__('os').getpid()"], eval, got.__setitem__)
        idle = got["__import__('os').getpid()"]
        os.kill(idle, signal.SIGKILL)
        _wait_for(lambda: not processes.alive(idle), timeout=10, what="the idle worker's end")
        pool.run(["6 * 6"], eval, got.__setitem__)
        assert got["6 * 6"] == 36
        # An exception in a task is raised in the parent, as it would be serially.
        with pytest.raises(ZeroDivisionError):
            pool.run(["1 / 0"], eval, got.__setitem__)


def test_a_signal_during_a_table_write_waits_for_the_rename(tmp_path, monkeypatch):
    """SIGINT in the middle of a rewrite: the new table is whole, then KeyboardInterrupt."""
    store = ResultStore(tmp_path, [])
    store.columns.append("x")
    store.rows = {f"p{i}": {"index": str(i), "point_id": f"p{i}", "x": "1"} for i in range(3)}
    real_replace = os.replace

    def replace_with_signal(a, b):
        os.kill(os.getpid(), signal.SIGINT)  # arrives mid-write, before the rename
        real_replace(a, b)

    # Python's own SIGINT handler (a shell's background job starts with SIGINT ignored).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    monkeypatch.setattr(os, "replace", replace_with_signal)
    try:
        with pytest.raises(KeyboardInterrupt):
            store.finalize()
    finally:
        monkeypatch.undo()
        signal.signal(signal.SIGINT, previous)
    assert not list(tmp_path.glob("*.tmp"))
    assert len(_data_rows(tmp_path / "results.csv")) == 3


def _dask(*args: str, log) -> subprocess.Popen:
    """``dask scheduler`` / ``dask worker`` as processes of this Python (``python -m``)."""
    return subprocess.Popen([sys.executable, "-m", *args], stdout=log, stderr=log)


@pytest.mark.skipif(
    not executors.dask_available(),
    reason='Dask is not installed (pip install "morf-drake[dask]")',
)
def test_a_real_dask_cluster_loses_a_worker_and_the_table_is_the_local_one(
    study_file, reference, tmp_path
):
    """``dask scheduler`` + two ``dask worker`` processes on loopback, one SIGKILLed mid-study."""
    scheduler_file = tmp_path / "scheduler.json"
    log = (tmp_path / "dask.log").open("w")
    common = ["--no-dashboard", "--scheduler-file", str(scheduler_file)]
    procs = [
        _dask(
            "distributed.cli.dask_scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            *common,
            log=log,
        )
    ]
    out = tmp_path / "out"
    try:
        _wait_for(scheduler_file.is_file, what="the scheduler")
        for name in ("w1", "w2"):
            procs.append(
                _dask(
                    "distributed.cli.dask_worker",
                    "--nthreads",
                    "1",
                    "--no-nanny",
                    "--host",
                    "127.0.0.1",
                    "--name",
                    name,
                    *common,
                    log=log,
                )
            )
        address = json.loads(scheduler_file.read_text())["address"]
        from distributed import Client  # optional dependency

        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=90)

        killed: list = []

        def kill_one_worker_mid_study():
            _wait_for(lambda: len(_data_rows(out / "results.csv")) >= 2, what="two points")
            procs[1].kill()
            killed.append(len(_data_rows(out / "results.csv")))

        watcher = threading.Thread(target=kill_one_worker_mid_study, daemon=True)
        watcher.start()
        outcome = run_study(load_study(study_file), out, scheduler=address, report=False)
        watcher.join(5)
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
        log.close()
    assert killed and killed[0] < 16, "the worker was killed after the study had finished"
    assert procs[1].returncode == -signal.SIGKILL
    # Dask ran the lost worker's points again on the other one: nothing lost.
    assert outcome.ok == 16 and outcome.failed == 0
    assert _rows(out) == reference
