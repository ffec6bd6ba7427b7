"""What a run leaves in its output folder, what it prints, and the overview figure it draws."""

import io
import json
import logging
import sys
from importlib.metadata import version

import matplotlib.pyplot as plt
import numpy as np
import pytest

from morf_drake.cli.main import EXIT_SKIPPED, main, version_text
from morf_drake.paths import scenarios_dir
from morf_drake.run import run_scenario
from morf_drake.scenario import load_scenario
from morf_drake.simulation import simulate
from morf_drake.viz.figures import make_overview_figure


def _run(name, out, *extra):
    return main(["run", name, "--out", str(out), "--no-progress", *map(str, extra)])


def test_rerun_replaces_the_previous_runs_files_only(tmp_path, capsys):
    out = tmp_path / "o"
    assert _run("morf_open_loop", out, "--duration", "0.3", "--html", out / "replay.html") == 0
    (out / "notes.txt").write_text("mine")
    first = (out / "timeseries.csv").read_bytes()
    capsys.readouterr()
    assert _run("morf_open_loop", out, "--duration", "0.5") == 0
    assert "removed the previous run's replay.html" in capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == [
        "notes.txt", "overview.png", "scenario.yaml", "summary.json", "timeseries.csv",
    ]  # fmt: skip
    assert (out / "timeseries.csv").read_bytes() != first
    assert (out / "notes.txt").read_text() == "mine"
    # No staging folder beside the output folder.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]


def test_skipped_run_leaves_no_folder(tmp_path):
    out = tmp_path / "deep" / "o"
    rc = _run(
        "morf_reference_policy", out,
        "--set", "controller.policy.file=no/such/policy.json",
        "--set", "controller.policy.skip_if_missing=true",
    )  # fmt: skip
    assert rc == EXIT_SKIPPED
    assert list(tmp_path.iterdir()) == []


