"""One ``study`` command for both kinds: a learning-study file runs as a learning study."""

import csv

import pytest
from test_learning_study_conditions import SHORT, STUDY

from morf_drake.cli import main as morf_drake_main
from morf_drake.study.spec import (
    LearningStudyError,
    StudyError,
    load_learning_study,
    study_kind,
)

#: The short two-condition learning study of the ``--conditions`` tests, as id K.
LEARNING_STUDY = STUDY.replace("id: C", "id: K")


@pytest.mark.parametrize(
    ("raw", "kind"),
    [
        ({"task": "base_walking", "conditions": [{"name": "a"}]}, "learning"),
        ({"seeds": [1, 2], "conditions": [{"name": "a"}]}, "learning"),
        ({"id": "E8"}, "learning"),
        ({"base": "quickstart", "conditions": [{"name": "a"}]}, "simulation"),
        ({"axes": [], "seeds": 3}, "simulation"),
        ({"conditions": [{"name": "a"}]}, "simulation"),
        ({}, "simulation"),
        # Keys of both kinds: the simulation loader names the stray key.
        ({"base": "quickstart", "task": "base_walking"}, "simulation"),
    ],
)
def test_the_kind_of_a_study_file(raw, kind):
    assert study_kind(raw) == kind


def test_a_learning_study_given_to_study_runs_as_one(tmp_path, capsys):
    path, out = tmp_path / "k.yaml", tmp_path / "out"
    path.write_text(LEARNING_STUDY)
    argv = ["study", str(path), "--out", str(out), "--conditions", "b"]
    argv += ["--workers", "1", "--no-progress"]
    for item in SHORT:
        argv += ["--set", item]
    assert morf_drake_main(argv) == 0
    assert "summary.csv, report.md" in capsys.readouterr().out
    with (out / "summary.csv").open(newline="") as f:
        assert [(r["condition"], r["seed"]) for r in csv.DictReader(f)] == [("b", "1")]
    assert (out / "curves.csv").is_file() and (out / "b" / "seed_1" / "policy.json").is_file()
    assert "| b | 1 | 1 |" in (out / "report.md").read_text()


def test_conditions_option_of_study_needs_a_learning_study(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text("base: {scenario: quickstart, duration: 0.1}\n")
    argv = ["study", str(path), "--out", str(tmp_path / "o"), "--conditions", "a"]
    assert morf_drake_main(argv) == 2
    assert "--conditions applies to learning-study files only" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_one_key_walker_checks_both_kinds(tmp_path):
    path = tmp_path / "k.yaml"
    path.write_text(LEARNING_STUDY + "final_windw: 3\n")
    with pytest.raises(LearningStudyError, match=r"unknown key 'final_windw'; allowed keys"):
        load_learning_study(path)
    assert issubclass(LearningStudyError, StudyError)
