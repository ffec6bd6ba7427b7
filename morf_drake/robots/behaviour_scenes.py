"""Environments of the advanced behaviour modules (E13; thesis Paper IV Fig. 5 and S2).

Like the primitive modules' environments (:mod:`morf_drake.robots.scenes`),
each is a small frozen dataclass that is itself an ``add_scene`` hook: called
with ``(plant, scene_graph)`` before ``Finalize`` it adds real contact
geometry to the robot's plant and returns a *scene* (what it added, what it
can do with a Context, and how a roll-out's table is judged in it). World
frame: MORF starts at the origin facing +x, y left, the scenario's ground at
z = 0.

=========================  =================================================  ======
environment                what                                               module
=========================  =================================================  ======
:class:`Pipe`              a cylinder along x, diameter 0.7 m, friction 1.0,  pipe
                           lying on the ground; MORF starts on its top
:class:`WallGap`           a raised floor that ends 0.3 m ahead, over a pit   wall
                           (the scenario's ground), between two vertical
                           walls 0.41 m apart; MORF starts on the floor
:class:`HighObstacles`     three bars 0.08 m high, 0.2 m wide, along the      high
                           path between the left and right legs
:class:`LowCeiling`        a ceiling 0.146 m above the ground, 0.5 m long     low
:class:`NarrowPassage`     two walls on the ground 0.40 m apart, 0.5 m long   narrow
=========================  =================================================  ======

Context parameters (one built Diagram serves every value, as the plate and
platform heights of the primitive modules): the walls' distance
(:meth:`WallGapScene.set_distance`), the bars' height
(:meth:`HighObstaclesScene.set_height`), the ceiling's clearance
(:meth:`LowCeilingScene.set_clearance`) and the passage's width
(:meth:`NarrowPassageScene.set_width`): each is the pose of a world-fixed
frame the geometry hangs from. The pipe's diameter (a shape) and every
friction coefficient (a proximity property the plant reads at Finalize) are
build-time fields: a sweep over them builds one Diagram per value.

Geometry welded to the world through a frame of its own is not part of the
run monitor's terrain (it only reads the world body's boxes), so a ceiling
or a wall above the body does not count as a surface the body fell under.

Each scene's :meth:`outcome` judges a roll-out's logged table by the
behaviour's own success measure (Paper IV S2): the distance walked along
the pipe without falling off, the gap cleared between the walls, the bars
passed over, the ceiling passed under, the passage passed through.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Box, Cylinder
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.tree import FixedOffsetFrame, SpatialInertia, WeldJoint

from morf_drake.robots.terrain import (
    AdjustableBox,
    ContactMaterial,
    add_adjustable_box,
    add_box,
)
from morf_drake.validation import check_int, check_nonnegative, check_positive, check_range

#: Roll-outs are judged on samples at t ≥ this (s): after the 1 s hold and its settling.
JUDGE_START = 1.3
#: Body origin this far below a surface's top (m) means MORF fell off it
#: (the run monitor's MORF threshold, ``monitor.ROBOT_FALL_LIMITS``).
FALL_MARGIN = 0.05


# --------------------------------------------------------------------------- helpers


def _column(table: Mapping[str, np.ndarray], name: str) -> np.ndarray:
    if name not in table:
        raise ValueError(f"the roll-out's table has no column {name!r}")
    return np.asarray(table[name], dtype=float)


def _judged(table: Mapping[str, np.ndarray]) -> np.ndarray:
    """Boolean mask of the samples at t ≥ :data:`JUDGE_START` (all, if none are)."""
    t = _column(table, "time")
    keep = t >= JUDGE_START
    return keep if keep.any() else np.ones_like(t, dtype=bool)


def _feet_in_world(robot, root_context) -> np.ndarray:
    """(6, 3) foot-sphere centres (m, world) in a Context."""
    plant = robot.plant
    ctx = plant.GetMyContextFromRoot(root_context)
    world = plant.world_frame()
    return np.array(
        [
            plant.CalcPointsPositions(ctx, tibia.body_frame(), np.reshape(p, (3, 1)), world)[:, 0]
            for tibia, p in zip(robot.foot_bodies, robot.foot_offsets, strict=True)
        ]
    )


def _lift_robot(robot, root_context, dz: float) -> None:
    """Move MORF's base up by ``dz`` (m), velocity unchanged (zero at the start)."""
    plant = robot.plant
    ctx = plant.GetMyMutableContextFromRoot(root_context)
    X = plant.EvalBodyPoseInWorld(ctx, robot.body)
    p = X.translation() + np.array([0.0, 0.0, float(dz)])
    plant.SetFreeBodyPose(ctx, robot.body, RigidTransform(X.rotation(), p))


