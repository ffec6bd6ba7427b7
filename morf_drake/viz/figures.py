"""Matplotlib figures of runs (headless: the Agg backend)."""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from morf_drake.timing import hz_to_phi, phi_to_hz
from morf_drake.viz.plotting import decimate, new_figure, save, step_changes, tight

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Characters per line of the figure title (longer titles are wrapped).
TITLE_WIDTH = 90
#: Colour of the shaded block windows.
BLOCK_COLOUR = "0.6"
#: Resolution of the written PNG (8 in wide: 880 px).
DPI = 110


def overview_panels(table: Mapping[str, np.ndarray], *, walking: bool = True) -> list[str]:
    """The panels the overview draws for ``table``, top to bottom.

    ``phi`` (with a frequency axis), ``error`` (the tracking error fed to the
    adapter), ``current`` (the scheduled servo current limit, when the run has
    a current schedule), ``supply`` (the supply voltage, when it changes
    during the run; a constant supply is not drawn), ``body`` (forward
    position, only for a robot that walks).
    """
    panels = []
    if "phi" in table:
        panels.append("phi")
    if "tracking_error" in table or "tracking_error_filtered" in table:
        panels.append("error")
    if "current_limit" in table:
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


def _draw_error(ax, t, table, error: str) -> None:
    raw_label, filtered_label, ylabel = _ERROR_LABELS[
        "amplitude" if error == "amplitude" else "forward_model"
    ]
    if "tracking_error" in table:
        _line(ax, t, table["tracking_error"], color="0.7", lw=0.6, label=raw_label)
    if "tracking_error_filtered" in table:
        _line(ax, t, table["tracking_error_filtered"], color="C3", label=filtered_label)
    if error == "amplitude":
        ax.axhline(0.0, color="0.4", lw=0.6)
    ax.set_ylabel(ylabel)
    ax.legend(loc="upper right", fontsize=8)


def make_overview_figure(
    table: Mapping[str, np.ndarray],
    title: str = "",
    *,
    error: str = "forward_model",
    walking: bool = True,
    blocks: Sequence[tuple[str, float, float]] = (),
) -> Figure:
    """The overview figure of a run (see :func:`overview_panels` for the panels).

    ``error``: the scenario's error form, ``forward_model`` or ``amplitude``
    (labels the error panel for what it is). ``walking``: whether the robot
    moves over the ground (MORF on its stand and the GummiArm do not: no body
    position panel). ``blocks``: (body, start, end) windows in which a body is
    held; they are shaded on every panel. The figure is not registered with
    pyplot (nothing to close); lines longer than the axes is wide are thinned
    keeping each pixel column's minimum and maximum.
    """
    if error not in ("forward_model", "amplitude"):
        raise ValueError(f"error must be 'forward_model' or 'amplitude', got {error!r}")
    t = np.asarray(table["time"])
    panels = overview_panels(table, walking=walking)
    if not panels:
        raise ValueError("table has none of the columns the overview figure draws")
    fig, axes = new_figure((8, 2.2 * len(panels)), len(panels), dpi=DPI, sharex=True)
    for ax, panel in zip(axes, panels, strict=True):
        if panel == "phi":
            _line(ax, t, table["phi"], color="C0")
            ax.set_ylabel("φ (rad/step)", color="C0")
            # Right axis: f ≈ φ · 60 / (2π) Hz (SPEC 1).
            sec = ax.secondary_yaxis("right", functions=(phi_to_hz, hz_to_phi))
            sec.set_ylabel("f (Hz)")
        elif panel == "error":
            _draw_error(ax, t, table, error)
        elif panel == "current":
            ax.step(*step_changes(t, table["current_limit"]), where="post", color="C1")
            ax.set_ylabel("servo current\nlimit (A)")
        elif panel == "supply":
            _line(ax, t, table["supply_voltage"], color="C2")
            ax.set_ylabel("supply (V)")
        elif panel == "body":
            _line(ax, t, table["body_x"], color="C4")
            ax.set_ylabel("body x (m)")
        for i, (body, start, end) in enumerate(blocks):
            ax.axvspan(
                start,
                end,
                color=BLOCK_COLOUR,
                alpha=0.25,
                lw=0,
                label=f"{body} blocked" if ax is axes[0] and i < 3 else None,
            )
        ax.grid(alpha=0.3)
    if blocks:
        axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    if title:
        axes[0].set_title(textwrap.fill(title, TITLE_WIDTH), fontsize=10)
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
