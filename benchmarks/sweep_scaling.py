"""How studies scale over worker processes and Dask, and the parent's memory.

    python benchmarks/sweep_scaling.py [--duration 10] [--points 16] [--repeats 1] [--big 1000]

1. A 16-point φ sweep of walking MORF (``morf_open_loop``, ``--duration`` s
   each) run serially, with 1 and 2 local worker processes and on a 2-worker
   Dask ``LocalCluster`` on loopback, in ``--repeats`` interleaved rounds
   (``harness.py``: order shuffled per round, the fastest kept); prints each
   wall time and the ratios with their ranges (targets: 2 workers ≥ 1.8 ×
   faster than 1 worker; Dask within 1.15 × of 2 local processes). Every run
   writes a fresh folder; the tables are checked to be identical.
2. A ``--big``-point sweep of a cheap scenario (light sled leg, 0.1 s each)
   with 2 local workers, in a child process that prints its own peak
   resident memory (``ru_maxrss``; target < 500 MB).
3. ``--cpu N``: where Dask's per-point time goes, in a form that survives a
   loaded machine: N MORF points (3 s each) one after the other in one
   local worker process, in one Dask worker with Dask's default settings,
   and in one with the study's settings
   (``morf_drake.executors.QUIET_WORKER_CONFIG``), in ``--repeats``
   interleaved rounds; per point (the first, which imports and builds,
   apart) the CPU seconds of the whole worker process, all its threads
   (``time.process_time``), and the wall time; plus each executor's start-up
   and shut-down wall time; then the harness's table: per executor the sum
   over the points of each point's minimum, and the ratios to the local
   process, with ranges.

Figures depend on the machine and its load: each run prints the load
average and the CPU seconds it used (this process and its finished worker
processes) and how many cores that is on average; on a machine shared with
other work the wall-time ratios say more about the others than about the
engine. docs/performance.md records runs on the project's 2-core machine.
"""

from __future__ import annotations

import argparse
import csv
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import harness

from morf_drake.study.engine import run_study
from morf_drake.study.spec import study_from_raw


def _study(scenario: str, n: int, duration: float, lo: float, hi: float):
    raw = {
        "description": f"{n}-point phi sweep of {scenario}",
        "base": {"scenario": scenario, "duration": duration},
        "axes": [{"key": "controller.phi0", "values": f"linspace({lo}, {hi}, {n})"}],
    }
    return study_from_raw(raw, "benchmark")


