"""Sub-behaviour module sensing: an optional section of :func:`morf_drake.build.build_scenario`.

.. code-block:: text

    SO(2) CPG ─► CPG-RBF network ─────────────────────────► MORF (servos + plant
                   ▲ obstacle ▲ tilt ▲ direction                 + scenes)
                   │          │      │                               │
        ObstacleSensing ◄─ HeadDistanceSensor ◄── SceneGraph query ──┤
        BodyPostureSensing ◄─ BodyOrientation.roll ◄── body pose ────┤
        DirectionalSensing ◄─ yaw, TargetBearing ◄── body pose, target

``build_scenario(scenario, scenes=..., sensing=ModuleSensing(), modules=...)``
adds the scenes (plates, platforms, targets of :mod:`morf_drake.robots.scenes`)
to the robot's plant and, per motor-layer module, its raw sensor and
pre-processing into the module's input (:func:`add_module_sensing`);
advanced modules get an activation of 1 (their ``enable_<module>`` input
switches them). The scenario is MORF walking, ``pattern: cpg_rbf`` at a
fixed φ (``NoAdaptation``); :func:`module_scenario` makes one.

Logged columns, beyond a scenario's (``body_*``, ``foot<leg>_*``,
``target_<joint>``, ``position_/velocity_/torque_<joint>``, ``cpg_o0/o1``,
``phi``): ``imu_roll``, ``imu_yaw`` (rad), and per module
``head_distance`` (m), ``head_detection`` (obstacle); ``heading_error``,
``target_bearing`` (rad), ``target_visible`` (direction);
``sensor_<module>_<leg>`` (the S_k fed to the motor layer) and
``foot_in_contact_<leg>`` (plant contact, valid on raised terrain). A
module roll-out logs neither the supply voltage nor the tracking error
(:func:`module_rollout_columns`).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from morf_drake.robots.morf import MorfHandles
from morf_drake.robots.scenes import Scene
from morf_drake.scenario import (
    ControllerConfig,
    NoAdaptation,
    PolicyConfig,
    RobotConfig,
    Scenario,
    ScenarioError,
)
from morf_drake.systems import module_sensors, sensing
from morf_drake.systems.motor import REFERENCE_MODULES

#: Modules with a sensor of their own (mechanisms §2.8); the others take an activation.
SENSOR_MODULES: tuple[str, ...] = ("obstacle", "tilt", "direction")
#: Advanced modules (mechanisms §2.8): binary activation (1 while enabled).
ACTIVATION_MODULES: tuple[str, ...] = tuple(
    m for m in REFERENCE_MODULES if m not in SENSOR_MODULES
)

#: Sign conventions of the reference implementation, found by running its
#: learned module weight sets in these environments (docs/modules.md): its
#: tilt is positive with the right side up (our roll, right-handed about the
#: forward axis, is positive with the left side up), and its heading error
#: is positive with the target to the left (ours, yaw − bearing with yaw
#: counter-clockwise, is positive with the target to the right). With the
#: signs of mechanisms §2.8 as written, the reference tilt module doubles the roll
#: on the platform and the directional module turns away from the target.
REFERENCE_ROLL_SIGN = -1.0
REFERENCE_HEADING_SIGN = -1.0
#: DirectionalSensing's own gain (1.2, mechanisms §2.8), given its sign here.
DIRECTIONAL_GAIN = inspect.signature(sensing.DirectionalSensing).parameters["gain"].default

#: Columns a module roll-out does not log: its scenario schedules no supply
#: change and adapts no frequency.
MODULE_ROLLOUT_UNLOGGED: tuple[str, ...] = (
    "supply_voltage",
    "tracking_error",
    "tracking_error_filtered",
)


@dataclass(frozen=True)
class ModuleSensing:
    """The module-sensing section of a build: each module's sensor into its motor-layer input.

    ``roll_sign``, ``heading_sign``: ±1, the sign of the roll fed to body
    posture (``BodyPostureSensing.roll_sign``) and of the heading error fed
    to the directional module (its gain's sign); the defaults are the
    reference implementation's conventions (:data:`REFERENCE_ROLL_SIGN`),
    under which its learned weight sets work, so that policies swap between
    the two; +1, +1 are mechanisms §2.8's signs as written.
    """

    roll_sign: float = REFERENCE_ROLL_SIGN
    heading_sign: float = REFERENCE_HEADING_SIGN

    def __post_init__(self):
        for name in ("roll_sign", "heading_sign"):
            value = getattr(self, name)
            if value not in (1, -1):
                raise ValueError(f"{name} must be one of [-1, 1], got {value!r}")
            object.__setattr__(self, name, float(value))


@dataclass
class ModuleSensors:
    """The systems :func:`add_module_sensing` added (each None when no module needs it).

    ``orientation``: the body's roll and yaw; ``head_sensor``: the obstacle
    module's head distance sensor; ``target_bearing``: the direction module's
    bearing to the target; ``preprocessing``: {module: its pre-processing
    system (``<module>_sensing``), whose output is the module's input};
    ``foot_contacts``: the feet's plant contacts (logged).
    """

    orientation: module_sensors.BodyOrientation
    head_sensor: module_sensors.HeadDistanceSensor | None = None
    target_bearing: module_sensors.TargetBearing | None = None
    preprocessing: dict[str, LeafSystem] = field(default_factory=dict)
    foot_contacts: module_sensors.FootContacts | None = None


def module_rollout_columns(name: str) -> bool:
    """Whether a module roll-out logs column ``name`` (all but :data:`MODULE_ROLLOUT_UNLOGGED`)."""
    return name not in MODULE_ROLLOUT_UNLOGGED


def check_scene_robot(sc: Scenario) -> None:
    """Scenes and module sensors need MORF walking (not on its stand)."""
    if sc.robot.name != "morf" or sc.robot.on_stand:
        raise ScenarioError("robot.name: module environments need MORF walking (not on the stand)")


def check_module_scenario(sc: Scenario) -> None:
    """A scenario module sensing can wire: MORF walking, ``cpg_rbf`` at a fixed φ."""
    check_scene_robot(sc)
    if sc.controller.pattern != "cpg_rbf":
        raise ScenarioError("controller.pattern must be cpg_rbf for module environments")
    if not isinstance(sc.controller.adaptation, NoAdaptation):
        raise ScenarioError("controller.adaptation must be NoAdaptation for module environments")


def check_modules(modules: Sequence[str]) -> None:
    """Every name is a motor-layer module of the reference (:data:`REFERENCE_MODULES`)."""
    for m in modules:
        if m not in REFERENCE_MODULES:
            raise ScenarioError(f"modules: {m!r} must be one of {list(REFERENCE_MODULES)}")


def scene_modules(scenes: Sequence) -> set[str]:
    """The modules the scenes' environments train."""
    return {e.module for e in scenes if getattr(e, "module", None)}


def target_scene(scenes: Sequence[Scene]):
    """The scene with the direction module's target (a ``robots.scenes.TargetScene``)."""
    found = [s for s in scenes if s.module == "direction" and hasattr(s, "target_position")]
    if not found:
        raise ScenarioError(
            "modules: 'direction' needs a target environment (e.g. environments='target_right')"
        )
    return found[0]


def add_module_sensing(
    builder,
    sensing_section: ModuleSensing,
    robot: MorfHandles,
    motor,
    modules: Sequence[str],
    scenes: Sequence[Scene],
    logs,
) -> ModuleSensors:
    """Raw sensor → pre-processing → the motor layer's module input, per module; logs them."""
    legs = motor.num_legs
    orientation = builder.AddSystem(module_sensors.BodyOrientation())
    orientation.set_name("orientation")
    builder.Connect(robot.body_pose, orientation.body_pose_input_port)
    sensors = ModuleSensors(orientation)
    logs.add(["imu_roll"], orientation.roll_output_port)
    logs.add(["imu_yaw"], orientation.yaw_output_port)
    for m in modules:
        if m == "obstacle":
            head = builder.AddSystem(
                module_sensors.HeadDistanceSensor.for_body(robot.plant, robot.body)
            )
            head.set_name("head_sensor")
            builder.Connect(robot.scene_graph.get_query_output_port(), head.get_input_port())
            pre = builder.AddSystem(sensing.ObstacleSensing(num_legs=legs))
            builder.Connect(head.detection_output_port, pre.input_port)
            sensors.head_sensor = head
            logs.add(["head_distance"], head.distance_output_port)
            logs.add(["head_detection"], head.detection_output_port)
        elif m == "tilt":
            pre = builder.AddSystem(
                sensing.BodyPostureSensing(num_legs=legs, roll_sign=sensing_section.roll_sign)
            )
            builder.Connect(orientation.roll_output_port, pre.roll_input_port)
        elif m == "direction":
            target = target_scene(scenes)
            bearing = builder.AddSystem(module_sensors.TargetBearing())
            bearing.set_name("target_bearing")
            builder.Connect(robot.body_pose, bearing.body_pose_input_port)
            builder.Connect(target.target_position, bearing.target_input_port)
            builder.Connect(target.target_visible, bearing.target_visible_input_port)
            gain = sensing_section.heading_sign * DIRECTIONAL_GAIN
            pre = builder.AddSystem(sensing.DirectionalSensing(num_legs=legs, gain=gain))
            builder.Connect(orientation.yaw_output_port, pre.yaw_input_port)
            builder.Connect(bearing.bearing_output_port, pre.bearing_input_port)
            sensors.target_bearing = bearing
            logs.add(["heading_error"], bearing.heading_error_output_port)
            logs.add(["target_bearing"], bearing.bearing_output_port)
            logs.add(["target_visible"], target.target_visible)
        else:  # advanced module: activation 1 (its enable input switches it)
            pre = builder.AddSystem(sensing.ActivationSensing(num_legs=legs))
            on = builder.AddSystem(ConstantVectorSource([1.0]))
            builder.Connect(on.get_output_port(), pre.activation_input_port)
        pre.set_name(f"{m}_sensing")
        sensors.preprocessing[m] = pre
        builder.Connect(pre.sensor_output_port, motor.get_sensor_input_port(m))
        logs.add([f"sensor_{m}_{k}" for k in range(legs)], pre.sensor_output_port)
    return sensors


def add_foot_contacts(builder, robot: MorfHandles, logs) -> module_sensors.FootContacts:
    """The feet's plant contacts, logged as ``foot_in_contact_<leg>``."""
    legs = robot.foot_positions.size() // 3
    contacts = builder.AddSystem(module_sensors.FootContacts(robot.foot_bodies))
    contacts.set_name("foot_contacts")
    builder.Connect(robot.contact_results, contacts.contact_results_input_port)
    logs.add([f"foot_in_contact_{k}" for k in range(legs)], contacts.contact_output_port)
    return contacts


def module_scenario(
    duration: float, *, policy_file: str = "", hold_time: float = 1.0, seed: int = 0, **robot
) -> Scenario:
    """A Scenario for a module roll-out: MORF, ``cpg_rbf`` at φ = 0.015π, body held.

    ``robot``: further :class:`~morf_drake.scenario.RobotConfig` fields (e.g. ``time_step``).
    """
    return Scenario(
        description="module roll-out",
        duration=float(duration),
        seed=seed,
        robot=RobotConfig(name="morf", **robot),
        controller=ControllerConfig(
            pattern="cpg_rbf",
            phi0=0.015 * math.pi,
            hold_time=hold_time,
            policy=PolicyConfig(file=policy_file),
        ),
    )


def sensor_columns(table: Mapping[str, np.ndarray], module: str) -> np.ndarray:
    """The (legs, N) ``sensor_<module>_<leg>`` columns of a roll-out's table."""
    rows = []
    while f"sensor_{module}_{len(rows)}" in table:
        rows.append(np.asarray(table[f"sensor_{module}_{len(rows)}"]))
    if not rows:
        raise ValueError(f"the table has no sensor_{module}_<leg> columns")
    return np.array(rows)


__all__ = [
    "ACTIVATION_MODULES",
    "MODULE_ROLLOUT_UNLOGGED",
    "REFERENCE_HEADING_SIGN",
    "REFERENCE_ROLL_SIGN",
    "SENSOR_MODULES",
    "ModuleSensing",
    "ModuleSensors",
    "add_foot_contacts",
    "add_module_sensing",
    "module_rollout_columns",
    "module_scenario",
    "sensor_columns",
]
