"""Ctrl-C (or SIGTERM) at N moments of a short sweep: never a ``.tmp`` left, never a wrong message.

Each repetition starts ``morf-drake sweep`` (12 points of 0.2 s on the light
sled, ``--workers 2``) in its own process group, waits a moment and sends
the signal to the whole group, as a terminal's Ctrl-C does. One
uninterrupted run is timed first: half the moments spread evenly over its
start-up (imports, checks, the workers' start, until the first point is in
the table), half over the rest (the points and the final write). Each
repetition checks the folder against the command's last line:

* no ``*.tmp`` file anywhere in the folder;
* "holds the N point(s)": ``results.csv`` has exactly N finished rows;
* "before any point finished": no ``results.csv``;
* "no outputs written": no folder (or an empty one);
* exit 0: every point is in the table.

Printed: one line per repetition (moment, exit status, rows, verdict) and
the count of disagreements. Exit status 0 when there is none.

Usage::

    python benchmarks/interrupt_loop.py            # 20 moments, SIGINT
    python benchmarks/interrupt_loop.py -n 20 --signal TERM

The machine's load shifts the moments: run it ``nice``d and say so.
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

POINTS = 12
SWEEP = [
    "sweep",
    "sled_light_none",
    "--axis",
    f"controller.phi0=linspace(0.1, 0.4, {POINTS})",
    "--duration",
    "0.2",
    "--set",
    "perturbations.current=[]",
    "--workers",
    "2",
    "--no-progress",
]


def _start(out: Path) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "morf_drake.cli", *SWEEP, "--out", str(out)]
    return subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        # A shell starts background jobs with SIGINT ignored, and an ignored
        # signal stays ignored in the child: give it back its default.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def _finished_rows(table: Path) -> int:
    with table.open(newline="") as f:
        return sum(1 for r in csv.DictReader(f) if r.get("status") in ("ok", "failed"))


def check(out: Path, rc: int, err: str) -> str:
    """'' when the folder agrees with the exit status and the last line; else why not."""
    tmp = list(out.rglob("*.tmp")) if out.exists() else []
    if tmp:
        return f"left {[p.name for p in tmp]}"
    table = out / "results.csv"
    last = err.strip().splitlines()[-1] if err.strip() else ""
    if rc == 0:
        n = _finished_rows(table) if table.is_file() else 0
        return "" if n == POINTS else f"exit 0 but {n} rows"
    if rc == 4 and table.is_file():
        with table.open(newline="") as f:
            errors = {r["error"] for r in csv.DictReader(f) if r["status"] == "failed"}
        return f"exit 4, failed points: {sorted(errors)}"
    if rc not in (130, 143):
        return f"exit {rc}: {last}"
    m = re.search(r"holds the (\d+) point", last)
    if m:
        if not table.is_file():
            return "says results.csv holds points; there is none"
        n = _finished_rows(table)
        return "" if n == int(m.group(1)) else f"says {m.group(1)} points, table has {n}"
    if "before any point finished" in last:
        return "" if not table.exists() else "says nothing written; results.csv exists"
    if "no outputs written" in last:
        return "" if not out.exists() or not any(out.iterdir()) else "says nothing; folder has"
    return f"unexpected last line: {last!r}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=20, help="moments (repetitions)")
    ap.add_argument("--signal", default="INT", choices=["INT", "TERM"])
    args = ap.parse_args()
    sig = signal.SIGINT if args.signal == "INT" else signal.SIGTERM
    with tempfile.TemporaryDirectory(prefix="interrupt-loop-") as tmp:
        t0 = time.monotonic()
        whole_out = Path(tmp) / "whole"
        proc = _start(whole_out)
        first = None
        while proc.poll() is None:
            if first is None and (whole_out / "results.csv").is_file():
                if _finished_rows(whole_out / "results.csv"):
                    first = time.monotonic() - t0
            time.sleep(0.02)
        whole = time.monotonic() - t0
        first = first if first is not None else 0.5 * whole
        print(
            f"uninterrupted run: {whole:.2f} s wall (first point at {first:.2f} s), "
            f"exit {proc.returncode}",
            flush=True,
        )
        # Half the moments in the start-up, half while the points run.
        half = args.n // 2
        moments = [first * (i + 0.5) / half for i in range(half)]
        moments += [
            first + 0.95 * (whole - first) * (i + 0.5) / (args.n - half)
            for i in range(args.n - half)
        ]
        bad = 0
        for i in range(args.n):
            out = Path(tmp) / f"run{i}"
            moment = moments[i]
            proc = _start(out)
            time.sleep(moment)
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                pass
            _, err = proc.communicate(timeout=120)
            why = check(out, proc.returncode, err)
            rows = _finished_rows(out / "results.csv") if (out / "results.csv").is_file() else 0
            bad += bool(why)
            verdict = "ok" if not why else "DISAGREES: " + why
            print(
                f"{i + 1:3d}  at {moment:6.2f} s  exit {proc.returncode:3d}  rows {rows:2d}  "
                f"{verdict}",
                flush=True,
            )
    print(f"{bad} of {args.n} moments disagree")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
