"""Robots by scenario name: the list of robots, their facts, builders, gaits, blocking hooks.

This is the robot side of ``morf_drake.build`` and of the scenario schema. It
names the robots a scenario may ask for (:data:`ROBOTS`) and states, per robot
and without building it, what the schema needs to check and resolve a
scenario (:func:`robot_facts`: option defaults, supply range, current limit,
joints; :func:`block_names`: the bodies a block window may hold). It maps a
scenario's robot section (any object with the fields of
:class:`~morf_drake.scenario.RobotConfig`; this module does not import the
schema) onto the robot builders and their options (:func:`robot_kind`), adds
the robot, its terrain and any scene to one plant (:func:`add_robot`), and
knows per robot

* the default **CPG gait**: joint targets as an affine map of the SO(2)
  outputs, ``q_d = D · (o0, o1) + y0`` (numbers only; no mechanism is
  imported here), used by the scenario pattern ``cpg``;
* the body names a scenario may block (``foot0`` … ``foot5`` and ``body`` on
  MORF, ``foot`` and ``body`` on a sled leg, link names on the GummiArm);
* how to set a run's initial state.

``None`` in a robot section's field means "the robot's own default".
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig

from morf_drake.layout import MORF_JOINT_NAMES, NUM_LEGS
from morf_drake.robots import gaits
from morf_drake.robots.gaits import (  # noqa: F401  (the gait numbers live in gaits; re-exported)
    CPG_AMPLITUDE,
    GUMMIARM_SAW_AMPLITUDE,
    MORF_BC_AMPLITUDE,
    MORF_BC_AMPLITUDE_MAX,
    MORF_CF_LIFT,
    MORF_FT_OFFSET,
    SLED_CF_LIFT_GAIN,
    SLED_CF_STANCE,
    SLED_FT_STANCE,
)
from morf_drake.robots.gummiarm import (
    GUMMIARM_BODY_NAMES,
    GUMMIARM_JOINT_NAMES,
    GummiArmOptions,
    add_gummiarm_model,
    wire_gummiarm,
)
from morf_drake.robots.gummiarm_drive import DEFAULT_SERVOS
from morf_drake.robots.handles import RobotHandles
from morf_drake.robots.morf import MORF_BODY_NAMES, MorfOptions, add_morf_model, wire_morf
from morf_drake.robots.perturbations import BASE_HOLD_GAINS, BodyHold, connect_spatial_forces
from morf_drake.robots.servo import MORF_SERVO_SPEED_SCALE, SERVO_SPECS
from morf_drake.robots.sled_leg import (
    SLED_LEG_BODY_NAMES,
    SLED_LEG_JOINT_NAMES,
    SLED_LEG_VARIANTS,
    SledLegOptions,
    add_sled_leg_model,
    wire_sled_leg,
)
from morf_drake.robots.terrain import ContactMaterial, add_terrain
from morf_drake.validation import check_choice

#: The robots a scenario may name (``robot.name``).
ROBOTS = ("morf", "sled_light", "sled_heavy", "gummiarm")

#: Delay (controller steps) between a joint target and the measured angle
#: following it, identified by the lag that minimises |target(n − d) − q(n)| in
#: open-loop runs (MORF walking at φ = 0.08–0.25: d = 2). The sled legs and the
#: GummiArm use the same servo family and controller rate; 2 is assumed there.
IDENTIFIED_DELAY_STEPS = {"morf": 2, "sled_light": 2, "sled_heavy": 2, "gummiarm": 2}


def forward_model_delay(cfg) -> int:
    """The identified forward-model delay d of the robot (controller steps)."""
    return IDENTIFIED_DELAY_STEPS[cfg.name]


def _check_known(name: str) -> None:
    if name not in ROBOTS:
        raise ValueError(f"robot.name must be one of {sorted(ROBOTS)}, got {name!r}")


#: Which builder option each set (not None) robot-section field sets, per robot kind.
OPTION_FIELDS = {
    "morf": {
        "time_step": "time_step",
        "total_mass": "total_mass",
        "friction": "ground_friction",
        "supply_voltage": "nominal_voltage",
    },
    "sled": {
        "time_step": "time_step",
        "total_mass": "body_mass",
        "friction": "sled_friction",
        "supply_voltage": "supply_voltage",
    },
    "gummiarm": {"time_step": "time_step", "supply_voltage": "supply_voltage"},
}


#: MORF's robot-section fields that are not body-builder options: the walking
#: gait's BC swing (rad; default :data:`~morf_drake.robots.gaits.MORF_BC_AMPLITUDE`)
#: and the servos' top-speed factor (:meth:`~morf_drake.robots.servo.ServoSpec.derated`;
#: default the calibrated :data:`~morf_drake.robots.servo.MORF_SERVO_SPEED_SCALE`).
#: The other robots take neither.
MORF_ONLY_FIELDS = ("bc_amplitude", "servo_speed_scale")


def _morf_only_defaults() -> dict:
    return {
        "bc_amplitude": float(gaits.MORF_BC_AMPLITUDE),
        "servo_speed_scale": float(MORF_SERVO_SPEED_SCALE),
    }


def _check_morf_only(cfg) -> None:
    """The MORF-only fields must be unset (None) on the other robots."""
    for field in MORF_ONLY_FIELDS:
        if cfg.name != "morf" and getattr(cfg, field, None) is not None:
            raise ValueError(f"robot.{field} is an option of robot 'morf' only, not {cfg.name!r}")


def morf_bc_amplitude(cfg) -> float:
    """MORF's gait BC swing (rad) a robot section asks for (``None``: the default 0.30)."""
    value = getattr(cfg, "bc_amplitude", None)
    return float(gaits.MORF_BC_AMPLITUDE if value is None else value)


