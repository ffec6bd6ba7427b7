"""E13 learning study in a short variant: an advanced behaviour learns, then is judged.

The short variant learns 1 exploring iteration of 2 roll-outs of 1.4 s
for one behaviour and judges the run over one trial; its summary's
measure must be what the module protocol gives run directly on the run
folder, and the report must table it beside the published figure.
"""

import csv
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from morf_drake.learning.module_checks import environment_preset
from morf_drake.learning.module_eval import BEHAVIOUR_MEASURES, evaluate, summarise
from morf_drake.learning.task import load_task, rollout_scenario
from morf_drake.policy.files import read_policy
from morf_drake.policy.names import resolve_policy_name
from morf_drake.study.learning import run_learning_study
from morf_drake.study.spec import LearningStudyError, load_learning_study
from morf_drake.study.store import best_seed

STUDY = Path(__file__).resolve().parents[2] / "studies" / "e13_advanced.yaml"
SHORT = ["pibb.iterations=1", "pibb.rollouts=2", "rollout.duration=1.4"]


def test_e13_study_file_learns_each_behaviour_over_five_seeds():
    study = load_learning_study(STUDY)
    tasks = {c.name: load_task(c.task) for c in study.conditions}
    assert {t.module.name for t in tasks.values()} == set(BEHAVIOUR_MEASURES)
    assert len(study.seeds) >= 5 and study.evaluate_trials >= 10
    assert study.evaluate_duration == 30.0


@pytest.mark.slow  # one learning run and two judged trials: ~3 s of CPU
def test_e13_short_variant_matches_the_direct_protocol(tmp_path):
    # The study file with 1.4 s trials (its own are 30 s).
    text = STUDY.read_text().replace("evaluate_duration: 30.0", "evaluate_duration: 1.4")
    short = tmp_path / "e13_short.yaml"
    short.write_text(text)
    study = load_learning_study(short)
    assert study.evaluate_duration == 1.4
    out = run_learning_study(
        short,
        tmp_path / "out",
        workers=1,
        overrides=SHORT,
        conditions=["high_module"],
        seeds=[1],
        progress=False,
        evaluate_trials=1,
    )
    with (out / "summary.csv").open(newline="") as f:
        (row,) = list(csv.DictReader(f))
    run = out / "high_module" / "seed_1"
    task = load_task(run / "task.yaml")
    policy = read_policy(run / study.evaluate_policy_file)
    scenario = rollout_scenario(task)
    scenario.robot.time_step = study.evaluate_time_step
    scenario.duration = study.evaluate_duration
    direct = evaluate(
        "high",
        policy.base_weights,
        policy.modules["high"],
        [0],
        environment_name=environment_preset(task),
        height=0.08,
        encoding=policy.encoding,
        scenario=scenario,
    )
    assert row["eval_behaviour"] == "high"
    for label in ("base", "module"):
        s = summarise("high", direct[label])
        assert float(row[f"eval_{label}_measure_mean"]) == s["measure_mean"]
        assert float(row[f"eval_{label}_final_x_mean"]) == s["final_x_mean"]
    report = (out / "report.md").read_text()
    assert "| high_module | 1 | high | 1 | passed " in report
    assert "; trials 1.4 s; every trial in `trials.csv`" in report
    # Each behaviour timed to its own rise (two iterations: too short to reach it).
    assert "first reaches r0 + 0.9·(r_final − r0) of its own curve" in report
    assert "| high_module | 2 | " in report and "| not reached | — |" in report
    assert "| high: 0.08 m bars passed (of 3), base + module | clears 0.08 m" in report


