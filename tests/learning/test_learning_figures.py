"""Learning-curve figures: the iteration axis has whole-number ticks only."""

import csv

import numpy as np
import pytest

from morf_drake.learning import figures


def _learning_csv(path, iterations=4, rollouts=3):
    rng = np.random.default_rng(1)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["iteration", "index", "sigma", "reward", "w_distance", "status"])
        for it in range(iterations):
            for k in range(rollouts):
                w.writerow([it, k, 0.02, it + rng.normal(), rng.normal(), "ok"])
    return path


@pytest.fixture
def saved(monkeypatch):
    """The figures ``figures`` writes, kept instead of written."""
    kept = []

    def keep(fig, path, **_kw):
        kept.append(fig)
        return path

    monkeypatch.setattr(figures, "save", keep)
    return kept


def _iteration_ticks(fig):
    ax = fig.axes[-1]
    fig.canvas.draw()
    lo, hi = ax.get_xlim()
    return [t for t in ax.get_xticks() if lo <= t <= hi]


def test_learning_curves_have_integer_iteration_ticks(tmp_path, saved):
    # 4 iterations (0–3): matplotlib's default ticks would be 0, 0.5, 1, ... 3.
    figures.learning_figures(_learning_csv(tmp_path / "learning.csv"), tmp_path)
    assert len(saved) == 2
    for fig in saved:
        ticks = _iteration_ticks(fig)
        assert len(ticks) >= 2 and all(float(t).is_integer() for t in ticks), ticks


def test_study_figure_has_integer_iteration_ticks(tmp_path, saved):
    curves = {"A": {"reward": [np.array([0.0, 1.0, 1.5, 2.0])] * 2}}
    figures.study_figure(curves, tmp_path / "s.png")
    ticks = _iteration_ticks(saved[0])
    assert len(ticks) >= 2 and all(float(t).is_integer() for t in ticks), ticks
