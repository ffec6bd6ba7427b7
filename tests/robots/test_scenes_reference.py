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
def test_reference_obstacle_module_acts_from_the_first_plate_detection(reference):
    """The reference's obstacle module, wired to the head sensor, changes the gait once
    the plate is seen and not before.

    Whether it then gets all feet onto the plate is a measurement over trials
    (E10, ``studies/e10_obstacle_generalisation.yaml``): on the body corrected
    after the reference scene (the body box at the body's origin, no
    respondable head) this one warm-up no longer crosses the 0.04 m plate.
    """
    base, w = _weights(reference, "RL_job_obstacle.json")
    tables = {}
    for label, weights in (("base", 0 * w), ("obstacle", w)):
        table, built = _run("plate", "obstacle", base, weights, 11.0, warmup=442)
        tables[label] = table
    seen = tables["obstacle"]["head_detection"]
    assert seen.max() == 1.0  # the plate was seen
    first = int(np.argmax(seen > 0))
    names = [f"target_{j}{i}" for i in range(6) for j in ("BC", "CF", "FT")]
    before = [
        np.array_equal(tables["base"][n][:first], tables["obstacle"][n][:first]) for n in names
    ]
    assert all(before)  # no detection yet: the module's output is zero
    after = max(
        float(np.max(np.abs(tables["base"][n][first:] - tables["obstacle"][n][first:])))
        for n in names
    )
    assert after > 0.01  # rad: the module moves the joints once the plate is seen