@dataclass(frozen=True)
class MountedBox:
    """A box on a body welded to a world-fixed frame whose pose is a Context parameter.

    ``frame``: the mount (its pose in the world is the box centre's);
    ``geometry_id``: the box's collision geometry; ``size``: (x, y, z) m.
    """

    plant: object
    name: str
    frame: object
    geometry_id: object
    size: tuple[float, float, float]

    def set_center(self, root_context, center) -> None:
        """Put the box's centre at ``center`` (world, m) in a Diagram Context."""
        ctx = self.plant.GetMyMutableContextFromRoot(root_context)
        self.frame.SetPoseInParentFrame(ctx, RigidTransform(np.asarray(center, dtype=float)))

    def center(self, root_context) -> np.ndarray:
        """The box's centre (world, m) in a Diagram Context."""
        ctx = self.plant.GetMyContextFromRoot(root_context)
        return np.array(self.frame.GetPoseInParentFrame(ctx).translation())


def add_mounted_box(
    plant, name: str, size, center, material: ContactMaterial, color
) -> MountedBox:
    """A level box of ``size`` centred at ``center`` whose pose is a Context parameter."""
    if plant.HasModelInstanceNamed(name):
        raise ValueError(f"name {name!r} is already a model instance of the plant")
    size = tuple(float(s) for s in size)
    instance = plant.AddModelInstance(name)
    body = plant.AddRigidBody(name, instance, SpatialInertia.Zero())
    X = RigidTransform(np.asarray(center, dtype=float))
    frame = plant.AddFrame(FixedOffsetFrame(f"{name}_mount", plant.world_frame(), X))
    plant.AddJoint(WeldJoint(f"{name}_weld", frame, body.body_frame(), RigidTransform()))
    shape = Box(*size)
    gid = plant.RegisterCollisionGeometry(
        body, RigidTransform(), shape, name, material.properties()
    )
    plant.RegisterVisualGeometry(
        body, RigidTransform(), shape, f"{name}_visual", np.asarray(color, float)
    )
    return MountedBox(plant, name, frame, gid, size)


class BehaviourScene:
    """What an advanced behaviour's environment added; the base does nothing after Finalize.

    ``environment``: the dataclass that made it; ``module``: the module it trains.
    Subclasses judge a roll-out's table with :meth:`outcome`.
    """

    environment: object

    @property
    def module(self) -> str:
        return self.environment.module

    def wire(self, builder) -> None:
        """Add the scene's systems to ``builder`` after Finalize (none)."""

    def set_robot_state(self, robot, root_context) -> None:
        """Adjust the robot's start state for this scene (after its own initial state)."""

    def outcome(self, table: Mapping[str, np.ndarray]) -> dict:
        """The behaviour's success measure from a roll-out's logged table."""
        raise NotImplementedError


def _progress(x: np.ndarray, end: float) -> float:
    """How far (m) the body origin got past ``end`` at its furthest sample (< 0: not there)."""
    return float(np.max(x) - end)


# --------------------------------------------------------------------------- pipe


