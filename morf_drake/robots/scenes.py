"""Environments of the sub-behaviour modules (mechanisms §2.8, E10–E12; thesis Paper IV Figs. 2–3).

Each environment is a small frozen dataclass that is itself usable as the
``add_scene`` hook of :func:`morf_drake.robots.registry.add_robot`: called
with ``(plant, scene_graph)`` before ``Finalize`` it adds its geometry to the
robot's own plant and returns a *scene* (what it added, and what it can do
with a Context afterwards). World frame: MORF starts at the origin facing
+x, y left, ground at z = 0.

==================  ==================================================  =========
environment         what                                               module
==================  ==================================================  =========
:class:`PlateObstacle`  a plate across the path, 0.04 m high (up to       obstacle
                    0.07 m for the generalisation test), front edge
                    0.5 m ahead of the start
:class:`RightPlatform`  a platform under the right legs, 0.04 m (E11:     tilt
                    random heights 0.035–0.075 m per Context); MORF
                    starts on it, tilted to touch both levels
:class:`TargetMarker`   a target 45° to the right, 1.5 m away, appearing  direction
                    at 2 s: a visual marker and its position as a
                    Drake output
==================  ==================================================  =========

Heights of the plate and the platform are Context parameters
(:class:`~morf_drake.robots.terrain.AdjustableBox`): one built Diagram serves
every height (``scene.set_height(context, h)``). Named presets are in
:data:`ENVIRONMENTS` (:func:`environment` builds one with overrides).

The Diagram that puts environments, the module sensors
(:mod:`morf_drake.systems.module_sensors`), their pre-processing
(:mod:`morf_drake.systems.sensing`) and the motor layer's modules together is
:func:`morf_drake.build.build_scenario` with ``scenes=`` and ``sensing=``
(:mod:`morf_drake.build_modules`); its robot handles are a
:class:`SceneMorfHandles` (the start state applies the scenes' adjustments).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity
from pydrake.systems.primitives import ConstantVectorSource

from morf_drake.robots.behaviour_scenes import BEHAVIOUR_ENVIRONMENTS
from morf_drake.robots.morf import MorfHandles
from morf_drake.robots.perturbations import piecewise_constant_source
from morf_drake.robots.terrain import AdjustableBox, add_adjustable_box, add_marker
from morf_drake.validation import check_int, check_positive, check_range

#: E11's range of platform heights (m), thesis Paper III supplement.
E11_HEIGHT_RANGE: tuple[float, float] = (0.035, 0.075)
#: Thickness of the adjustable plate and platform: their largest height (m).
MAX_OBSTACLE_HEIGHT = 0.1


# --------------------------------------------------------------------------- scenes


class Scene:
    """What an environment added to one plant; the base does nothing after Finalize.

    ``module``: the module this environment trains (or None).
    """

    module: str | None = None

    def wire(self, builder) -> None:
        """Add the scene's systems (sources) to ``builder`` after Finalize."""

    def set_robot_state(self, robot, root_context) -> None:
        """Adjust the robot's start state for this scene (after its own initial state)."""


@dataclass
class HeightScene(Scene):
    """A plate or platform whose height is a Context parameter."""

    environment: object
    box: AdjustableBox

    @property
    def module(self) -> str:
        return self.environment.module

    def set_height(self, root_context, height: float) -> None:
        """Set the top height (m, in (0, 0.1]) in a Diagram Context."""
        self.box.set_height(root_context, height)

    def height(self, root_context) -> float:
        return self.box.height(root_context)


class PlateScene(HeightScene):
    """The plate of a :class:`PlateObstacle`."""

    def crossed(self, table: Mapping[str, np.ndarray]) -> bool:
        """Whether every foot ends beyond the plate's front edge (MORF is on the plate)."""
        x0 = self.environment.x_start
        legs = [k for k in range(6) if f"foot{k}_x" in table]
        if not legs:
            raise ValueError("crossed needs the foot<leg>_x columns of a roll-out's table")
        return all(float(np.asarray(table[f"foot{k}_x"])[-1]) > x0 for k in legs)


