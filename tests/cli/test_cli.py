"""The command line: every bundled scenario runs, outputs, errors, reproducibility."""

import json

import numpy as np
import pytest

from morf_drake.cli.main import EXIT_SKIPPED, bundled_scenarios, main, make_parser
from morf_drake.paths import reference_dir, scenarios_dir

SCENARIOS = sorted(p.name for p in scenarios_dir().glob("*.yaml"))


def _csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1)


def test_bundled_scenarios_are_listed(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert len(SCENARIOS) >= 10
    for name, desc in bundled_scenarios():
        assert name in out and desc, name


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_bundled_scenario_runs_shortened(name, tmp_path, capsys):
    rc = main(["run", name, "--out", str(tmp_path), "--duration", "1.0", "--no-progress"])
    if rc == EXIT_SKIPPED:
        assert reference_dir() is None, "skipped although the reference folder is present"
        pytest.skip(f"{name}: {capsys.readouterr().err.strip()}")
    assert rc == 0, capsys.readouterr().err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["duration"]["value"] == pytest.approx(1.0, abs=0.02)
    header, data = _csv(tmp_path / "timeseries.csv")
    assert header[0] == "time" and "phi" in header and "supply_voltage" in header
    assert data.shape[0] >= 55 and np.all(np.isfinite(data))
    assert (tmp_path / "overview.png").stat().st_size > 10_000
    assert (tmp_path / "scenario.yaml").is_file()


def test_outputs_and_resolved_scenario_reproduce_bit_for_bit(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    args = ["--duration", "2.0", "--no-progress", "--set", "controller.phi0=0.3"]
    assert main(["run", "morf_supply_drop_dil", "--out", str(first), *args]) == 0
    summary = json.loads((first / "summary.json").read_text())
    for key in ("mean_tracking_error", "final_phi", "distance", "mean_speed"):
        assert summary[key]["unit"]
    # The resolved file alone reruns the same run.
    resolved = first / "scenario.yaml"
    assert main(["run", str(resolved), "--out", str(second), "--no-progress"]) == 0
    assert (first / "timeseries.csv").read_bytes() == (second / "timeseries.csv").read_bytes()


def _noisy_run(tmp_path, name, seed):
    out = tmp_path / name
    rc = main(
        [
            "run", "morf_open_loop", "--out", str(out), "--duration", "1.5", "--no-progress",
            "--set", "perturbations.sensor_noise_variance=0.01",
            "--set", "controller.adaptation=!DualIntegralLearner {}",
            "--set", f"seed={seed}",
        ]
    )  # fmt: skip
    assert rc == 0
    return (out / "timeseries.csv").read_bytes()


def test_one_seed_one_result_and_seeds_differ(tmp_path):
    a = _noisy_run(tmp_path, "a", 7)
    b = _noisy_run(tmp_path, "b", 7)
    c = _noisy_run(tmp_path, "c", 8)
    assert a == b
    assert a != c


def test_unknown_key_names_key_and_file(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: {name: morf}\ncontroler: {phi0: 0.2}\n")
    assert main(["run", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "controler" in err and str(bad) in err and "Traceback" not in err


def test_out_of_range_value_names_field_and_range(tmp_path, capsys):
    rc = main(["run", "quickstart", "--out", str(tmp_path), "--set", "controller.phi0=3.5"])
    assert rc == 2
    err = capsys.readouterr().err
    assert "controller.phi0" in err and "(0, 3.14159)" in err


def test_missing_policy_file_names_path(tmp_path, capsys):
    rc = main(
        [
            "run", "morf_reference_policy", "--out", str(tmp_path),
            "--set", "controller.policy.file=no/such/policy.json",
            "--set", "controller.policy.skip_if_missing=false",
        ]
    )  # fmt: skip
    assert rc == 2
    err = capsys.readouterr().err
    assert "no/such/policy.json" in err and "not found" in err


def test_unknown_block_body_is_a_user_error(tmp_path, capsys):
    rc = main(
        [
            "run", "morf_blocked_leg", "--out", str(tmp_path), "--duration", "0.5",
            "--set", "perturbations.blocks=[{body: foot9, start: 0.1, end: 0.2}]",
        ]
    )  # fmt: skip
    assert rc == 2
    assert "foot9" in capsys.readouterr().err


def test_help_explains_every_option():
    parser = make_parser()
    sub = parser._subparsers._group_actions[0].choices["run"]
    text = sub.format_help()
    for option in ("--out", "--set", "--duration", "--html", "--meshcat", "--no-progress"):
        assert option in text
    for action in sub._actions:
        assert action.help, action.dest


def test_html_replay_is_written(tmp_path):
    html = tmp_path / "replay.html"
    rc = main(
        ["run", "morf_open_loop", "--out", str(tmp_path), "--duration", "0.5",
         "--html", str(html), "--no-progress"]
    )  # fmt: skip
    assert rc == 0
    text = html.read_text()
    assert len(text) > 100_000 and "meshcat" in text.lower()


def test_diagram_svg(tmp_path, missing_tool):
    import shutil

    if shutil.which("dot") is None:
        missing_tool("graphviz", "Graphviz 'dot' is not installed (apt-get install graphviz)")
    svg = tmp_path / "d.svg"
    assert main(["diagram", "quickstart", "--svg", str(svg)]) == 0
    text = svg.read_text()
    assert "<svg" in text and "frequency_adapter" in text and "cpg" in text


def test_robot_option_the_robot_lacks_is_named(tmp_path, capsys):
    rc = main(
        ["run", "gummiarm_sawing_dil_block", "--out", str(tmp_path), "--duration", "0.2",
         "--set", "robot.total_mass=3.0"]
    )  # fmt: skip
    assert rc == 2
    err = capsys.readouterr().err
    assert "robot.total_mass" in err and "gummiarm" in err
