"""Learning-curve and sub-reward figures from ``learning.csv`` (one or several runs).

Figures are drawn with the package's Agg helpers (:mod:`morf_drake.viz.plotting`),
not through pyplot, and written as PNG at :data:`DPI`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from morf_drake.learning.table import read_learning_csv
from morf_drake.sample_stats import mean_sd_over
from morf_drake.viz.plotting import integer_ticks, new_figure, save, set_title, tight

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Resolution of the written figures (dots per inch).
DPI = 120
#: Resolution the figures are laid out at (matplotlib's default figure dpi; the
#: layout these figures have always had).
LAYOUT_DPI = 100


def per_iteration(columns: dict, name: str, how=np.mean) -> tuple[np.ndarray, np.ndarray]:
    """(iterations, ``how`` of column ``name`` per iteration)."""
    it = columns["iteration"].astype(int)
    its = np.unique(it)
    return its, np.array([how(columns[name][it == i]) for i in its])


def stack_curves(curves) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Iterations, mean and sample SD (ddof 1) over repetitions, and their count.

    ``curves``: one per-iteration curve per repetition; they are compared over
    the iterations every repetition ran (the shortest). A single repetition has
    SD NaN (no spread to show).
    """
    curves = [np.asarray(c, dtype=float) for c in curves]
    if not curves:
        raise ValueError("stack_curves: no curves")
    n = min(len(c) for c in curves)
    mean, sd, runs = mean_sd_over([c[:n] for c in curves])
    return np.arange(n), mean, sd, runs


def curve_stats(runs: list[dict], name: str = "reward"):
    """Iterations and mean ± SD (sample SD) over runs of the per-iteration mean of ``name``."""
    its, mean, sd, _ = stack_curves([per_iteration(r, name)[1] for r in runs])
    return its, mean, sd


#: Axis labels of the study figure's panels.
_STUDY_PANELS = {
    "reward": "reward",
    "distance": "distance (m)",
    "speed": "speed (m/s)",
    "cot": "CoT (pooled, log)",
}


def study_figure(curves: dict, path, *, title: str = "", reference=None) -> Path:
    """Every condition's mean ± SD over repetitions, one panel per quantity.

    ``curves``: condition → quantity → one per-iteration curve per repetition
    (as :func:`morf_drake.study.statistics.study_curves` returns); panels for the
    quantities of ``_STUDY_PANELS`` that every condition has. ``reference``:
    (iterations, mean reward) curves drawn grey in the reward panel.
    """
    panels = [q for q in _STUDY_PANELS if all(q in per_q for per_q in curves.values())]
    fig, axes = new_figure(
        (6.4, 2.2 * len(panels) + 0.6), len(panels), dpi=LAYOUT_DPI, sharex=True
    )
    for ax, q in zip(axes, panels, strict=True):
        if q == "reward":
            for k, (rit, rmean) in enumerate(reference or []):
                ax.plot(rit, rmean, color="0.6", lw=0.7, label="original logs" if not k else None)
        for k, (cond, per_q) in enumerate(curves.items()):
            its, mean, sd, n = stack_curves(per_q[q])
            ax.plot(
                its, mean, color=f"C{k}", lw=1.2, label=f"{cond} ({n})" if q == panels[0] else None
            )
            if n > 1:
                ax.fill_between(its, mean - sd, mean + sd, color=f"C{k}", alpha=0.2)
        ax.set_ylabel(_STUDY_PANELS[q], fontsize=8)
        if q == "cot":  # near-standing gaits have CoTs orders of magnitude above walking ones
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, title="condition (runs); band ± SD", title_fontsize=7)
    set_title(
        axes[0],
        (title + ": " if title else "") + "mean over seeds of the iteration's mean roll-out",
        fontsize=9,
    )
    axes[-1].set_xlabel("iteration")
    integer_ticks(axes[-1].xaxis)
    return _save(fig, path)


def learning_figures(csv_paths, out_dir, *, title: str = "", reference=None) -> list[Path]:
    """Write ``learning_curve.png`` and ``sub_rewards.png``; returns the paths.

    ``csv_paths``: one learning.csv or a list (repetitions: mean ± SD over them).
    ``reference``: optional list of (iterations, mean reward) curves drawn for
    comparison (e.g. the original learning logs).
    """
    paths = [csv_paths] if isinstance(csv_paths, str | Path) else list(csv_paths)
    runs = [read_learning_csv(p) for p in paths]
    out_dir = Path(out_dir)
    fig, (ax,) = new_figure((6.4, 3.8), dpi=LAYOUT_DPI)
    if len(runs) == 1:
        r = runs[0]
        its, mean = per_iteration(r, "reward")
        _, lo = per_iteration(r, "reward", np.min)
        _, hi = per_iteration(r, "reward", np.max)
        ax.fill_between(its, lo, hi, alpha=0.25, label="min–max of the roll-outs")
        ax.plot(its, mean, label="mean of the roll-outs")
        ax.plot(its, np.maximum.accumulate(hi), "--", lw=1, label="best so far")
    else:
        its, mean, sd = curve_stats(runs)
        ax.fill_between(its, mean - sd, mean + sd, alpha=0.25, label=f"± SD ({len(runs)} runs)")
        ax.plot(its, mean, label="mean reward")
    for k, (rit, rmean) in enumerate(reference or []):
        ax.plot(
            rit, rmean, color="0.5", lw=0.8, label="original learning logs" if k == 0 else None
        )
    set_title(ax, title[:80] if title else "PIBB learning curve", fontsize=9)
    written = [_save_curves(fig, ax, "reward", out_dir / "learning_curve.png")]

    subs = [c for c in runs[0] if c.startswith("w_")]
    fig, (ax,) = new_figure((6.4, 3.8), dpi=LAYOUT_DPI)
    for c in subs:
        its, mean, sd = curve_stats(runs, c)
        ax.plot(its, mean, label=c[2:])
        if len(runs) > 1:
            ax.fill_between(its, mean - sd, mean + sd, alpha=0.2)
    ylabel = "weighted sub-reward (mean of the roll-outs)"
    written.append(_save_curves(fig, ax, ylabel, out_dir / "sub_rewards.png"))
    return written


def _save(fig: Figure, path) -> Path:
    """Lay ``fig`` out and write it to ``path`` (PNG at :data:`DPI`); returns the path."""
    return save(tight(fig), path, dpi=DPI)


def _save_curves(fig: Figure, ax: Axes, ylabel: str, path) -> Path:
    """A per-iteration panel's labels, legend and grid, then :func:`_save`."""
    ax.set_xlabel("iteration")
    integer_ticks(ax.xaxis)  # iterations are whole numbers: no tick at 2.5
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)