@dataclass
class PipeScene(BehaviourScene):
    """The cylinder of a :class:`Pipe`; MORF starts on its top.

    ``geometry_id``: the pipe's collision geometry (on the world body).
    """

    environment: Pipe
    geometry_id: object

    @property
    def axis_height(self) -> float:
        """Height of the pipe's axis (m)."""
        return self.environment.elevation + self.environment.diameter / 2

    @property
    def top(self) -> float:
        """Height of the pipe's top line (m)."""
        return self.environment.elevation + self.environment.diameter

    def surface_height(self, y) -> np.ndarray:
        """Height (m) of the pipe's upper surface at lateral position ``y`` (NaN beyond it)."""
        r = self.environment.diameter / 2
        y = np.asarray(y, dtype=float)
        with np.errstate(invalid="ignore"):
            return np.where(np.abs(y) <= r, self.axis_height + np.sqrt(r * r - y * y), np.nan)

    def set_robot_state(self, robot, root_context) -> None:
        """Lift the base so that the foot that needs it most just touches the pipe.

        From the start posture on the ground: each foot's lift to the
        pipe's surface at its y (plus the foot radius); the largest applies,
        so no foot starts inside the pipe and the others drop onto it when
        the body hold ends.
        """
        feet = _feet_in_world(robot, root_context)
        surface = self.surface_height(feet[:, 1])
        if np.any(np.isnan(surface)):
            raise ValueError(
                f"pipe diameter {self.environment.diameter:g} m is narrower than MORF's stance"
            )
        _lift_robot(robot, root_context, float(np.max(surface + robot.foot_radius - feet[:, 2])))

    def outcome(self, table: Mapping[str, np.ndarray]) -> dict:
        """``distance_on_pipe`` (m along x until it fell, or the end), ``fell_off``, ``final_x``.

        Fallen off: the body origin below the pipe's top by more than
        :data:`FALL_MARGIN` plus its standing height on the ground (the
        body never sinks that far while its feet are on the pipe), or off
        to the side of the pipe's axis by more than its radius.
        """
        keep = _judged(table)
        x, y, z = (_column(table, f"body_{a}")[keep] for a in "xyz")
        low = z < self.top + 0.035 - FALL_MARGIN
        off = low | (np.abs(y) > self.environment.diameter / 2)
        last = int(np.argmax(off)) - 1 if off.any() else x.size - 1
        distance = float(x[max(last, 0)] - x[0])
        return {"distance_on_pipe": distance, "fell_off": bool(off.any()), "final_x": float(x[-1])}


@dataclass(frozen=True)
class Pipe:
    """A pipe along MORF's path that it walks on top of (E13 pipe climbing).

    Attributes: ``diameter`` (m; Paper IV learns on 0.7 m and generalises
    above 0.6 m), ``friction`` (Coulomb μ of the pipe's surface, 1.0 as
    published; the feet's own material combines with it), ``length`` (m),
    ``x_start`` (m, world x of its rear end; MORF starts at x = 0),
    ``elevation`` (m, the pipe's bottom above the ground: 0, lying on it).
    The pipe is a :class:`~pydrake.geometry.Cylinder` welded to the world.
    Returns a :class:`PipeScene`.
    """

    diameter: float = 0.7
    friction: float = 1.0
    length: float = 6.0
    x_start: float = -1.0
    elevation: float = 0.0
    name: str = "pipe"
    module = "pipe"

    def __post_init__(self):
        check_range("diameter", self.diameter, 0.2, 3.0)
        check_nonnegative("friction", self.friction)
        check_positive("length", self.length)
        check_range("x_start", self.x_start, -math.inf, -0.3)
        check_range("length", self.length, -self.x_start + 0.3, math.inf)
        check_nonnegative("elevation", self.elevation)

    def __call__(self, plant, scene_graph=None) -> PipeScene:
        r = self.diameter / 2
        X = RigidTransform(
            RotationMatrix.MakeYRotation(math.pi / 2),
            [self.x_start + self.length / 2, 0.0, self.elevation + r],
        )
        shape = Cylinder(r, self.length)
        world = plant.world_body()
        props = ContactMaterial(friction=self.friction).properties()
        gid = plant.RegisterCollisionGeometry(world, X, shape, self.name, props)
        plant.RegisterVisualGeometry(
            world, X, shape, f"{self.name}_visual", np.array([0.5, 0.5, 0.55, 1.0])
        )
        return PipeScene(self, gid)


