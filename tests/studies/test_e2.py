"""E2: the φ sweep study file in its short variant (SPEC 4; Paper II Fig. 9)."""

from pathlib import Path

import pytest

from morf_drake.study import statistics as analysis
from morf_drake.study.store import read_results

STUDY = Path(__file__).resolve().parents[2] / "studies" / "e2_frequency_sweep.yaml"
CONDITIONS = {"morf_15.5V", "morf_12.8V", "sled_light", "sled_heavy", "gummiarm"}
#: The short variant: three φ points, 3 s runs (the last 1.5 s averaged).
PHIS = (0.1, 0.3, 0.5)


@pytest.fixture(scope="module")
def e2_short(tmp_path_factory):
    from morf_drake.cli import main

    out = tmp_path_factory.mktemp("e2")
    rc = main(
        [
            "study",
            str(STUDY),
            "--out",
            str(out),
            "--set",
            "axes[0].values=" + ",".join(str(p) for p in PHIS),
            "--set",
            "base.duration=3",
            "--workers",
            "1",
            "--no-progress",
        ]
    )
    return rc, out


def test_short_variant_runs_every_robot_and_writes_the_report(e2_short):
    rc, out = e2_short
    assert rc == 0
    table = read_results(out)
    assert set(table["condition"]) == CONDITIONS
    assert len(table["status"]) == len(CONDITIONS) * len(PHIS)
    assert set(table["status"]) == {"ok"}
    report = (out / "report.md").read_text()
    assert "Published vs ours" in report
    assert "knee of sensor_amplitude" in report
    for name in CONDITIONS:
        assert f"| {name} |" in report
    assert (out / "figures" / "curve_sensor_amplitude.png").stat().st_size > 0


def test_morf_knee_is_lower_at_the_lower_supply(e2_short):
    _, out = e2_short
    table = read_results(out)
    knees = {
        c.group["condition"]: analysis.curve_knee(c)
        for c in analysis.frequency_error_curve(table, group_by=["condition"])
    }
    low, high = knees["morf_12.8V"], knees["morf_15.5V"]
    assert low.value < high.value, (low, high)
    # Every robot's knee comes with an uncertainty (here: half the grid step).
    for name in CONDITIONS:
        assert knees[name].uncertainty > 0, name
