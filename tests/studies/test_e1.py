"""E1: DL and DIL against the square-wave setpoint 0, +1, −1, +1 (Papers I/II Figs. 2–3).

The learner runs alone in its setpoint loop (:mod:`morf_drake.study.setpoint`);
the study file runs the three conditions through the study engine.
"""

from pathlib import Path

import pytest

from morf_drake.cli import main
from morf_drake.study.setpoint import SetpointLoop, run_setpoint_task, simulate_loop
from morf_drake.study.spec import StudyError, load_study
from morf_drake.study.store import read_results
from morf_drake.timing import CONTROL_PERIOD

STUDY = Path(__file__).resolve().parents[2] / "studies" / "e1_dual_learners.yaml"
#: Every plateau 20 s (the DIL settles to 1e-3 in ≈ 13 s with the Paper I set).
SETTLED = [2.0, 20.0, 20.0, 20.0]


def run(learner: str, parameters: str, plateaus=None):
    loop = SetpointLoop(learner=learner, parameters=parameters)
    if plateaus is not None:
        loop.plateaus = list(plateaus)
    return simulate_loop(loop)


def test_dil_removes_the_steady_state_error_and_dl_keeps_it():
    dil = run("dil", "paper1", SETTLED).end_errors()
    dl = run("dl", "paper1", SETTLED).end_errors()
    assert all(abs(e) < 1e-3 for e in dil), dil
    # Plateaus at ±1 (the first, at 0, has nothing to learn).
    assert all(abs(e) > 0.05 for e in dl[1:]), dl
    # The DL's steady error at +1 is 1 / (1 + B_f/(1 − A_f) + B_s/(1 − A_s)) (Paper I set).
    a_f, a_s, b_f, b_s = 0.2, 0.4, 0.2, 0.02
    assert dl[3] == pytest.approx(1 / (1 + b_f / (1 - a_f) + b_s / (1 - a_s)), rel=1e-6)


def test_savings_on_relearning_after_a_brief_minus_one():
    # Default plateaus: 2 s at 0, 20 s at +1, 1 s at −1, 20 s at +1.
    dil = run("dil", "paper1")
    r1, r2 = dil.rise_times()
    assert r2 < r1, (r1, r2)
    # ... although the second rise starts below the output before learning.
    assert dil.x[dil.plateau_bounds()[2][1]] < 0.0
    assert abs(dil.end_errors()[1]) < 1e-3 and abs(dil.end_errors()[3]) < 1e-3

    smith = run("dl", "smith2006")
    r1, r2 = smith.rise_times()
    assert r2 < r1, (r1, r2)
    assert smith.x[smith.plateau_bounds()[2][1]] < 0.0
    assert abs(smith.end_errors()[3]) > 0.05


def test_dl_with_the_paper1_set_forgets_within_a_step():
    # Documented limitation: with A_s = 0.4 the plain DL settles in one
    # 60 Hz step, so it cannot show savings (both rises take one step).
    r1, r2 = run("dl", "paper1").rise_times()
    assert r1 == pytest.approx(CONTROL_PERIOD) and r2 == pytest.approx(CONTROL_PERIOD)


def test_the_study_runs_its_three_conditions_through_the_engine(tmp_path):
    out = tmp_path / "e1"
    argv = ["study", str(STUDY), "--out", str(out), "--workers", "1", "--no-progress"]
    argv += ["--set", "base.setpoint_loop.plateaus=[0.5, 4, 0.5, 4]"]
    assert main(argv) == 0
    cols = read_results(out / "results.csv")
    assert list(cols["condition"]) == ["DL_paper1", "DIL_paper1", "DL_smith2006"]
    assert set(cols["status"]) == {"ok"}
    by = dict(zip(cols["condition"], cols["end_error_4"], strict=True))
    assert abs(by["DIL_paper1"]) < abs(by["DL_smith2006"]) < abs(by["DL_paper1"])
    report = (out / "report.md").read_text()
    assert "Published vs ours" in report and "end_error_4" in report
    for name in ("setpoint", "x", "error"):
        assert (out / "figures" / f"timeseries_{name}.png").read_bytes()[:4] == b"\x89PNG"
    assert len(list((out / "timeseries").glob("*.csv.gz"))) == 3


def test_a_bad_setpoint_loop_is_refused_at_load_naming_the_field(tmp_path):
    with pytest.raises(StudyError, match=r"setpoint_loop\.learner must be one of"):
        load_study(STUDY, ["conditions[0].set=[setpoint_loop.learner=afdc]"])
    with pytest.raises(StudyError, match=r"plateaus must give one length per level"):
        load_study(STUDY, ["base.setpoint_loop.plateaus=[1, 2]"])
    with pytest.raises(StudyError, match=r"unknown key 'robot'"):
        load_study(STUDY, ["conditions[1].set=[robot.name=morf]"])


def test_a_failed_loop_is_a_failed_row_not_an_exception():
    task = {"base": "setpoint_loop: {learner: dil}\n", "overrides": ["setpoint_loop.levels=[1]"]}
    result = run_setpoint_task(task)
    assert result["row"]["status"] == "failed"
    assert "one length per level" in result["row"]["error"]