# --------------------------------------------------------------------------- walls over a gap


@dataclass
class WallGapScene(BehaviourScene):
    """The floor and walls of a :class:`WallGap`; MORF starts on the floor.

    ``left``, ``right``: the walls (:class:`MountedBox`, their distance a
    Context parameter); ``floor_id``: the floor's collision geometry.
    """

    environment: WallGap
    left: MountedBox
    right: MountedBox
    floor_id: object

    def set_distance(self, root_context, distance: float) -> None:
        """Set the distance between the walls' inner faces (m, in [0.2, 1]) in a Context."""
        check_range("distance", distance, 0.2, 1.0)
        left, right = self.environment.wall_centers(float(distance))
        self.left.set_center(root_context, left)
        self.right.set_center(root_context, right)

    def distance(self, root_context) -> float:
        """The distance between the walls' inner faces (m) in a Context."""
        gap = self.left.center(root_context)[1] - self.right.center(root_context)[1]
        return float(gap - self.environment.wall_thickness)

    def set_robot_state(self, robot, root_context) -> None:
        """Lift the base onto the raised floor."""
        _lift_robot(robot, root_context, self.environment.elevation)

    def outcome(self, table: Mapping[str, np.ndarray]) -> dict:
        """``gap_cleared`` (m), ``fell`` (bool), ``final_x``.

        ``gap_cleared``: how far past the floor's edge the body origin got
        before it fell (its origin more than :data:`FALL_MARGIN` below the
        floor's top plus its standing height), 0 if it never passed the edge.
        """
        env = self.environment
        keep = _judged(table)
        x, z = _column(table, "body_x")[keep], _column(table, "body_z")[keep]
        fell = z < env.elevation + 0.035 - FALL_MARGIN
        upto = np.ones_like(fell) if not fell.any() else np.arange(fell.size) < np.argmax(fell)
        cleared = float(np.max(x[upto]) - env.gap_start) if upto.any() else 0.0
        final = float(x[-1])
        return {"gap_cleared": max(0.0, cleared), "fell": bool(fell.any()), "final_x": final}


@dataclass(frozen=True)
class WallGap:
    """Two vertical walls over a gap in the floor that MORF climbs forward between (E13 wall).

    A floor ``elevation`` m high (a box welded to the world) ends at world
    x = ``gap_start``; beyond it is the pit down to the scenario's ground.
    Two walls parallel to x, their inner faces ``distance`` m apart
    (centred on y = 0; 0.41 m as published, a Context parameter), stand on
    the ground from ``wall_behind`` m behind the floor's edge over
    ``wall_length`` m, ``wall_height`` m high (above the floor too).
    ``friction_left`` / ``friction_right``: each wall's Coulomb μ (1.0 as
    published; Paper IV reduces one or both by 20 %). Returns a
    :class:`WallGapScene`.
    """

    distance: float = 0.41
    friction_left: float = 1.0
    friction_right: float = 1.0
    elevation: float = 0.5
    gap_start: float = 0.3
    wall_length: float = 5.0
    wall_behind: float = 1.0
    wall_height: float = 1.0
    wall_thickness: float = 0.05
    name: str = "walls"
    module = "wall"

    def __post_init__(self):
        check_range("distance", self.distance, 0.2, 1.0)
        check_nonnegative("friction_left", self.friction_left)
        check_nonnegative("friction_right", self.friction_right)
        check_range("elevation", self.elevation, 0.2, 5.0)
        check_range("gap_start", self.gap_start, 0.0, 5.0)
        check_range("wall_behind", self.wall_behind, 0.5, math.inf)
        check_range("wall_length", self.wall_length, self.wall_behind + 0.5, math.inf)
        check_range("wall_height", self.wall_height, self.elevation + 0.2, math.inf)
        check_positive("wall_thickness", self.wall_thickness)

    def wall_centers(self, distance: float) -> tuple[list[float], list[float]]:
        """World centres (m) of the left and right walls for inner faces ``distance`` apart."""
        x = self.gap_start + self.wall_length / 2 - self.wall_behind
        off = distance / 2 + self.wall_thickness / 2
        return [x, off, self.wall_height / 2], [x, -off, self.wall_height / 2]

    def __call__(self, plant, scene_graph=None) -> WallGapScene:
        x0 = self.gap_start - self.wall_behind - 1.0
        length = self.gap_start - x0
        floor = f"{self.name}_floor"
        add_box(
            plant,
            floor,
            (length, 1.0, self.elevation),
            (x0 + length / 2, 0.0, self.elevation / 2),
            ContactMaterial(),
            color=(0.45, 0.35, 0.25, 1.0),
        )
        floor_id = plant.GetCollisionGeometriesForBody(plant.world_body())[-1]
        size = (self.wall_length, self.wall_thickness, self.wall_height)
        centers = self.wall_centers(self.distance)
        walls = [
            add_mounted_box(
                plant,
                f"{self.name}_{side}",
                size,
                center,
                ContactMaterial(friction=mu),
                (0.6, 0.6, 0.7, 0.6),
            )
            for side, mu, center in (
                ("left", self.friction_left, centers[0]),
                ("right", self.friction_right, centers[1]),
            )
        ]
        return WallGapScene(self, walls[0], walls[1], floor_id)


