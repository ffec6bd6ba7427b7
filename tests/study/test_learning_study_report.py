"""Learning-study tables, mean ± SD curves and the reach computation on synthetic learning.csv."""

import csv
import re

import numpy as np
import pytest

from morf_drake.learning.figures import stack_curves
from morf_drake.sample_stats import mean_sd
from morf_drake.study.learning import (
    run_learning_study,
    run_summary,
    study_curves,
    write_study_report,
)
from morf_drake.study.spec import (
    LearningCondition,
    LearningStudy,
    LearningStudyError,
    load_learning_study,
)
from morf_drake.study.statistics import first_reach, reach

COLUMNS = ["iteration", "index", "sigma", "reward", "distance", "w_distance", "speed"]
COLUMNS += ["power", "cot", "status", "error", "wall_time"]


def write_run(folder, rewards, *, speed=0.1, cot=0.7, failed=()):
    """A learning.csv with ``rewards[i][k]`` for roll-out k of iteration i."""
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / "learning.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for i, row in enumerate(rewards):
            for k, r in enumerate(row):
                # m·g = 10 N: power = CoT · m g · speed (the first roll-out: no CoT).
                c = float("nan") if (i, k) == (0, 0) else cot + 0.01 * i
                power = 1.0 if c != c else c * 10.0 * speed
                status = "failed" if (i, k) in failed else "ok"
                row = [i, k, 0.02, repr(r), repr(r / 3), repr(r), speed, power, repr(c)]
                w.writerow(row + [status, "", 1.0])
    return folder


def test_run_summary_final_window_best_and_metrics(tmp_path):
    rewards = [[0.0, 0.2], [0.4, 0.6], [0.8, 1.4], [1.0, 1.2]]
    d = write_run(tmp_path / "run", rewards, failed={(1, 0)})
    s = run_summary(d, final_window=2)
    assert s["iterations"] == 4 and s["final_window"] == 2
    assert s["final_reward"] == pytest.approx((1.1 + 1.1) / 2)
    assert s["last_mean_reward"] == pytest.approx(1.1)
    assert (s["best_reward"], s["best_iteration"]) == (1.4, 2)
    assert s["final_cot"] == pytest.approx(np.mean([0.72, 0.72, 0.73, 0.73]))
    assert s["final_speed"] == pytest.approx(0.1)
    assert s["final_distance"] == pytest.approx(np.mean([0.8, 1.4, 1.0, 1.2]) / 3)
    assert s["failed_rollouts"] == 1
    # A window longer than the run uses every iteration; the NaN CoT is skipped.
    s_all = run_summary(d, final_window=50)
    assert s_all["final_window"] == 4
    assert s_all["final_reward"] == pytest.approx(np.mean([0.1, 0.5, 1.1, 1.1]))
    assert np.isfinite(s_all["final_cot"])


def test_pooled_cot_is_energy_per_distance_not_a_mean_of_ratios():
    from morf_drake.study.statistics import pooled_cot

    # m g = 10 N: a walking roll-out (CoT 1) and a near-standing one (CoT 50).
    power, speed = np.array([1.0, 0.5]), np.array([0.1, 0.001])
    cot = power / (10.0 * speed)
    assert pooled_cot(power, speed, cot) == pytest.approx(0.75 / (10.0 * 0.0505))
    assert np.mean(cot) > 20  # what a plain mean would report
    assert np.isnan(pooled_cot(power, -speed, cot))  # no forward progress
    assert np.isnan(pooled_cot(power, speed, [np.nan, np.nan]))


def test_stack_curves_trims_to_shortest_and_uses_sample_sd():
    its, mean, sd, n = stack_curves([[0.0, 1.0, 2.0], [2.0, 3.0]])
    assert n == 2 and list(its) == [0, 1]
    assert list(mean) == [1.0, 2.0]
    assert sd == pytest.approx([np.sqrt(2.0), np.sqrt(2.0)])
    _, _, sd1, n1 = stack_curves([[1.0, 2.0]])
    assert n1 == 1 and np.all(np.isnan(sd1))
    m, s, k = mean_sd([1.0, 0.8, float("nan")])
    assert (m, k) == (pytest.approx(0.9), 2) and s == pytest.approx(np.std([1.0, 0.8], ddof=1))


