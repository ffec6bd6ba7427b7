"""Raw sensors of the sub-behaviour modules, as Drake systems (mechanisms §2.8; thesis Paper IV).

They feed the pre-processing systems of :mod:`morf_drake.systems.sensing`:

=====================  ===============================  =========================
sensor                 reads                            feeds
=====================  ===============================  =========================
:class:`HeadDistanceSensor`  SceneGraph's QueryObject   ObstacleSensing.detection
:class:`BodyOrientation`     the base pose (7)          BodyPostureSensing.roll,
                                                        DirectionalSensing.yaw
:class:`TargetBearing`       base pose, target position DirectionalSensing.bearing
:class:`FootContacts`        the plant's contact results  rewards (slippage)
=====================  ===============================  =========================

None has state: each output is computed when it is evaluated, which in a
module Diagram is once per controller tick (60 Hz), by the pre-processing
system's periodic update, and once per logged sample (the cache serves the
second read). A mechanism never imports a robot: the systems take a plant,
a body and the geometry to ignore, not a robot model.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import GeometryId, QueryObject
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, LeafSystem

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.rotations import roll_pitch_yaw
from morf_drake.systems.sensing import OBSTACLE_CUTOFF_DISTANCE, bearing_to_target, wrap_angle
from morf_drake.validation import check_array, check_int, check_positive, check_range

#: Mount of MORF's head distance sensor in the body frame (m): the top front
#: edge of the head box (front box 0.1 × 0.124 × 0.0785 m centred at x =
#: 0.21425 m, mechanisms §3.1). At the standing height (body origin ≈ 0.080 m) the
#: mount is ≈ 0.119 m above the ground, so the ray 30° forward of straight
#: down meets flat ground at ≈ 0.138 m (beyond the 0.115 m cut-off) and the
#: top of a 0.04 m plate at ≈ 0.092 m (within it). The thesis gives no mount
#: position; this one puts the flat-ground and plate readings equally far
#: (≈ 0.023 m) on either side of the cut-off.
MORF_HEAD_SENSOR_MOUNT: tuple[float, float, float] = (0.26425, 0.0, 0.03927)
#: The sensor's ray points this far forward of straight down (rad), mechanisms §2.8.
HEAD_SENSOR_TILT: float = math.radians(30.0)
#: Longest distance the sensor reports (m), the range of the Sharp GP2Y0A51SK0F on
#: the physical MORF (2–15 cm); "nothing within range" reads as this.
HEAD_SENSOR_RANGE: float = 0.15


@no_witness_lookup
class HeadDistanceSensor(LeafSystem):
    """Binary optic distance sensor on a body: a ray cast through SceneGraph's signed distances.

    .. code-block:: text

                          ┌────────────────────┐
        geometry_query ──►│ HeadDistanceSensor ├────► distance  (1)
                          │                    ├────► detection (1)
                          └────────────────────┘

    The ray starts at ``mount`` (body frame) and points ``tilt`` forward
    (+x) of the body's −z axis. Its first hit is found by sphere tracing on
    SceneGraph's ``QueryObject.ComputeSignedDistanceToPoint``: from the ray's
    current point, step along the ray by the smallest signed distance to any
    geometry not ignored (exact for the convex shapes of terrain and
    obstacles: each step ends on or before the surface), until that distance
    is below ``tolerance`` (a hit) or the ray is ``max_range`` long (none).
    A point inside a geometry reads 0.

    Ports:
        geometry_query (input, abstract QueryObject): SceneGraph's query output.
        distance (output, 1, m): distance along the ray to the first
            geometry, ``max_range`` when there is none within it.
        detection (output, 1): 1 when distance < cutoff, else 0 (the
            reference's binary sensor).

    State: none. Parameters (Context): ``cutoff`` (m, default 0.115, mechanisms §2.8;
    the thesis lowers it to 0.07 m for the low-walking module).

    Ignored geometry: ``ignore`` (the robot's own collision geometry, so that
    the sensor sees terrain and obstacles only; visual-only markers have no
    proximity role and are never seen).
    """

    def __init__(
        self,
        frame_id,
        *,
        mount: Sequence[float] = MORF_HEAD_SENSOR_MOUNT,
        tilt: float = HEAD_SENSOR_TILT,
        cutoff: float = OBSTACLE_CUTOFF_DISTANCE,
        max_range: float = HEAD_SENSOR_RANGE,
        ignore: Iterable[GeometryId] = (),
        tolerance: float = 1e-5,
        max_iterations: int = 64,
    ):
        super().__init__()
        self._frame_id = frame_id
        self.mount = check_array("mount", mount, (3,))
        self.tilt = check_range("tilt", tilt, -math.pi / 2, math.pi / 2)
        self.max_range = check_positive("max_range", max_range)
        check_range("cutoff", cutoff, 0.0, self.max_range, low_open=True)
        self.tolerance = check_positive("tolerance", tolerance)
        self.max_iterations = check_int("max_iterations", max_iterations, low=1)
        self.direction = np.array([math.sin(self.tilt), 0.0, -math.cos(self.tilt)])
        self._ignore = frozenset(ignore)
        self._cutoff = self.DeclareNumericParameter(BasicVector([float(cutoff)]))
        self.geometry_query_input_port = self.DeclareAbstractInputPort(
            "geometry_query", AbstractValue.Make(QueryObject())
        )
        query = {self.geometry_query_input_port.ticket()}
        self.distance_output_port = self.DeclareVectorOutputPort(
            "distance", 1, self.CalcDistance, prerequisites_of_calc=query
        )
        self.detection_output_port = self.DeclareVectorOutputPort(
            "detection",
            1,
            self.CalcDetection,
            prerequisites_of_calc={
                self.geometry_query_input_port.ticket(),
                self.all_parameters_ticket(),
            },
        )

    @classmethod
    def for_body(cls, plant, body, ignore_instances: Iterable = (), **kwargs):
        """A sensor on ``body`` of a finalized ``plant``, blind to ``ignore_instances``.

        ``ignore_instances``: model instances whose collision geometry the
        ray passes through (default: the body's own instance).
        """
        instances = list(ignore_instances) or [body.model_instance()]
        ignore = [
            gid
            for inst in instances
            for i in plant.GetBodyIndices(inst)
            for gid in plant.GetCollisionGeometriesForBody(plant.get_body(i))
        ]
        return cls(plant.GetBodyFrameIdOrThrow(body.index()), ignore=ignore, **kwargs)

    def get_cutoff(self, context) -> float:
        return float(context.get_numeric_parameter(self._cutoff).GetAtIndex(0))

    def set_cutoff(self, context, cutoff: float) -> None:
        """Set the detection cut-off (m, in (0, max_range]) in this system's Context."""
        c = check_range("cutoff", cutoff, 0.0, self.max_range, low_open=True)
        context.get_mutable_numeric_parameter(self._cutoff).SetAtIndex(0, c)

    def ray_in_world(self, query) -> tuple[np.ndarray, np.ndarray]:
        """(origin, unit direction) of the ray in world, from a QueryObject."""
        X_WB = query.GetPoseInWorld(self._frame_id)
        return X_WB @ self.mount, X_WB.rotation() @ self.direction

    def cast(self, query) -> float:
        """Distance (m) along the ray to the first geometry not ignored, or ``max_range``."""
        return self.trace(query)[0]

    def trace(self, query) -> tuple[float, int]:
        """(distance as :meth:`cast`, number of signed-distance queries it took)."""
        origin, u = self.ray_in_world(query)
        t = 0.0
        for step in range(1, self.max_iterations + 1):
            nearest = math.inf
            for r in query.ComputeSignedDistanceToPoint(origin + t * u, self.max_range - t):
                if r.distance < nearest and r.id_G not in self._ignore:
                    nearest = r.distance
            if nearest == math.inf:
                return self.max_range, step
            if nearest <= self.tolerance:
                return t, step
            t += nearest
            if t >= self.max_range:
                return self.max_range, step
        return t, self.max_iterations

    def CalcDistance(self, context, output):
        output.SetAtIndex(0, self.cast(self.geometry_query_input_port.Eval(context)))

    def CalcDetection(self, context, output):
        d = self.distance_output_port.Eval(context)[0]
        output.SetAtIndex(0, 1.0 if d < self.get_cutoff(context) else 0.0)


@no_witness_lookup
class BodyOrientation(LeafSystem):
    """IMU orientation of the base: roll, pitch, yaw from its pose (``morf_drake.rotations``).

    .. code-block:: text

                     ┌─────────────────┐
        body_pose ──►│ BodyOrientation ├────► rpy  (3)
                     │                 ├────► roll (1)
                     │                 ├────► yaw  (1)
                     └─────────────────┘

    Ports:
        body_pose (input, 7): (qw, qx, qy, qz, x, y, z) of the base in world;
            the quaternion is normalised first.
        rpy (output, 3, rad): Drake's RollPitchYaw (extrinsic x-y-z) of the
            base. Roll is the tilt about the walking (body x) axis, positive
            when the left side (+y) is up; yaw the heading about +z.
        roll (output, 1, rad), yaw (output, 1, rad): entries of ``rpy``.

    State: none. Parameters: none.
    """

    def __init__(self):
        super().__init__()
        self.body_pose_input_port = self.DeclareVectorInputPort("body_pose", 7)
        pose = {self.body_pose_input_port.ticket()}
        self.rpy_output_port = self.DeclareVectorOutputPort(
            "rpy", 3, self.CalcRpy, prerequisites_of_calc=pose
        )
        rpy = pose  # roll and yaw read the (cached) rpy output
        self.roll_output_port = self.DeclareVectorOutputPort(
            "roll", 1, lambda c, o: o.SetAtIndex(0, self._rpy(c)[0]), prerequisites_of_calc=rpy
        )
        self.yaw_output_port = self.DeclareVectorOutputPort(
            "yaw", 1, lambda c, o: o.SetAtIndex(0, self._rpy(c)[2]), prerequisites_of_calc=rpy
        )

    def _rpy(self, context) -> np.ndarray:
        return self.rpy_output_port.Eval(context)

    def CalcRpy(self, context, output):
        q = np.asarray(self.body_pose_input_port.Eval(context))[:4]
        output.SetFromVector(roll_pitch_yaw(q))


@no_witness_lookup
class TargetBearing(LeafSystem):
    """Bearing from the base to a target, and the heading error yaw − bearing.

    .. code-block:: text

                          ┌───────────────┐
        body_pose ───────►│               ├────► bearing       (1)
        target ──────────►│ TargetBearing │
        target_visible ──►│               ├────► heading_error (1)
                          └───────────────┘

    Ports:
        body_pose (input, 7): (qw, qx, qy, qz, x, y, z) of the base in world.
        target (input, 3, m): target position in world (only x, y are used).
        target_visible (input, 1): ≥ 0.5 while the target is there;
            unconnected means always there.
        bearing (output, 1, rad): direction from the base origin to the
            target (:func:`~morf_drake.systems.sensing.bearing_to_target`);
            while the target is not there, the base's own yaw (no error).
        heading_error (output, 1, rad): wrap(yaw − bearing) in (−π, π]
            (:func:`~morf_drake.systems.sensing.wrap_angle`); positive when
            the target is to the right.

    State: none. Parameters: none.
    """

    def __init__(self):
        super().__init__()
        self.body_pose_input_port = self.DeclareVectorInputPort("body_pose", 7)
        self.target_input_port = self.DeclareVectorInputPort("target", 3)
        self.target_visible_input_port = self.DeclareVectorInputPort("target_visible", 1)
        self.bearing_output_port = self.DeclareVectorOutputPort(
            "bearing",
            1,
            self.CalcBearing,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )
        self.heading_error_output_port = self.DeclareVectorOutputPort(
            "heading_error",
            1,
            self.CalcHeadingError,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )

    def _yaw(self, context) -> float:
        return float(roll_pitch_yaw(np.asarray(self.body_pose_input_port.Eval(context))[:4])[2])

    def visible(self, context) -> bool:
        port = self.target_visible_input_port
        return not port.HasValue(context) or float(port.Eval(context)[0]) >= 0.5

    def CalcBearing(self, context, output):
        if not self.visible(context):
            output.SetAtIndex(0, self._yaw(context))
            return
        pose = np.asarray(self.body_pose_input_port.Eval(context))
        target = np.asarray(self.target_input_port.Eval(context))
        output.SetAtIndex(0, bearing_to_target(pose[4:6], target[:2]))

    def CalcHeadingError(self, context, output):
        bearing = float(self.bearing_output_port.Eval(context)[0])
        output.SetAtIndex(0, wrap_angle(self._yaw(context) - bearing))


@no_witness_lookup
class FootContacts(LeafSystem):
    """Which feet touch anything, from the plant's contact results (for slippage on terrain).

    .. code-block:: text

                            ┌──────────────┐
        contact_results ───►│ FootContacts ├────► contact (L)
                            └──────────────┘

    Ports:
        contact_results (input, abstract ContactResults): the plant's output.
        contact (output, L): 1 for each foot body in a point contact (with
            the ground, a plate, a platform or another body), else 0.

    Unlike a height test (foot sphere within 1 mm of z = 0), this holds on
    raised terrain. State: none. Parameters: none.
    """

    def __init__(self, foot_bodies: Sequence):
        super().__init__()
        self._slot = {int(b.index()): k for k, b in enumerate(foot_bodies)}
        self.num_feet = len(self._slot)
        if self.num_feet == 0:
            raise ValueError("foot_bodies must name at least one body")
        self.contact_results_input_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self.contact_output_port = self.DeclareVectorOutputPort(
            "contact",
            self.num_feet,
            self.CalcContact,
            prerequisites_of_calc={self.contact_results_input_port.ticket()},
        )

    def CalcContact(self, context, output):
        results = self.contact_results_input_port.Eval(context)
        flags = np.zeros(self.num_feet)
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            for b in (info.bodyA_index(), info.bodyB_index()):
                k = self._slot.get(int(b))
                if k is not None:
                    flags[k] = 1.0
        output.SetFromVector(flags)


__all__ = [
    "HEAD_SENSOR_RANGE",
    "HEAD_SENSOR_TILT",
    "MORF_HEAD_SENSOR_MOUNT",
    "BodyOrientation",
    "FootContacts",
    "HeadDistanceSensor",
    "TargetBearing",
]