def _generalisation_module():
    # The study script is a file, not a package module.
    path = STUDY.parent / "e13_generalisation.py"
    spec = importlib.util.spec_from_file_location("e13_generalisation", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_generalisation_report_from_a_results_folder(tmp_path):
    gen = _generalisation_module()
    # Every sweep's environment field exists in its behaviour's preset.
    for behaviour, field, values, _ in gen.SWEEPS:
        assert gen._environment(behaviour, field, values[0])[0].module == behaviour
    rows = []
    for value, base, module in ((0.6, [0.0, 0.0], [0.5, 0.7]), (0.7, [0.1, 0.1], [1.0, 1.2])):
        for label, measures in (("base", base), ("module", module)):
            for trial, m in enumerate(measures):
                rows.append(
                    {
                        "behaviour": "pipe",
                        "field": "diameter",
                        "value": value,
                        "label": label,
                        "trial": trial,
                        "status": "ok" if m != 0.7 else "fallen",
                        "measure": m,
                        "final_x": m,
                    }
                )
    with (tmp_path / "generalisation.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=gen.COLUMNS)
        w.writeheader()
        w.writerows(rows)
    text = gen.report(tmp_path).read_text()
    assert "## pipe: diameter (distance_on_pipe)" in text
    assert "Published: works for diameters above 0.6 m." in text
    # mean ± sample SD of the hand-made trials
    assert "| 0.6 | 0.000 ± 0.000 | 0.600 ± 0.141 | 0, 1 |" in text
    assert "| 0.7 | 0.100 ± 0.000 | 1.100 ± 0.141 | 0, 0 |" in text
    assert (tmp_path / "generalisation_pipe.png").stat().st_size > 1000


def _script(name):
    spec = importlib.util.spec_from_file_location(name, STUDY.parent / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_combination_verdicts_and_report_from_a_results_folder(tmp_path):
    comb = _script("e13_combinations")
    assert comb.judged_of("tilt", "pipe") == ("pipe", "tilt")
    assert comb.judged_of("low", "wall") == ("wall", "low")
    assert comb.judged_of("direction", "obstacle") == ("obstacle", "direction")
    assert comb.verdict([1.0, 1.0], [0.95, 0.93], (0, 0)) == "works"  # within 10 %
    assert comb.verdict([1.0, 1.0], [0.8, 0.8], (0, 0)) == "fails"
    assert comb.verdict([1.0, 1.0], [1.0, 1.0], (0, 1)) == "fails"  # a trial more failed
    assert comb.verdict([0.05], [0.035], (0, 0)) == "works"  # near 0: the absolute tolerance
    assert comb.verdict([0.0], [-0.01], (0, 0)) == "undecided"  # nothing achieved in either
    rows = [
        {
            "pair": "low+obstacle",
            "judged": "low",
            "other": "obstacle",
            "arm": arm,
            "trial": k,
            "status": "ok",
            "score": s,
            "final_x": 0.0,
        }
        for arm, scores in (("alone", [1.0, 1.0]), ("pair", [0.0, 1.0]))
        for k, s in enumerate(scores)
    ]
    with (tmp_path / "combinations.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=comb.COLUMNS)
        w.writeheader()
        w.writerows(rows)
    text = comb.report(tmp_path).read_text()
    line = next(x for x in text.splitlines() if x.startswith("| low+obstacle"))
    assert "| 1.000 ± 0.000 | 0.500 ± 0.707 | 0, 0 | fails | fails | the head sensor" in line


@pytest.mark.slow  # one pair's Diagram and two 1.4 s trials
def test_a_pair_runs_both_modules_on_the_base():
    comb = _script("e13_combinations")
    base = read_policy(resolve_policy_name("base_walking_s1")).base_weights
    rng = np.random.default_rng(3)
    weights = {m: 0.2 * rng.standard_normal((3, 20)) for m in ("high", "tilt")}
    rows = comb.pair_trials("high", "tilt", base, weights, 1, duration=1.4)
    assert [r["arm"] for r in rows] == ["alone", "pair"]
    assert all(r["status"] == "ok" for r in rows)
    # The tilt module acts: the two arms differ.
    assert rows[0]["final_x"] != rows[1]["final_x"]


def test_evaluate_duration_is_checked(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(STUDY.read_text().replace("evaluate_duration: 30.0", "evaluate_duration: 0"))
    with pytest.raises(LearningStudyError, match=r"evaluate_duration must be in \(0, 600\] s"):
        load_learning_study(bad)


def test_best_seed_is_the_run_whose_module_scored_highest(tmp_path):
    rows = [
        ("pipe_module", 1, "0.0"),
        ("pipe_module", 2, "2.1"),
        ("pipe_module", 3, "2.1"),  # a tie: the lower seed
        ("pipe_module", 4, "nan"),
        ("wall_module", 1, "0.3"),
    ]
    with (tmp_path / "summary.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["condition", "seed", "eval_module_measure_mean"])
        w.writerows(rows)
    assert best_seed(tmp_path, "pipe_module") == 2
    assert best_seed(tmp_path, "wall_module") == 1
    assert best_seed(tmp_path, "high_module") is None
    with pytest.raises(SystemExit, match="summary.csv"):
        best_seed(tmp_path / "nowhere", "pipe_module")


def test_sub_reward_table_gives_the_start_and_the_final_window(tmp_path, capsys):
    spec = importlib.util.spec_from_file_location(
        "e13_sub_rewards", STUDY.parent / "e13_sub_rewards.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    cols = ["iteration", "index", "reward", "w_distance", "w_instability", "passed", "status"]
    for seed, scale in ((1, 1.0), (2, 3.0)):
        run = tmp_path / "high_module" / f"seed_{seed}"
        run.mkdir(parents=True)
        with (run / "learning.csv").open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(cols)
            for it in range(4):  # instability falls 4, 3, 2, 1 (x scale); reward = -it.
                for k in range(2):
                    w.writerow([it, k, -scale * (4 - it), 0.0, scale * (4 - it), it / 3, "ok"])
    assert mod.main([str(tmp_path), "--window", "2"]) == 0
    out = capsys.readouterr().out
    assert "#### high_module (2 runs: seed_1, seed_2)" in out
    # Mean over seeds (scale 1 and 3): iteration 0 → 8.0; last 2 iterations → mean(2, 1) x 2 = 3.0.
    assert "| w_instability | 8.000 | 3.000 | -5.000 |" in out
    assert "| passed | 0.000 | 0.833 | +0.833 |" in out
    assert mod.main([str(tmp_path / "empty")]) == 2
