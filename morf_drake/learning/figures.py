"""Learning-curve and sub-reward figures from ``learning.csv`` (one or several runs)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def per_iteration(columns: dict, name: str, how=np.mean) -> tuple[np.ndarray, np.ndarray]:
    """(iterations, ``how`` of column ``name`` per iteration)."""
    it = columns["iteration"].astype(int)
    its = np.unique(it)
    return its, np.array([how(columns[name][it == i]) for i in its])


def curve_stats(runs: list[dict], name: str = "reward"):
    """Iterations and mean ± SD over runs of the per-iteration mean of ``name``."""
    curves = [per_iteration(r, name)[1] for r in runs]
    n = min(len(c) for c in curves)
    arr = np.array([c[:n] for c in curves])
    return np.arange(n), arr.mean(axis=0), arr.std(axis=0)


def learning_figures(csv_paths, out_dir, *, title: str = "", reference=None) -> list[Path]:
    """Write ``learning_curve.png`` and ``sub_rewards.png``; returns the paths.

    ``csv_paths``: one learning.csv or a list (repetitions: mean ± SD over them).
    ``reference``: optional list of (iterations, mean reward) curves drawn for
    comparison (e.g. the original learning logs).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from morf_drake.learning.runner import read_learning_csv

    paths = [csv_paths] if isinstance(csv_paths, str | Path) else list(csv_paths)
    runs = [read_learning_csv(p) for p in paths]
    out_dir = Path(out_dir)
    written = []
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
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
    ax.set_xlabel("iteration")
    ax.set_ylabel("reward")
    ax.set_title(title[:80] if title else "PIBB learning curve", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    p = out_dir / "learning_curve.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    written.append(p)

    subs = [c for c in runs[0] if c.startswith("w_")]
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for c in subs:
        its, mean, sd = curve_stats(runs, c)
        ax.plot(its, mean, label=c[2:])
        if len(runs) > 1:
            ax.fill_between(its, mean - sd, mean + sd, alpha=0.2)
    ax.set_xlabel("iteration")
    ax.set_ylabel("weighted sub-reward (mean of the roll-outs)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    p = out_dir / "sub_rewards.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    written.append(p)
    return written
