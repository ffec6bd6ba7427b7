"""Run the same tests N times, each in a fresh pytest process; count passes and time them.

Each repetition is one ``python -m pytest -q -p no:randomly NODE...`` process
(its own interpreter, Meshcat servers, Chromium runs), killed with its whole
process group when it outlives ``--timeout`` (counted as *hung*). Per test
node, the outcome and duration of each repetition are read from pytest's
JUnit XML. Printed: per repetition one line (wall time, counts); then per
test node passed/failed/skipped/hung out of N and the median and max of its
duration (setup + call + teardown); and a JSON file if ``--json`` is given.

The machine's load is not controlled: run it ``nice``d beside other work
and say so with the figures, or start busy loops beside it with ``--load K``
(K processes spinning at nice 19 while the loop runs) to see a flake that
only shows under load.

Usage::

    python benchmarks/flake_loop.py -n 20 tests/viz/test_html_replay.py
    python benchmarks/flake_loop.py -n 50 --load 2 \\
        "tests/interactive/test_session.py::test_sigint_ends_the_cli_session_and_writes_the_outputs"
    python benchmarks/flake_loop.py -n 5 --pytest-args="-n 2" tests/viz

Exit status 0 when every repetition passed, 1 otherwise. (Not one of
``morf-drake bench``'s speed benchmarks: it needs the test nodes to run.)
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import signal
import statistics
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _spin() -> None:  # pragma: no cover - a busy loop in a child process
    os.nice(19)
    while True:
        pass


def _junit_outcomes(path: Path) -> dict[str, tuple[str, float]]:
    """{node id: (outcome, seconds)} from a JUnit XML file written by pytest."""
    outcomes: dict[str, tuple[str, float]] = {}
    if not path.is_file() or path.stat().st_size == 0:
        return outcomes
    for case in ET.parse(path).getroot().iter("testcase"):
        module = case.get("classname", "")
        # pytest writes "tests.viz.test_x" (or "tests.viz.test_x.TestClass").
        parts = module.split(".")
        for k in range(len(parts), 0, -1):
            candidate = ROOT / Path(*parts[:k]).with_suffix(".py")
            if candidate.is_file():
                node = "/".join(parts[:k]) + ".py::" + "::".join([*parts[k:], case.get("name")])
                break
        else:
            node = f"{module}::{case.get('name')}"
        outcome = "passed"
        for child in case:
            if child.tag in ("failure", "error"):
                outcome = "failed"
            elif child.tag == "skipped" and outcome == "passed":
                outcome = "skipped"
        seconds = float(case.get("time", "nan"))
        if node in outcomes:
            # A test with an error in teardown appears twice: keep the worse outcome.
            old, old_s = outcomes[node]
            outcome = old if old == "failed" else outcome
            seconds = max(seconds, old_s)
        outcomes[node] = (outcome, seconds)
    return outcomes


def run_once(nodes, pytest_args, timeout, log_dir: Path, k: int):
    """One pytest process; returns (status, wall s, {node: (outcome, s)}, log path)."""
    junit = log_dir / f"run{k:03d}.xml"
    log = log_dir / f"run{k:03d}.log"
    cmd = [
        sys.executable,
        "-m",
        "pytest",
        "-q",
        "-p",
        "no:randomly",
        "-p",
        "no:cacheprovider",
        f"--junitxml={junit}",
        *pytest_args,
        *nodes,
    ]
    start = time.monotonic()
    with open(log, "wb") as f:
        proc = subprocess.Popen(
            cmd,
            cwd=ROOT,
            stdin=subprocess.DEVNULL,
            stdout=f,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        try:
            rc = proc.wait(timeout=timeout)
            status = "passed" if rc == 0 else "failed"
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            status = "hung"
    wall = time.monotonic() - start
    # Anything the run left behind in its session (a Chromium, a CLI child) goes too.
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    return status, wall, _junit_outcomes(junit), log


def main(arguments: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("nodes", nargs="+", help="pytest node ids or files")
    p.add_argument("-n", "--runs", type=int, default=20, help="repetitions (default 20)")
    p.add_argument("--timeout", type=float, default=600.0, help="s per repetition (default 600)")
    p.add_argument("--pytest-args", default="-n 0", help='extra pytest arguments (default "-n 0")')
    p.add_argument("--load", type=int, default=0, help="busy-loop processes beside the runs")
    p.add_argument("--json", type=Path, help="write the per-run results here")
    p.add_argument("--logs", type=Path, help="keep each run's log and JUnit XML in this folder")
    p.add_argument("--stop-on-fail", action="store_true", help="stop at the first failing run")
    args = p.parse_args(arguments)
    if args.runs < 1:
        p.error(f"--runs must be >= 1, got {args.runs}")
    if args.timeout <= 0:
        p.error(f"--timeout must be > 0, got {args.timeout}")
    if args.load < 0:
        p.error(f"--load must be >= 0, got {args.load}")
    pytest_args = shlex.split(args.pytest_args)
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        # A shell's background job: give the runs Ctrl-C as in a terminal
        # (SIG_IGN would pass on through exec; a caught signal resets to default).
        signal.signal(signal.SIGINT, signal.default_int_handler)

    import multiprocessing

    spinners = [multiprocessing.Process(target=_spin, daemon=True) for _ in range(args.load)]
    for s in spinners:
        s.start()
    runs = []
    per_node: dict[str, list[tuple[str, float]]] = {}
    tmp = None
    if args.logs is None:
        tmp = tempfile.TemporaryDirectory(prefix="flake-loop-")
        log_dir = Path(tmp.name)
    else:
        log_dir = args.logs
        log_dir.mkdir(parents=True, exist_ok=True)
    try:
        for k in range(1, args.runs + 1):
            status, wall, outcomes, log = run_once(
                args.nodes, pytest_args, args.timeout, log_dir, k
            )
            counts = {
                o: sum(1 for v, _ in outcomes.values() if v == o)
                for o in ("passed", "failed", "skipped")
            }
            runs.append({"run": k, "status": status, "wall_s": wall, **counts})
            for node, result in outcomes.items():
                per_node.setdefault(node, []).append(result)
            line = (
                f"run {k:3d}/{args.runs}: {status:6s} {wall:7.1f} s  "
                f"({counts['passed']} passed, {counts['failed']} failed, "
                f"{counts['skipped']} skipped)"
            )
            print(line, flush=True)
            if status != "passed":
                tail = log.read_text(errors="replace").strip().splitlines()[-30:]
                print("    " + "\n    ".join(tail), flush=True)
                if args.stop_on_fail:
                    break
    finally:
        for s in spinners:
            s.terminate()
        if tmp is not None:
            tmp.cleanup()

    done = len(runs)
    ok = sum(r["status"] == "passed" for r in runs)
    hung = sum(r["status"] == "hung" for r in runs)
    walls = [r["wall_s"] for r in runs]
    print()
    print(
        f"runs: {ok}/{done} passed, {hung} hung; wall per run median "
        f"{statistics.median(walls):.1f} s, max {max(walls):.1f} s"
    )
    print(f"command: pytest -q -p no:randomly {' '.join(pytest_args)} {' '.join(args.nodes)}")
    width = max((len(n) for n in per_node), default=10)
    print(f"\n{'test':<{width}}  passed  failed  skipped  missing  median s   max s")
    for node, results in sorted(per_node.items()):
        n_ok = sum(o == "passed" for o, _ in results)
        n_fail = sum(o == "failed" for o, _ in results)
        n_skip = sum(o == "skipped" for o, _ in results)
        secs = [s for _, s in results]
        print(
            f"{node:<{width}}  {n_ok:3d}/{done:<3d} {n_fail:5d}  {n_skip:7d}  "
            f"{done - len(results):7d}  {statistics.median(secs):8.2f}  {max(secs):6.2f}"
        )
    if args.json is not None:
        args.json.write_text(
            json.dumps(
                {
                    "command": args.nodes,
                    "pytest_args": pytest_args,
                    "load": args.load,
                    "runs": runs,
                    "tests": per_node,
                },
                indent=2,
            )
        )
    return 0 if ok == done else 1


if __name__ == "__main__":
    sys.exit(main())