class PlatformScene(HeightScene):
    """The platform of a :class:`RightPlatform`; MORF starts on it."""

    def set_robot_state(self, robot, root_context) -> None:
        """Tilt and lift the base so the right feet rest on the platform, the left on the ground.

        From the feet's positions in the base frame (the robot's start
        posture): the roll r with sin r = −h / (y_left − y_right) (the right
        side up, so r < 0) and the height that puts the lowest left foot on
        the ground. Base velocity stays zero.
        """
        plant, body = robot.plant, robot.body
        ctx = plant.GetMyMutableContextFromRoot(root_context)
        h = self.height(root_context)
        X_WB = plant.EvalBodyPoseInWorld(ctx, body)
        feet = np.array(
            [
                plant.CalcPointsPositions(
                    ctx, tibia.body_frame(), np.reshape(p, (3, 1)), body.body_frame()
                )[:, 0]
                for tibia, p in zip(robot.foot_bodies, robot.foot_offsets, strict=True)
            ]
        )
        left, right = feet[:3], feet[3:]
        span = float(left[:, 1].mean() - right[:, 1].mean())
        roll = -math.asin(min(1.0, h / span))
        R = RollPitchYaw(roll, 0.0, 0.0).ToRotationMatrix()
        radius = float(robot.foot_radius)
        z_left = min(float((R @ p)[2]) for p in left)
        yaw = RollPitchYaw(X_WB.rotation()).yaw_angle()
        p = X_WB.translation()
        pose = RigidTransform(RollPitchYaw(roll, 0.0, yaw), [p[0], p[1], radius - z_left])
        plant.SetFreeBodyPose(ctx, body, pose)
        plant.SetFreeBodySpatialVelocity(ctx, body, SpatialVelocity(np.zeros(3), np.zeros(3)))


@dataclass
class TargetScene(Scene):
    """The target of a :class:`TargetMarker`; :meth:`wire` adds its output ports.

    After :meth:`wire`: ``target_position`` (output, 3, m, world) and
    ``target_visible`` (output, 1: 0 before ``appear_time``, then 1).
    """

    environment: object
    position: np.ndarray
    module = "direction"
    target_position: object = None
    target_visible: object = None

    def wire(self, builder) -> None:
        src = builder.AddSystem(ConstantVectorSource(self.position))
        src.set_name("target_position")
        self.target_position = src.get_output_port()
        t = self.environment.appear_time
        times, values = ([0.0], [1.0]) if t <= 0 else ([0.0, t], [0.0, 1.0])
        vis = builder.AddSystem(piecewise_constant_source(times, values))
        vis.set_name("target_visible")
        self.target_visible = vis.get_output_port()


# --------------------------------------------------------------------------- environments


def _check_box(env) -> None:
    check_range("height", env.height, 0.0, MAX_OBSTACLE_HEIGHT, low_open=True)
    check_positive("length", env.length)
    check_positive("width", env.width)


def _add_box(plant, env, centre, color) -> AdjustableBox:
    size = (env.length, env.width)
    return add_adjustable_box(
        plant, env.name, size, centre, env.height, MAX_OBSTACLE_HEIGHT, color=color
    )


@dataclass(frozen=True)
class PlateObstacle:
    """A plate across MORF's path (E10 obstacle reflex; generalisation up to 0.07 m).

    Attributes (m): ``height`` in (0, 0.1] (default 0.04); ``x_start``: world
    x of the front edge (MORF starts at x = 0; its head's front is at
    x ≈ 0.26); ``length`` along x; ``width`` across (centred on y = 0).
    Call with ``(plant, scene_graph)`` to add it; returns a :class:`PlateScene`.
    """

    height: float = 0.04
    x_start: float = 0.5
    length: float = 1.5
    width: float = 1.0
    name: str = "plate"
    module = "obstacle"

    def __post_init__(self):
        _check_box(self)
        check_range("x_start", self.x_start, 0.3, math.inf)

    def __call__(self, plant, scene_graph=None) -> PlateScene:
        centre = (self.x_start + self.length / 2, 0.0)
        return PlateScene(self, _add_box(plant, self, centre, (0.45, 0.35, 0.25, 1.0)))


@dataclass(frozen=True)
class RightPlatform:
    """A platform under MORF's right legs (E10 body posture; E11 uneven terrain).

    Attributes (m): ``height`` in (0, 0.1] (default 0.04); ``y_edge``: world y
    of its left edge (between the body's right side, y = −0.062, and the
    right feet, y ≈ −0.189); ``x_start``, ``length`` along x; ``width``
    towards −y. Call with ``(plant, scene_graph)``; returns a
    :class:`PlatformScene` (MORF starts on it, see
    :meth:`PlatformScene.set_robot_state`).
    """

    height: float = 0.04
    y_edge: float = -0.12
    x_start: float = -0.6
    length: float = 3.0
    width: float = 1.0
    name: str = "platform"
    module = "tilt"

    def __post_init__(self):
        _check_box(self)
        check_range("y_edge", self.y_edge, -0.17, -0.07)
        check_range("x_start", self.x_start, -math.inf, -0.3)
        check_range("length", self.length, -self.x_start + 0.3, math.inf)

    def __call__(self, plant, scene_graph=None) -> PlatformScene:
        centre = (self.x_start + self.length / 2, self.y_edge - self.width / 2)
        return PlatformScene(self, _add_box(plant, self, centre, (0.35, 0.45, 0.3, 1.0)))


