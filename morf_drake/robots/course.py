"""Paper V's course (thesis Paper V Fig. 3; E14) and the slow-servo stretch along a path.

The course, in MORF's world frame (start at the origin facing +x, y left,
ground z = 0), laid out along a predetermined path of waypoints:

.. code-block:: text

         y
         ▲        waypoints ●──●
         │       ╱            ╲
    0 ───●──────●   ┃wall┃     ●──────── slow stretch ───────●═step1═step2═step3═ x
       start  straight                   (max velocity −30 %)      ▲ steps
                                                                   the slow stretch ends here

* **straight** walking for ``straight_length`` (1.5 m);
* a **wall** across the straight line (``wall_height`` 0.2 m, from
  y = −``wall_span`` to ``wall_end_y``); the path steers left around its end
  through two waypoints ``detour_y`` to the left and back to y = 0;
* the **slow stretch**: ``slow_length`` (1.5 m, Paper V) of path after the
  wall, where a scenario's ``perturbations.servo_slowdowns`` lowers the
  servos' maximum velocity (the stretch is marked on the ground; the
  slowdown itself is the scenario's, by path position, see
  :class:`ServoSlowdown`);
* three **steps** up along +x right after it (``step_rise`` 0.04 m each,
  the height the obstacle reflex learns on; ``step_run`` 0.5 m deep).

Where the thesis is silent (it gives no dimensions of Fig. 3), the numbers
are chosen so that MORF (0.40 m long, 0.38 m across the feet) fits between
the wall's end and the detour and walks at least one body length on each
tread; every one is a field of :class:`StepCourse`.

Path position: the arc length along the waypoint polyline of the closest
point on it (:func:`path_position`); the zones (``wall``, ``slow``,
``steps``) are intervals of it (:attr:`CourseScene.zones`).

The maximum motor velocity (Paper V Fig. 3B, "motor performance") is the
speed intercept of the servo's torque–speed line, ω_max = τ_stall / b
(``morf_drake.robots.servo``: b the back-EMF damping). Lowering it by a
factor ``f`` (0.7: −30 %) while the stall torque stays is the line
``τ_net = τ_m − (b / f)·v``: :func:`add_servo_slowdowns` adds the extra
damping ``−b·(1/f − 1)·v`` of each servo joint to the plant's
``applied_generalized_force`` input while the body's path position is in
a slowdown's [start, end) (checked at the controller rate).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Box, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.symbolic import Variable
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, Multiplexer, SymbolicVectorSystem

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.robots.scenes import (
    ENVIRONMENTS,
    MAX_OBSTACLE_HEIGHT,
    HeightScene,
    PlateObstacle,
    Scene,
    TargetMarker,
)
from morf_drake.robots.terrain import add_adjustable_box, add_box
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_int, check_positive, check_range

#: Paper V: the maximum motor velocity is lowered by 30 % over the slow stretch.
PAPER5_SLOWDOWN_FACTOR = 0.7
#: Paper V: length of the slow stretch (m).
PAPER5_SLOW_LENGTH = 1.5

#: Ground-marking colours (RGBA) of the zones in Meshcat and the replay.
ZONE_COLORS = {
    "wall": (0.35, 0.55, 0.95, 1.0),
    "slow": (0.95, 0.3, 0.3, 1.0),
    "steps": (0.35, 0.8, 0.4, 1.0),
}


# --------------------------------------------------------------------------- path


def path_lengths(waypoints) -> np.ndarray:
    """Cumulative arc length (m) at each waypoint of a polyline (first 0)."""
    w = np.asarray(waypoints, dtype=float)
    if w.ndim != 2 or w.shape[1] != 2 or len(w) < 2:
        raise ValueError(f"waypoints must be at least two (x, y) points, got shape {w.shape}")
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(w, axis=0), axis=1))])


def path_position(waypoints, x: float, y: float) -> float:
    """Arc length (m) along the polyline ``waypoints`` of its point closest to (x, y).

    Beyond the last waypoint the last segment is continued (so the position
    keeps growing past the end); before the first, it is negative.
    """
    w = np.asarray(waypoints, dtype=float)
    s = path_lengths(w)
    p = np.array([x, y], dtype=float)
    best, best_d = 0.0, math.inf
    last = len(w) - 2
    for k in range(len(w) - 1):
        a, b = w[k], w[k + 1]
        ab = b - a
        t = float(np.dot(p - a, ab) / np.dot(ab, ab))
        lo = -math.inf if k == 0 else 0.0
        hi = math.inf if k == last else 1.0
        t = min(max(t, lo), hi)
        d = float(np.linalg.norm(a + t * ab - p))
        if d < best_d - 1e-12:
            best, best_d = s[k] + t * (s[k + 1] - s[k]), d
    return float(best)


def path_point(waypoints, position: float) -> np.ndarray:
    """The (x, y) point at arc length ``position`` along the polyline (extended at both ends)."""
    w = np.asarray(waypoints, dtype=float)
    s = path_lengths(w)
    k = int(np.clip(np.searchsorted(s, position, side="right") - 1, 0, len(w) - 2))
    t = (position - s[k]) / (s[k + 1] - s[k])
    return w[k] + t * (w[k + 1] - w[k])


#: The path of a scene without one: the straight line along +x from the start.
STRAIGHT_PATH: tuple[tuple[float, float], ...] = ((0.0, 0.0), (1.0, 0.0))


# --------------------------------------------------------------------------- the course


#: How far ahead along the path the steering target lies (m): about MORF's body length.
LOOKAHEAD = 0.4
#: Half the range of body x around a step's edge over which MORF climbs that step (m):
#: the front feet reach the edge with the body 0.25 m before it, the hind feet
#: leave it 0.25 m after (MORF's feet span 0.46 m along x).
CLIMB_HALF_RANGE = 0.3

#: Columns a course run logs (:class:`CourseTracker`): path position (m), zone
#: index (−1 straight, then :data:`ZONE_NAMES` order), the step being climbed
#: (−1 none), the path left to the finish (m).
COURSE_COLUMNS = ("path_position", "course_zone", "course_step", "course_remaining")
#: The zones in index order (``course_zone``).
ZONE_NAMES = ("wall", "slow", "steps")


@dataclass
class CourseScene(Scene):
    """What a :class:`StepCourse` added: its path, zones and step boxes.

    ``waypoints``: (N, 2) world x, y of the path (m); ``zones``: {name:
    (start, end)} path positions (m) of ``wall`` (the detour), ``slow``
    (the slow stretch) and ``steps``; ``step_edges``: world x of each step's
    front edge (m); ``step_heights``: each step's top (m).

    As the directional module's scene (``module = "direction"``, the
    steering module Wb1 of Paper V: the IMU heading error) its target is
    the path point :data:`LOOKAHEAD` ahead of the body's path position:
    after :meth:`wire` and :meth:`connect_robot`, ``target_position``
    (output, 3) and ``target_visible`` (output, 1: always 1) as a
    :class:`~morf_drake.robots.scenes.TargetScene`'s; ``tracker`` is the
    :class:`CourseTracker` (its logged columns :data:`COURSE_COLUMNS`).
    """

    environment: object
    waypoints: np.ndarray
    zones: dict
    step_edges: tuple
    step_heights: tuple
    module = "direction"
    tracker: object = None
    target_position: object = None
    target_visible: object = None

    def path_position(self, x: float, y: float) -> float:
        """Arc length (m) along the path of the point closest to (x, y)."""
        return path_position(self.waypoints, x, y)

    def zone_of(self, position: float) -> str | None:
        """The zone a path position is in (None: straight walking)."""
        for name, (lo, hi) in self.zones.items():
            if lo <= position < hi:
                return name
        return None

    def climbing_step(self, x: float) -> int:
        """The step MORF climbs with its body at world x (−1: none; :data:`CLIMB_HALF_RANGE`)."""
        for k, edge in enumerate(self.step_edges):
            if edge - CLIMB_HALF_RANGE <= x < edge + CLIMB_HALF_RANGE:
                return k
        return -1

    @property
    def finish_position(self) -> float:
        """Path position of the end of the last tread (m): the course is finished there."""
        return float(self.zones["steps"][1])

    def wire(self, builder) -> None:
        self.tracker = builder.AddNamedSystem("course_tracker", CourseTracker(self))
        self.target_position = self.tracker.target_output_port
        visible = builder.AddNamedSystem("course_target_visible", ConstantVectorSource([1.0]))
        self.target_visible = visible.get_output_port()

    def replay_frame(self) -> tuple[np.ndarray, float, np.ndarray]:
        """(centre, radius, camera direction) of a view of the whole course (m, world).

        A replay of a course run looks at the course from its right side and
        above and stays there (the robot walks through the view).
        """
        w = np.asarray(self.waypoints)
        lo, hi = w.min(axis=0), w.max(axis=0)
        centre = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.05])
        radius = 0.3 * float(np.linalg.norm(hi - lo)) + 0.2
        return centre, radius, np.array([0.0, -0.8, 1.0])

    def connect_robot(self, builder, robot) -> None:
        """Feed the robot's body pose to the tracker (after :meth:`wire`)."""
        builder.Connect(robot.body_pose, self.tracker.body_pose_input_port)

    def logged_columns(self) -> list[tuple[list[str], object]]:
        """(column names, output port) the run logs: :data:`COURSE_COLUMNS`."""
        return [(list(COURSE_COLUMNS), self.tracker.progress_output_port)]


