"""Scenario fields robot.servo and controller.tracking_error.amplitude_reading, end to end."""

import numpy as np
import pytest

from morf_drake.build import build_scenario
from morf_drake.paths import scenarios_dir
from morf_drake.scenario import ScenarioError, load_scenario
from morf_drake.simulation import electrical_power, simulate
from morf_drake.systems.signal import WindowAmplitudeTrackingError


def _load(*overrides):
    return load_scenario(
        scenarios_dir() / "morf_open_loop.yaml",
        ["controller.adaptation=!DualIntegralLearner {}", "duration=0.5", *overrides],
    )


def test_mx106_morf_with_a_window_reading_builds_runs_and_draws_power():
    sc = _load(
        "robot.servo=MX-106",
        "robot.supply_voltage=12.0",
        "controller.tracking_error.form=amplitude",
        "controller.tracking_error.amplitude_reading=rms",
    )
    built = build_scenario(sc)
    assert built.robot.servo_spec.name == "MX-106"
    assert isinstance(built.tracking_error, WindowAmplitudeTrackingError)
    table = simulate(built)
    p = electrical_power(table, built)
    # 18 servos' standby draw (100 mA at 12 V) is the floor; walking draws more.
    assert p.shape == table["time"].shape
    assert np.all(p >= 18 * 12.0 * 0.100 - 1e-9)
    assert np.mean(p) > 18 * 12.0 * 0.100 + 1.0


def test_extremum_is_the_default_reading():
    # The build path of the default (AmplitudeTrackingError) is exercised by
    # tests/test_build_tracking_error_columns.py; here only the default itself.
    assert (
        _load(
            "controller.tracking_error.form=amplitude"
        ).controller.tracking_error.amplitude_reading
        == "extremum"
    )


@pytest.mark.parametrize(
    "override, field",
    [
        ("controller.tracking_error.amplitude_reading=peak", "amplitude_reading"),
        ("robot.servo=AX-12A", "robot.servo"),
        ("robot.servo=MX-28", "robot.servo"),
    ],
)
def test_bad_values_name_the_field(override, field):
    with pytest.raises(ScenarioError, match=field):
        _load(override)


def test_mx106_supply_range_and_current_cut_follow_the_servo():
    # MX-106's range ends at 14.8 V (the XM430's at 16 V): 15.5 V is refused only with it.
    _load("robot.supply_voltage=15.5")
    with pytest.raises(ScenarioError, match="robot.supply_voltage"):
        _load("robot.servo=MX-106", "robot.supply_voltage=15.5")
    # A 3 A cut is below the MX-106's 3.84 A at 12 V but above the XM430's 2.3 A at 12 V.
    cut = "perturbations.current=[{time: 0.2, reduction: 3.0}]"
    _load("robot.servo=MX-106", "robot.supply_voltage=12.0", cut)
    with pytest.raises(ScenarioError, match="reduction"):
        _load("robot.supply_voltage=12.0", cut)
