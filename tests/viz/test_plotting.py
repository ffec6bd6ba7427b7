"""The cheap-figure helpers: thinning keeps what a reader sees, one layout pass, no pyplot."""

import matplotlib.pyplot as plt
import numpy as np
from PIL import Image

from morf_drake.viz.figures import DPI, FIGURE_WIDTH, make_overview_figure, overview_figure
from morf_drake.viz.plotting import (
    MAX_LINE_POINTS,
    decimate,
    new_figure,
    save,
    set_title,
    step_changes,
    tight,
)


def test_decimate_keeps_short_lines_and_every_bucket_extreme_of_long_ones():
    t = np.linspace(0.0, 100.0, 100_001)
    y = np.sin(t)
    y[5003], y[77_777] = 9.0, -9.0  # one-sample spikes
    band = 2.0 * y
    short = decimate(t[:100], y[:100], band[:100])
    expected = (t[:100], y[:100], band[:100])
    assert all(np.array_equal(a, b) for a, b in zip(short, expected, strict=True))

    tx, yx, bx = decimate(t, y, band)
    assert len(tx) <= MAX_LINE_POINTS + 2
    assert tx[0] == t[0] and tx[-1] == t[-1]
    assert np.all(np.diff(tx) > 0)
    assert yx.max() == 9.0 and yx.min() == -9.0
    # Other lines are sampled at the same instants (a band stays on its mean).
    assert np.array_equal(bx, 2.0 * yx)
    # Every stretch of max_points/2 buckets keeps its own extremes.
    size = -(-len(t) // (MAX_LINE_POINTS // 2))
    for k in (0, 17, 1000):
        seg = slice(k * size, (k + 1) * size)
        inside = (tx >= t[seg][0]) & (tx <= t[seg][-1])
        assert yx[inside].max() == y[seg].max() and yx[inside].min() == y[seg].min()


def test_decimate_ignores_nans_in_the_reference_line():
    t = np.arange(50_000.0)
    y = np.cos(t / 1000.0)
    y[:20_000] = np.nan
    tx, yx = decimate(t, y)
    assert np.nanmax(yx) == np.nanmax(y) and np.nanmin(yx) == np.nanmin(y)
    assert len(tx) <= MAX_LINE_POINTS + 2


def test_step_changes_draws_the_same_steps():
    t = np.arange(10.0)
    y = np.array([1, 1, 1, 2, 2, 2, 2, 1, 1, 1.0])
    tx, yx = step_changes(t, y)
    assert tx.tolist() == [0.0, 3.0, 7.0, 9.0] and yx.tolist() == [1.0, 2.0, 1.0, 1.0]
    # Value at any time (where="post") is unchanged.
    probe = np.linspace(0.0, 9.0, 91)
    full = y[np.searchsorted(t, probe, side="right") - 1]
    thin = yx[np.searchsorted(tx, probe, side="right") - 1]
    assert np.array_equal(full, thin)


def test_figures_are_not_pyplot_figures_and_save_without_a_second_layout(tmp_path):
    before = plt.get_fignums()
    fig, axes = new_figure((4, 3), 2, dpi=90, sharex=True)
    axes[0].plot([0, 1], [0, 1])
    axes[1].set_xlabel("time (s)")
    tight(fig)
    draws = []
    fig.canvas.mpl_connect("draw_event", lambda event: draws.append(event))
    path = save(fig, tmp_path / "a.png")
    assert plt.get_fignums() == before
    assert len(draws) == 1
    assert Image.open(path).size == (360, 270)


def test_overview_of_a_long_run_is_thinned_but_keeps_its_spike(tmp_path):
    t = np.arange(0.0, 600.0, 1 / 60)
    err = np.abs(np.sin(t))
    err[20_000] = 5.0
    table = {"time": t, "phi": np.full_like(t, 0.1), "tracking_error": err}
    fig = make_overview_figure(table, "long run")
    assert fig.get_layout_engine() is None  # laid out once, not again at save
    lines = [ln for ax in fig.axes for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
    assert lines and all(len(ln.get_xdata()) <= MAX_LINE_POINTS + 2 for ln in lines)
    raw = next(ln for ln in lines if ln.get_label() == "|expected − actual|")
    assert max(raw.get_ydata()) == 5.0
    out = overview_figure(table, tmp_path / "overview.png", "long run")
    assert Image.open(out).size == (int(FIGURE_WIDTH * DPI), int(2.2 * 2 * DPI))


def _title_pixels(tmp_path, name, place, top_axis=False):
    fig, (ax,) = new_figure((4.0, 3.0))
    ax.plot([0, 1, 2], [0, 1, 0])
    if top_axis:
        ax.secondary_xaxis("top").set_xlabel("frequency (Hz)")
    place(ax, "a title, wrapped\nover two lines", fontsize=9)
    tight(fig)
    return np.asarray(Image.open(save(fig, tmp_path / f"{name}.png")))


def test_fixed_title_draws_the_automatic_titles_pixels_without_a_top_axis(tmp_path):
    auto = _title_pixels(tmp_path, "auto", lambda ax, t, **k: ax.set_title(t, **k))
    fixed = _title_pixels(tmp_path, "fixed", set_title)
    assert np.array_equal(auto, fixed)
    # With a top axis the automatic place differs (lifted above it): there the
    # figures keep matplotlib's placement.
    auto_top = _title_pixels(tmp_path, "auto_top", lambda ax, t, **k: ax.set_title(t, **k), True)
    fixed_top = _title_pixels(tmp_path, "fixed_top", set_title, True)
    assert not np.array_equal(auto_top, fixed_top)
