"""``--conditions NAME [NAME ...]`` of ``morf-drake learn STUDY`` and of the study report."""

import csv

from test_learning_study_report import write_run

from morf_drake.cli import main as morf_drake_main
from morf_drake.study.learning import main as study_main

STUDY = """\
id: C
task: base_walking
set: ["rollout.set=[robot.time_step=0.008]"]
seeds: [1]
evaluate_time_step: 0.0166
conditions:
  - {name: a, set: [encoding=indirect]}
  - {name: b, set: [encoding=direct]}
"""
#: A baseline iteration of two short roll-outs: a learning study in a few seconds.
SHORT = [
    "pibb.iterations=0",
    "pibb.rollouts=2",
    "rollout.duration=1.2",
    "rollout.hold_time=0.5",
    "reward.start=0.8",
]


def _study(tmp_path):
    p = tmp_path / "study.yaml"
    p.write_text(STUDY)
    return p


def _conditions_in(summary):
    with summary.open(newline="") as f:
        return [(r["condition"], r["seed"]) for r in csv.DictReader(f)]


def test_learn_runs_only_the_named_conditions(tmp_path):
    out = tmp_path / "out"
    argv = ["learn", str(_study(tmp_path)), "--out", str(out), "--conditions", "b"]
    argv += ["--workers", "1", "--no-progress"]
    for item in SHORT:
        argv += ["--set", item]
    assert morf_drake_main(argv) == 0
    assert _conditions_in(out / "summary.csv") == [("b", "1")]
    assert (out / "b" / "seed_1" / "learning.csv").is_file()
    assert not (out / "a").exists()
    assert "| b | 1 | 1 |" in (out / "report.md").read_text()


def test_learn_with_an_unknown_condition_exits_2_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["learn", str(_study(tmp_path)), "--out", str(out), "--conditions", "b", "semi"]
    assert morf_drake_main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "--conditions" in err and "['a', 'b']" in err and "'semi'" in err
    assert not out.exists()


def test_learn_conditions_needs_a_study_file(tmp_path, capsys):
    argv = ["learn", "base_walking", "--out", str(tmp_path / "o"), "--conditions", "a"]
    assert morf_drake_main(argv) == 2
    assert "--conditions applies to learning-study files" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_report_of_the_named_conditions_only(tmp_path, capsys):
    from morf_drake.learning.task import dump_task
    from morf_drake.study.learning import condition_task
    from morf_drake.study.spec import load_learning_study

    study, out = _study(tmp_path), tmp_path / "out"
    for cond in load_learning_study(study).conditions:
        d = write_run(out / cond.name / "seed_1", [[0.0, 0.2], [0.4, 0.6]])
        task = condition_task(load_learning_study(study), cond, 1)
        (d / "task.yaml").write_text(dump_task(task))
    argv = ["report", str(study), "--out", str(out), "--no-evaluate"]
    assert study_main([*argv, "--conditions", "a"]) == 0
    assert _conditions_in(out / "summary.csv") == [("a", "1")]
    assert study_main(argv) == 0  # without the option: every condition
    assert _conditions_in(out / "summary.csv") == [("a", "1"), ("b", "1")]
    (out / "summary.csv").unlink()
    capsys.readouterr()
    assert study_main([*argv, "--conditions", "c"]) == 2
    err = capsys.readouterr().err
    assert "--conditions: choose from ['a', 'b']" in err and len(err.strip().splitlines()) == 1
    assert not (out / "summary.csv").exists()


def test_a_module_base_policy_file_is_relative_to_the_study(tmp_path):
    """E14's module conditions learn on a base the study's own output holds."""
    import shutil

    from morf_drake.policy.names import policies_dir, resolve_policy_name
    from morf_drake.study.learning import condition_task
    from morf_drake.study.spec import load_learning_study

    (tmp_path / "runs").mkdir()
    shutil.copy(policies_dir() / "base_walking_s1.json", tmp_path / "runs" / "base.json")
    (tmp_path / "studies").mkdir()
    study = tmp_path / "studies" / "s.yaml"
    study.write_text(
        "id: M\nseeds: [1]\nconditions:\n"
        "  - {name: step, task: paper5_step, set: [module.base_policy=../runs/base.json]}\n"
        "  - {name: named, task: paper5_step, set: [module.base_policy=base_walking_s1]}\n"
    )
    spec = load_learning_study(study)
    step, named = (condition_task(spec, c, 1) for c in spec.conditions)
    assert resolve_policy_name(step.module.base_policy).resolve() == (
        tmp_path / "runs" / "base.json"
    )
    assert named.module.base_policy == "base_walking_s1"
