"""A calibration row: the parameter value that puts the set point φ*(β) at a published number."""

import numpy as np
import pytest

from morf_drake.study import statistics as analysis
from morf_drake.study.report import published_table, published_value
from morf_drake.study.spec import PublishedRow, StudyError, study_from_raw

PHI = np.round(np.arange(0.20, 0.361, 0.02), 2)


def _table(scales=(1.0, 0.9, 0.8)):
    """Error curves whose crossing of the bias 0.008 sits at φ = 0.4·k − 0.08 for scale k."""
    k = np.repeat(scales, PHI.size)
    phi = np.tile(PHI, len(scales))
    knee = 0.4 * k - 0.08  # 0.32, 0.28, 0.24
    return {
        "status": np.array(["ok"] * phi.size, dtype=object),
        "robot.servo_speed_scale": k,
        "controller.phi0": phi,
        # Linear in φ with slope 0.5: 0.008 exactly at φ = knee.
        "amplitude_error": 0.008 + 0.5 * (phi - knee),
    }


ROW = PublishedRow(
    quantity="factor",
    published="knee 0.27",
    value=0.27,
    metric="amplitude_error",
    stat="fit",
    fit="robot.servo_speed_scale",
    x="controller.phi0",
    bias=0.008,
    digits=4,
)


def test_the_fit_interpolates_the_parameter_between_the_bracketing_set_points():
    fit = analysis.fit_set_point(
        _table(), "robot.servo_speed_scale", "controller.phi0", 0.008, 0.27
    )
    np.testing.assert_allclose(fit.set_points, [0.24, 0.28, 0.32], atol=1e-12)
    # 0.27 lies between k = 0.8 (0.24) and 0.9 (0.28): three quarters of the way.
    assert fit.value == pytest.approx(0.875)
    assert fit.bracket == (0.8, 0.9)
    v, text, n = published_value(_table(), ROW)
    assert v == pytest.approx(0.875) and n == 3 and "0.875" in text
    line = published_table(_table(), [ROW], {}).splitlines()[-1]
    assert "calibration (fitted to the published value)" in line


def test_a_target_no_two_values_bracket_gives_no_fit():
    fit = analysis.fit_set_point(
        _table((1.0, 0.95)), "robot.servo_speed_scale", "controller.phi0", 0.008, 0.27
    )
    assert np.isnan(fit.value)
    v, text, _ = published_value(_table((1.0, 0.95)), ROW)
    assert np.isnan(v) and text.startswith("n/a (no two values")


def test_fit_rows_and_verdicts_are_checked_naming_the_key():
    base = {"base": {"duration": 1.0}}
    row = {"quantity": "q", "metric": "amplitude_error", "stat": "fit", "x": "controller.phi0"}
    with pytest.raises(StudyError, match=r"stat fit needs fit"):
        study_from_raw({**base, "report": {"published": [{**row, "bias": 0.008}]}}, "s.yaml")
    good = {**row, "bias": 0.008, "fit": "robot.servo_speed_scale"}
    with pytest.raises(StudyError, match=r"value' must be the published number"):
        study_from_raw({**base, "report": {"published": [good]}}, "s.yaml")
    board = {"id": "E2", "verdict": "calibration"}
    report = {"published": [{**good, "value": 0.27}], "scoreboard": board}
    study = study_from_raw({**base, "report": report}, "s.yaml")
    assert study.report.scoreboard.verdict == "calibration"
    with pytest.raises(StudyError, match=r"scoreboard.verdict must be one of"):
        bad = {**report, "scoreboard": {**board, "verdict": "great"}}
        study_from_raw({**base, "report": bad}, "s.yaml")
