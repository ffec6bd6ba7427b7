"""GummiArm: a 7-DOF compliant arm, series-elastic antagonistic joints (mechanisms §3.3; Paper II).

Kinematics and masses (``urdf/gummiarm/gummiarm.sdf``): the community-edition
joint origins and link masses of mechanisms §3.3; joint axes shoulder yaw z,
shoulder roll x, shoulder pitch y, upper-arm roll z, elbow y, forearm roll x,
wrist pitch y; zero configuration with the upper arm hanging down and the
forearm pointing forward (+x). The base is welded to the world at
``base_height``; there is no floor.

Drives (choices where the papers are silent):

* **Antagonistic joints** (shoulder yaw, shoulder roll, shoulder pitch, elbow,
  wrist pitch): two motors, flexor and extensor, pull the link through elastic
  tendons. Each motor is a 1-DOF rotor body on the joint's parent link (same
  axis) carrying the servo's reflected rotor inertia, driven by its own
  Dynamixel position servo (:mod:`morf_drake.robots.servo`; MX-106 on the
  shoulder, MX-64 on the elbow, AX-12 on the wrist). The motor targets follow
  the GummiArm's equilibrium / co-contraction mapping (mechanisms §3.3)::

      φ_flexor   = −eq · R/4 + cc · π/2
      φ_extensor = +eq · R/4 + cc · π/2          (R: servo range, default 2π)

  **Tendon model.** The tendon stretches, in motor radians, are
  ``s_f = φ_f + (R/4)·q + s0`` and ``s_e = φ_e − (R/4)·q + s0`` (q the link
  angle, s0 a pre-stretch at cc = 0) and each tendon pulls only when
  stretched, with a quadratic force law ``T = k · max(s, 0)²`` (N·m at the
  motor pulley; k = ``tendon_stiffness``, N·m/rad²). The tendons apply
  ``τ_q = (R/4)(T_e − T_f)`` to the link and ``−T_f``, ``−T_e`` to the motors.
  At q = eq both stretches are ``cc·π/2 + s0``, so the link rests at eq, and
  while both tendons are taut the joint stiffness is
  ``K(cc) = (R²/4) · k · (cc·π/2 + s0)``: linear in the co-contraction, in
  series with the (stiffer) motor servos. The Filaflex tendon stiffness is not
  published: k is an option per joint.
* **The third motor** at each antagonistic joint is an encoder only; its
  friction is the link joint's viscous damping ``encoder_damping``.
* **Direct joints** (upper-arm roll, forearm roll): one AX-12 class position
  servo each, acting on the link joint (no tendon).

Built in two steps around ``plant.Finalize()``: :func:`add_gummiarm_model`
(arm, motor rotors, base weld, servo mechanics) and :func:`wire_gummiarm`
(command, servos, tendons, ports); :func:`add_gummiarm` composes them.

Tendon forces reach the plant through its ``applied_generalized_force``
input, computed from the last plant state (explicit). Plant settings by
default: 2 ms, ``lagged``, output ports sampled (Drake's default). The
sawing tracking error, free and blocked, stays within 1 % of a 1 ms
reference at 2 ms, 1/240 s and 4 ms, also with the outputs not sampled, and
doubles when blocked at 1/120 s (``benchmarks/bench_gummiarm_time_step.py``);
but 1/240 s without sampling (0.38 × the CPU) moves the E7 short variant's
tracking error and adapted φ by 14 % (``benchmarks/compare_defaults.py``),
beyond the 5 % tolerance. 2 ms keeps the stiffest tendon mode (the hand
about the wrist, ω·h ≈ 0.45 at cc = 1) far from the explicit-coupling limit.
The ``applied_spatial_force`` input stays free for perturbations (e.g.
:class:`~morf_drake.robots.perturbations.BodyHold` on the ``forearm`` body to
block the arm).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import (
    Joint,
    ModelInstanceIndex,
    RevoluteJoint,
    RigidBody,
    SpatialInertia,
)
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort, System

from morf_drake.paths import models_dir
from morf_drake.robots.gummiarm_drive import (  # noqa: F401  (re-exported)
    ANTAGONISTIC_JOINTS,
    DEFAULT_SERVOS,
    DEFAULT_TENDON_STIFFNESS,
    DIRECT_JOINTS,
    GUMMIARM_JOINT_NAMES,
    AntagonistCommand,
    SupplyVoltage,
    TendonDrive,
    joint_stiffness,
    per_joint,
)
from morf_drake.robots.handles import (
    RobotHandles,
    add_base_body_state,
)
from morf_drake.robots.model_text import add_model_file
from morf_drake.robots.selectors import add_joint_selectors, add_selector, select_rows
from morf_drake.robots.servo import (
    ServoSpec,
    add_servos,
    configure_servo_joints,
)
from morf_drake.validation import (
    check_choice,
    check_nonnegative,
    check_positive,
    check_range,
)

#: The bodies of the arm's model instance with the default options, in plant order
#: (``gummiarm.sdf``; a test checks the plant).
GUMMIARM_BODY_NAMES: tuple[str, ...] = (
    "base",
    "shoulder_yaw_link",
    "shoulder_roll_link",
    "upper_arm",
    "upper_arm_roll_link",
    "forearm",
    "forearm_roll_link",
    "hand",
)


@dataclass
class GummiArmOptions:
    """Options of :func:`add_gummiarm`.

    Attributes:
        time_step: plant step (s), > 0.
        co_contraction: default cc in [0, 1] (one value, 5 values in
            :data:`ANTAGONISTIC_JOINTS` order, or a {joint: cc} map), used
            while the ``co_contraction`` input is unconnected.
        tendon_stiffness: k (N·m/rad², > 0) per antagonistic joint; a value, 5
            values or a map overriding :data:`DEFAULT_TENDON_STIFFNESS`.
        tendon_pretension: s0 (motor rad, ≥ 0), tendon pre-stretch at cc = 0.
        servo_range: R (rad, > 0) of the equilibrium mapping (joint rad →
            motor rad is R/4).
        encoder_damping: viscous friction of each antagonistic link joint
            (N·m·s/rad, ≥ 0), from the encoder motor.
        supply_voltage: nominal servo supply (V, > 0) while ``supply_voltage``
            is unconnected.
        base_height: height of the base above the world origin (m).
        servos: servo type per joint name (overrides :data:`DEFAULT_SERVOS`).
        contact_approximation: the plant's discrete contact approximation
            ("lagged", "similar" or "sap").
        use_sampled_output_ports: the plant's outputs sampled at each step
            (Drake's default) or computed from the state when read (False).
        model_name: name of the arm's model instance.
    """

    time_step: float = 2e-3
    co_contraction: float | Sequence[float] | Mapping[str, float] = 0.5
    tendon_stiffness: float | Sequence[float] | Mapping[str, float] = field(
        default_factory=lambda: dict(DEFAULT_TENDON_STIFFNESS)
    )
    tendon_pretension: float = 0.1
    servo_range: float = 2.0 * math.pi
    encoder_damping: float = 0.1
    supply_voltage: float = 12.0
    base_height: float = 0.4
    servos: Mapping[str, ServoSpec] = field(default_factory=dict)
    model_name: str = "gummiarm"
    contact_approximation: str = "lagged"
    use_sampled_output_ports: bool = True

    def validate(self) -> GummiArmOptions:
        check_positive("time_step", self.time_step)
        for c in self.co_contraction_vector():
            check_range("co_contraction", c, 0.0, 1.0)
        for k in self.tendon_stiffness_vector():
            check_positive("tendon_stiffness", k)
        check_nonnegative("tendon_pretension", self.tendon_pretension)
        check_positive("servo_range", self.servo_range)
        check_nonnegative("encoder_damping", self.encoder_damping)
        check_positive("supply_voltage", self.supply_voltage)
        check_choice(
            "contact_approximation", self.contact_approximation, ("lagged", "similar", "sap")
        )
        if not isinstance(self.use_sampled_output_ports, bool):
            raise ValueError("use_sampled_output_ports must be True or False")
        check_range("base_height", self.base_height)
        self.servo_specs()
        if not self.model_name:
            raise ValueError("model_name must be a non-empty string")
        return self

    def co_contraction_vector(self) -> np.ndarray:
        return per_joint("co_contraction", self.co_contraction, ANTAGONISTIC_JOINTS, None)

    def tendon_stiffness_vector(self) -> np.ndarray:
        return per_joint(
            "tendon_stiffness", self.tendon_stiffness, ANTAGONISTIC_JOINTS,
            DEFAULT_TENDON_STIFFNESS,
        )  # fmt: skip

    def servo_specs(self) -> dict[str, ServoSpec]:
        unknown = [k for k in self.servos if k not in GUMMIARM_JOINT_NAMES]
        if unknown:
            raise ValueError(
                f"servos: unknown joint name(s) {unknown}; allowed {list(GUMMIARM_JOINT_NAMES)}"
            )
        specs = {**DEFAULT_SERVOS, **dict(self.servos)}
        for k, s in specs.items():
            if not isinstance(s, ServoSpec):
                raise ValueError(f"servos[{k!r}] must be a ServoSpec, got {type(s).__name__}")
        return specs

    def plant_config(self) -> MultibodyPlantConfig:
        """The plant configuration the arm is tuned for (step, contact approximation, sampling)."""
        return MultibodyPlantConfig(
            time_step=self.time_step,
            discrete_contact_approximation=self.contact_approximation,
            use_sampled_output_ports=self.use_sampled_output_ports,
        )


def _add_motor(plant, instance, link_joint, side: str):
    rotor = plant.AddRigidBody(
        f"{link_joint.name()}_{side}_rotor",
        instance,
        SpatialInertia.SolidCylinderWithMass(1e-3, 0.01, 0.005, [0.0, 0.0, 1.0]),
    )
    joint = plant.AddJoint(
        RevoluteJoint(
            f"{link_joint.name()}_{side}",
            link_joint.frame_on_parent(),
            rotor.body_frame(),
            link_joint.revolute_axis(),
        )
    )
    return joint


@dataclass(kw_only=True)
class GummiArmModel:
    """What :func:`add_gummiarm_model` added to a plant (before Finalize).

    Attributes:
        instance: the arm's model instance; group_instances: {servo type
            name: motor model instance}; groups: {servo type name: its
            antagonistic joints}.
        links: {joint name: link joint}; motor_joints: {joint: (flexor, extensor)}.
        options: the validated options.
    """

    instance: ModelInstanceIndex
    group_instances: dict[str, ModelInstanceIndex]
    groups: dict[str, list[str]]
    links: dict[str, Joint]
    motor_joints: dict[str, tuple[Joint, Joint]]
    options: GummiArmOptions


@dataclass(kw_only=True)
class GummiArmHandles(RobotHandles):
    """:class:`~morf_drake.robots.handles.RobotHandles` of the GummiArm (no current limit).

    Attributes:
        co_contraction: input (5, [0, 1], :data:`ANTAGONISTIC_JOINTS` order);
            unconnected → ``options.co_contraction``.
        command: the :class:`AntagonistCommand`; tendons: the :class:`TendonDrive`.
        servos: {group: servo system}, one per servo type of the motor pairs
            (keyed by the spec name, e.g. ``"MX-106"``) plus ``"direct"``.
        motor_joints: {joint: (flexor joint, extensor joint)}.
        motor_positions: output (10) of the motor angles (motor rad).
        forearm_body, hand_body: bodies to block or load.
        options: the validated options.
    """

    co_contraction: InputPort
    command: System
    tendons: System
    servos: dict[str, System]
    motor_joints: dict[str, tuple[Joint, Joint]]
    motor_positions: OutputPort
    forearm_body: RigidBody
    hand_body: RigidBody
    options: GummiArmOptions


def add_gummiarm_model(
    plant: MultibodyPlant,
    scene_graph: SceneGraph | None = None,
    options: GummiArmOptions | None = None,
) -> GummiArmModel:
    """Add the GummiArm and its motor rotors to ``plant`` (not finalized).

    Parses ``gummiarm.sdf``, names the instance ``options.model_name``
    (``RenameModelInstance``), welds the base at ``base_height``, adds one
    model instance of motor rotors per servo type and prepares every servo
    joint (``configure_servo_joints``). ``scene_graph`` is not needed (kept
    for the same signature as the other robots).
    """
    options = replace(options) if options is not None else GummiArmOptions()
    options.validate()
    if plant.is_finalized():
        raise ValueError("add_gummiarm_model needs a plant that is not finalized yet")
    specs = options.servo_specs()
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    (arm,) = add_model_file(parser, models_dir() / "gummiarm" / "gummiarm.sdf")
    if plant.GetModelInstanceName(arm) != options.model_name:
        plant.RenameModelInstance(arm, options.model_name)
    plant.WeldFrames(
        plant.world_frame(),
        plant.GetFrameByName("base", arm),
        RigidTransform([0.0, 0.0, options.base_height]),
    )
    name = plant.GetModelInstanceName(arm)
    link = {j: plant.GetJointByName(j, arm) for j in GUMMIARM_JOINT_NAMES}
    for j in ANTAGONISTIC_JOINTS:
        link[j].set_default_damping(options.encoder_damping)

    # Motor rotors: one model instance per servo type (one servo system each).
    groups: dict[str, list[str]] = {}
    for j in ANTAGONISTIC_JOINTS:
        groups.setdefault(specs[j].name, []).append(j)
    motor_joints: dict[str, tuple] = {}
    group_instances = {}
    cc0 = options.co_contraction_vector()
    for spec_name, joints in groups.items():
        inst = plant.AddModelInstance(f"{name}_motors_{spec_name.lower().replace('-', '')}")
        group_instances[spec_name] = inst
        for j in joints:
            motor_joints[j] = (
                _add_motor(plant, inst, link[j], "flexor"),
                _add_motor(plant, inst, link[j], "extensor"),
            )
            # Start with the motors where the default command puts them (eq = 0).
            wind = cc0[ANTAGONISTIC_JOINTS.index(j)] * math.pi / 2.0
            for motor in motor_joints[j]:
                motor.set_default_angle(wind)
        motor_names = [m.name() for j in joints for m in motor_joints[j]]
        configure_servo_joints(plant, inst, motor_names, specs[joints[0]])
    direct_specs = {specs[j].name for j in DIRECT_JOINTS}
    if len(direct_specs) != 1:
        raise ValueError(
            f"servos: the direct joints must share one servo type, got {direct_specs}"
        )
    configure_servo_joints(plant, arm, list(DIRECT_JOINTS), specs[DIRECT_JOINTS[0]])
    return GummiArmModel(
        instance=arm,
        group_instances=group_instances,
        groups=groups,
        links=link,
        motor_joints=motor_joints,
        options=options,
    )


def wire_gummiarm(
    builder: DiagramBuilder, plant: MultibodyPlant, scene_graph: SceneGraph, model: GummiArmModel
) -> GummiArmHandles:
    """Add the GummiArm's command, servos, tendons and ports (``plant`` finalized).

    Returns :class:`GummiArmHandles` with ``joint_names`` =
    :data:`GUMMIARM_JOINT_NAMES`; ``joint_targets`` are the equilibrium
    positions of the antagonistic joints and the targets of the direct joints;
    ``joint_torques`` are the tendon torques (antagonistic) and the servo
    torques (direct) on the link joints; ``body_pose`` is the fixed base's.
    All servos share the one ``supply_voltage`` input.
    """
    if not plant.is_finalized():
        raise ValueError("wire_gummiarm needs a finalized plant (call add_gummiarm_model first)")
    options, arm, link = model.options, model.instance, model.links
    motor_joints, groups = model.motor_joints, model.groups
    specs = options.servo_specs()
    name = plant.GetModelInstanceName(arm)
    supply = builder.AddSystem(SupplyVoltage(options.supply_voltage))
    supply.set_name(f"{name}_supply")
    command = builder.AddSystem(
        AntagonistCommand(options.co_contraction_vector(), options.servo_range)
    )
    command.set_name(f"{name}_command")
    servos = {}
    # Rows of the command vector: (flexor, extensor) per antagonistic joint, then direct joints.
    row_of = {}
    for i, j in enumerate(ANTAGONISTIC_JOINTS):
        row_of[motor_joints[j][0].name()] = 2 * i
        row_of[motor_joints[j][1].name()] = 2 * i + 1
    for i, j in enumerate(DIRECT_JOINTS):
        row_of[j] = 2 * len(ANTAGONISTIC_JOINTS) + i
    servo_groups = [
        (spec_name, model.group_instances[spec_name],
         [m.name() for j in js for m in motor_joints[j]])
        for spec_name, js in groups.items()
    ] + [("direct", arm, list(DIRECT_JOINTS))]  # fmt: skip
    for label, inst, joint_names in servo_groups:
        spec = specs[DIRECT_JOINTS[0]] if label == "direct" else specs[groups[label][0]]
        servo = add_servos(
            builder,
            plant,
            inst,
            joint_names,
            spec,
            nominal_voltage=options.supply_voltage,
            name=f"{name}_servos_{label.lower().replace('-', '')}",
        )
        targets = select_rows(
            builder,
            command.motor_targets_output_port,
            [row_of[jn] for jn in joint_names],
            f"{servo.get_name()}_targets",
        )
        builder.Connect(targets, servo.joint_targets_input_port)
        builder.Connect(supply.supply_output_port, servo.supply_voltage_input_port)
        servos[label] = servo

    # Tendons.
    tendons = builder.AddSystem(
        TendonDrive(
            plant,
            [link[j] for j in ANTAGONISTIC_JOINTS],
            [motor_joints[j][0] for j in ANTAGONISTIC_JOINTS],
            [motor_joints[j][1] for j in ANTAGONISTIC_JOINTS],
            options.tendon_stiffness_vector(),
            options.tendon_pretension,
            options.servo_range,
        )
    )
    tendons.set_name(f"{name}_tendons")
    builder.Connect(plant.get_state_output_port(), tendons.state_input_port)
    builder.Connect(
        tendons.generalized_force_output_port, plant.get_applied_generalized_force_input_port()
    )

    # Outputs.
    q_out, v_out = add_joint_selectors(
        builder, plant, [link[j] for j in GUMMIARM_JOINT_NAMES], name
    )
    motors = [m for j in ANTAGONISTIC_JOINTS for m in motor_joints[j]]
    motor_q, _ = add_joint_selectors(builder, plant, motors, f"{name}_motors")
    # Joint torques in GUMMIARM_JOINT_NAMES order: tendon torques (input 0) for
    # the antagonistic joints, the direct servos' torques (input 1) for the others.
    picks = [
        (0, ANTAGONISTIC_JOINTS.index(j))
        if j in ANTAGONISTIC_JOINTS
        else (1, DIRECT_JOINTS.index(j))
        for j in GUMMIARM_JOINT_NAMES
    ]
    torques = add_selector(
        builder,
        [tendons.joint_torques_output_port, servos["direct"].torque_output_port],
        picks,
        f"{name}_joint_torques",
    )
    base = add_base_body_state(builder, plant, plant.GetBodyByName("base", arm))
    instances = [arm, *model.group_instances.values()]
    mass_bodies = [plant.get_body(i) for inst in instances for i in plant.GetBodyIndices(inst)]
    total_mass = sum(b.default_mass() for b in mass_bodies)
    return GummiArmHandles(
        plant=plant,
        scene_graph=scene_graph,
        model_instance=arm,
        joint_names=list(GUMMIARM_JOINT_NAMES),
        joint_targets=command.joint_targets_input_port,
        supply_voltage=supply.supply_voltage_input_port,
        joint_positions=q_out,
        joint_velocities=v_out,
        joint_torques=torques.get_output_port(0),
        body_pose=base.body_pose_output_port,
        body_velocity=base.body_velocity_output_port,
        total_mass=float(total_mass),
        body=plant.GetBodyByName("base", arm),
        nominal_voltage=float(options.supply_voltage),
        mass_bodies=mass_bodies,
        co_contraction=command.co_contraction_input_port,
        command=command,
        tendons=tendons,
        servos=servos,
        motor_joints=motor_joints,
        motor_positions=motor_q,
        forearm_body=plant.GetBodyByName("forearm", arm),
        hand_body=plant.GetBodyByName("hand", arm),
        options=options,
    )


def add_gummiarm(
    builder: DiagramBuilder, options: GummiArmOptions | None = None
) -> GummiArmHandles:
    """Add a plant with the GummiArm, its motors, tendons and servos to ``builder``.

    The plant is configured by :meth:`GummiArmOptions.plant_config`; composed
    of :func:`add_gummiarm_model`, ``Finalize`` and :func:`wire_gummiarm`.
    """
    options = replace(options) if options is not None else GummiArmOptions()
    options.validate()
    plant, scene_graph = AddMultibodyPlant(options.plant_config(), builder)
    model = add_gummiarm_model(plant, scene_graph, options)
    plant.Finalize()
    return wire_gummiarm(builder, plant, scene_graph, model)


__all__ = [
    "GUMMIARM_BODY_NAMES",
    "ANTAGONISTIC_JOINTS",
    "DEFAULT_SERVOS",
    "DEFAULT_TENDON_STIFFNESS",
    "DIRECT_JOINTS",
    "GUMMIARM_JOINT_NAMES",
    "AntagonistCommand",
    "GummiArmHandles",
    "GummiArmModel",
    "GummiArmOptions",
    "SupplyVoltage",
    "TendonDrive",
    "add_gummiarm",
    "add_gummiarm_model",
    "joint_stiffness",
    "wire_gummiarm",
]
