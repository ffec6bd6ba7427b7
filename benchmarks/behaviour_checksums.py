"""Checksums of what the toolkit computes, to show a change of structure changed no behaviour.

Runs a fixed set of cases through the command line (and one module scenario
through the Python API) and prints, per output file, a SHA-256 of its
content with what legitimately differs between two runs taken out: wall
times, dates, host names, versions and output paths. ``--record FILE``
writes the checksums as JSON; ``--compare FILE`` runs again and prints
``same`` or ``DIFFERENT`` per file, exiting 1 if any differs.

Cases (each as the test suite's short variants run them):

* runs: ``quickstart`` (30 s), ``morf_supply_drop_dl`` and
  ``morf_supply_drop_afdc`` (12 s), ``morf_reference_policy`` (5 s):
  ``timeseries.csv``, ``summary.json``, ``scenario.yaml``;
* a module scenario: MORF with the bundled learned base, the obstacle
  module and the 0.04 m plate, 4 s: its logged table and summary metrics;
* studies: E2, E3, E4 short variants: ``results.csv``, ``report.md``;
* learning: ``base_walking`` short (3 iterations of 2 roll-outs):
  ``learning.csv``, ``policy.json``; the E8 learning study short (1 seed):
  ``summary.csv``, ``curves.csv``, ``report.md``.

Usage::

    python benchmarks/behaviour_checksums.py --record before.json
    python benchmarks/behaviour_checksums.py --compare before.json
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import io
import json
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from short_variants import E2, E3, E4

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"

#: Columns that hold wall-clock figures (they differ between any two runs).
VOLATILE_COLUMNS = {"wall_time", "wall_s", "elapsed", "elapsed_s", "wall_seconds", "worker"}
#: Lines of text outputs that hold wall-clock figures, dates or paths.
VOLATILE_LINE = re.compile(
    r"\bwall\b|wall[-_ ]time|\d{4}-\d\d-\d\dT|/tmp/|morf-drake \d|drake \d",
    re.IGNORECASE,
)

LEARN = [
    "pibb.iterations=2",
    "pibb.rollouts=2",
    "rollout.duration=1.6",
    "rollout.hold_time=0.5",
    "reward.start=0.8",
    "rollout.set=[robot.time_step=0.008]",
]
E8 = ["pibb.iterations=1", "pibb.rollouts=2", "rollout.hold_time=0.5", "reward.start=0.8"]
E8 += ["rollout.duration=1.2"]


def _sets(items):
    out = []
    for s in items:
        out += ["--set", s]
    return out


#: name -> (command-line arguments after ``morf-drake``, files to hash)
CLI_CASES: dict[str, tuple[list[str], list[str]]] = {
    "quickstart": (["run", "quickstart", "--no-progress"], ["timeseries.csv", "summary.json"]),
    "dl": (
        ["run", "morf_supply_drop_dl", "--duration", "12", "--no-progress"],
        ["timeseries.csv", "summary.json", "scenario.yaml"],
    ),
    "afdc": (
        ["run", "morf_supply_drop_afdc", "--duration", "12", "--no-progress"],
        ["timeseries.csv", "summary.json", "scenario.yaml"],
    ),
    "reference_policy": (
        ["run", "morf_reference_policy", "--duration", "5", "--no-progress"],
        ["timeseries.csv", "summary.json", "scenario.yaml"],
    ),
    "e2_short": (
        ["study", str(STUDIES / "e2_frequency_sweep.yaml"), "--workers", "1", "--no-progress"]
        + _sets(E2),
        ["results.csv", "report.md"],
    ),
    "e3_short": (
        ["study", str(STUDIES / "e3_dil_convergence.yaml"), "--workers", "1", "--no-progress"]
        + _sets(E3),
        ["results.csv", "report.md"],
    ),
    "e4_short": (
        ["study", str(STUDIES / "e4_mechanism_comparison.yaml"), "--workers", "1"]
        + ["--no-progress"]
        + _sets(E4),
        ["results.csv", "report.md"],
    ),
    "base_walking_short": (
        ["learn", "base_walking", "--workers", "1", "--no-progress"] + _sets(LEARN),
        ["learning.csv", "policy.json"],
    ),
    "e8_short": (
        ["learn", str(STUDIES / "e8_encodings.yaml"), "--workers", "1", "--seeds", "1"]
        + ["--no-progress"]
        + _sets(E8),
        ["summary.csv", "curves.csv", "report.md"],
    ),
}

#: The module scenario, run through the Python API in a child process; it
#: writes table.csv and summary.json into the folder given as argv[1].
MODULE_CASE = r"""
import importlib, json, sys
from pathlib import Path
import numpy as np
out = Path(sys.argv[1]); out.mkdir(parents=True, exist_ok=True)

def first(name, *modules):  # the same function where the package keeps it now, or kept before
    for m in modules:
        try:
            return getattr(importlib.import_module(m), name)
        except (ImportError, AttributeError):
            pass
    raise ImportError(name)