def gait(cfg, handles: RobotHandles) -> gaits.CpgGait:
    """The forward CPG gait of the robot ``cfg`` names, with its robot-section gait fields.

    ``handles``: the built robot's handles (or ``None``: by name). MORF's BC
    swing is ``cfg.bc_amplitude`` (:func:`morf_bc_amplitude`).
    """
    _check_morf_only(cfg)
    amplitude = morf_bc_amplitude(cfg) if cfg.name == "morf" else None
    return gaits.cpg_gait(handles if handles is not None else cfg.name, bc_amplitude=amplitude)


def _apply_config(opts, cfg, kind: str):
    """Copy the set (not None) robot-section fields onto the builder options."""
    fields = OPTION_FIELDS[kind]
    for field in ("time_step", "total_mass", "friction", "supply_voltage"):
        value = getattr(cfg, field)
        if value is None:
            continue
        if field not in fields:
            raise ValueError(
                f"robot.{field} is not an option of robot {cfg.name!r}; it takes "
                f"{', '.join(f'robot.{f}' for f in fields)}"
            )
        setattr(opts, fields[field], value)
    servo = getattr(cfg, "servo", None)
    if servo is not None:
        if kind not in SERVO_ROBOT_KINDS:
            raise ValueError(
                f"robot.servo is not an option of robot {cfg.name!r} (its servos are fixed)"
            )
        check_choice("robot.servo", servo, SERVO_CHOICES)
        opts.servo = SERVO_SPECS[servo]
    return opts


#: The robot kinds whose one servo type ``robot.servo`` may replace.
SERVO_ROBOT_KINDS = ("morf", "sled")
#: The servo types ``robot.servo`` may name (the position servos with electrical data).
SERVO_CHOICES = tuple(name for name, spec in SERVO_SPECS.items() if spec.has_electrical_data)


# --------------------------------------------------------------------------- robot facts


@dataclass(frozen=True)
class RobotFacts:
    """What validation and resolution need to know about a robot, without building it.

    ``defaults``: the value each robot-section option field takes when it is
    ``None`` (only the fields the robot takes). ``supply_range``: the servos'
    operating supply range (V; the intersection over the robot's servo types).
    ``servos``: the servo type names. ``current_limit``: firmware current limit
    (A), or ``None`` if the robot has no current-limit input. ``joint_names``:
    the actuated joints, in joint-vector order.
    """

    defaults: dict
    supply_range: tuple[float, float]
    servos: tuple[str, ...]
    current_limit: float | None
    stall_current: Callable[[float], float]
    joint_names: tuple[str, ...]


@functools.cache
def robot_facts(name: str, servo: str | None = None) -> RobotFacts:
    """The :class:`RobotFacts` of robot ``name`` (from the builders' option defaults).

    ``servo``: the servo type a scenario's ``robot.servo`` puts in instead of
    the robot's own (MORF and the sled legs); None: the robot's own.
    """
    check_choice("robot.name", name, ROBOTS)
    if servo is not None:
        check_choice("robot.servo", servo, SERVO_CHOICES)
    if name == "morf":
        opts, kind, joints = MorfOptions(), "morf", MORF_JOINT_NAMES
        servos = [SERVO_SPECS[servo] if servo else opts.servo]
        has_current = True
    elif name in ("sled_light", "sled_heavy"):
        opts, kind = SledLegOptions(variant=name.split("_")[1]), "sled"
        joints = SLED_LEG_JOINT_NAMES
        if opts.body_mass is None:
            opts.body_mass = SLED_LEG_VARIANTS[opts.variant].body_mass
        servos = [SERVO_SPECS[servo] if servo else opts.servo]
        has_current = True
    else:
        opts, kind, joints = GummiArmOptions(), "gummiarm", GUMMIARM_JOINT_NAMES
        servos = list({**DEFAULT_SERVOS, **dict(opts.servos)}.values())
        has_current = False
    option_of = OPTION_FIELDS[kind]
    defaults = {f: float(getattr(opts, o)) for f, o in option_of.items()}
    if name == "morf":
        defaults.update(_morf_only_defaults())
    low = max(s.voltage_range[0] for s in servos)
    high = min(s.voltage_range[1] for s in servos)
    spec = servos[0]
    return RobotFacts(
        defaults=defaults,
        supply_range=(low, high),
        servos=tuple(dict.fromkeys(s.name for s in servos)),
        current_limit=float(spec.current_limit) if has_current else None,
        stall_current=spec.stall_current,
        joint_names=tuple(joints),
    )


