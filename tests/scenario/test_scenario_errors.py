"""Scenario-value mistakes of a first hour, through the command line.

A refused value exits with status 2 and one line naming the dotted field (and
the file), with no traceback and no output folder; an accepted one runs and
the resolved ``scenario.yaml`` states the value used.
"""

import pytest
import yaml

from morf_drake.cli import main

SUPPLY_TWICE = "perturbations:\n  supply: [{time: 2, voltage: 12}, {time: 2, voltage: 13}]\n"
SUPPLY_BACKWARDS = "perturbations:\n  supply: [{time: 3, voltage: 12}, {time: 1, voltage: 13}]\n"

REFUSED = [
    # (id, scenario file text or bundled name, extra arguments, field named)
    ("time_step_5", "quickstart", ["--set", "robot.time_step=5"], "robot.time_step"),
    ("time_step_0.5", "quickstart", ["--set", "robot.time_step=0.5"], "robot.time_step"),
    (
        "current_reduction_10",
        "sled_light_dil",
        ["--set", "perturbations.current=[{time: 1, reduction: 10}]"],
        "perturbations.current[0].reduction",
    ),
    ("supply_3", "quickstart", ["--set", "robot.supply_voltage=3"], "robot.supply_voltage"),
    (
        "supply_step_3",
        "perturbations:\n  supply: [{time: 1, voltage: 3}]\n",
        [],
        "perturbations.supply[0].voltage",
    ),
    ("alpha_0.5", "morf_open_loop", ["--set", "controller.alpha=0.5"], "controller.alpha"),
    (
        "error_after_a_warning",  # no warning line before the error
        "controller: {alpha: 0.5}\nperturbations: {supply: [{time: 50, voltage: 12}]}\n",
        [],
        "controller.alpha",
    ),
    ("events_same_time", SUPPLY_TWICE, [], "perturbations.supply[1].time"),
    ("events_out_of_order", SUPPLY_BACKWARDS, [], "perturbations.supply[1].time"),
    ("empty_file", "", [], "empty"),
    ("duplicate_key", "controller:\n  phi0: 0.2\n  phi0: 0.3\n", [], "controller.phi0"),
    ("sled_friction_0", "sled_light_none", ["--set", "robot.friction=0"], "robot.friction"),
    ("set_bad_yaml", "quickstart", ["--set", "controller.phi0=[0.3"], "controller.phi0"),
    (
        "parameter_set",
        "quickstart",
        ["--set", "controller.adaptation.parameter_set=paper9"],
        "controller.adaptation.parameter_set",
    ),
    (
        "old_flat_mechanism",
        "controller:\n  adaptation: {mechanism: dil, parameter_set: paper5}\n",
        [],
        "!DualIntegralLearner {parameter_set: paper5}",
    ),
]


def _scenario_arg(tmp_path, source: str) -> tuple[str, str]:
    """(command-line scenario argument, file name expected in the message)."""
    if "\n" in source or source == "":
        path = tmp_path / "mine.yaml"
        path.write_text(source)
        return str(path), str(path)
    return source, f"{source} (bundled)"  # a bundled file is named, not its package path


@pytest.mark.parametrize(
    "source, extra, field", [r[1:] for r in REFUSED], ids=[r[0] for r in REFUSED]
)
def test_refused_with_one_line_naming_the_field(tmp_path, capsys, source, extra, field):
    scenario, filename = _scenario_arg(tmp_path, source)
    out = tmp_path / "out"
    rc = main(["run", scenario, "--out", str(out), "--no-progress", *extra])
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("morf-drake: error: ") and "Traceback" not in err
    assert field in lines[0] and filename in lines[0], lines[0]
    assert not out.exists()


def _run_ok(tmp_path, capsys, scenario, *extra):
    out = tmp_path / "out"
    rc = main(["run", scenario, "--out", str(out), "--no-progress", "--duration", "0.2", *extra])
    err = capsys.readouterr().err
    assert rc == 0, err
    text = (out / "scenario.yaml").read_text()
    return yaml.load(text, Loader=yaml.BaseLoader), err


ACCEPTED = """\
robot: {time_step: 1e-3, friction: 0}
controller:
  phi0: 0.2
  adaptation: !DualIntegralLearner {bias: -0.05}
perturbations:
  supply: [{time: 10, voltage: 12.8}]
"""


def test_accepted_values_run_and_the_resolved_file_states_them(tmp_path, capsys):
    # 1e-3 (a YAML 1.1 string) is a number; friction 0 is a frictionless MORF
    # ground; a negative bias is honoured; an event after the end is warned.
    path = tmp_path / "mine.yaml"
    path.write_text(ACCEPTED)
    resolved, err = _run_ok(tmp_path, capsys, str(path))
    assert float(resolved["robot"]["time_step"]) == 1e-3
    assert float(resolved["robot"]["friction"]) == 0.0
    assert float(resolved["controller"]["adaptation"]["bias"]) == -0.05
    warnings = [x for x in err.splitlines() if x.startswith("morf-drake: warning: ")]
    assert warnings == [
        "morf-drake: warning: perturbations.supply[0].time = 10 s is at or after the end "
        "of the run (duration 0.2 s): it has no effect"
    ], err
    assert "Traceback" not in err
