"""The public CPG gait maps: numbers, sign conventions, and which sign walks forward."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from morf_drake.layout import MORF_START_POSTURE
from morf_drake.robots import (
    MorfOptions,
    SledLegOptions,
    add_gummiarm,
    add_morf,
    add_sled_leg,
    registry,
)
from morf_drake.robots.gaits import CPG_AMPLITUDE, GAIT_ROBOTS, cpg_gait
from morf_drake.runner import Runner
from morf_drake.scenario import RobotConfig
from morf_drake.systems import SO2Oscillator


def test_morf_tripod_numbers():
    gait = cpg_gait("morf")
    swing = gait.targets([CPG_AMPLITUDE, 0.0])
    lift = gait.targets([0.0, CPG_AMPLITUDE])
    # BC with o0: legs 0, 2, 4 one way, the tripod partners 1, 3, 5 the other;
    # the right legs' BC negated (BC turns about +z on both sides).
    np.testing.assert_allclose(swing[0::3], [0.3, -0.3, 0.3, 0.3, -0.3, 0.3])
    np.testing.assert_allclose(lift[1::3] - MORF_START_POSTURE[1], [-0.25, 0.25] * 3)
    np.testing.assert_allclose(gait.offset, np.tile(MORF_START_POSTURE, 6))
    np.testing.assert_allclose(gait.start_posture, gait.offset)
    assert gait.joint_names[:3] == ("BC0", "CF0", "FT0")
    back = cpg_gait("morf", direction=-1)
    np.testing.assert_allclose(back.matrix[0::3], -gait.matrix[0::3])
    np.testing.assert_allclose(back.matrix[1::3], gait.matrix[1::3])


@pytest.mark.parametrize("name", GAIT_ROBOTS)
def test_registry_delegates_to_the_public_gait(name):
    D, y0 = registry.cpg_gait(RobotConfig(name=name), None)
    gait = cpg_gait(name)
    np.testing.assert_array_equal(D, gait.matrix)
    np.testing.assert_array_equal(y0, gait.offset)
    assert len(gait.joint_names) == D.shape[0]


def test_bad_robot_and_direction_are_named():
    with pytest.raises(ValueError, match="robot must be one of"):
        cpg_gait("hexapod")
    with pytest.raises(ValueError, match="direction must be 1"):
        cpg_gait("morf", direction=2)
    with pytest.raises(TypeError, match="no gait for handles"):
        cpg_gait(object())


def _walked(add_robot, options, direction: int, duration: float) -> float:
    """Forward distance (m, world x) of a hand-built CPG + gait Diagram."""
    builder = DiagramBuilder()
    robot = add_robot(builder, options)
    cpg = builder.AddSystem(SO2Oscillator(phi=0.2))
    gait = cpg_gait(robot, direction=direction)
    builder.Connect(gait.add_to(builder, cpg.GetOutputPort("cpg"), robot), robot.joint_targets)
    log = LogVectorOutput(robot.body_pose, builder, 1 / 60)
    runner = Runner(builder.Build(), {"pose": log}, initialize=robot.set_initial_state)
    x = runner.run(duration)["pose"][4]
    return float(x[-1] - x[0])


@pytest.mark.parametrize(
    ("add_robot", "options", "duration", "least"),
    [(add_morf, MorfOptions(), 2.0, 0.2), (add_sled_leg, SledLegOptions("light"), 3.0, 0.05)],
    ids=["morf", "sled_light"],
)
def test_direction_plus_one_walks_forward(add_robot, options, duration, least):
    forward = _walked(add_robot, options, +1, duration)
    backward = _walked(add_robot, options, -1, duration)
    assert forward > least, forward
    assert backward < -least / 2, backward


@pytest.mark.parametrize(
    ("add_robot", "options"),
    [(add_morf, MorfOptions()), (add_sled_leg, SledLegOptions("heavy")), (add_gummiarm, None)],
    ids=["morf", "sled_heavy", "gummiarm"],
)
def test_start_posture_is_where_the_robot_starts(add_robot, options):
    builder = DiagramBuilder()
    robot = add_robot(builder, options)
    context = builder.Build().CreateDefaultContext()
    robot.set_initial_state(context)
    plant_context = robot.plant.GetMyContextFromRoot(context)
    q = [
        robot.plant.GetJointByName(name, robot.model_instance).get_angle(plant_context)
        for name in robot.joint_names
    ]
    gait = cpg_gait(robot)
    np.testing.assert_allclose(q, gait.start_posture, atol=1e-12)
    assert gait.joint_names == tuple(robot.joint_names)
