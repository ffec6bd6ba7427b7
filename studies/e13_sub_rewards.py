"""E13: what each behaviour's reward paid for, at the start of learning and at its end.

For every condition of an E13 results folder (``<condition>/seed_<k>/learning.csv``),
the mean over the seeds of the iteration's mean roll-out value of every
weighted sub-reward (``w_*``; the reward is ``w_distance`` minus the sum of
the others, ``morf_drake.learning.module_rewards``: a negative ``w_min_height``
or ``w_climb`` is a bonus), of the raw terms
behind them, and of the behaviour's own measure (``distance_on_pipe``,
``gap_cleared``, ``passed``), at iteration 0 (the base gait with the
module's weights at zero) and over the last ``--window`` iterations. A
reward that rises while the behaviour's measure does not shows which term
PIBB bought the rise with::

    python studies/e13_sub_rewards.py results/e13 [--window 10]

Prints one Markdown table per condition.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from morf_drake.learning.figures import per_iteration
from morf_drake.learning.table import LEARNING_CSV, read_learning_csv

#: Raw terms shown beside the weighted ones (when a run's learning.csv has them).
RAW_TERMS = ("distance", "instability", "slippage", "min_width", "min_height", "climb")
#: The behaviours' own measures (learning.csv columns).
MEASURES = ("distance_on_pipe", "gap_cleared", "passed", "fell_off", "fell", "final_x")


def condition_table(condition_dir: Path, window: int) -> list[str]:
    """The Markdown lines of one condition: quantity, iteration 0, final window, change."""
    runs = sorted(p for p in condition_dir.glob("seed_*") if (p / LEARNING_CSV).is_file())
    if not runs:
        return []
    tables = [read_learning_csv(r / LEARNING_CSV) for r in runs]
    columns = ["reward"]
    columns += [c for c in tables[0] if c.startswith("w_")]
    columns += [c for c in RAW_TERMS + MEASURES if c in tables[0]]
    lines = [
        f"#### {condition_dir.name} ({len(runs)} runs: {', '.join(r.name for r in runs)})",
        "",
        f"| quantity | iteration 0 | last {window} iterations | change |",
        "|---|---|---|---|",
    ]
    for c in columns:
        starts, ends = [], []
        for t in tables:
            if c not in t:
                continue
            _, curve = per_iteration(t, c, np.nanmean)
            starts.append(curve[0])
            ends.append(float(np.mean(curve[-window:])))
        if not starts:
            continue
        a, b = float(np.mean(starts)), float(np.mean(ends))
        lines.append(f"| {c} | {a:.3f} | {b:.3f} | {b - a:+.3f} |")
    return lines


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results", help="an E13 study's results folder")
    p.add_argument("--window", type=int, default=10, help="final iterations averaged")
    args = p.parse_args(argv)
    if args.window < 1:
        p.error(f"--window must be >= 1, got {args.window}")
    root = Path(args.results)
    found = False
    for d in sorted(x for x in root.iterdir() if x.is_dir()) if root.is_dir() else []:
        lines = condition_table(d, args.window)
        if lines:
            found = True
            print("\n".join(lines) + "\n")
    if not found:
        print(f"{root}: no <condition>/seed_<k>/{LEARNING_CSV}", flush=True)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
