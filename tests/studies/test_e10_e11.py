"""E10 and E11 learning studies in a short variant: each module learns, then is judged.

The short variant learns 1 exploring iteration of 2 roll-outs per
condition and judges each run over 2 trials of short roll-outs. Its
outcome numbers in ``summary.csv`` and ``trials.csv`` must be exactly what
the module protocol gives when it is run directly on the same run folder
(:func:`morf_drake.learning.module_eval.evaluate`: one
:class:`~morf_drake.learning.module_eval.ModuleTrials` per run, trials one
after the other, nothing shared), as the stand-alone evaluation script
computed them before the studies ran through the engine.
"""

import csv
import math
import re
from pathlib import Path

import pytest

from morf_drake.learning.module_checks import environment_preset
from morf_drake.learning.module_eval import evaluate, summarise
from morf_drake.learning.task import load_task, rollout_scenario
from morf_drake.paths import reference_dir
from morf_drake.policy.files import read_policy
from morf_drake.robots.scenes import random_heights
from morf_drake.study.learning import run_learning_study
from morf_drake.study.module_trials import (
    build_height,
    module_setup,
    trial_heights,
    trial_jobs,
)
from morf_drake.study.spec import (
    LearningStudyError,
    load_learning_study,
    read_study_raw,
    study_kind,
)

STUDIES = Path(__file__).resolve().parents[2] / "studies"
SHORT = ["pibb.iterations=1", "pibb.rollouts=2"]
TRIALS = 1


def _rows(path):
    with Path(path).open(newline="") as f:
        return list(csv.DictReader(f))


def _direct(run_dir: Path, study, trials: int) -> dict:
    """The module protocol run directly on one run folder: {"base": rows, "module": rows}."""
    task = load_task(run_dir / "task.yaml")
    policy = read_policy(run_dir / study.evaluate_policy_file)
    module = task.module.name
    scenario = rollout_scenario(task)
    scenario.robot.time_step = study.evaluate_time_step
    seeds = list(range(trials))
    heights = (
        [float(random_heights(s, 1)[0]) for s in seeds] if study.evaluate_random_heights else None
    )
    return evaluate(
        module,
        policy.base_weights,
        policy.modules[module],
        seeds,
        heights=heights,
        environment_name=environment_preset(task),
        height=task.module.environment.height,
        roll_sign=task.module.roll_sign,
        heading_sign=task.module.heading_sign,
        encoding=policy.encoding,
        scenario=scenario,
    )


def _same(csv_value: str, value) -> bool:
    """A summary.csv / trials.csv cell against the direct protocol's value, exactly."""
    if isinstance(value, bool | str):
        return csv_value == str(value)
    if value is None:
        return csv_value == "nan"
    if isinstance(value, float) and math.isnan(value):
        return csv_value == "nan"
    return float(csv_value) == value


def _check_against_direct(out: Path, study, conditions: list[str]) -> None:
    summary = {r["condition"]: r for r in _rows(out / "summary.csv")}
    trials = _rows(out / "trials.csv")
    assert sorted(summary) == sorted(conditions)
    for cond in conditions:
        row = summary[cond]
        run_dir = out / cond / "seed_1"
        task = load_task(run_dir / "task.yaml")
        module = task.module.name
        direct = _direct(run_dir, study, TRIALS)
        assert int(row["eval_trials"]) == TRIALS
        for label in ("base", "module"):
            expected = summarise(module, direct[label])
            assert expected["failed"] == 0
            for k, v in expected.items():
                if k != "n":
                    key = f"eval_{label}_{k}"
                    assert _same(row[key], v), (cond, key, row[key], v)
            mine = [t for t in trials if t["condition"] == cond and t["label"] == label]
            assert [int(t["trial"]) for t in mine] == list(range(TRIALS))
            for t, d in zip(mine, direct[label], strict=True):
                for k, v in d.items():
                    if k not in ("seed", "wall", "height"):
                        assert _same(t[k], v), (cond, label, k, t[k], v)
                # A trial that sets no height is on the environment as built.
                built = d["height"] if d["height"] is not None else build_height(task)
                assert _same(t["height"], built), (cond, label, t["height"], built)
        if module == "tilt":
            b = summarise(module, direct["base"])["roll_mean"]
            m = summarise(module, direct["module"])["roll_mean"]
            assert float(row["eval_roll_reduction_percent"]) == 100.0 * (1.0 - m / b)
        # The learned module differs from the base alone (the comparison can fail).
        assert direct["module"] != direct["base"]


