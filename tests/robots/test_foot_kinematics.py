"""MORF's feet after a run: the batched kinematics equal the plant's body poses."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from morf_drake.robots import registry
from morf_drake.robots.morf import FootKinematics
from morf_drake.scenario import RobotConfig


@pytest.mark.parametrize("on_stand", [False, True])
def test_batched_feet_equal_the_plant_body_poses_on_random_states(on_stand):
    builder = DiagramBuilder()
    robot = registry.add_robot(builder, RobotConfig(name="morf", on_stand=on_stand))
    plant, instance = robot.plant, robot.model_instance
    rng = np.random.default_rng(3)
    n = plant.num_positions(instance) + plant.num_velocities(instance)
    # Joint angles over several turns and, off the stand, quaternions far from
    # unit norm (the plant normalises them; so must the batched version).
    states = rng.normal(scale=2.0, size=(40, n))
    ctx = plant.CreateDefaultContext()
    want = np.empty((len(states), 18))
    for k, x in enumerate(states):
        plant.SetPositionsAndVelocities(ctx, instance, x)
        for leg, (body, p) in enumerate(zip(robot.foot_bodies, robot.foot_offsets, strict=True)):
            X = plant.EvalBodyPoseInWorld(ctx, body)
            want[k, 3 * leg : 3 * leg + 3] = X @ np.asarray(p, float).reshape(3)
    got = robot.foot_positions_from_states(states)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert np.ptp(want, axis=0).min() > 0.01  # the feet moved between the samples


def test_foot_kinematics_names_an_unsupported_joint():
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import PrismaticJoint, SpatialInertia

    plant = MultibodyPlant(0.0)
    body = plant.AddRigidBody("slider", SpatialInertia.SolidSphereWithMass(1.0, 0.1))
    plant.AddJoint(PrismaticJoint("rail", plant.world_frame(), body.body_frame(), [1.0, 0.0, 0.0]))
    plant.Finalize()
    with pytest.raises(ValueError, match="rail of type prismatic"):
        FootKinematics(plant, body.model_instance(), [body], [np.zeros(3)])