# --------------------------------------------------------------------------- high: bars


@dataclass
class HighObstaclesScene(BehaviourScene):
    """The bars of a :class:`HighObstacles`; their common height is a Context parameter."""

    environment: HighObstacles
    bars: list[AdjustableBox]

    def set_height(self, root_context, height: float) -> None:
        """Set every bar's top height (m, in (0, 0.2]) in a Diagram Context."""
        for bar in self.bars:
            bar.set_height(root_context, height)

    def height(self, root_context) -> float:
        """The bars' top height (m) in a Diagram Context."""
        return self.bars[0].height(root_context)

    def outcome(self, table: Mapping[str, np.ndarray]) -> dict:
        """``passed`` (bars whose far end the body origin got beyond), ``final_x``."""
        keep = _judged(table)
        x = _column(table, "body_x")[keep]
        ends = self.environment.bar_ends()
        furthest = float(np.max(x))
        return {"passed": int(sum(furthest > e for e in ends)), "final_x": float(x[-1])}


@dataclass(frozen=True)
class HighObstacles:
    """Bars along MORF's path that it walks over with its body high (E13 high locomotion).

    ``count`` bars, each ``height`` m high (0.08 m as published, a Context
    parameter up to 0.2 m), ``width`` m across (centred on y = 0, between
    the left and right feet; Paper IV's largest cleared is 0.29 m) and
    ``length`` m along x, the first starting at x = ``x_start``, the
    others every ``spacing`` m. Returns a :class:`HighObstaclesScene`.
    """

    height: float = 0.08
    count: int = 3
    width: float = 0.2
    length: float = 0.1
    x_start: float = 0.4
    spacing: float = 0.4
    name: str = "bars"
    module = "high"
    max_height = 0.2

    def __post_init__(self):
        check_range("height", self.height, 0.0, self.max_height, low_open=True)
        check_int("count", self.count, low=1)
        check_range("width", self.width, 0.01, 0.35)
        check_positive("length", self.length)
        check_range("x_start", self.x_start, 0.3, math.inf)
        check_range("spacing", self.spacing, self.length, math.inf)

    def bar_ends(self) -> list[float]:
        """World x (m) of each bar's far end."""
        return [self.x_start + k * self.spacing + self.length for k in range(self.count)]

    def __call__(self, plant, scene_graph=None) -> HighObstaclesScene:
        bars = [
            add_adjustable_box(
                plant,
                f"{self.name}_{k}",
                (self.length, self.width),
                (end - self.length / 2, 0.0),
                self.height,
                self.max_height,
                color=(0.7, 0.45, 0.2, 1.0),
            )
            for k, end in enumerate(self.bar_ends())
        ]
        return HighObstaclesScene(self, bars)