@no_witness_lookup
class CourseTracker(LeafSystem):
    """Where the body is on the course, and the steering target ahead of it.

    Ports:
        body_pose (input, 7): (qw, qx, qy, qz, x, y, z) of the body.
        progress (output, 4): :data:`COURSE_COLUMNS` at the last update.
        target (output, 3, m): the path point :data:`LOOKAHEAD` ahead (z = 0).

    State (discrete, updated every controller period from the body pose):
    the progress and the target. Parameters: none.
    """

    def __init__(self, scene: CourseScene):
        super().__init__()
        self.scene = scene
        self.body_pose_input_port = self.DeclareVectorInputPort("body_pose", 7)
        s0 = scene.path_position(0.0, 0.0)
        x0 = np.concatenate([[s0, -1.0, -1.0, scene.finish_position - s0], self._target(s0)])
        self.DeclareDiscreteState(BasicVector(x0))
        self.DeclarePeriodicDiscreteUpdateEvent(CONTROL_PERIOD, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.progress_output_port = self.DeclareVectorOutputPort(
            "progress",
            4,
            lambda context, out: out.SetFromVector(context.get_discrete_state(0).value()[:4]),
            prerequisites_of_calc={self.xd_ticket()},
        )
        self.target_output_port = self.DeclareVectorOutputPort(
            "target",
            3,
            lambda context, out: out.SetFromVector(context.get_discrete_state(0).value()[4:]),
            prerequisites_of_calc={self.xd_ticket()},
        )

    def _target(self, position: float) -> np.ndarray:
        x, y = path_point(self.scene.waypoints, position + LOOKAHEAD)
        return np.array([x, y, 0.0])

    def progress(self, x: float, y: float) -> np.ndarray:
        """:data:`COURSE_COLUMNS` for a body at world (x, y)."""
        sc = self.scene
        s = sc.path_position(x, y)
        zone = sc.zone_of(s)
        z = -1.0 if zone is None else float(ZONE_NAMES.index(zone))
        return np.array([s, z, float(sc.climbing_step(x)), sc.finish_position - s])

    def _update(self, context, discrete_state):
        pose = self.body_pose_input_port.Eval(context)
        p = self.progress(float(pose[4]), float(pose[5]))
        discrete_state.get_mutable_vector(0).SetFromVector(np.concatenate([p, self._target(p[0])]))


@dataclass(frozen=True)
class StepCourse:
    """Paper V's course (Fig. 3): straight, a wall to steer around, the slow stretch, three steps.

    Attributes (m unless stated): ``straight_length`` before the detour;
    ``wall_distance``: the wall's x beyond the end of the straight;
    ``wall_thickness``, ``wall_height``; ``wall_span``: how far it reaches
    to the right (−y); ``wall_end_y``: y of its left end; ``detour_y``: y
    of the two waypoints that pass it; ``detour_length``: x between the
    straight's end and the return to y = 0; ``slow_length``: the slow
    stretch after the detour (Paper V 1.5 m); ``step_rise``, ``step_run``,
    ``step_count`` (3), ``step_width``; ``marker_radius``: the waypoint
    spheres (visual only). Call with ``(plant, scene_graph)``; returns a
    :class:`CourseScene`.
    """

    straight_length: float = 1.5
    wall_distance: float = 0.6
    wall_thickness: float = 0.1
    wall_height: float = 0.2
    wall_span: float = 0.8
    wall_end_y: float = 0.15
    detour_y: float = 0.6
    detour_length: float = 1.2
    slow_length: float = PAPER5_SLOW_LENGTH
    step_rise: float = 0.04
    step_run: float = 0.5
    step_count: int = 3
    step_width: float = 1.2
    marker_radius: float = 0.02
    name: str = "course"
    module = "direction"

    def __post_init__(self):
        for f in (
            "straight_length",
            "wall_thickness",
            "wall_height",
            "wall_span",
            "slow_length",
            "step_run",
            "step_width",
            "marker_radius",
        ):
            check_positive(f, getattr(self, f))
        check_range("detour_length", self.detour_length, 0.4, math.inf)
        check_range("wall_distance", self.wall_distance, 0.1, self.detour_length - 0.1)
        check_range("wall_end_y", self.wall_end_y, -self.wall_span, 0.5)
        check_range("detour_y", self.detour_y, self.wall_end_y + 0.3, 3.0)
        check_range("step_rise", self.step_rise, 0.0, 0.1, low_open=True)
        object.__setattr__(self, "step_count", check_int("step_count", self.step_count, 1, 10))

    @property
    def wall_x(self) -> float:
        """World x of the wall's centre."""
        return self.straight_length + self.wall_distance

    @property
    def steps_x(self) -> float:
        """World x of the first step's front edge (the end of the slow stretch)."""
        return self.straight_length + self.detour_length + self.slow_length

    @property
    def waypoints(self) -> np.ndarray:
        """The path's waypoints (N, 2): start, straight end, two past the wall, steps' end."""
        a, d, y = self.straight_length, self.detour_length, self.detour_y
        end = self.steps_x + self.step_run * self.step_count
        return np.array(
            [[0.0, 0.0], [a, 0.0], [a + d / 3, y], [a + 2 * d / 3, y], [a + d, 0.0], [end, 0.0]]
        )

    @property
    def zones(self) -> dict[str, tuple[float, float]]:
        """{zone: (start, end)} path positions (m): the detour, the slow stretch, the steps."""
        s = path_lengths(self.waypoints)
        return {
            "wall": (float(s[1]), float(s[4])),
            "slow": (float(s[4]), float(s[4] + self.slow_length)),
            "steps": (float(s[4] + self.slow_length), float(s[5])),
        }

    def __call__(self, plant, scene_graph=None) -> CourseScene:
        add_box(
            plant,
            f"{self.name}_wall",
            (self.wall_thickness, self.wall_span + self.wall_end_y, self.wall_height),
            (self.wall_x, (self.wall_end_y - self.wall_span) / 2, self.wall_height / 2),
            color=(0.6, 0.6, 0.65, 1.0),
        )
        edges, heights = [], []
        for k in range(self.step_count):
            h = self.step_rise * (k + 1)
            x0 = self.steps_x + k * self.step_run
            # Each step reaches to the course's end (a staircase of solid blocks).
            length = self.step_run * (self.step_count - k)
            add_box(
                plant,
                f"{self.name}_step{k}",
                (length, self.step_width, self.step_rise),
                (x0 + length / 2, 0.0, h - self.step_rise / 2),
                color=(0.45, 0.35, 0.25, 1.0),
            )
            edges.append(x0)
            heights.append(h)
        waypoints = self.waypoints
        for k, (x, y) in enumerate(waypoints):
            X = RigidTransform([x, y, self.marker_radius])
            plant.RegisterVisualGeometry(
                plant.world_body(),
                X,
                Sphere(self.marker_radius),
                f"{self.name}_waypoint{k}",
                np.array([0.95, 0.75, 0.1, 1.0]),
            )
        zones = self.zones
        for name, (lo, hi) in zones.items():
            # Each zone ends where the next starts: a gate at the last one's end only.
            last = name == list(zones)[-1]
            _mark_zone(
                plant, f"{self.name}_zone_{name}", waypoints, lo, hi, ZONE_COLORS[name], last
            )
        return CourseScene(self, waypoints, zones, tuple(edges), tuple(heights))


def _mark_zone(
    plant, name: str, waypoints, lo: float, hi: float, color, end_gate: bool = False
) -> None:
    """Visual-only marks of a zone: a coloured gate across the path at its start (and, with
    ``end_gate``, its end: two 0.3 m posts 0.7 m apart and a bar over the path) and a strip
    along the path (0.5 m wide, 1 cm high)."""
    s = path_lengths(waypoints)
    rgba = np.asarray(color, float)
    cuts = sorted({lo, hi, *[float(v) for v in s if lo < v < hi]})
    for k, (a, b) in enumerate(zip(cuts[:-1], cuts[1:], strict=True)):
        p, q = path_point(waypoints, a), path_point(waypoints, b)
        mid, d = (p + q) / 2, q - p
        yaw = math.atan2(d[1], d[0])
        X = RigidTransform(RotationMatrix.MakeZRotation(yaw), [mid[0], mid[1], 0.005])
        shape = Box(float(np.linalg.norm(d)), 0.5, 0.01)
        plant.RegisterVisualGeometry(plant.world_body(), X, shape, f"{name}_{k}", rgba)
    for end, at in (("start", lo), ("end", hi))[: 2 if end_gate else 1]:
        p = path_point(waypoints, at)
        q = path_point(waypoints, at + 1e-3)
        yaw = math.atan2(q[1] - p[1], q[0] - p[0])
        R = RotationMatrix.MakeZRotation(yaw)
        across = R.matrix()[:2, 1]
        for side, sign in (("left", 1.0), ("right", -1.0)):
            c = p + sign * 0.35 * across
            plant.RegisterVisualGeometry(
                plant.world_body(),
                RigidTransform(R, [c[0], c[1], 0.15]),
                Box(0.03, 0.03, 0.3),
                f"{name}_{end}_{side}",
                rgba,
            )
        plant.RegisterVisualGeometry(
            plant.world_body(),
            RigidTransform(R, [p[0], p[1], 0.3]),
            Box(0.03, 0.73, 0.03),
            f"{name}_{end}_bar",
            rgba,
        )


# --------------------------------------------------------------------------- slowdown


@dataclass(frozen=True)
class ServoSlowdown:
    """The servos' maximum velocity times ``factor`` for path positions in [start, end) (m).

    ``factor`` in (0, 1] (Paper V: 0.7, i.e. −30 %).
    """

    start: float
    end: float
    factor: float = PAPER5_SLOWDOWN_FACTOR

    def __post_init__(self):
        check_range("end", self.end, self.start, math.inf, low_open=True)
        check_range("factor", self.factor, 0.0, 1.0, low_open=True)


@no_witness_lookup
class SlowdownZone(LeafSystem):
    """The extra joint damping of the slowdown the body is in, from its path position.

    Ports:
        body_pose (input, 7): qw, qx, qy, qz, x, y, z of the body (m).
        extra_damping (output, 1): Δb = b·(1/f − 1) (N·m·s/rad) inside a
            slowdown of factor f, 0 outside (the state).
        path_position (output, 1): the body's path position at the last update (m).

    State (discrete, updated every controller period 1/60 s): [Δb, path
    position], evaluated from the body pose at the update. Parameters: none.
    """

    def __init__(self, waypoints, slowdowns: Sequence[ServoSlowdown], damping: float):
        super().__init__()
        self.waypoints = np.asarray(waypoints, dtype=float)
        path_lengths(self.waypoints)
        self.slowdowns = tuple(slowdowns)
        self.damping = check_positive("damping", damping)
        self.body_pose_input_port = self.DeclareVectorInputPort("body_pose", 7)
        self.DeclareDiscreteState(BasicVector([0.0, -math.inf]))
        self.DeclarePeriodicDiscreteUpdateEvent(CONTROL_PERIOD, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.path_position_output_port = self.DeclareVectorOutputPort(
            "path_position",
            1,
            lambda context, out: out.SetAtIndex(0, context.get_discrete_state(0).GetAtIndex(1)),
            prerequisites_of_calc={self.xd_ticket()},
        )
        self.extra_damping_output_port = self.DeclareVectorOutputPort(
            "extra_damping",
            1,
            lambda context, out: out.SetAtIndex(0, context.get_discrete_state(0).GetAtIndex(0)),
            prerequisites_of_calc={self.xd_ticket()},
        )

    def extra_damping_at(self, position: float) -> float:
        """Δb at a path position (0 outside every slowdown; the first that contains it)."""
        for sd in self.slowdowns:
            if sd.start <= position < sd.end:
                return self.damping * (1.0 / sd.factor - 1.0)
        return 0.0

    def velocity_factor(self, context) -> float:
        """The maximum velocity's factor in force in ``context`` (1 outside a slowdown)."""
        db = context.get_discrete_state(0).GetAtIndex(0)
        return self.damping / (self.damping + db)

    def _update(self, context, discrete_state):
        pose = self.body_pose_input_port.Eval(context)
        s = path_position(self.waypoints, float(pose[4]), float(pose[5]))
        discrete_state.get_mutable_vector(0).SetFromVector([self.extra_damping_at(s), s])


def add_servo_slowdowns(builder, robot, slowdowns: Sequence[ServoSlowdown], waypoints):
    """The slowdowns on ``robot`` (MORF walking): a :class:`SlowdownZone` and the damping force.

    ``waypoints``: the path the positions are measured along. The force
    ``−Δb·v`` on each servo joint (a ``SymbolicVectorSystem``, C++ at the
    plant rate) goes into the plant's ``applied_generalized_force`` input.
    Returns the :class:`SlowdownZone`.
    """
    plant = robot.plant
    spec = robot.servo_spec
    zone = builder.AddNamedSystem(
        "servo_slowdown_zone", SlowdownZone(waypoints, slowdowns, spec.back_emf_damping)
    )
    builder.Connect(robot.body_pose, zone.body_pose_input_port)
    names = list(robot.joint_names)
    c = Variable("extra_damping")
    v = [Variable(f"v{i}") for i in range(len(names))]
    out = [0.0 * c] * plant.num_velocities()
    for i, name in enumerate(names):
        joint = plant.GetJointByName(name, robot.model_instance)
        out[joint.velocity_start()] = -c * v[i]
    force = builder.AddNamedSystem(
        "servo_slowdown_force", SymbolicVectorSystem(input=[c, *v], output=out)
    )
    mux = builder.AddNamedSystem("servo_slowdown_inputs", Multiplexer([1, len(names)]))
    builder.Connect(zone.extra_damping_output_port, mux.get_input_port(0))
    builder.Connect(robot.joint_velocities, mux.get_input_port(1))
    builder.Connect(mux.get_output_port(), force.get_input_port())
    builder.Connect(force.get_output_port(), plant.get_applied_generalized_force_input_port())
    return zone


def scene_path(scenes) -> np.ndarray:
    """The path positions are measured along: a course's waypoints, else :data:`STRAIGHT_PATH`."""
    for scene in scenes:
        if isinstance(scene, CourseScene):
            return scene.waypoints
    return np.asarray(STRAIGHT_PATH)


# --------------------------------------------------------------------------- E12


@dataclass(frozen=True)
class SidePlatform:
    """A raised strip under MORF's right legs part of the way (E12: the body-posture module).

    Attributes (m): ``height`` in (0, 0.1]; ``x_start``, ``length`` along x;
    ``y_edge``: y of its left edge (between the body's side, −0.062, and the
    right feet, ≈ −0.189); ``width`` towards −y. Unlike
    :class:`~morf_drake.robots.scenes.RightPlatform` MORF does not start on
    it: it walks onto it. Returns a :class:`~morf_drake.robots.scenes.HeightScene`.
    """

    height: float = 0.04
    x_start: float = 2.2
    length: float = 1.2
    y_edge: float = -0.12
    width: float = 1.0
    name: str = "side_platform"
    module = "tilt"

    def __post_init__(self):
        check_range("height", self.height, 0.0, MAX_OBSTACLE_HEIGHT, low_open=True)
        check_positive("length", self.length)
        check_positive("width", self.width)
        check_range("y_edge", self.y_edge, -0.17, -0.07)

    def __call__(self, plant, scene_graph=None) -> HeightScene:
        centre = (self.x_start + self.length / 2, self.y_edge - self.width / 2)
        box = add_adjustable_box(
            plant,
            self.name,
            (self.length, self.width),
            centre,
            self.height,
            MAX_OBSTACLE_HEIGHT,
            color=(0.35, 0.45, 0.3, 1.0),
        )
        return HeightScene(self, box)


#: E12's obstacle course (Paper IV Fig. 4a): a 0.04 m plate to climb, then the
#: right legs onto a 0.04 m strip, with a target 5 m ahead, slightly right.
OBSTACLE_COURSE: tuple = (
    PlateObstacle(height=0.04, x_start=0.6, length=1.2, width=1.5),
    SidePlatform(x_start=2.2, length=1.2),
    TargetMarker(distance=5.0, angle=-0.1, appear_time=0.0),
)

ENVIRONMENTS["course"] = (StepCourse(),)
ENVIRONMENTS["obstacle_course"] = OBSTACLE_COURSE

__all__ = [
    "CLIMB_HALF_RANGE",
    "COURSE_COLUMNS",
    "LOOKAHEAD",
    "PAPER5_SLOWDOWN_FACTOR",
    "PAPER5_SLOW_LENGTH",
    "STRAIGHT_PATH",
    "ZONE_COLORS",
    "ZONE_NAMES",
    "CourseScene",
    "CourseTracker",
    "OBSTACLE_COURSE",
    "SidePlatform",
    "ServoSlowdown",
    "SlowdownZone",
    "StepCourse",
    "add_servo_slowdowns",
    "path_lengths",
    "path_point",
    "path_position",
    "scene_path",
]
