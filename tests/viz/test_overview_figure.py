"""The overview figure says what ran: panels, event markers, the bias β, legends off the data."""

import numpy as np
import pytest

from morf_drake.viz.figures import EVENT_COLOUR, make_overview_figure, overview_panels


def _table(duration=10.0, **columns):
    t = np.linspace(0.0, duration, int(duration * 60) + 1)
    table = {
        "time": t,
        "phi": 0.3 - 0.01 * t,
        "tracking_error": 0.05 + 0.01 * np.sin(t),
        "tracking_error_filtered": 0.05 + 0.005 * np.sin(t),
        "body_x": 0.05 * t,
    }
    for name, f in columns.items():
        table[name] = f(t)
    return table


def _event_lines(ax):
    return [ln for ln in ax.get_lines() if ln.get_color() == EVENT_COLOUR]


def test_a_schedule_that_never_changes_during_the_run_gets_no_panel():
    flat = _table(
        current_limit=lambda t: np.full_like(t, 2.0), supply_voltage=lambda t: 0 * t + 15
    )
    assert overview_panels(flat) == ["phi", "error", "body"]
    stepped = _table(current_limit=lambda t: np.where(t < 4.0, 2.0, 0.5))
    assert overview_panels(stepped) == ["phi", "error", "current", "body"]


def test_events_are_marked_on_every_panel_and_blocks_are_clipped_to_the_run():
    table = _table(supply_voltage=lambda t: np.where(t < 4.0, 15.5, 12.8))
    fig = make_overview_figure(
        table,
        "test",
        blocks=[("foot", 7.0, 30.0), ("knee", 40.0, 50.0)],
        events=[(4.0, "supply 12.8 V"), (25.0, "supply 15.5 V")],
    )
    assert len(fig.axes) == 4
    for ax in fig.axes:
        lines = _event_lines(ax)
        assert [ln.get_xdata()[0] for ln in lines] == [4.0]  # 25 s is after the end
        spans = ax.patches
        assert len(spans) == 1 and spans[0].get_width() == pytest.approx(3.0)  # 7–10 s
        assert ax.get_xlim() == pytest.approx((0.0, 10.0))
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "foot blocked 7–10 s" in legend and "4 s: supply 12.8 V" in legend


def test_the_bias_is_drawn_on_the_error_panel():
    fig = make_overview_figure(_table(), bias=0.03)
    error = fig.axes[1]
    beta = [ln for ln in error.get_lines() if ln.get_label().startswith("bias β")]
    assert len(beta) == 1 and np.all(np.asarray(beta[0].get_ydata()) == 0.03)
    assert beta[0].get_label() == "bias β = 0.03 rad"
    without = make_overview_figure(_table())
    assert not [ln for ln in without.axes[1].get_lines() if "β" in ln.get_label()]


def test_legends_do_not_cover_the_data():
    fig = make_overview_figure(
        _table(supply_voltage=lambda t: np.where(t < 4.0, 15.5, 12.8)),
        "a title",
        error="amplitude",
        blocks=[("foot", 2.0, 3.0)],
        events=[(4.0, "supply 12.8 V")],
        bias=0.05,
    )
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = 0
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is None:
            continue
        legends += 1
        box, area = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
        assert box.x0 >= area.x1, (ax.get_ylabel(), box, area)  # right of the axes
        assert box.x1 <= fig.bbox.width + 1  # and inside the figure
    assert legends == 2  # the top panel's events and blocks, the error panel's traces
