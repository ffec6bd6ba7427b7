"""Matplotlib figures of runs (headless: the Agg backend)."""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from morf_drake.timing import hz_to_phi, phi_to_hz
from morf_drake.viz.plotting import decimate, new_figure, save, set_title, step_changes, tight

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Characters per line of the figure title (longer titles are wrapped).
TITLE_WIDTH = 80
#: Characters per line of a legend entry (longer labels are wrapped).
LEGEND_WIDTH = 26
#: Colour of the shaded block windows.
BLOCK_COLOUR = "0.6"
#: Resolution of the written PNG (8 in wide: 880 px).
DPI = 110
#: Colour of the event markers (vertical lines at the schedule's event times).
EVENT_COLOUR = "0.25"
#: Figure width (in): the axes, and the legends to the right of them.
FIGURE_WIDTH = 9.0


def overview_panels(table: Mapping[str, np.ndarray], *, walking: bool = True) -> list[str]:
    """The panels the overview draws for ``table``, top to bottom.

    ``phi`` (with a frequency axis), ``error`` (the tracking error fed to the
    adapter), ``current`` (the scheduled servo current limit, when it changes
    during the run), ``supply`` (the supply voltage, when it changes during
    the run), ``body`` (forward position, only for a robot that walks). A
    schedule that never changes during the run (its steps all after the end,
    or none) is not drawn: a flat line says nothing the title does not.
    """
    panels = []
    if "phi" in table:
        panels.append("phi")
    if "tracking_error" in table or "tracking_error_filtered" in table:
        panels.append("error")
    if "current_limit" in table and np.ptp(np.asarray(table["current_limit"])) > 0:
        panels.append("current")
    if "supply_voltage" in table and np.ptp(np.asarray(table["supply_voltage"])) > 0:
        panels.append("supply")
    if walking and "body_x" in table:
        panels.append("body")
    return panels


#: Per error form: (raw trace label, filtered trace label, y label).
_ERROR_LABELS = {
    # Papers I/II: e = A_expected − A_actual, signed (negative when the joint
    # swings wider than the forward model expects).
    "amplitude": (
        "before the low-pass",
        "A_expected − A_actual (fed to the adapter)",
        "amplitude error\nA_expected − A_actual (rad)",
    ),
    # Paper V: |forward model − actual| and its low-pass filtered mean.
    "forward_model": (
        "|expected − actual|",
        "low-pass filtered (fed to the adapter)",
        "forward-model error (rad)",
    ),
}


def _line(ax, t, y, **style) -> None:
    """``ax.plot`` of ``y`` over ``t``, thinned (min/max kept) when longer than the axes."""
    ax.plot(*decimate(t, np.asarray(y)), **style)


def _draw_error(ax, t, table, error: str, bias: float | None) -> None:
    raw_label, filtered_label, ylabel = _ERROR_LABELS[
        "amplitude" if error == "amplitude" else "forward_model"
    ]
    if "tracking_error" in table:
        _line(ax, t, table["tracking_error"], color="0.7", lw=0.6, label=raw_label)
    if "tracking_error_filtered" in table:
        _line(ax, t, table["tracking_error_filtered"], color="C3", label=filtered_label)
    if error == "amplitude":
        ax.axhline(0.0, color="0.4", lw=0.6)
    if bias is not None:
        # The learner steps on e = ε − β: φ falls while the filtered error is above β.
        ax.axhline(bias, color="C0", ls="--", lw=1.0, label=f"bias β = {bias:.3g} rad")
    ax.set_ylabel(ylabel)