# --------------------------------------------------------------------------- low: ceiling


@dataclass
class LowCeilingScene(BehaviourScene):
    """The ceiling of a :class:`LowCeiling`; its clearance is a Context parameter."""

    environment: LowCeiling
    ceiling: MountedBox

    def set_clearance(self, root_context, clearance: float) -> None:
        """Set the ceiling's underside height (m, in [0.05, 0.5]) in a Diagram Context."""
        check_range("clearance", clearance, 0.05, 0.5)
        self.ceiling.set_center(root_context, self.environment.center(float(clearance)))

    def clearance(self, root_context) -> float:
        """The ceiling's underside height (m) in a Diagram Context."""
        z = self.ceiling.center(root_context)[2]
        return float(z - self.environment.thickness / 2)

    def outcome(self, table: Mapping[str, np.ndarray]) -> dict:
        """``passed`` (1: the body origin got past the ceiling's far end), ``under``, ``final_x``.

        ``under``: how far (m) the body origin got past the ceiling's front
        edge (≤ 0: it never went under).
        """
        env = self.environment
        keep = _judged(table)
        x = _column(table, "body_x")[keep]
        return {
            "passed": int(np.max(x) > env.x_start + env.length),
            "under": _progress(x, env.x_start),
            "final_x": float(x[-1]),
        }


@dataclass(frozen=True)
class LowCeiling:
    """A ceiling over MORF's path that it walks under with its body low (E13 low locomotion).

    ``clearance``: the underside's height above the ground (m; 0.146 m as
    published, a Context parameter); the ceiling is ``length`` m long from
    x = ``x_start``, ``width`` m across, ``thickness`` m thick. Returns a
    :class:`LowCeilingScene`.
    """

    clearance: float = 0.146
    x_start: float = 0.35
    length: float = 0.5
    width: float = 1.0
    thickness: float = 0.05
    name: str = "ceiling"
    module = "low"

    def __post_init__(self):
        check_range("clearance", self.clearance, 0.05, 0.5)
        check_range("x_start", self.x_start, 0.3, math.inf)
        check_positive("length", self.length)
        check_positive("width", self.width)
        check_positive("thickness", self.thickness)

    def center(self, clearance: float) -> list[float]:
        """The ceiling box's centre (world, m) for an underside at ``clearance``."""
        return [self.x_start + self.length / 2, 0.0, clearance + self.thickness / 2]

    def __call__(self, plant, scene_graph=None) -> LowCeilingScene:
        box = add_mounted_box(
            plant,
            self.name,
            (self.length, self.width, self.thickness),
            self.center(self.clearance),
            ContactMaterial(),
            (0.5, 0.4, 0.3, 0.7),
        )
        return LowCeilingScene(self, box)


# --------------------------------------------------------------------------- narrow: passage


