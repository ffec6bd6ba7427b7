"""The calibration study: the servo top-speed factor that puts MORF's stand knee at 0.27.

Runs the study file's short variant (two factors, two φ, 3 s) the way CI
does and checks that the report's fit row is the interpolation of this run's
``results.csv`` and that the study marks itself as a calibration.
"""

import math

from study_helpers import STUDIES, study_argv

from morf_drake.cli import main
from morf_drake.study import statistics as analysis
from morf_drake.study.spec import load_study
from morf_drake.study.store import read_results

STUDY = "calibrate_morf_knee.yaml"


def test_short_variant_fits_the_factor_from_its_own_results(tmp_path):
    sets = ["axes[0].values=1.0,0.9", "axes[1].values=0.2,0.35", "base.duration=3"]
    assert main(study_argv(STUDY, tmp_path, sets)) == 0
    table = read_results(tmp_path)
    assert set(table["status"]) == {"ok"} and len(table["status"]) == 4
    fit = analysis.fit_set_point(table, "robot.servo_speed_scale", "controller.phi0", 0.008, 0.27)
    # A slower servo falls behind the gait at a lower φ: its knee is lower.
    assert fit.set_points[0] < fit.set_points[1]  # factor 0.9 before 1.0
    line = next(
        x for x in (tmp_path / "report.md").read_text().splitlines() if "top-speed factor" in x
    )
    if math.isfinite(fit.value):
        assert 0.9 <= fit.value <= 1.0
        assert f"robot.servo_speed_scale = {fit.value:.4g}" in line
    else:
        assert "n/a (no two values" in line
    # E2 is the calibration's check on the scoreboard, not a reproduction.
    e2 = load_study(STUDIES / "e2_frequency_sweep.yaml")
    assert e2.report.scoreboard.verdict == "calibration"
