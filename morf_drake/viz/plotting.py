"""Small helpers for writing matplotlib figures cheaply (headless, Agg).

Figures are made from :class:`matplotlib.figure.Figure` with an Agg canvas
rather than through pyplot: nothing is registered in pyplot's global state, so
nothing has to be closed and nothing leaks when a caller forgets to.

:func:`tight` lays a figure out once (``tight_layout``) and then removes the
placeholder layout engine that ``tight_layout`` leaves behind; with it in place
every ``savefig`` first draws the whole figure once more only to "lay it out"
again. :func:`save` writes PNG with a light zlib level (a few per cent larger
files, a fraction of the encoding time). :func:`decimate` thins a line with more
samples than the axes has pixels while keeping every bucket's minimum and
maximum, so spikes stay visible.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: zlib level of written PNGs (PIL's default is 6; 1–3 encode several times
#: faster for line plots at a few per cent more bytes).
PNG_COMPRESS_LEVEL = 3
#: Lines with more samples than this are thinned by :func:`decimate`
#: (about twice the pixel width of the widest figure written at its dpi).
MAX_LINE_POINTS = 4000


def new_figure(
    figsize: tuple[float, float], nrows: int = 1, *, dpi: float = 100.0, **subplot_kw
) -> tuple[Figure, list]:
    """A Figure (Agg canvas, not registered with pyplot) and its ``nrows`` × 1 axes.

    ``dpi``: the resolution the figure will be saved at. Layout at the save
    resolution lets the save reuse the text measurements of the layout pass
    (matplotlib caches them per renderer). ``subplot_kw`` goes to
    :meth:`Figure.subplots` (e.g. ``sharex=True``). Returns ``(figure, axes)``
    with ``axes`` always a list.
    """
    # matplotlib is heavy: loaded by the first figure, not by importing this module
    # (the command line, studies and learning import it without drawing).
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, 1, squeeze=False, **subplot_kw)[:, 0]
    return fig, list(axes)


def integer_ticks(axis) -> None:
    """Ticks at whole numbers only on ``axis`` (e.g. ``ax.xaxis``: iterations, counts)."""
    # matplotlib is heavy: loaded with the first figure (new_figure), never by importing this.
    from matplotlib.ticker import MaxNLocator

    axis.set_major_locator(MaxNLocator(integer=True))


def set_title(ax, label: str, **kwargs) -> None:
    """``ax.set_title(label, **kwargs)`` at ``y = 1`` (the top of the axes), fixed.

    matplotlib places an axes title automatically by default: before each
    layout and each draw it measures the bounding boxes of the axes' top-side
    ticks and labels to lift the title above them, which is about a fifth of
    the cost of a typical figure here. The figures of this package have no
    top-side ticks where this is used, so the automatic place is ``y = 1``
    anyway (same pixels); where an axes has a top axis (e.g. the frequency
    axis of a phi sweep), call ``ax.set_title`` and keep the automatic place.
    """
    ax.set_title(label, y=1.0, **kwargs)


def tight(fig: Figure) -> Figure:
    """``fig.tight_layout()`` once, leaving no layout engine that re-runs at save."""
    fig.tight_layout()
    fig.set_layout_engine(None)
    return fig


def save(fig: Figure, path: str | Path, *, dpi: float | None = None) -> Path:
    """Write ``fig`` to ``path`` (format from its suffix); returns the path.

    ``dpi``: the resolution written (None: the figure's). Text is measured at
    the resolution the figure was laid out at, so a figure laid out at one dpi
    and written at another keeps the layout of the first. PNGs use
    :data:`PNG_COMPRESS_LEVEL`.
    """
    path = Path(path)
    kw = {"pil_kwargs": {"compress_level": PNG_COMPRESS_LEVEL}} if path.suffix == ".png" else {}
    fig.savefig(path, dpi="figure" if dpi is None else dpi, **kw)
    return path


def step_changes(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The samples of a piecewise-constant ``y`` where it changes (and the first and last).

    ``ax.step(*step_changes(x, y), where="post")`` draws the same line as the
    full arrays.
    """
    x, y = np.asarray(x), np.asarray(y)
    if len(y) < 3:
        return x, y
    keep = np.ones(len(y), dtype=bool)
    keep[1:-1] = y[1:-1] != y[:-2]
    return x[keep], y[keep]


def decimate(
    x: np.ndarray, *ys: np.ndarray, max_points: int = MAX_LINE_POINTS
) -> tuple[np.ndarray, ...]:
    """``(x, *ys)`` thinned to at most about ``max_points`` samples, min/max preserving.

    Arrays with ``max_points`` samples or fewer are returned unchanged. Longer
    ones are cut into ``max_points // 2`` buckets of consecutive samples; of
    each bucket the samples at the minimum and the maximum of the first of
    ``ys`` are kept (in time order), so a line drawn through the result covers
    the same vertical extent in every pixel column as the full line. Every
    ``ys`` is sampled at the same indices (a mean and its band stay aligned).
    """
    x = np.asarray(x)
    n = len(x)
    if n <= max_points or not ys:
        return (x, *ys)
    ref = np.asarray(ys[0], dtype=float)
    size = -(-n // max(max_points // 2, 1))  # samples per bucket (ceil)
    rows = -(-n // size)
    padded = np.full(rows * size, np.nan)
    padded[:n] = ref
    padded = padded.reshape(rows, size)
    base = np.arange(rows) * size
    # NaNs (and the padding) never win: +inf for the minimum, -inf for the maximum.
    lo = base + np.argmin(np.where(np.isnan(padded), np.inf, padded), axis=1)
    hi = base + np.argmax(np.where(np.isnan(padded), -np.inf, padded), axis=1)
    idx = np.unique(np.concatenate([lo, hi, [0, n - 1]]))
    idx = idx[idx < n]
    return (x[idx], *(np.asarray(y)[idx] for y in ys))