def nominal_current(name: str, supply_voltage: float, servo: str | None = None) -> float:
    """The servos' current at the nominal supply: min(firmware limit, stall current) (A).

    ``servo``: a ``robot.servo`` type in place of the robot's own (None: its own).
    """
    facts = robot_facts(name, servo)
    if facts.current_limit is None:
        raise ValueError(f"robot {name!r} has no current-limit input")
    return float(min(facts.current_limit, facts.stall_current(supply_voltage)))


#: The bodies of each robot's model instance, in plant order (declared by the robot modules).
BODY_NAMES: dict[str, tuple[str, ...]] = {
    "morf": MORF_BODY_NAMES,
    "sled_light": SLED_LEG_BODY_NAMES,
    "sled_heavy": SLED_LEG_BODY_NAMES,
    "gummiarm": GUMMIARM_BODY_NAMES,
}


@functools.cache
def block_names(robot_name: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(names besides the links, link names) a block window of robot ``robot_name`` takes.

    ``body`` and the robot's own names (MORF: ``foot0`` … ``foot5``; a sled
    leg: ``foot``), and the bodies of its model instance as the robot module
    declares them (:data:`BODY_NAMES`), so a scenario's blocks are checked
    when it is loaded, without building the robot.
    """
    _check_known(robot_name)
    special = ["body"]
    if robot_name == "morf":
        special += [f"foot{leg}" for leg in range(NUM_LEGS)]
    elif robot_name.startswith("sled"):
        special.append("foot")
    return tuple(special), BODY_NAMES[robot_name]


# --------------------------------------------------------------------------- building


@dataclass(frozen=True)
class RobotKind:
    """How to add one robot: its options, the model step, the wiring step, its ground."""

    options: Any
    add_model: Callable
    wire: Callable
    terrain: str
    ground: ContactMaterial | None


def robot_kind(cfg) -> RobotKind:
    """The builder options and steps of the robot a robot section names (validated)."""
    _check_known(cfg.name)
    _check_morf_only(cfg)
    if cfg.name == "morf":
        opts = MorfOptions(
            on_stand=cfg.on_stand, morf_d=cfg.middle_legs_lifted, terrain=cfg.terrain
        )
        opts = _apply_config(opts, cfg, "morf")
        scale = getattr(cfg, "servo_speed_scale", None)
        if scale is not None:
            opts.servo_speed_scale = float(scale)
        opts = opts.validate()
        return RobotKind(opts, add_morf_model, wire_morf, opts.terrain, opts.ground_material())
    if cfg.name in ("sled_light", "sled_heavy"):
        opts = SledLegOptions(variant=cfg.name.split("_")[1], on_stand=cfg.on_stand)
        opts = _apply_config(opts, cfg, "sled").validate()
        return RobotKind(opts, add_sled_leg_model, wire_sled_leg, "flat", opts.ground_material())
    opts = _apply_config(GummiArmOptions(), cfg, "gummiarm").validate()
    return RobotKind(opts, add_gummiarm_model, wire_gummiarm, "none", None)


def add_robot(
    builder, cfg, plant_config: MultibodyPlantConfig | None = None, add_scene=None
) -> RobotHandles:
    """Add one plant with the robot a robot section (a ``RobotConfig``) names.

    The plant is created once (``AddMultibodyPlant`` with ``plant_config``,
    default: the robot's own ``options.plant_config()``); the robot's model,
    its terrain (MORF: ``cfg.terrain``; sled legs: the floor; GummiArm: none)
    and, if given, ``add_scene(plant, scene_graph)`` (obstacles, platforms,
    targets) are added to it, then it is finalized and the robot wired.
    Returns the robot's typed handles.
    """
    kind = robot_kind(cfg)
    config = kind.options.plant_config() if plant_config is None else plant_config
    plant, scene_graph = AddMultibodyPlant(config, builder)
    model = kind.add_model(plant, scene_graph, kind.options)
    add_terrain(plant, kind.terrain, kind.ground)
    if add_scene is not None:
        add_scene(plant, scene_graph)
    plant.Finalize()
    return kind.wire(builder, plant, scene_graph, model)


def own_plant_config(name: str, time_step: float | None = None) -> MultibodyPlantConfig:
    """Robot ``name``'s own plant configuration (its builder options' ``plant_config()``).

    Every field as the robot's builder sets it (MORF: point contact, its
    contact approximation and output sampling; Drake's defaults for the
    rest), at ``time_step`` when given, else at the robot's own step. This
    is what a scenario's ``robot.plant`` starts from: a field the scenario
    leaves unset keeps this value.
    """
    _check_known(name)
    if name == "morf":
        opts = MorfOptions()
    elif name in ("sled_light", "sled_heavy"):
        opts = SledLegOptions(variant=name.split("_")[1])
    else:
        opts = GummiArmOptions()
    if time_step is not None:
        opts.time_step = float(time_step)
    return opts.plant_config()


def scenario_plant_config(cfg) -> MultibodyPlantConfig | None:
    """The plant configuration a RobotConfig asks for, or None for the robot's own.

    ``cfg.plant`` (a ``MultibodyPlantConfig``) with ``cfg.time_step`` as its
    step when that is set (the per-robot step takes precedence). A scenario
    read from YAML holds a complete ``cfg.plant``: the fields it did not give
    are the robot's own (:func:`own_plant_config`).
    """
    plant = getattr(cfg, "plant", None)
    if plant is None:
        return None
    config = copy.deepcopy(plant)
    if cfg.time_step is not None:
        config.time_step = float(cfg.time_step)
    return config


def nominal_voltage(handles: RobotHandles) -> float:
    """The supply voltage the robot's servos run at when nothing changes it (V)."""
    return float(handles.nominal_voltage)