def test_reach_seed_mean_and_per_seed():
    assert first_reach([0.1, 0.5, 0.4, 0.9], 0.45) == 1
    assert first_reach([0.1, 0.2], 0.45) is None
    curves = {
        "prior": [np.array([0.5, 0.8, 1.0, 1.0]), np.array([0.3, 0.6, 0.7, 1.0])],
        "scratch": [np.array([0.0, 0.2, 0.5, 0.8]), np.array([0.0, 0.1, 0.3, 0.6])],
    }
    res = reach(curves, 0.7, {"prior": 0.8, "scratch": 0.8})
    # prior: seed-mean 0.4, 0.7, ... → iteration 1, i.e. 2 iterations × 0.8 min.
    assert res["prior"]["iteration"] == 1
    assert res["prior"]["minutes"] == pytest.approx(1.6)
    assert res["prior"]["per_seed"] == [1, 2]
    # scratch: seed-mean 0, 0.15, 0.4, 0.7 → iteration 3; seed 2 never.
    assert res["scratch"]["iteration"] == 3 and res["scratch"]["per_seed"] == [3, None]
    res_hi = reach(curves, 2.0, {"prior": 0.8, "scratch": 0.8})
    assert res_hi["prior"]["iteration"] is None and res_hi["prior"]["minutes"] is None
    assert res_hi["prior"]["minutes_compared"] == pytest.approx(3.2)


def _study(**kw):
    return LearningStudy(
        id="T",
        description="synthetic",
        seeds=[1, 2],
        conditions=[LearningCondition("scratch"), LearningCondition("prior")],
        published="13 vs 133 minutes",
        **kw,
    )


def _rows(out, study, rollouts=2, duration=6.0):
    rows = []
    for c in study.conditions:
        for seed in study.seeds:
            rows.append(
                {
                    "condition": c.name,
                    "seed": seed,
                    **run_summary(out / c.name / f"seed_{seed}", study.final_window),
                    "iterations_run_now": 0,
                    "rollouts_per_iteration": rollouts,
                    "rollout_duration": duration,
                }
            )
    return rows


def test_write_study_report_tables_curves_and_reach(tmp_path):
    out = tmp_path / "study"
    # scratch: seed 1 ends at 1.0, seed 2 at 0.8 (final window 2: both flat at the end).
    write_run(out / "scratch" / "seed_1", [[0.0, 0.0], [0.5, 0.5], [1.0, 1.0], [1.0, 1.0]])
    write_run(out / "scratch" / "seed_2", [[0.0, 0.0], [0.2, 0.2], [0.8, 0.8], [0.8, 0.8]])
    # prior: seed-mean 0.6, 0.95, 1.1, 1.2 → reaches the scratch final 0.9 at iteration 1.
    write_run(out / "prior" / "seed_1", [[0.7, 0.7], [1.0, 1.0], [1.2, 1.2], [1.2, 1.2]])
    write_run(out / "prior" / "seed_2", [[0.5, 0.5], [0.9, 0.9], [1.0, 1.0], [1.2, 1.2]])
    study = _study(reach_condition="scratch", final_window=2)
    rows = _rows(out, study)
    write_study_report(study, out, rows)
    report = (out / "report.md").read_text()
    # Final reward per condition: scratch 0.9 ± SD(1.0, 0.8), prior mean(1.2, 1.1) ± SD.
    sd = np.std([1.0, 0.8], ddof=1)
    assert f"| scratch | 2 | 4 | 0.900 ± {sd:.3f} |" in report
    assert f"| prior | 2 | 4 | 1.150 ± {np.std([1.2, 1.1], ddof=1):.3f} |" in report
    assert "Published: 13 vs 133 minutes" in report
    # Reach: 2 roll-outs × 6 s = 0.2 min per iteration.
    assert "reaches the final reward of `scratch` (0.900" in report
    assert "| prior | 1 | 0.4 | 1, 1 |" in report
    assert "| scratch | 2 | 0.6 | 2, — |" in report
    assert "Runs finished before this command" in report
    with (out / "curves.csv").open(newline="") as f:
        curves = list(csv.DictReader(f))
    prior_reward = [r for r in curves if r["condition"] == "prior" and r["quantity"] == "reward"]
    assert [float(r["mean"]) for r in prior_reward] == pytest.approx([0.6, 0.95, 1.1, 1.2])
    assert float(prior_reward[0]["sd"]) == pytest.approx(np.std([0.7, 0.5], ddof=1))
    assert {r["quantity"] for r in curves} >= {"reward", "speed", "cot", "w_distance"}
    with (out / "summary.csv").open(newline="") as f:
        summary = list(csv.DictReader(f))
    assert [(r["condition"], r["seed"]) for r in summary] == [
        ("scratch", "1"),
        ("scratch", "2"),
        ("prior", "1"),
        ("prior", "2"),
    ]
    for name in ("learning_curves.png", "prior/learning_curve.png", "scratch/sub_rewards.png"):
        assert (out / name).stat().st_size > 1000


