"""The sweep and study commands check before they run: exit 2, one line, nothing written."""

import csv

import pytest

from morf_drake import executors
from morf_drake.cli import main
from morf_drake.cli import study as study_cli
from morf_drake.study.spec import StudyError, parse_values


def _sweep(out, *args) -> list[str]:
    return ["sweep", "sled_light_none", *args, "--duration", "0.2", "--out", str(out)]


def _one_line_refusal(capsys, argv, out) -> str:
    """Run ``argv``: exit 2, one stderr line, no output folder; returns the line."""
    rc = main([*argv, "--workers", "1", "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("morf-drake: error: "), err
    assert not out.exists(), sorted(p.name for p in out.iterdir())
    return lines[0]


@pytest.mark.parametrize(
    ("axis", "says"),
    [
        ("controller.nope=1,2", "unknown key 'controller.nope'"),
        # Split at its comma, it used to run the two points "linspace(0.1" and "0.5)".
        ("controller.phi0=linspace(0.1,0.5)", "is not a SPEC"),
        # Used to run one point for two values (a missing row, counts that disagree).
        ("controller.phi0=0.2,0.3,0.2", "the value 0.2 is given twice"),
        ("controller.phi0=", "no values"),
        ("controller.phi0=0.2,abc", "must be a number, got 'abc'"),
        ("controller.phi0=0.5:0.1:0.1", "is empty"),
    ],
)
def test_a_bad_axis_is_refused_before_anything_is_written(tmp_path, capsys, axis, says):
    out = tmp_path / "out"
    line = _one_line_refusal(capsys, _sweep(out, "--axis", axis), out)
    assert says in line and "controller." in line, line


def test_seeds_zero_and_an_empty_out_are_refused(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    line = _one_line_refusal(
        capsys, _sweep(out, "--axis", "controller.phi0=0.2", "--seeds", "0"), out
    )
    assert "--seeds must be at least 1, got 0" in line
    monkeypatch.chdir(tmp_path)
    argv = _sweep("", "--axis", "controller.phi0=0.2")
    line = _one_line_refusal(capsys, argv, tmp_path / "nothing")
    assert "--out must name a folder" in line
    assert list(tmp_path.iterdir()) == []  # not the working directory either


def test_a_missing_dask_is_refused_before_the_folder_is_made(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(executors, "dask_available", lambda: False)
    out = tmp_path / "out"
    argv = _sweep(out, "--axis", "controller.phi0=0.2", "--dask-local", "2")
    line = _one_line_refusal(capsys, argv[:-2] + ["--out", str(out)], out)
    assert "need Dask" in line


def test_a_study_file_with_an_empty_spec_writes_nothing(tmp_path, capsys):
    study = tmp_path / "s.yaml"
    study.write_text(
        "base: {scenario: sled_light_none, duration: 0.2}\n"
        "axes: [{key: controller.phi0, values: ''}]\n"
    )
    out = tmp_path / "out"
    line = _one_line_refusal(capsys, ["study", str(study), "--out", str(out)], out)
    assert "axes[0].values" in line and "no values" in line


def test_axis_values_are_stored_as_written():
    """linspace's floats come out as one writes them, so a table filter finds them."""
    values = parse_values("linspace(0.1, 0.5, 9)", "x") + parse_values("0.22:0.46:0.06", "x")
    # results.csv holds a float as its shortest round-trip repr (the store's docstring).
    written = [repr(v) for v in values]
    assert "0.35" in written and "0.15" in written and "0.45" in written and "0.34" in written
    assert all(len(w) <= 5 for w in written), written
    with pytest.raises(StudyError, match="given twice"):
        study_cli.study_from_raw(
            study_cli.sweep_study_raw("sled_light_none", ["controller.phi0=0.1,0.10"], 1, 0.2, []),
            "sweep",
        )


def _rows(folder):
    with open(folder / "results.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_a_finished_sweep_extends_in_place(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(_sweep(out, "--axis", "controller.phi0=0.2,0.3", "--workers", "1")) == 0
    first = {r["point_id"]: r for r in _rows(out)}
    capsys.readouterr()
    # One value more and a second seed: only the four new points run.
    argv = _sweep(out, "--axis", "controller.phi0=0.2,0.25,0.3", "--seeds", "2")
    assert main([*argv, "--workers", "1"]) == 0
    assert "6 points, 4 run now, 6 ok" in capsys.readouterr().out
    rows = _rows(out)
    assert [r["index"] for r in rows] == [str(i) for i in range(6)]
    assert [(r["controller.phi0"], r["seed_index"]) for r in rows] == [
        (phi, k) for phi in ("0.2", "0.25", "0.3") for k in ("0", "1")
    ]
    for pid, row in first.items():  # the finished rows are kept as they were
        kept = next(r for r in rows if r["point_id"] == pid)
        assert {k: v for k, v in kept.items() if k != "index"} == {
            k: v for k, v in row.items() if k != "index"
        }
    # A change that cannot be appended names the key that differs.
    argv = _sweep(out, "--axis", "controller.phi0=0.2", "--set", "controller.alpha=1.02")
    assert main([*argv, "--workers", "1"]) == 2
    assert "differs at 'base.controller.alpha'" in capsys.readouterr().err
    assert len(_rows(out)) == 6