def nominal_current_limit(handles: RobotHandles) -> float:
    """The current the servos can draw at the nominal supply (A).

    That is the smaller of the firmware limit and the stall current
    ``τ_stall(V)/k_t``: Paper I's power drop ("motor current lowered by 1.5 A")
    is taken from this value, since a limit above the stall current changes
    nothing.
    """
    if handles.current_limit is None:
        raise ValueError("perturbations.current: this robot's servos have no current-limit input")
    return handles.nominal_current_limit()


def cpg_gait(cfg, handles: RobotHandles) -> tuple[np.ndarray, np.ndarray]:
    """(D, y0) of the robot's default CPG gait, ``q_d = D · (o0, o1) + y0`` (rad).

    See :func:`morf_drake.robots.gaits.cpg_gait` (by robot name or handles) for the
    conventions; this is its forward gait for the robot ``cfg`` names.
    """
    g = gait(cfg, handles)
    return g.matrix.copy(), g.offset.copy()


def foot_radius(handles: RobotHandles) -> float | None:
    """Radius of the robot's foot spheres (m), or None for a robot without feet logged."""
    return handles.foot_radius


def joint_limits(handles: RobotHandles) -> tuple[np.ndarray, np.ndarray]:
    """Position limits (rad) of the actuated joints, from the plant, in joint-vector order."""
    return gaits.joint_limits(handles)


def block_target(handles: RobotHandles, name: str):
    """(body, point in body frame, holds orientation) for a blocked body name."""
    return handles.block_target(name)


def add_blocks(builder, handles: RobotHandles, windows, extra_ports=()) -> list:
    """A :class:`~morf_drake.robots.perturbations.BodyHold` per (name, start, end, stiffness).

    ``stiffness`` None → the hold's default (``BASE_HOLD_GAINS`` for ``body``).
    ``extra_ports``: more spatial-force outputs (e.g. switched holds) that
    share the plant's applied-force input with these holds.
    """
    ports, holds = [], []
    for name, start, end, stiffness in windows:
        body, point, hold_rotation = block_target(handles, name)
        # The base is held in orientation too (BASE_HOLD_GAINS); a given stiffness wins.
        kwargs = {"point_in_body": point, **(BASE_HOLD_GAINS if hold_rotation else {})}
        if stiffness is not None:
            kwargs["stiffness"] = stiffness
        hold = BodyHold.connect(builder, handles.plant, body, start, end, **kwargs)
        holds.append(hold)
        ports.append(hold.spatial_forces_output_port)
    connect_spatial_forces(builder, handles.plant, ports + list(extra_ports))
    return holds


def set_initial_state(cfg, handles: RobotHandles, root_context) -> None:
    """Put the robot in its start state (and its options' Context parameters) in a context."""
    handles.set_initial_state(root_context)
