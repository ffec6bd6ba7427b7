"""E14's figures along the course (Paper V Fig. 3C-D): tracking error and frequency against
the path position, the course's zones marked, mean ± SD over each condition's trials.

Reads an E14 results folder (``morf-drake study studies/e14_course.yaml --out DIR``:
``results.csv`` and ``timeseries/<point_id>.csv.gz``); writes
``DIR/figures/along_course.png``. Each trial's samples are binned by path
position (5 cm) and averaged in the bin; the bins are then averaged over the
trials. The zones (the wall's detour, the slow stretch, the steps) are those
of the bundled course (``morf_drake.robots.course.StepCourse``); Paper V's
nine snapshots are not placed (the paper gives no positions), the zone
boundaries stand for them.

Usage::

    python studies/e14_course_figures.py results/e14
"""

from __future__ import annotations

import csv
import gzip
import sys
import warnings
from pathlib import Path

import numpy as np

from morf_drake.robots.course import ZONE_COLORS, StepCourse
from morf_drake.viz.plotting import new_figure, save

BIN = 0.05
ROWS = (
    ("frequency_hz", "CPG frequency (Hz)"),
    ("tracking_error_filtered", "tracking error (rad)"),
)


def _trial(path: Path) -> dict[str, np.ndarray]:
    with gzip.open(path, "rt") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


def binned(table: dict, column: str, edges: np.ndarray) -> np.ndarray:
    """Mean of ``column`` in each path-position bin (NaN where the trial has no sample)."""
    s = table["path_position"]
    idx = np.digitize(s, edges) - 1
    out = np.full(len(edges) - 1, np.nan)
    for b in np.unique(idx[(idx >= 0) & (idx < len(out))]):
        out[b] = float(np.mean(table[column][idx == b]))
    return out


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print(__doc__.split("Usage::")[1].strip(), file=sys.stderr)
        return 2
    folder = Path(argv[0])
    rows = list(csv.DictReader((folder / "results.csv").open()))
    course = StepCourse()
    edges = np.arange(0.0, course.zones["steps"][1] + BIN, BIN)
    centres = (edges[:-1] + edges[1:]) / 2
    fig, axes = new_figure(figsize=(8, 5), nrows=2, sharex=True)
    for ax, (column, label) in zip(axes, ROWS, strict=True):
        for name, (lo, hi) in course.zones.items():
            ax.axvspan(lo, hi, color=ZONE_COLORS[name][:3], alpha=0.15, lw=0)
        for condition in sorted({r["condition"] for r in rows}):
            trials = [
                binned(_trial(folder / "timeseries" / f"{r['point_id']}.csv.gz"), column, edges)
                for r in rows
                if r["condition"] == condition and r["status"] == "ok"
            ]
            if not trials:
                continue
            stack = np.array(trials)
            with warnings.catch_warnings():  # bins no trial reached: NaN, as intended
                warnings.simplefilter("ignore", RuntimeWarning)
                mean, sd = np.nanmean(stack, axis=0), np.nanstd(stack, axis=0)
            line = ax.plot(centres, mean, label=f"{condition} (n={len(trials)})")[0]
            ax.fill_between(centres, mean - sd, mean + sd, color=line.get_color(), alpha=0.2)
        ax.set_ylabel(label)
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("path position (m); shaded: detour, slow stretch, steps")
    path = save(fig, folder / "figures" / "along_course.png")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
