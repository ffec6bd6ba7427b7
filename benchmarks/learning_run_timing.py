"""Per-run learning timing: iterations, roll-outs, simulated and wall minutes of run folders.

For each learning run folder (``morf-drake learn ... --out RUN_DIR``: its
``learning.csv``, one row per roll-out with its ``wall_time``, and
``task.yaml``) prints one Markdown table row: the module learned, the
iterations in ``learning.csv`` of those the task plans (baseline included),
the roll-outs, the roll-out length, the simulated minutes (roll-outs ×
length), the summed roll-out wall time and the simulated-to-wall ratio of
that sum (one worker process's simulation speed, its Diagram build
included), and, from ``checkpoint.json``, the run's elapsed wall time and
its ratio (all workers together). The wall times are those of the machine
the run had: state its load beside them.

Usage::

    python benchmarks/learning_run_timing.py RUN_DIR [RUN_DIR ...]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from morf_drake.study.learning import run_timing
from morf_drake.study.spec import LearningStudyError

HEADER = (
    "| run | module | iterations (planned) | roll-outs | roll-out (s) | simulated (min) | "
    "roll-out wall, summed (min) | ratio | elapsed wall (min) | ratio, elapsed | workers |"
)


def table_row(t: dict, label: str) -> str:
    def opt(key, fmt):
        return format(t[key], fmt) if t.get(key) is not None else "—"

    cells = [
        label,
        t["module"] or "base",
        f"{t['iterations']} ({t['planned']})",
        str(t["rollouts"]),
        f"{t['rollout_duration']:g}",
        f"{t['simulated_min']:.1f}",
        f"{t['rollout_wall_min']:.1f}",
        f"{t['ratio']:.2f}",
        opt("elapsed_min", ".1f"),
        opt("elapsed_ratio", ".2f"),
        opt("workers", ""),
    ]
    return "| " + " | ".join(cells) + " |"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", metavar="RUN_DIR", help="learning run folders")
    args = p.parse_args(argv)
    rows = []
    for d in args.runs:
        try:
            t = run_timing(d)
        except (LearningStudyError, FileNotFoundError, KeyError) as e:
            print(f"{d}: error: {e}", file=sys.stderr)
            return 2
        rows.append(table_row(t, f"{Path(d).parent.name}/{Path(d).name}"))
    print(HEADER)
    print("|" + "---|" * HEADER.count(" | ") + "---|")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
