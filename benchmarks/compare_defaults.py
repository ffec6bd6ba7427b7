"""Headline metrics of every bundled scenario and the short E2–E7 studies, before vs after.

Two steps:

* ``collect OUT``: runs every bundled scenario (``morf-drake run``, each for
  its own duration capped at ``--max-duration``, default 45 s) and the short
  variants of E2–E7 (the commands the study files' comments give, the ones
  ``behaviour_checksums.py`` runs for E2–E4) into ``OUT``; with
  ``--pythonpath DIR`` the package is imported from ``DIR`` (e.g. an
  exported checkout of the commit before a change, ``git archive COMMIT |
  tar -x -C DIR``), so that the same script collects "before" and "after";
* ``compare BEFORE AFTER``: every number of each run's ``summary.json`` and
  every numeric cell of each study's ``results.csv`` (rows matched by their
  trial key), side by side, and whether it stays within the tolerance:
  ``|after − before| <= rel · |before| + abs`` (``--rel``, default the
  time-step study's 5 %; ``--abs``, default 1e-3 in the metric's own unit,
  for metrics that are near zero). Prints a Markdown table of the ones
  beyond it and a count; exit status 1 if any is beyond it.

Usage::

    python benchmarks/compare_defaults.py collect /tmp/after
    python benchmarks/compare_defaults.py collect /tmp/before --pythonpath /tmp/src_before
    python benchmarks/compare_defaults.py compare /tmp/before /tmp/after
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

from short_variants import SHORT_STUDIES

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"
SCENARIOS = ROOT / "diagrams"

#: Relative and absolute tolerance (the time-step study's 5 %; 1e-3 in the metric's unit).
REL_TOLERANCE = 0.05
ABS_TOLERANCE = 1e-3

#: results.csv columns that are not measurements (wall times, hosts) or name the trial.
VOLATILE = {"wall_time", "wall_s", "elapsed", "elapsed_s", "wall_seconds", "worker", "seconds"}


def _cli(args: list[str], pythonpath: str, log) -> int:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    cmd = [sys.executable, "-m", "morf_drake.cli", *args]
    print(" ".join(cmd), file=log, flush=True)
    return subprocess.run(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, cwd="/").returncode


def _duration(path: Path) -> float:
    for line in path.read_text().splitlines():
        if line.startswith("duration:"):
            return float(line.split(":", 1)[1].split("#")[0])
    return math.inf


def collect(out: Path, pythonpath: str, max_duration: float, only: list[str]) -> None:
    """Run every case into ``out`` (``runs/NAME``, ``studies/NAME``); ``cases.json`` says how."""
    out.mkdir(parents=True, exist_ok=True)
    cases: dict = {}
    with (out / "collect.log").open("a") as log:
        for path in sorted(SCENARIOS.glob("*.yaml")):
            name = path.stem
            if only and name not in only:
                continue
            duration = min(_duration(path), max_duration)
            args = ["run", name, "--out", str(out / "runs" / name), "--no-progress"]
            args += ["--duration", f"{duration:g}"]
            t0 = time.perf_counter()
            rc = _cli(args, pythonpath, log)
            cases[name] = {"args": args, "rc": rc, "wall_s": time.perf_counter() - t0}
            print(f"run {name} ({duration:g} s): exit {rc}", flush=True)
        for name, (study, sets) in SHORT_STUDIES.items():
            if only and name not in only:
                continue
            args = ["study", str(STUDIES / study), "--out", str(out / "studies" / name)]
            args += ["--workers", "1", "--no-progress"]
            for item in sets:
                args += ["--set", item]
            rc = _cli(args, pythonpath, log)
            cases[name] = {"args": args, "rc": rc}
            print(f"study {name} short: exit {rc}", flush=True)
    old = json.loads((out / "cases.json").read_text()) if (out / "cases.json").exists() else {}
    old.update(cases)
    (out / "cases.json").write_text(json.dumps(old, indent=1) + "\n")


def _numbers(summary: dict, prefix: str = "") -> dict[str, float]:
    """Every number of a summary.json (``{"value": x, "unit": u}`` read as x), by dotted key."""
    out: dict[str, float] = {}
    for key, value in summary.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict) and "value" in value:
            value = value["value"]
        if isinstance(value, bool):
            continue
        if isinstance(value, (int, float)):
            out[name] = float(value)
        elif isinstance(value, dict):
            out.update(_numbers(value, name + "."))
    return out


def _float(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _results(path: Path) -> dict[str, float]:
    """Numeric cells of a results.csv by ``row key / column`` (key: its non-numeric cells)."""
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    out: dict[str, float] = {}
    seen: dict[str, int] = {}
    for row in rows:
        key = "/".join(f"{k}={v}" for k, v in row.items() if _float(v) is None and v)
        for k in ("trial", "trial_id", "seed", "controller.phi0", "condition"):
            if k in row:
                key += f"/{k}={row[k]}"
        n = seen.get(key, 0)
        seen[key] = n + 1
        key = f"{key}#{n}" if n else key
        for col, v in row.items():
            x = _float(v) if v is not None else None
            if x is not None and col not in VOLATILE:
                out[f"{key}: {col}"] = x
    return out


def gather(folder: Path) -> dict[str, dict[str, float]]:
    """Per case (``run NAME`` / ``study NAME``), its numbers."""
    out = {}
    for summary in sorted((folder / "runs").glob("*/summary.json")):
        out[f"run {summary.parent.name}"] = _numbers(json.loads(summary.read_text()))
    for results in sorted((folder / "studies").glob("*/results.csv")):
        out[f"study {results.parent.name}"] = _results(results)
    return out


def compare(before: Path, after: Path, rel: float, abs_tol: float) -> int:
    a, b = gather(before), gather(after)
    beyond, total, missing = [], 0, []
    for case in sorted(a.keys() | b.keys()):
        if case not in a or case not in b:
            missing.append(case)
            continue
        for key in sorted(a[case].keys() & b[case].keys()):
            x, y = a[case][key], b[case][key]
            total += 1
            if math.isnan(x) and math.isnan(y):
                continue
            if not abs(y - x) <= rel * abs(x) + abs_tol:
                beyond.append((case, key, x, y))
    print(
        f"tolerance: |after - before| <= {rel:g} |before| + {abs_tol:g}; "
        f"{total} numbers in {len(a.keys() & b.keys())} cases; {len(beyond)} beyond it"
    )
    if missing:
        print(f"in one folder only: {', '.join(missing)}")
    if beyond:
        print("| case | metric | before | after | change |")
        print("|---|---|---|---|---|")
        for case, key, x, y in beyond:
            change = f"{100 * (y / x - 1):+.1f} %" if x else f"{y - x:+.3g}"
            print(f"| {case} | {key} | {x:.6g} | {y:.6g} | {change} |")
    per_case = {}
    for case, *_ in beyond:
        per_case[case] = per_case.get(case, 0) + 1
    for case in sorted(a.keys() & b.keys()):
        shared = len(a[case].keys() & b[case].keys())
        print(f"{case}: {shared} numbers, {per_case.get(case, 0)} beyond")
    return 1 if beyond else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    c = sub.add_parser("collect", help="run every case into a folder")
    c.add_argument("out")
    c.add_argument("--pythonpath", default="", help="import the package from this folder")
    c.add_argument("--max-duration", type=float, default=45.0)
    c.add_argument("--only", nargs="*", default=[], help="cases to run (scenario or e2..e7)")
    d = sub.add_parser("compare", help="compare two collected folders")
    d.add_argument("before")
    d.add_argument("after")
    d.add_argument("--rel", type=float, default=REL_TOLERANCE)
    d.add_argument("--abs", type=float, default=ABS_TOLERANCE)
    args = parser.parse_args(argv)
    if args.command == "collect":
        collect(Path(args.out), args.pythonpath, args.max_duration, args.only)
        return 0
    return compare(Path(args.before), Path(args.after), args.rel, args.abs)


if __name__ == "__main__":
    sys.exit(main())
