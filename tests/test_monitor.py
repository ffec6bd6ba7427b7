"""RunMonitor's pose checks: the quaternion path equals the rotation-matrix path; box footprints.

The monitor judges a body pose in two ways: from the plant Context
(``check_pose``, the rotation matrix's ``R[2, 2]``) and from a pose vector
(``check_body_pose``, the quaternion, used inside a Diagram). Both must say
the same for any heading: a robot that has turned by π/2 or π about the
vertical is not tilted at all. The terrain footprint of a box that is longer
than wide must use each half-width on its own axis.
"""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.framework import DiagramBuilder

from morf_drake.monitor import FallLimits, RunMonitor, RunStatus, TerrainExtent


@pytest.fixture(scope="module")
def free_body():
    """A plant with one free body, its Context and the body (no terrain geometry)."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=0.01)
    body = plant.AddRigidBody("box", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    return plant, plant.GetMyMutableContextFromRoot(context), body


def _pose_vector(X: RigidTransform) -> np.ndarray:
    q = X.rotation().ToQuaternion()
    return np.array([q.w(), q.x(), q.y(), q.z(), *X.translation()])


@pytest.mark.parametrize("yaw", [math.pi / 2, math.pi, -math.pi / 2, 3.0])
@pytest.mark.parametrize("tilt_deg", [0.0, 30.0, 75.0])
def test_tilt_from_the_quaternion_equals_the_rotation_matrix_at_any_heading(
    free_body, yaw, tilt_deg
):
    plant, context, body = free_body
    monitor = RunMonitor(plant, body, None, FallLimits(max_tilt=math.radians(60.0)))
    X = RigidTransform(RollPitchYaw(math.radians(tilt_deg), 0.0, yaw), [0.3, -0.2, 0.1])
    plant.SetFreeBodyPose(context, body, X)
    from_matrix = monitor.check_pose(context)
    from_quaternion = monitor.check_body_pose(_pose_vector(X))
    # Drake's own drifting quaternions are not unit: the same pose scaled.
    scaled = _pose_vector(X)
    scaled[:4] *= 1.07
    assert monitor.check_body_pose(scaled) == from_quaternion
    if tilt_deg < 60.0:
        # A turned robot that stands upright (or leans 30°) has not fallen.
        assert from_matrix is None and from_quaternion is None
    else:
        assert from_quaternion is not None and from_quaternion[0] is RunStatus.FALLEN
        assert from_quaternion == from_matrix
        assert f"body tilt {tilt_deg:.1f}°" in from_quaternion[1]


def _one_box(yaw: float) -> TerrainExtent:
    """A 2 m × 0.4 m box centred at the origin, top at z = 0, turned by ``yaw``."""
    row = [0.0, 0.0, math.cos(yaw), math.sin(yaw), 1.0, 0.2, 0.0]
    return TerrainExtent(np.array([row]), bounded=True, floor=None)


def test_off_terrain_on_a_box_longer_than_wide():
    box = _one_box(0.0)
    # |y| between the half-widths (0.2 < 0.5 < 1.0): off the box.
    assert box.support_height(0.0, 0.5) is None
    assert box.support_height(0.0, -0.5) is None
    assert box.support_height(0.9, 0.1) == 0.0
    # Turned a quarter: the long axis is y now.
    turned = _one_box(math.pi / 2)
    assert turned.support_height(0.0, 0.5) == 0.0
    assert turned.support_height(0.5, 0.0) is None
    monitor = RunMonitor(None, object(), box, FallLimits(max_tilt=None))
    status, message = monitor.check_position_and_tilt(0.0, 0.5, 0.1, 1.0)
    assert status is RunStatus.LEFT_TERRAIN and "(0.000, 0.500)" in message
    assert monitor.check_position_and_tilt(0.9, 0.1, 0.1, 1.0) is None