def _rows(folder: Path) -> list[dict]:
    with open(folder / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r.pop("wall_time")
    return rows


def _cpu() -> float:
    """CPU seconds of this process and of its finished (waited-for) descendants."""
    me, kids = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _timed(study, folder: Path, **kw) -> float:
    load0 = os.getloadavg()[0]
    cpu0 = _cpu()
    t0 = time.perf_counter()
    out = run_study(study, folder, report=False, progress=False, **kw)
    wall = time.perf_counter() - t0
    cpu = _cpu() - cpu0
    assert out.failed == 0, f"{out.failed} points failed in {folder}"
    with open(folder / "results.csv", newline="") as f:
        per_point = [float(r["wall_time"]) for r in csv.DictReader(f)]
    print(
        f"  {folder.name:<7} wall {wall:7.2f} s, "
        f"mean per point {sum(per_point) / len(per_point):.2f} s, CPU {cpu:6.1f} s "
        f"({cpu / wall:.2f} cores), load average {load0:.1f} -> {os.getloadavg()[0]:.1f}",
        flush=True,
    )
    return wall


BIG_CHILD = """
import resource, sys, time
from morf_drake.study.engine import run_study
from morf_drake.study.spec import study_from_raw
n, out = int(sys.argv[1]), sys.argv[2]
raw = {"base": {"scenario": "sled_light_none", "duration": 0.1},
       "axes": [{"key": "controller.phi0", "values": f"linspace(0.05, 0.5, {n})"}]}
t0 = time.perf_counter()
o = run_study(study_from_raw(raw, "benchmark"), out, workers=2, progress=False)
print(f"{o.ok} {o.failed} {time.perf_counter() - t0:.1f} "
      f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f}")
"""


def _cpu_timed_task(task: dict) -> tuple[float, float]:
    """Run one point; (CPU s of this whole process, wall s)."""
    from morf_drake.study.worker import run_task

    c0, w0 = time.process_time(), time.perf_counter()
    run_task(task)
    return time.process_time() - c0, time.perf_counter() - w0


def _cpu_probe(n: int, rounds: int) -> None:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    import dask
    from distributed import Client, LocalCluster

    from morf_drake.executors import QUIET_WORKER_CONFIG
    from morf_drake.study.engine import point_task
    from morf_drake.study.spec import study_points

    study = _study("morf_open_loop", n, 3.0, 0.1, 0.4)
    tasks = [point_task(study, p) for p in study_points(study)]

    def local():
        t0 = time.perf_counter()
        pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
        t1 = time.perf_counter()
        res = [pool.submit(_cpu_timed_task, t).result() for t in tasks]
        t2 = time.perf_counter()
        pool.shutdown()
        return t1 - t0, res, time.perf_counter() - t2

    def on_dask(cfg):
        def go():
            t0 = time.perf_counter()
            with dask.config.set(cfg):
                cluster = LocalCluster(
                    n_workers=1,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                )
            client = Client(cluster)
            t1 = time.perf_counter()
            res = [client.submit(_cpu_timed_task, t, pure=False).result() for t in tasks]
            t2 = time.perf_counter()
            client.close()
            cluster.close()
            return t1 - t0, res, time.perf_counter() - t2

        return go

    runs = {
        "local process": local,
        "Dask, defaults": on_dask({}),
        "Dask, study settings": on_dask(QUIET_WORKER_CONFIG),
    }

    def sampled(name: str, go):
        def run() -> list[float]:
            """CPU s of each point after the first (which imports and builds)."""
            start, res, stop = go()
            cpu = [c for c, _ in res[1:]]
            wall = [w for _, w in res[1:]]
            print(
                f"  {name:<21} CPU/point {sum(cpu) / len(cpu):.3f} s, "
                f"wall/point {sum(wall) / len(wall):.3f} s, first point CPU {res[0][0]:.2f} s, "
                f"start {start:.2f} s, stop {stop:.2f} s, load {os.getloadavg()[0]:.1f}",
                flush=True,
            )
            return cpu

        return run

    print(f"\nper-point CPU, {n} MORF points of 3 s in one worker, {rounds} interleaved rounds:")
    m = harness.measure(
        {name: sampled(name, go) for name, go in runs.items()},
        rounds,
        warm=0,
        baseline="local process",
    )
    harness.print_table(
        m, what="CPU seconds of the worker process per point, summed over the points"
    )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0, help="simulated s per MORF point")
    ap.add_argument("--points", type=int, default=16)
    ap.add_argument("--big", type=int, default=1000, help="points of the memory run (0: skip)")
    ap.add_argument(
        "--repeats", type=int, default=1, help="interleaved rounds of each executor (fastest kept)"
    )
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--cpu", type=int, default=0, help="points of the CPU probe (0: skip)")
    ap.add_argument("--only-cpu", action="store_true", help="run only the per-point CPU probe")
    args = ap.parse_args(argv)
    if args.only_cpu:
        _cpu_probe(args.cpu or 8, args.repeats)
        return

    print(f"cores: {len(os.sched_getaffinity(0))}, load average: {os.getloadavg()}")
    study = _study("morf_open_loop", args.points, args.duration, 0.1, 0.4)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        runs = {
            "serial": ("serial", {"workers": 1}),
            "1 worker": ("p1", {"workers": 1, "executor": "processes"}),
            "2 workers": ("p2", {"workers": 2}),
        }
        if not args.no_dask:
            runs["dask 2"] = ("dask", {"dask_local": 2})
        made: dict[str, list[Path]] = {name: [] for name in runs}

        def timed_run(name: str, folder: str, kw: dict):
            def run() -> float:
                path = tmp / f"{folder}{len(made[name])}"
                made[name].append(path)
                return _timed(study, path, **kw)

            return run

        # Interleaved rounds (the harness's; no warm-up: each run starts its own
        # workers), the fastest of each kept: other load on the machine only ever
        # slows a run down.
        m = harness.measure(
            {name: timed_run(name, *how) for name, how in runs.items()},
            args.repeats,
            warm=0,
            pairs=[("1 worker", "2 workers"), ("serial", "2 workers")]
            + ([("dask 2", "2 workers")] if "dask 2" in runs else []),
        )
        for name, paths in made.items():
            assert _rows(paths[0]) == _rows(made["serial"][0]), f"{name}: table differs"
        walls = {name: v["estimate"] for name, v in m["variants"].items()}
        print(
            f"\n{args.points}-point MORF sweep (morf_open_loop, {args.duration:g} s each, "
            f"fastest of {args.repeats}):"
        )
        harness.print_table(m, what="wall seconds of each study")
        print(
            f"  speed-up 2 workers / 1 worker: {walls['1 worker'] / walls['2 workers']:.2f} "
            "(target >= 1.8)"
        )
        print(f"  speed-up 2 workers / serial:   {walls['serial'] / walls['2 workers']:.2f}")
        if "dask 2" in walls:
            print(
                f"  Dask 2 / local 2 workers:      {walls['dask 2'] / walls['2 workers']:.2f} "
                "(target <= 1.15)"
            )
        print("  tables identical under every executor: yes")

        if args.big:
            res = subprocess.run(
                [sys.executable, "-c", BIG_CHILD, str(args.big), str(tmp / "big")],
                capture_output=True,
                text=True,
                check=True,
            )
            ok, failed, wall, rss = res.stdout.split()[-4:]
            print(
                f"\n{args.big}-point sweep of sled_light_none (0.1 s each), 2 workers: "
                f"{ok} ok, {failed} failed, {wall} s; parent peak RSS {rss} MB "
                "(target < 500)"
            )
    if args.cpu:
        _cpu_probe(args.cpu, args.repeats)


if __name__ == "__main__":
    main()
