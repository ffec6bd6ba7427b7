"""`morf-drake bench`: the entry point finds the benchmark scripts, runs them, writes JSON."""

import json

from morf_drake.bench import _load, available
from morf_drake.cli import main


def test_bench_lists_the_speed_benchmarks():
    names = available()
    assert {"plant_floor", "scenario_speed"} <= set(names)


def test_unknown_benchmark_is_a_one_line_error(capsys):
    assert main(["bench", "no_such_bench"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no_such_bench" in err[0] and "plant_floor" in err[0]


def test_scenario_speed_writes_json(tmp_path, capsys):
    assert (
        main(
            ["bench", "scenario_speed", "--duration", "0.1", "--reps", "1", "--out", str(tmp_path)]
        )
        == 0
    )
    data = json.loads((tmp_path / "scenario_speed.json").read_text())
    assert data["duration"] == 0.1 and data["reps"] == 1
    assert data["scenarios"]["quickstart"]["wall"] > 0
    assert "| quickstart |" in capsys.readouterr().out


def test_plant_floor_measures_floor_builtin_pd_and_a_controller(tmp_path, capsys):
    """The floor benchmark builds all its variants on the current robot API and writes JSON."""
    out = tmp_path / "plant_floor.json"
    args = ["--duration", "0.2", "--reps", "1", "--steps", "0.004"]
    args += ["--controllers", "quickstart", "--json", str(out)]
    _load("plant_floor").main(args)
    text = capsys.readouterr().out
    for variant in ("floor", "builtin_pd", "quickstart", "quickstart replay"):
        assert f"| {variant} |" in text
    assert out.is_file()


def test_controller_overhead_times_a_scenario_against_its_replay(tmp_path, capsys):
    out = tmp_path / "controller_overhead.json"
    args = ["--duration", "0.1", "--reps", "1", "--steps", "0.016666666666666666"]
    args += ["--controllers", "quickstart", "--json", str(out)]
    _load("controller_overhead").main(args)
    data = json.loads(out.read_text())
    row = data["steps"]["16.7 ms"]
    assert set(row) == {
        "quickstart A",
        "quickstart B",
        "quickstart replay A",
        "quickstart replay B",
    }
    assert row["quickstart A"]["ratio_to_replay"] > 0 and row["quickstart replay B"]["min"] > 0
    assert "| 16.7 ms | quickstart A |" in capsys.readouterr().out
