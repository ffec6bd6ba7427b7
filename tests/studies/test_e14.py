"""E14: the course metrics (time to finish, stuck on a step, CoT as Paper V) on synthetic
signals, and the study's short variant (three conditions on the course)."""

import csv

import numpy as np
import pytest

from morf_drake.cli import main
from morf_drake.metrics import STUCK_PROGRESS, course_summary, stuck_mask
from studies.e14_course_figures import main as figures_main

T = np.arange(0, 20 * 60 + 1) / 60.0


def _course_table(position, step):
    return {
        "time": T,
        "path_position": position,
        "course_remaining": 5.0 - position,
        "course_step": step,
        "course_zone": 0 * T,
    }


def test_stuck_is_no_progress_for_two_seconds_while_climbing():
    # 0.1 m/s, then stopped from 8 s to 11 s, then on; climbing step 0 from 6 s to 14 s.
    s = np.where(T < 8, 0.1 * T, np.where(T < 11, 0.8, 0.8 + 0.1 * (T - 11)))
    climbing = (T >= 6) & (T < 14)
    mask = stuck_mask(T, s, climbing)
    assert mask.any() and not mask[T < 6].any()
    stuck_t = T[mask]
    # Stuck from the stop until it walks on (each end widened by the 0.02 m allowed).
    assert stuck_t[0] == pytest.approx(8 - STUCK_PROGRESS / 0.1, abs=0.02)
    assert stuck_t[-1] == pytest.approx(11 + STUCK_PROGRESS / 0.1, abs=0.02)
    # A stop shorter than STUCK_TIME is not stuck.
    s2 = np.where(T < 8, 0.1 * T, np.where(T < 9.5, 0.8, 0.8 + 0.1 * (T - 9.5)))
    assert not stuck_mask(T, s2, climbing).any()


def test_course_summary_time_to_finish_and_stuck_per_step():
    s = np.where(T < 8, 0.4 * T, np.where(T < 12, 3.2, 3.2 + 0.4 * (T - 12)))
    step = np.where((T >= 7) & (T < 13), 1.0, -1.0)
    out = course_summary(_course_table(s, step))
    # Finishes where 5 m is reached: 12 s + 1.8 / 0.4.
    assert out["time_to_finish"]["value"] == pytest.approx(16.5, abs=1 / 60)
    assert out["stuck_step1"]["value"] == 1.0 and out["stuck_step0"]["value"] == 0.0
    assert out["reached_step0"]["value"] == 0.0 and out["reached_step1"]["value"] == 1.0
    assert out["stuck_time_step1"]["value"] == pytest.approx(4.0 + 0.05 / 0.4 + 1 / 60, abs=0.1)
    assert out["stuck_fraction"]["value"] == pytest.approx(1 / 3)
    never = course_summary(_course_table(0.1 * T, -1 + 0 * T))
    assert never["time_to_finish"]["value"] is None  # not finished (NaN)
    assert never["course_speed"]["value"] == pytest.approx(0.1)


def test_course_cost_of_transport_is_papers():
    """P / (m g v): 1 N·m at 2 rad/s on one joint, 4.2 kg, 9.82 m/s², 0.25 m/s."""
    table = _course_table(0.25 * T, -1 + 0 * T)
    table["torque_BC0"] = np.ones_like(T)
    table["velocity_BC0"] = 2.0 + 0 * T
    out = course_summary(table, total_mass=4.2)
    assert out["course_cost_of_transport"]["value"] == pytest.approx(2.0 / (4.2 * 9.82 * 0.25))


def test_e14_short_variant_runs_the_three_conditions(tmp_path, study_argv):
    assert main(study_argv("e14_course.yaml", tmp_path, ["base.duration=1.5", "seeds=1"])) == 0
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert sorted(r["condition"] for r in rows) == ["DIL", "fixed_0.30Hz", "fixed_1.6Hz"]
    assert all(r["status"] == "ok" for r in rows), [r["error"] for r in rows]
    by = {r["condition"]: r for r in rows}
    assert float(by["fixed_1.6Hz"]["final_frequency"]) == pytest.approx(1.6)
    assert float(by["fixed_0.30Hz"]["final_frequency"]) == pytest.approx(0.30)
    # The DIL adapts on the raw error of the learned pattern (it leaves 0.30 Hz).
    assert float(by["DIL"]["final_frequency"]) != pytest.approx(0.30)
    for r in rows:
        assert float(r["course_progress"]) > 0 and "stuck_fraction" in r
    assert "Published vs ours" in (tmp_path / "report.md").read_text()
    assert figures_main([str(tmp_path)]) == 0
    assert (tmp_path / "figures" / "along_course.png").stat().st_size > 10_000