def random_heights(seed: int, count: int, low: float = E11_HEIGHT_RANGE[0], high=None):
    """``count`` platform heights drawn uniformly in [low, high] (m) from ``seed`` (E11)."""
    high = E11_HEIGHT_RANGE[1] if high is None else high
    count = check_int("count", count, low=1)
    check_range("low", low, 0.0, MAX_OBSTACLE_HEIGHT, low_open=True)
    check_range("high", high, low, MAX_OBSTACLE_HEIGHT)
    return np.random.default_rng(check_int("seed", seed, low=0)).uniform(low, high, count)


@dataclass(frozen=True)
class TargetMarker:
    """A target appearing to MORF's right (E10 directional locomotion).

    Attributes: ``distance`` (m) from the start, ``angle`` (rad, from +x
    towards +y; −π/4 is 45° to the right), ``appear_time`` (s; before it the
    bearing is MORF's own heading, no error), ``radius`` of the red marker
    sphere (m, visual only). Returns a :class:`TargetScene`.
    """

    distance: float = 1.5
    angle: float = -math.pi / 4
    appear_time: float = 2.0
    radius: float = 0.03
    name: str = "target"
    module = "direction"

    def __post_init__(self):
        check_positive("distance", self.distance)
        check_range("angle", self.angle, -math.pi, math.pi)
        check_range("appear_time", self.appear_time, 0.0, math.inf)
        check_positive("radius", self.radius)

    @property
    def position(self) -> np.ndarray:
        a, d = self.angle, self.distance
        return np.array([d * math.cos(a), d * math.sin(a), self.radius])

    def __call__(self, plant, scene_graph=None) -> TargetScene:
        return TargetScene(self, add_marker(plant, self.name, self.position, self.radius))


#: Named environments a task or study selects (each a tuple of environments).
ENVIRONMENTS: dict[str, tuple] = {
    "flat": (),
    "plate": (PlateObstacle(),),
    "plate_high": (PlateObstacle(height=0.07),),
    "platform": (RightPlatform(),),
    "target_right": (TargetMarker(),),
    **BEHAVIOUR_ENVIRONMENTS,
}


def environment(name: str, **overrides) -> tuple:
    """The environments of preset ``name`` (:data:`ENVIRONMENTS`), fields overridden.

    ``overrides`` apply to the preset's (single) environment, e.g.
    ``environment("plate", height=0.06)``.
    """
    if name not in ENVIRONMENTS:
        raise ValueError(f"environment must be one of {sorted(ENVIRONMENTS)}, got {name!r}")
    envs = ENVIRONMENTS[name]
    if overrides:
        if len(envs) != 1:
            raise ValueError(f"environment {name!r} takes no overrides")
        try:
            envs = (replace(envs[0], **overrides),)
        except TypeError:
            fields = sorted(envs[0].__dataclass_fields__)
            raise ValueError(
                f"environment {name!r} fields are {fields}, got {sorted(overrides)}"
            ) from None
    return envs


def as_environments(environments) -> tuple:
    """A tuple of environments from a preset name (:data:`ENVIRONMENTS`), one or a sequence."""
    if isinstance(environments, str):
        return environment(environments)
    if callable(environments):
        return (environments,)
    return tuple(environments)


def add_scenes(environments):
    """An ``add_scene(plant, scene_graph)`` for ``add_robot`` and the list its scenes go into."""
    scenes: list = []

    def add_scene(plant, scene_graph):
        for env in environments:
            scenes.append(env(plant, scene_graph))

    return add_scene, scenes


@dataclass(kw_only=True)
class SceneMorfHandles(MorfHandles):
    """MORF's handles whose start state also applies the scenes' adjustments (a platform)."""

    scenes: list = field(default_factory=list)

    @classmethod
    def of(cls, robot: MorfHandles, scenes: list) -> SceneMorfHandles:
        """``robot``'s handles with ``scenes``."""
        return cls(**{f.name: getattr(robot, f.name) for f in fields(robot)}, scenes=scenes)

    def set_initial_state(self, root_context) -> None:
        super().set_initial_state(root_context)
        for scene in self.scenes:
            scene.set_robot_state(self, root_context)


__all__ = [
    "E11_HEIGHT_RANGE",
    "ENVIRONMENTS",
    "PlateObstacle",
    "PlateScene",
    "PlatformScene",
    "RightPlatform",
    "Scene",
    "SceneMorfHandles",
    "TargetMarker",
    "TargetScene",
    "add_scenes",
    "as_environments",
    "environment",
    "random_heights",
]
