"""E14's figures along the course (Paper V Fig. 3C-D): tracking error and frequency against
the path position, the course's zones marked, mean ± SD over each condition's trials.

Reads an E14 results folder (``morf-drake study studies/e14_course.yaml --out DIR``:
``results.csv`` and ``timeseries/<point_id>.csv.gz``); writes
``DIR/figures/along_course.png`` and ``DIR/along_course.md``: the CPG
frequency and the raw tracking error (``tracking_error``: |c(n − d) − q(n)|
of BC0, no β, no filter) in each stretch of the course (the straight before
the wall, the detour, the slow stretch, the steps; the course's
``course_zone`` column): per trial the mean over the stretch's samples
after the hold, then mean ± SD over the trials that reached it. For the
figure each trial's samples are binned by path position (5 cm) and averaged
in the bin; the bins are then averaged over the trials. The zones (the
wall's detour, the slow stretch, the steps) are those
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


#: The stretches of the zone table: (label, course_zone index, path-position test).
STRETCHES = (
    ("straight (before the wall)", -1, lambda s, zones: s < zones["wall"][0]),
    ("detour (steering)", 0, None),
    ("slow stretch (servos -30 %)", 1, None),
    ("steps (climbing)", 2, None),
)


def zone_means(
    table: dict, zones: dict, column: str = "frequency_hz", hold: float = 1.0
) -> list[float]:
    """The trial's mean of ``column`` in each of :data:`STRETCHES` (NaN: not reached)."""
    keep = table["time"] >= hold
    out = []
    for _, index, test in STRETCHES:
        mask = keep & (table["course_zone"] == index)
        if test is not None:
            mask &= test(table["path_position"], zones)
        out.append(float(np.mean(table[column][mask])) if mask.any() else np.nan)
    return out


def zone_table(folder: Path, rows: list[dict], zones: dict, column: str = "frequency_hz") -> str:
    """Markdown: ``column`` per stretch and condition, mean ± SD (n reached)."""
    conditions = sorted({r["condition"] for r in rows})
    lines = [
        "| condition | " + " | ".join(label for label, _, _ in STRETCHES) + " |",
        "|---" * (len(STRETCHES) + 1) + "|",
    ]
    for condition in conditions:
        per_trial = np.array(
            [
                zone_means(
                    _trial(folder / "timeseries" / f"{r['point_id']}.csv.gz"), zones, column
                )
                for r in rows
                if r["condition"] == condition and r["status"] == "ok"
            ]
        ).reshape(-1, len(STRETCHES))
        cells = []
        for k in range(len(STRETCHES)):
            v = per_trial[:, k][~np.isnan(per_trial[:, k])]
            sd = float(np.std(v, ddof=1)) if v.size > 1 else 0.0
            cells.append(f"{np.mean(v):.4g} ± {sd:.2g} (n={v.size})" if v.size else "not reached")
        lines.append(f"| {condition} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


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
    text = "".join(
        f"{title} per stretch of the course: per trial the mean after the hold, then mean ±"
        " SD over the trials that reached the stretch.\n\n"
        f"{zone_table(folder, rows, course.zones, c)}\n"
        for c, title in (
            ("frequency_hz", "CPG frequency (Hz)"),
            ("tracking_error", "Raw tracking error of BC0 (rad)"),
        )
    )
    (folder / "along_course.md").write_text(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