summarize = first("summarize", "morf_drake.metrics")
simulate = first("simulate", "morf_drake.simulation", "morf_drake.run")
environment = first("environment", "morf_drake.robots.scenes", "morf_drake.learning.environments")
policy = first("resolve_policy_name", "morf_drake.policy.names", "morf_drake.learning.module_task")
base = str(policy("base_walking_s1"))
try:  # one builder: the scenes and the module sensing are sections of build_scenario
    scenario = first("module_scenario", "morf_drake.build_modules")
    sensing = first("ModuleSensing", "morf_drake.build_modules")
    build = first("build_scenario", "morf_drake.build")
    built = build(
        scenario(4.0, policy_file=base),
        scenes=environment("plate", height=0.04),
        sensing=sensing(),
        modules=["obstacle"],
    )
except ImportError:
    scenario = first("module_scenario", "morf_drake.learning.module_diagram")
    build = first("build_module_scenario", "morf_drake.learning.module_diagram")
    built = build(scenario(4.0, policy_file=base), environment("plate", height=0.04), ["obstacle"])
table = simulate(built)
names = sorted(table)
with (out / "table.csv").open("w") as f:
    f.write(",".join(names) + "\n")
    np.savetxt(f, np.column_stack([np.asarray(table[n]) for n in names]), delimiter=",",
               fmt="%.17g")
m = summarize(table, skip_time=1.0)
(out / "summary.json").write_text(json.dumps(m, sort_keys=True, default=str))
"""


def normalised_csv(text: str) -> str:
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return ""
    keep = [i for i, h in enumerate(rows[0]) if h not in VOLATILE_COLUMNS]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for r in rows:
        w.writerow([r[i] for i in keep if i < len(r)])
    return buf.getvalue()


def normalised_text(text: str) -> str:
    return "\n".join(line for line in text.splitlines() if not VOLATILE_LINE.search(line))


def normalised_json(text: str) -> str:
    def walk(v):
        if isinstance(v, dict):
            return {
                k: walk(x)
                for k, x in v.items()
                if not VOLATILE_LINE.search(k) and k not in VOLATILE_COLUMNS
            }
        if isinstance(v, list):
            return [walk(x) for x in v]
        return v

    return json.dumps(walk(json.loads(text)), sort_keys=True)


def digest(path: Path) -> str:
    text = path.read_text()
    if path.suffix == ".csv":
        text = normalised_csv(text)
    elif path.suffix == ".json":
        text = normalised_json(text)
    else:
        text = normalised_text(text)
    return hashlib.sha256(text.encode()).hexdigest()


def _morf_drake() -> list[str]:
    return [sys.executable, "-c", "import sys; from morf_drake.cli import main; sys.exit(main())"]


def run_case(name: str, scratch: Path) -> dict[str, str]:
    out = scratch / name
    if name == "module":
        argv = [sys.executable, "-c", MODULE_CASE, str(out)]
        files = ["table.csv", "summary.json"]
    else:
        args, files = CLI_CASES[name]
        argv = [*_morf_drake(), *args, "--out", str(out)]
    proc = subprocess.run(argv, capture_output=True, text=True, cwd=scratch)
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout)[-2000:]
        raise RuntimeError(f"{name}: exit {proc.returncode}\n{tail}")
    return {f"{name}/{f}": digest(out / f) for f in files}


def run_all(names: list[str], workers: int, keep: str = "") -> dict[str, str]:
    with tempfile.TemporaryDirectory() as d:
        scratch = Path(keep) if keep else Path(d)
        scratch.mkdir(parents=True, exist_ok=True)
        with ThreadPoolExecutor(workers) as pool:
            parts = list(pool.map(lambda n: run_case(n, scratch), names))
    result: dict[str, str] = {}
    for p in parts:
        result.update(p)
    return result


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--record", metavar="FILE", help="write the checksums to FILE (JSON)")
    g.add_argument("--compare", metavar="FILE", help="compare with the checksums in FILE")
    p.add_argument("--cases", nargs="+", default=[*CLI_CASES, "module"], help="cases to run")
    p.add_argument("--workers", type=int, default=2, help="cases run at once (default 2)")
    p.add_argument("--keep", metavar="DIR", default="", help="keep the outputs in DIR")
    args = p.parse_args(argv)
    got = run_all(args.cases, args.workers, args.keep)
    if args.record:
        Path(args.record).write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
        for k, v in sorted(got.items()):
            print(f"{k:40s} {v[:16]}")
        print(f"{len(got)} checksums written to {args.record}")
        return 0
    want = json.loads(Path(args.compare).read_text())
    bad = 0
    for k in sorted(set(want) | set(got)):
        if k not in got or k not in want:
            if any(k.startswith(c + "/") for c in args.cases):
                print(f"{k:40s} MISSING")
                bad += 1
            continue
        same = want[k] == got[k]
        bad += not same
        print(f"{k:40s} {'same' if same else 'DIFFERENT'}")
    print(f"{len(got) - bad} same, {bad} different")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