@dataclass
class NarrowPassageScene(BehaviourScene):
    """The walls of a :class:`NarrowPassage`; its width is a Context parameter."""

    environment: NarrowPassage
    left: MountedBox
    right: MountedBox

    def set_width(self, root_context, width: float) -> None:
        """Set the distance between the walls' inner faces (m, in [0.1, 1]) in a Context."""
        check_range("width", width, 0.1, 1.0)
        left, right = self.environment.wall_centers(float(width))
        self.left.set_center(root_context, left)
        self.right.set_center(root_context, right)

    def width(self, root_context) -> float:
        """The distance between the walls' inner faces (m) in a Context."""
        gap = self.left.center(root_context)[1] - self.right.center(root_context)[1]
        return float(gap - self.environment.wall_thickness)

    def outcome(self, table: Mapping[str, np.ndarray]) -> dict:
        """``passed`` (1 if the body origin got beyond the passage's end), ``inside``, ``final_x``.

        ``inside``: how far (m) the body origin got past the passage's
        entrance (≤ 0: it never entered). With the ``foot<leg>_y`` columns
        also ``feet_span``: the largest lateral distance (m) between the
        foot-sphere centres while every foot is still 0.02 m or more
        before the entrance (the gait's own width, before the walls
        constrain it; NaN if no such sample).
        """
        env = self.environment
        keep = _judged(table)
        x = _column(table, "body_x")[keep]
        out = {
            "passed": int(np.max(x) > env.x_start + env.length),
            "inside": _progress(x, env.x_start),
            "final_x": float(x[-1]),
        }
        legs = [k for k in range(6) if f"foot{k}_y" in table]
        if legs:
            y = np.array([_column(table, f"foot{k}_y")[keep] for k in legs])
            ahead = np.max([_column(table, f"foot{k}_x")[keep] for k in legs], axis=0)
            free = ahead < env.x_start - 0.02
            spread = np.max(y, axis=0) - np.min(y, axis=0)
            out["feet_span"] = float(np.max(spread[free])) if free.any() else math.nan
        return out


@dataclass(frozen=True)
class NarrowPassage:
    """Two walls on the ground that MORF walks between with its legs in (E13 narrow).

    ``width``: the distance between the walls' inner faces (m; 0.40 m as
    published, a Context parameter), from x = ``x_start`` over ``length``
    m; ``wall_height`` (above the legs' highest point), ``wall_thickness``
    (m). Returns a :class:`NarrowPassageScene`.
    """

    width: float = 0.40
    x_start: float = 0.35
    length: float = 0.5
    wall_height: float = 0.3
    wall_thickness: float = 0.05
    name: str = "passage"
    module = "narrow"

    def __post_init__(self):
        check_range("width", self.width, 0.1, 1.0)
        check_range("x_start", self.x_start, 0.3, math.inf)
        check_positive("length", self.length)
        check_positive("wall_height", self.wall_height)
        check_positive("wall_thickness", self.wall_thickness)

    def wall_centers(self, width: float) -> tuple[list[float], list[float]]:
        """World centres (m) of the left and right walls for inner faces ``width`` apart."""
        x = self.x_start + self.length / 2
        off = width / 2 + self.wall_thickness / 2
        return [x, off, self.wall_height / 2], [x, -off, self.wall_height / 2]

    def __call__(self, plant, scene_graph=None) -> NarrowPassageScene:
        size = (self.length, self.wall_thickness, self.wall_height)
        left, right = self.wall_centers(self.width)
        color = (0.6, 0.6, 0.7, 0.6)
        return NarrowPassageScene(
            self,
            add_mounted_box(plant, f"{self.name}_left", size, left, ContactMaterial(), color),
            add_mounted_box(plant, f"{self.name}_right", size, right, ContactMaterial(), color),
        )


#: Named environments of the advanced behaviours (part of ``scenes.ENVIRONMENTS``).
BEHAVIOUR_ENVIRONMENTS: dict[str, tuple] = {
    "pipe": (Pipe(),),
    "walls": (WallGap(),),
    "high_bars": (HighObstacles(),),
    "low_ceiling": (LowCeiling(),),
    "narrow_passage": (NarrowPassage(),),
}

#: The environment preset each advanced module is learned and judged in.
BEHAVIOUR_PRESETS: dict[str, str] = {
    "pipe": "pipe",
    "wall": "walls",
    "high": "high_bars",
    "low": "low_ceiling",
    "narrow": "narrow_passage",
}


__all__ = [
    "BEHAVIOUR_ENVIRONMENTS",
    "BEHAVIOUR_PRESETS",
    "FALL_MARGIN",
    "JUDGE_START",
    "BehaviourScene",
    "HighObstacles",
    "HighObstaclesScene",
    "LowCeiling",
    "LowCeilingScene",
    "MountedBox",
    "NarrowPassage",
    "NarrowPassageScene",
    "Pipe",
    "PipeScene",
    "WallGap",
    "WallGapScene",
    "add_mounted_box",
]