def test_report_single_run_has_no_sd_and_unreached_condition(tmp_path):
    out = tmp_path / "study"
    write_run(out / "scratch" / "seed_1", [[0.0, 0.0], [1.0, 1.0]])
    write_run(out / "prior" / "seed_1", [[0.1, 0.1], [0.2, 0.2]])
    study = _study(reach_condition="scratch", final_window=1)
    study.seeds = [1]
    write_study_report(study, out, _rows(out, study))
    report = (out / "report.md").read_text()
    assert "| scratch | 1 | 2 | 1.000 | 1.000 |" in report
    assert "| prior | not reached in 2 | > 0.4 | — |" in report
    assert set(study_curves([out / "prior" / "seed_1"])) >= {"reward", "w_distance"}


def test_study_file_checks_final_window_and_conditions(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("id: X\nconditions:\n  - {name: a}\nfinal_window: 0\n")
    with pytest.raises(LearningStudyError, match="final_window must be in"):
        load_learning_study(p)
    p.write_text("id: X\nconditions:\n  - {name: a}\n")
    with pytest.raises(LearningStudyError, match=r"conditions: choose from \['a'\]"):
        run_learning_study(p, tmp_path / "out", conditions=["b"], progress=False)


def test_report_from_existing_folders_without_learning(tmp_path):
    from morf_drake.learning.task import dump_task
    from morf_drake.study.learning import condition_task, report_learning_study

    p = tmp_path / "s.yaml"
    p.write_text(
        "id: R\ntask: base_walking\nseeds: [1]\nreach_condition: a\nfinal_window: 1\n"
        "conditions:\n  - {name: a, set: [encoding=indirect]}\n"
        "  - {name: b, set: [encoding=direct]}\n"
    )
    from morf_drake.study.spec import load_learning_study as load

    study = load(p)
    out = tmp_path / "out"
    runs = {("a", 1): [[0.0, 0.0], [1.0, 1.0]], ("a", 2): [[0.0, 0.0], [0.6, 0.6]]}
    runs[("b", 3)] = [[0.5, 0.5], [0.9, 0.9]]
    for (c, seed), rewards in runs.items():
        d = write_run(out / c / f"seed_{seed}", rewards)
        cond = next(x for x in study.conditions if x.name == c)
        extra = ["pibb.rollouts=4"] if c == "b" else []
        (d / "task.yaml").write_text(dump_task(condition_task(study, cond, seed, extra)))
    (out / "b" / "seed_x").mkdir()  # not a seed folder: ignored
    report_learning_study(p, out, evaluate=False, progress=False)
    with (out / "summary.csv").open(newline="") as f:
        rows = {(r["condition"], r["seed"]): r for r in csv.DictReader(f)}
    assert sorted(rows) == [("a", "1"), ("a", "2"), ("b", "3")]
    assert rows[("a", "2")]["task_matches_study"] == "True"
    assert rows[("b", "3")]["task_matches_study"] == "False"
    assert rows[("b", "3")]["rollouts_per_iteration"] == "4"
    report = (out / "report.md").read_text()
    assert "Seeds: a [1, 2], b [3]" in report
    assert "not the task the study file gives them (compare task.yaml): b/seed_3" in report
    # Target: a's final 0.8; b reaches it at iteration 1 = 2 iterations × 4 × 6 s = 0.8 min.
    assert "| b | 1 | 0.8 | 1 |" in report
    with pytest.raises(LearningStudyError, match="no <condition>/seed_<s>/learning.csv"):
        report_learning_study(p, tmp_path / "empty", evaluate=False, progress=False)


def test_report_compares_runs_of_different_length_at_equal_iterations(tmp_path):
    out = tmp_path / "study"
    write_run(out / "scratch" / "seed_1", [[0.0, 0.0], [0.4, 0.4], [0.6, 0.6], [2.0, 2.0]])
    write_run(out / "prior" / "seed_1", [[0.3, 0.3], [0.5, 0.5], [0.7, 0.7]])
    study = _study(final_window=2)
    study.seeds = [1]
    write_study_report(study, out, _rows(out, study))
    report = (out / "report.md").read_text()
    assert "mean over iterations 1..2 (the last 2 that every run has)" in report
    assert "| scratch | 1 | 0.500 |" in report and "| prior | 1 | 0.600 |" in report
    # Its own final (last 2 of 4) stays in the learning table.
    assert "| scratch | 1 | 4 | 1.300 |" in report


def test_first_reach_with_a_window_ignores_a_start_above_a_falling_curve():
    # Iteration 0 (the unperturbed start) is above the final level, then the curve
    # falls and climbs back: only the climb counts with a window.
    curve = [-0.06, -0.8, -0.5, -0.4, -0.3, -0.25, -0.2, -0.22]
    target = float(np.mean(curve[-3:]))
    assert first_reach(curve, target) == 0
    assert first_reach(curve, target, window=3) == 5  # its own last window
    assert first_reach(curve, 0.0, window=3) is None
    assert first_reach([1.0, 2.0], 0.0, window=3) is None  # no full window
    res = reach({"a": [np.array(curve)]}, target, {"a": 0.8}, window=3)
    assert res["a"]["iteration"] == 5 and res["a"]["minutes"] == pytest.approx(4.8)


def test_an_order_row_of_a_learning_study_orders_the_conditions_of_summary(tmp_path):
    from morf_drake.study.spec import PublishedRow

    out = tmp_path / "study"
    # scratch ends at 1.0 and 0.98, prior at 1.5 and 1.52: prior > scratch (Welch p < 0.05).
    write_run(out / "scratch" / "seed_1", [[0.0, 0.0], [1.0, 1.0]])
    write_run(out / "scratch" / "seed_2", [[0.0, 0.0], [0.98, 0.98]])
    write_run(out / "prior" / "seed_1", [[0.7, 0.7], [1.5, 1.5]])
    write_run(out / "prior" / "seed_2", [[0.5, 0.5], [1.52, 1.52]])
    row = PublishedRow(
        quantity="ordering of the return",
        published="scratch > prior",
        metric="final_reward",
        stat="order",
        order=["scratch", "prior"],
    )
    study = _study(final_window=1, published_rows=[row])
    write_study_report(study, out, _rows(out, study))
    line = next(
        x
        for x in (out / "report.md").read_text().splitlines()
        if x.startswith("| ordering of the return |")
    )
    assert "prior > scratch" in line and "same order: **no**" in line


@pytest.mark.parametrize(
    ("row", "message"),
    [
        (
            "{quantity: q, metric: final_reward, stat: order, order: [a]}",
            "must list the published",
        ),
        ("{quantity: q, metric: final_reward, order: [a, b]}", "needs stat order"),
        ("{quantity: q, metric: final_reward, stat: knee}", "'published_rows[0].stat' must be"),
    ],
)
def test_learning_study_order_rows_are_checked(tmp_path, row, message):
    p = tmp_path / "s.yaml"
    p.write_text(
        f"id: X\nconditions:\n  - {{name: a}}\n  - {{name: b}}\npublished_rows:\n  - {row}\n"
    )
    with pytest.raises(LearningStudyError, match=re.escape(message)):
        load_learning_study(p)


def test_each_condition_is_timed_to_its_own_rise_per_named_curve(tmp_path):
    out = tmp_path / "study"
    # scratch's seed-mean reward 0, 0.5, 1.0, 1.0 (distance a third of it): half its rise at
    # iteration 1, 90 % at iteration 2; 2 roll-outs x 6 s = 0.2 simulated minutes each.
    for seed in (1, 2):
        write_run(
            out / "scratch" / f"seed_{seed}", [[0.0, 0.0], [0.5, 0.5], [1.0, 1.0], [1.0, 1.0]]
        )
        write_run(out / "prior" / f"seed_{seed}", [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    study = _study(
        final_window=1, reach_own_fraction=0.5, reach_own_quantities=["reward", "distance", "nope"]
    )
    write_study_report(study, out, _rows(out, study))
    report = (out / "report.md").read_text()
    assert "Convergence of the reward:" in report and "Convergence of the `distance`:" in report
    assert "| scratch | 4 | 0.000 | 1.000 | 0.500 | 1 | 0.4 | 1, 1 |" in report
    assert "| scratch | 4 | 0.000 | 0.333 | 0.167 | 1 | 0.4 | 1, 1 |" in report
    assert "| prior | 4 | 0.000 | 1.000 | 0.500 | 3 | 0.8 | 3, 3 |" in report
    assert "| scratch | no `nope` column in learning.csv |" in report


def test_reach_own_quantities_must_name_curves(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("id: X\nconditions:\n  - {name: a}\nreach_own_quantities: []\n")
    with pytest.raises(LearningStudyError, match="reach_own_quantities must list curve names"):
        load_learning_study(p)