def _legend_outside(ax, offset: float = 0.0) -> None:
    """The axes' legend to the right of it (``offset``: past a secondary axis, in axes widths)."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(
            handles,
            [_wrap(label) for label in labels],
            loc="upper left",
            bbox_to_anchor=(1.02 + offset, 1.0),
            borderaxespad=0.0,
            fontsize=7,
        )


def _wrap(label: str, width: int = LEGEND_WIDTH) -> str:
    return textwrap.fill(label, width)


def make_overview_figure(
    table: Mapping[str, np.ndarray],
    title: str = "",
    *,
    error: str = "forward_model",
    walking: bool = True,
    blocks: Sequence[tuple[str, float, float]] = (),
    events: Sequence[tuple[float, str]] = (),
    bias: float | None = None,
) -> Figure:
    """The overview figure of a run (see :func:`overview_panels` for the panels).

    ``title``: what ran (the run's own resolved values: see
    ``morf_drake.run.overview_title``). ``error``: the scenario's error form,
    ``forward_model`` or ``amplitude`` (labels the error panel for what it
    is). ``walking``: whether the robot moves over the ground (MORF on its
    stand and the GummiArm do not: no body position panel). ``blocks``:
    (body, start, end) windows in which a body is held, shaded on every panel
    (clipped to the logged time; a window after the end is not drawn).
    ``events``: (time, label) of the schedule's events (supply and current
    steps, module windows, policy swaps), marked by a vertical line on every
    panel and named in the top panel's legend. ``bias``: the learner's β
    (rad), drawn on the error panel, or None (no learner). Legends sit to the
    right of their panel, off the data. The figure is not registered with
    pyplot (nothing to close); lines longer than the axes is wide are thinned
    keeping each pixel column's minimum and maximum.
    """
    if error not in ("forward_model", "amplitude"):
        raise ValueError(f"error must be 'forward_model' or 'amplitude', got {error!r}")
    t = np.asarray(table["time"])
    panels = overview_panels(table, walking=walking)
    if not panels:
        raise ValueError("table has none of the columns the overview figure draws")
    t_end = float(t[-1]) if len(t) else 0.0
    t_start = float(t[0]) if len(t) else 0.0
    shown = [
        (body, max(start, t_start), min(end, t_end))
        for body, start, end in blocks
        if start < t_end and end > t_start
    ]
    marks = [(time, label) for time, label in events if t_start < time < t_end]
    fig, axes = new_figure((FIGURE_WIDTH, 2.2 * len(panels)), len(panels), dpi=DPI, sharex=True)
    for ax, panel in zip(axes, panels, strict=True):
        offset = 0.0
        if panel == "phi":
            _line(ax, t, table["phi"], color="C0")
            ax.set_ylabel("φ (rad/step)", color="C0")
            # Right axis: f = φ / (2π) · 60 Hz (one CPG step per controller tick).
            sec = ax.secondary_yaxis("right", functions=(phi_to_hz, hz_to_phi))
            sec.set_ylabel("f (Hz)")
            offset = 0.1  # the legend goes past the frequency axis
        elif panel == "error":
            _draw_error(ax, t, table, error, bias)
        elif panel == "current":
            ax.step(*step_changes(t, table["current_limit"]), where="post", color="C1")
            ax.set_ylabel("servo current\nlimit (A)")
        elif panel == "supply":
            _line(ax, t, table["supply_voltage"], color="C2")
            ax.set_ylabel("supply (V)")
        elif panel == "body":
            _line(ax, t, table["body_x"], color="C4")
            ax.set_ylabel("body x (m)")
        top = ax is axes[0]
        for i, (body, start, end) in enumerate(shown):
            ax.axvspan(
                start,
                end,
                color=BLOCK_COLOUR,
                alpha=0.25,
                lw=0,
                label=f"{body} blocked {start:g}–{end:g} s" if top and i < 3 else None,
            )
        for i, (time, label) in enumerate(marks):
            ax.axvline(
                time,
                color=EVENT_COLOUR,
                ls=":",
                lw=1.0,
                label=f"{time:g} s: {label}" if top and i < 6 else None,
            )
        ax.grid(alpha=0.3)
        _legend_outside(ax, offset)
    axes[-1].set_xlabel("time (s)")
    if len(t):
        axes[-1].set_xlim(t_start, t_end)
    if title:
        set_title(axes[0], textwrap.fill(title, TITLE_WIDTH), fontsize=9)
    return tight(fig)


def overview_figure(
    table: Mapping[str, np.ndarray],
    filename: str | Path,
    title: str = "",
    **options,
) -> Path:
    """Write :func:`make_overview_figure` (same ``options``) as a PNG; returns the path."""
    fig = make_overview_figure(table, title, **options)
    out = Path(filename)
    out.parent.mkdir(parents=True, exist_ok=True)
    save(fig, out)
    return out