def test_version_names_package_and_drake(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    text = capsys.readouterr().out.strip()
    assert text == version_text()
    assert version("morf-drake") in text and f"Drake {version('drake')}" in text


def test_progress_frames_only_on_a_terminal(tmp_path, monkeypatch):
    scenario = load_scenario(scenarios_dir() / "morf_open_loop.yaml", ["duration=3.0"])
    from morf_drake.build import build_scenario

    class Stream(io.StringIO):
        def __init__(self, tty):
            super().__init__()
            self.tty = tty

        def isatty(self):
            return self.tty

    written = {}
    for tty in (True, False):
        stream = Stream(tty)
        monkeypatch.setattr(sys, "stderr", stream)
        simulate(build_scenario(scenario), progress=True)
        written[tty] = stream.getvalue()
    assert "\r[" in written[True] and "100.0%" in written[True]
    assert "\r" not in written[False] and "[#" not in written[False]
    assert written[False].strip().splitlines() == ["morf-drake: simulating 3 s"]


def test_meshcat_listening_is_logged_only_when_served(tmp_path, caplog):
    scenario = load_scenario(scenarios_dir() / "morf_open_loop.yaml", ["duration=0.1"])

    def logged(**kwargs):
        caplog.clear()
        with caplog.at_level(logging.INFO, logger="drake"):
            run_scenario(scenario, progress=False, **kwargs)
        return " ".join(r.getMessage() for r in caplog.records)

    assert "Meshcat listening" not in logged(out_dir=tmp_path / "a", html=tmp_path / "a.html")
    assert "Meshcat listening" in logged(out_dir=tmp_path / "b", meshcat=True)


def _labels(fig):
    return [ax.get_ylabel() for ax in fig.axes if ax.get_ylabel()]


def _result(tmp_path, name, *overrides):
    scenario = load_scenario(scenarios_dir() / f"{name}.yaml", ["duration=1.0", *overrides])
    return run_scenario(scenario, tmp_path / name, progress=False)


def test_overview_of_a_sled_leg_with_a_current_schedule(tmp_path):
    result = _result(
        tmp_path, "sled_light_dil", "perturbations.current=[{time: 0.5, reduction: 1.5}]"
    )
    fig = make_overview_figure(result.table, **result.figure_options)
    labels = " | ".join(_labels(fig))
    plt.close(fig)
    # The scheduled current limit, not the (constant) supply; the amplitude
    # error named as such; the sled slides, so its body position is drawn.
    assert "current" in labels and "limit (A)" in labels
    assert "supply" not in labels
    assert "A_expected − A_actual" in labels and "tracking error" not in labels
    assert "body x (m)" in labels
    assert result.summary["walks"] is True and "distance" in result.summary


def test_overview_of_a_walking_morf_and_of_robots_that_do_not_walk(tmp_path):
    walking = _result(tmp_path, "quickstart")
    fig = make_overview_figure(walking.table, **walking.figure_options)
    labels = " | ".join(_labels(fig))
    plt.close(fig)
    assert "forward-model error (rad)" in labels and "body x (m)" in labels
    assert "supply (V)" not in labels  # 1 s: before the supply drop at 10 s
    assert "distance" in walking.summary and walking.summary["walks"] is True

    for name in ("morf_stand_dil_high_phi", "gummiarm_sawing_dil_block"):
        still = _result(tmp_path, name)
        fig = make_overview_figure(still.table, **still.figure_options)
        labels = " | ".join(_labels(fig))
        plt.close(fig)
        assert "body x" not in labels, name
        assert still.summary["walks"] is False
        for key in ("distance", "mean_speed", "cost_of_transport"):
            assert key not in still.summary, (name, key)
        assert "distance" not in still.report()
        saved = json.loads((still.out_dir / "summary.json").read_text())
        assert saved["walks"] is False and "distance" not in saved


def test_block_windows_are_shaded_and_long_titles_fit():
    t = np.linspace(0.0, 1.0, 61)
    table = {"time": t, "phi": np.full_like(t, 0.1), "tracking_error_filtered": 0.1 - t / 5}
    title = "E7: GummiArm sawing on shoulder and elbow with DIL; the forearm is blocked " * 2
    fig = make_overview_figure(
        table, title, error="amplitude", walking=False, blocks=[("forearm", 0.2, 0.6)]
    )
    fig.canvas.draw()
    assert len(fig.axes) == 2
    for ax in fig.axes:
        spans = [p for p in ax.patches if p.get_x() == pytest.approx(0.2)]
        assert len(spans) == 1 and spans[0].get_width() == pytest.approx(0.4)
    text = fig.axes[0].title
    box = text.get_window_extent()
    width = fig.bbox.width
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    plt.close(fig)
    assert "\n" in text.get_text()
    assert box.x0 >= 0 and box.x1 <= width
    assert "forearm blocked 0.2–0.6 s" in legend


def test_the_overview_says_what_ran_not_the_files_description(tmp_path):
    """Title, events and β from the resolved scenario (--duration, --set), not the description.

    The file's description says "power reduction from 60 s to 120 s"; this
    1 s run has φ0 set to 0.3 and one current step at 0.5 s.
    """
    result = _result(
        tmp_path,
        "sled_light_dil",
        "controller.phi0=0.3",
        "perturbations.current=[{time: 0.5, reduction: 1.5}]",
    )
    options = result.figure_options
    title = options["title"].replace("\u00a0", " ")
    assert title.startswith("sled_light_dil: sled_light, DIL (paper1 set, β = 0.05 rad)")
    assert "φ0 = 0.3 rad/step" in title and ", 1 s, seed 1" in title
    assert "60 s" not in title and "120" not in title
    assert options["events"] == [(0.5, "current −1.5 A")]
    assert options["bias"] == 0.05
    fig = make_overview_figure(result.table, **options)
    assert fig.axes[0].get_title().replace("\n", " ").replace("\u00a0", " ") == title
    plt.close(fig)
    # The console names a dimensionless metric as such, not by the unit "1".
    cot = next(ln for ln in result.report().splitlines() if "cost_of_transport" in ln)
    assert cot.endswith("(dimensionless)"), cot
    assert (
        json.loads((result.out_dir / "summary.json").read_text())["cost_of_transport"]["unit"]
        == "1"
    )
