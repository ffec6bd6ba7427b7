"""MORF's robot fields for the calibration: the gait's BC swing and the servos' top speed."""

import math
import types

import numpy as np
import pytest

from morf_drake.robots import registry
from morf_drake.robots.gaits import CPG_AMPLITUDE, MORF_BC_AMPLITUDE_MAX, cpg_gait
from morf_drake.robots.servo import MORF_SERVO_SPEED_SCALE, RPM, XM430_W350
from morf_drake.scenario import RobotConfig, ScenarioError, load_scenario, validate_scenario
from morf_drake.scenario.checks import resolve_defaults


def test_a_derated_servo_keeps_its_stall_torque_and_loses_speed_at_every_supply():
    slow = XM430_W350.derated(0.8)
    for volts in (11.1, 12.8, 15.5):
        assert slow.stall_torque(volts) == XM430_W350.stall_torque(volts)
        assert slow.no_load_speed(volts) == pytest.approx(0.8 * XM430_W350.no_load_speed(volts))
    # The torque–speed line through (0, τ_stall) and (ω_noload, 0): b = τ_stall / ω_noload.
    b_12 = 4.1 / (0.8 * 46.0 * RPM)
    assert slow.back_emf_damping == pytest.approx(XM430_W350.back_emf_damping / 0.8)
    assert slow.back_emf_damping == pytest.approx(b_12, rel=0.05)  # one datasheet point: 12 V
    assert XM430_W350.derated(1.0) is XM430_W350
    for bad in (0.0, 1.2, -0.5):
        with pytest.raises(ValueError, match="speed_scale must be in"):
            XM430_W350.derated(bad)


def test_the_gait_takes_morf_s_bc_swing_and_refuses_it_for_other_robots():
    gait = cpg_gait("morf", bc_amplitude=0.2)
    np.testing.assert_allclose(np.abs(gait.matrix[0::3, 0]), 0.2 / CPG_AMPLITUDE)
    np.testing.assert_allclose(gait.matrix[1::3], cpg_gait("morf").matrix[1::3])  # CF unchanged
    with pytest.raises(ValueError, match="only MORF"):
        cpg_gait("sled_light", bc_amplitude=0.2)
    with pytest.raises(ValueError, match="must be > 0"):
        cpg_gait("morf", bc_amplitude=0.0)
    # The reference's BC target limit: 22° on the middle legs.
    assert MORF_BC_AMPLITUDE_MAX == pytest.approx(math.radians(22.0))


def test_the_robot_section_sets_the_servo_speed_and_the_gait():
    cfg = RobotConfig(name="morf", servo_speed_scale=0.7, bc_amplitude=0.25)
    servo = registry.robot_kind(cfg).options.servo_spec()
    assert servo.no_load_speed(15.5) == pytest.approx(0.7 * XM430_W350.no_load_speed(15.5))
    D, _ = registry.cpg_gait(cfg, None)
    assert abs(D[0, 0]) == pytest.approx(0.25 / CPG_AMPLITUDE)
    default = registry.robot_kind(RobotConfig(name="morf")).options.servo_spec()
    assert default.no_load_speed(15.5) == pytest.approx(
        MORF_SERVO_SPEED_SCALE * XM430_W350.no_load_speed(15.5)
    )
    with pytest.raises(ValueError, match="option of robot 'morf' only"):
        registry.robot_kind(
            types.SimpleNamespace(
                **{**vars(RobotConfig(name="sled_light")), "servo_speed_scale": 0.9}
            )
        )


def test_the_scenario_states_the_values_used_and_refuses_bad_ones_naming_the_field():
    sc = resolve_defaults(load_scenario("morf_stand_dil_high_phi"))
    assert sc.robot.servo_speed_scale == MORF_SERVO_SPEED_SCALE
    assert sc.robot.bc_amplitude == pytest.approx(0.30)
    cases = [
        ("morf_stand_dil_high_phi", "robot.servo_speed_scale", 1.5),
        ("morf_stand_dil_high_phi", "robot.servo_speed_scale", 0.0),
        ("morf_stand_dil_high_phi", "robot.bc_amplitude", 0.5),
        ("sled_light_dil", "robot.servo_speed_scale", 0.9),
        ("sled_light_dil", "robot.bc_amplitude", 0.2),
    ]
    for name, key, value in cases:
        sc = load_scenario(name)
        setattr(sc.robot, key.split(".")[1], value)
        with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
            validate_scenario(sc, warn=False)
