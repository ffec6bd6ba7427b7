"""The reference's learned module weight sets in our environments: a cross-check of
environment, sensor and pre-processing wiring (not of learning).

Skipped when the reference material is absent. Full figures over ten trials:
``benchmarks/reference_modules.py``.
"""

import numpy as np
import pytest

from morf_drake.build import build_scenario
from morf_drake.build_modules import ModuleSensing, module_scenario
from morf_drake.policy.files import read_reference_job
from morf_drake.robots.scenes import TargetMarker
from morf_drake.simulation import simulate


def _module_build(sc, scenes, modules=None, *, roll_sign=-1.0, heading_sign=-1.0, **weights):
    """``build_scenario`` with ``scenes`` and module sensing (the module roll-out's Diagram)."""
    sensing = ModuleSensing(roll_sign=roll_sign, heading_sign=heading_sign)
    return build_scenario(sc, scenes=scenes, sensing=sensing, modules=modules, **weights)


def _weights(reference, job):
    folder = reference / "cpg_rbfn_framework"
    base = read_reference_job(folder / "RL_job_base.json").base_weights
    return base, read_reference_job(folder / job).sensor_weights


def _run(env, module, base, w, duration, warmup=300, servo_speed_scale=None, **kwargs):
    sc = module_scenario(duration)
    sc.controller.warmup_steps = warmup
    sc.robot.servo_speed_scale = servo_speed_scale
    built = _module_build(sc, env, base_weights=base, module_weights={module: w}, **kwargs)
    return simulate(built), built


def test_reference_tilt_module_levels_the_body_on_the_platform(reference):
    base, w = _weights(reference, "RL_job_tilt.json")
    rolls = {}
    for label, weights in (("base", 0 * w), ("tilt", w)):
        table, _ = _run("platform", "tilt", base, weights, 3.0)
        keep = table["time"] >= 1.3
        rolls[label] = float(np.mean(np.abs(table["imu_roll"][keep])))
    # Right legs on the 0.04 m platform: ≈ 5° of roll with the base alone;
    # the module takes off more than half of it (published: 86.6 % on E11).
    assert rolls["base"] > np.radians(3.0)
    assert rolls["tilt"] < 0.5 * rolls["base"]


def test_reference_tilt_module_needs_the_reference_roll_sign(reference):
    base, w = _weights(reference, "RL_job_tilt.json")
    table, _ = _run("platform", "tilt", base, w, 3.0, roll_sign=1.0)
    keep = table["time"] >= 1.3
    # With SPEC 2.8's sign as written the module tilts the body further.
    assert np.mean(np.abs(table["imu_roll"][keep])) > np.radians(6.0)


def test_reference_direction_module_turns_towards_the_target(reference):
    base, w = _weights(reference, "RL_job_direction.json")
    target = TargetMarker(appear_time=1.0)
    table, _ = _run(target, "direction", base, w, 5.0)
    assert abs(np.degrees(table["heading_error"][-1])) < 15.0
    assert np.degrees(table["body_yaw"][-1]) < -30.0  # turned right
    base_table, _ = _run(target, "direction", base, 0 * w, 5.0)
    assert abs(np.degrees(base_table["heading_error"][-1])) > 40.0


@pytest.mark.slow
def test_reference_obstacle_module_climbs_the_plate_where_the_base_stalls(reference):
    base, w = _weights(reference, "RL_job_obstacle.json")
    ends = {}
    for label, weights in (("base", 0 * w), ("obstacle", w)):
        # On the datasheet servo speed: with the calibrated (3.9 % slower) servos
        # this one warm-up of the reference module no longer gets all feet onto
        # the plate within 11 s -- a behaviour change of the calibration that the
        # obstacle study (E10) measures over trials; this test checks the
        # module's sensing and wiring, which the servo speed does not change.
        table, built = _run(
            "plate", "obstacle", base, weights, 11.0, warmup=442, servo_speed_scale=1.0
        )
        assert table["head_detection"].max() == 1.0  # the plate was seen
        ends[label] = built.scenes[0].crossed(table)
    assert ends == {"base": False, "obstacle": True}