def test_e10_e11_study_files_are_learning_studies_of_module_tasks():
    e10 = load_learning_study(STUDIES / "e10_modules.yaml")
    assert [(c.name, c.task) for c in e10.conditions] == [
        ("obstacle_module", "obstacle_module_reference_base"),
        ("tilt_module", "tilt_module"),
        ("direction_module", "direction_module"),
    ]
    e11 = load_learning_study(STUDIES / "e11_uneven_posture.yaml")
    assert [c.task for c in e11.conditions] == ["tilt_module", "tilt_module_uneven"]
    assert e11.evaluate_random_heights and not e10.evaluate_random_heights
    for s in (e10, e11):
        assert s.evaluate_trials == 10 and s.evaluate_policy_file == "policy_final.json"
        assert s.evaluate_time_step == 0.008 and s.published_rows
    for name in ("e10_modules.yaml", "e11_uneven_posture.yaml"):
        assert study_kind(read_study_raw(STUDIES / name)) == "learning"


def test_e11_short_variant_matches_the_direct_protocol(tmp_path):
    study = load_learning_study(STUDIES / "e11_uneven_posture.yaml")
    out = run_learning_study(
        STUDIES / "e11_uneven_posture.yaml",
        tmp_path,
        workers=1,
        overrides=[*SHORT, "rollout.duration=2.0"],
        seeds=[1],
        progress=False,
        evaluate_trials=TRIALS,
    )
    _check_against_direct(out, study, ["tilt_module", "tilt_module_uneven"])
    trials = _rows(out / "trials.csv")
    # E11's terrain: trial k's height from seed k, the same for both runs and both arms.
    heights = [float(random_heights(k, 1)[0]) for k in range(TRIALS)]
    assert [float(t["height"]) for t in trials[:TRIALS]] == heights
    # The two runs share the base policy, the roll-out and the heights: one set of
    # base-alone trials serves both (the same numbers in both rows).
    base = [
        {k: v for k, v in t.items() if k != "condition"} for t in trials if t["label"] == "base"
    ]
    assert base[:TRIALS] == base[TRIALS:]
    setups = [
        module_setup(
            load_task(out / c / "seed_1" / "task.yaml"),
            out / c / "seed_1" / "policy_final.json",
            time_step=study.evaluate_time_step,
        )
        for c in ("tilt_module", "tilt_module_uneven")
    ]
    assert len(trial_jobs(setups, trial_heights(TRIALS, True))) == 3 * TRIALS
    report = (out / "report.md").read_text()
    assert "Module evaluation (`policy_final.json` of each run" in report
    assert f"| tilt_module_uneven | 1 | tilt | {TRIALS} | mean \\|roll\\|" in report
    assert "## Published vs ours" in report
    assert "Ours is computed from this run's `summary.csv`" in report
    assert "| mean \\|roll\\| lowered by (%), tilt_module_uneven | 86.6 %" in report
    with (out / "curves.csv").open(newline="") as f:
        quantities = {r["quantity"] for r in csv.DictReader(f)}
    assert {"reward", "mean_abs_roll_deg"} <= quantities


