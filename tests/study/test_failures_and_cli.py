"""Failed points are recorded with their message; the commands' outputs and exit status."""

import csv
import json

import pytest

from morf_drake.cli import main
from morf_drake.cli.study import EXIT_FAILED_POINTS
from morf_drake.study.spec import load_study
from morf_drake.study.store import read_results


def _sweep(out, scenario, *args) -> int:
    """``morf-drake sweep`` serially, 0.25 s per point."""
    return main(
        ["sweep", scenario, *args, "--duration", "0.25", "--out", str(out), "--workers", "1"]
    )


def _rows(path):
    with open(path / "results.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_out_of_range_values_fail_with_key_and_range_and_the_rest_complete(tmp_path, capsys):
    rc = _sweep(
        tmp_path,
        "sled_light_none",
        "--axis",
        "controller.phi0=0.2,3.5,0.3,-0.1",
        "--axis",
        "controller.alpha=1.01,-1",
    )
    assert rc == EXIT_FAILED_POINTS
    assert "6 point(s) failed" in capsys.readouterr().err
    rows = _rows(tmp_path)
    assert len(rows) == 8
    for r in rows:
        phi, alpha = float(r["controller.phi0"]), float(r["controller.alpha"])
        if 0 < phi < 3.14 and alpha > 0:
            assert r["status"] == "ok" and r["error"] == "" and float(r["final_phi"]) == phi
        else:
            assert r["status"] == "failed"
            if not 0 < phi < 3.14:
                assert "controller.phi0 must be in (0, 3.14159)" in r["error"], r["error"]
                assert f"got {phi}" in r["error"]
            else:
                assert "controller.alpha must be in" in r["error"] and "got -1" in r["error"]
            assert r["mean_tracking_error"] == ""
    assert "## Failed points" in (tmp_path / "report.md").read_text()


def test_a_point_whose_run_raises_is_recorded_and_the_study_goes_on(tmp_path, monkeypatch):
    import morf_drake.runner

    real = morf_drake.runner.simulate

    def simulate(built, *args, **kw):
        if built.scenario.controller.phi0 == 0.3:
            raise RuntimeError("the plant could not be finalized")
        return real(built, *args, **kw)

    monkeypatch.setattr(morf_drake.runner, "simulate", simulate)
    rc = _sweep(
        tmp_path,
        "sled_light_dil",
        "--axis",
        "controller.phi0=0.2,0.3,0.4",
        "--set",
        "perturbations.current=[]",
    )
    assert rc == EXIT_FAILED_POINTS
    ok1, bad, ok2 = _rows(tmp_path)
    assert ok1["status"] == ok2["status"] == "ok"
    assert bad["status"] == "failed"
    assert bad["error"] == "the plant could not be finalized"


def test_bad_axis_key_is_an_error_naming_it(tmp_path, capsys):
    rc = main(["sweep", "sled_light_none", "--axis", "controller.phi0", "--out", str(tmp_path)])
    assert rc == 2
    assert "expected KEY=SPEC" in capsys.readouterr().err
    rc = main(
        [
            "sweep",
            "sled_light_none",
            "--axis",
            "controller.nope=1,2",
            "--duration",
            "0.2",
            "--out",
            str(tmp_path / "b"),
            "--workers",
            "1",
        ]
    )
    # Refused before anything runs or is written (it used to fail every point).
    assert rc == 2
    err = capsys.readouterr().err
    assert "controller.nope" in err and "unknown key" in err, err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "b").exists()


def test_study_command_writes_report_figures_provenance_and_rerunnable_study(tmp_path, capsys):
    study = tmp_path / "s.yaml"
    study.write_text(
        """
description: "phi sweep with two conditions"
base: {duration: 2.0, perturbations: {current: []}}
axes: [{key: controller.phi0, values: "0.15:0.35:0.1"}]
seeds: 3
conditions:
  - {name: NA, scenario: sled_light_none}
  - {name: DIL, scenario: sled_light_dil}
report:
  figures:
    - {kind: curve, x: controller.phi0, y: sensor_amplitude, group: condition, file: amp}
    - {kind: bars, y: mean_tracking_error, file: bars}
  tables:
    - {kind: comparison, metric: mean_tracking_error}
    - {kind: knee, x: controller.phi0, by: condition, biases: [0.01, 0.05]}
    - {kind: curve, metric: sensor_amplitude, x: controller.phi0}
  notes: "## Published vs ours\\n\\n(none here)"
"""
    )
    out = tmp_path / "out"
    args = [
        "study",
        str(study),
        "--out",
        str(out),
        "--workers",
        "1",
        "--set",
        "seeds=1",
        "--set",
        "base.duration=0.3",
    ]
    assert main(args) == 0
    assert "6 points, 6 run now, 6 ok, 0 failed" in capsys.readouterr().out
    report = (out / "report.md").read_text()
    assert "Ordering (ascending):" in report and "Published vs ours" in report
    assert "knee of the sensor amplitude" in report
    assert "| condition | knee of sensor_amplitude | φ*(amplitude_error = 0.01) |" in report
    assert "| NA | " in report and "| DIL | " in report
    for name in ("amp", "bars"):
        for ext in ("png", "svg"):
            assert (out / "figures" / f"{name}.{ext}").stat().st_size > 1000
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["versions"]["drake"].startswith("1.51")
    assert prov["runs"][0]["command"].startswith("morf-drake study")
    units = json.loads((out / "units.json").read_text())
    assert units["mean_tracking_error"] == "rad" and units["final_phi"] == "rad/step"
    # The resolved study re-runs as it is (the --set values are in it) to the same table.
    resolved = load_study(out / "study.yaml")
    assert resolved.seeds == 1 and "duration: 0.3" in resolved.base_yaml
    assert "sled_light" in resolved.condition_yaml("DIL")
    assert (
        main(
            ["study", str(out / "study.yaml"), "--out", str(tmp_path / "again"), "--workers", "1"]
        )
        == 0
    )
    a, b = read_results(out), read_results(tmp_path / "again")
    assert list(a) == list(b)
    for col in a:
        if col != "wall_time":
            assert [str(x) for x in a[col]] == [str(x) for x in b[col]], col
    # Re-running into the same folder computes nothing.
    assert main(args) == 0
    assert "6 points, 0 run now" in capsys.readouterr().out


def test_results_read_with_pandas(tmp_path):
    pd = pytest.importorskip("pandas", reason="pandas is not installed")
    assert (
        main(
            [
                "sweep",
                "sled_light_none",
                "--axis",
                "controller.phi0=0.2,0.3",
                "--duration",
                "0.2",
                "--out",
                str(tmp_path),
                "--workers",
                "1",
            ]
        )
        == 0
    )
    df = pd.read_csv(tmp_path / "results.csv")
    assert list(df["controller.phi0"]) == [0.2, 0.3]
    assert (df["status"] == "ok").all()