def test_e10_short_variant_matches_the_direct_protocol(tmp_path):
    ref = reference_dir()
    conditions = ["direction_module"]
    if ref is not None and (ref / "cpg_rbfn_framework" / "RL_job_base.json").is_file():
        conditions.insert(0, "obstacle_module")  # learned on the reference's base gait
    study = load_learning_study(STUDIES / "e10_modules.yaml")
    # The target appears at 2 s: 3 s roll-outs.
    out = run_learning_study(
        STUDIES / "e10_modules.yaml",
        tmp_path,
        workers=1,
        overrides=[*SHORT, "rollout.duration=3.0"],
        conditions=conditions,
        progress=False,
        evaluate_trials=TRIALS,
    )
    _check_against_direct(out, study, conditions)
    report = (out / "report.md").read_text()
    assert f"| direction_module | 1 | direction | {TRIALS} | final \\|heading error\\|" in report
    assert "direction: final \\|heading error\\| (deg), base + module | < 15 deg" in report
    if "obstacle_module" in conditions:
        assert f"| obstacle_module | 1 | obstacle | {TRIALS} | all feet on the plate" in report


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("evaluate_trials: 0", "evaluate_trials must be in [1, 10000]"),
        ("evaluate_policy_file: runs/policy.json", "evaluate_policy_file must name a file"),
        ("evaluate_height: 0.5", "evaluate_height must be in (0, 0.1] m"),
        ("evaluate_heights: [0.04, 0.2]", "evaluate_heights must be in (0, 0.1] m, got 0.2"),
        ("evaluate_heights: [0.05]", "evaluate_heights and evaluate_random_heights exclude"),
    ],
)
def test_module_evaluation_fields_are_checked(tmp_path, line, message):
    key = line.split(":")[0]
    text = (STUDIES / "e11_uneven_posture.yaml").read_text()
    kept = [x for x in text.splitlines() if not x.startswith(f"{key}:")]
    path = tmp_path / "s.yaml"
    path.write_text("\n".join([*kept, line]) + "\n")
    with pytest.raises(LearningStudyError, match=re.escape(message)):
        load_learning_study(path)


def test_e10_protocol_files():
    """E10's re-runs: 5 seeds; the reflex judged at 0.04 and 0.07 m, posture over 0.04–0.10 m."""
    obstacle = load_learning_study(STUDIES / "e10_obstacle_generalisation.yaml")
    posture = load_learning_study(STUDIES / "e10_posture_limit.yaml")
    assert obstacle.seeds == posture.seeds == [1, 2, 3, 4, 5]
    assert obstacle.evaluate_heights == [0.04, 0.07]
    assert posture.evaluate_heights == [0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10]
    e11 = load_learning_study(STUDIES / "e11_uneven_posture.yaml")
    assert e11.seeds == [1, 2, 3]
    for c in e11.conditions:  # >= 31 iterations: the baseline and 30 updates
        assert load_task(c.task).pibb.iterations >= 30


def test_posture_sweep_sets_each_height_and_reports_it(tmp_path):
    """A height sweep runs every trial at each height (set in the Context) and tables it."""
    text = (STUDIES / "e10_posture_limit.yaml").read_text()
    text = text.replace(
        "evaluate_heights: [0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10]",
        "evaluate_heights: [0.02, 0.08]",
    )
    path = tmp_path / "sweep.yaml"
    path.write_text(text)
    out = run_learning_study(
        path,
        tmp_path / "out",
        workers=1,
        overrides=["pibb.iterations=0", "pibb.rollouts=2", "rollout.duration=2.5"],
        seeds=[1],
        progress=False,
        evaluate_trials=TRIALS,
    )
    trials = _rows(out / "trials.csv")
    assert sorted({float(t["height"]) for t in trials}) == [0.02, 0.08]
    base = {
        float(t["height"]): float(t["mean_abs_roll_deg"]) for t in trials if t["label"] == "base"
    }
    # Right legs on a higher platform: the base alone rolls more (a physical check).
    assert base[0.08] > base[0.02] + 1.0
    summary = _rows(out / "summary.csv")[0]
    assert float(summary["eval_height"]) == 0.02
    report = (out / "report.md").read_text()
    assert "Module trials by height" in report
    assert "| tilt_module | 0.080 | 1 | 1 | mean \\|roll\\| (deg) |" in report
