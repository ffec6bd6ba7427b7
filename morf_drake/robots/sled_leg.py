"""Single-leg robots on low-friction sleds, light and heavy (mechanisms §3.2; Paper I, Figs. 8-9).

No public model of these robots exists; they are parameterised from the
numbers in the thesis and mechanisms §3.2:

=========  =========  =======  ==========  ==========================================
variant    body (kg)  leg (m)  BC range    coxa / femur / tibia / foot radius (m)
=========  =========  =======  ==========  ==========================================
light      1.00       0.25     0.45 rad    0.046 / 0.074 / 0.121 / 0.0097
heavy      2.50       0.33     0.50 rad    0.060 / 0.097 / 0.160 / 0.013
=========  =========  =======  ==========  ==========================================

Model (``urdf/sled_leg/sled_leg_<variant>.sdf``), choices where the papers are
silent:

* **Sled.** The body rides on a translation-only carriage: prismatic joints
  ``sled_x``, ``sled_y``, ``sled_z`` and no rotational freedom, i.e. a sled
  kept upright by guide rails (roll, pitch and yaw removed by the joints). It
  rests on four sphere skids (radius 0.012 m) whose friction against the floor
  is ``sled_friction`` (default 0.08, in the paper's "low friction" range
  0.05-0.1). The leg can lift the body off the skids (``sled_z`` is free).
* **Leg.** Mounted on the body's left side (+y), perpendicular to it, MORF's
  axes (mechanisms §3.1): BC about +z, CF about +x, FT about −x. At zero angles the
  coxa and femur point straight out (+y) and the tibia straight down; the
  foot sphere then just touches the floor while the skids do. Positive BC
  swings the foot backwards (−x), so BC rising during stance pushes the body
  forwards (+x); positive CF lifts the foot; positive FT folds the tibia under
  the body. Link masses: coxa and tibia each carry an MX-106 (0.153 kg) plus
  structure; the femur is a light bracket; the BC servo is part of the body.
* **BC range of motion** is read as peak-to-peak: a CPG pattern should keep
  the BC amplitude at most ``bc_range / 2`` (0.225 rad light, 0.25 rad heavy);
  the hard joint limits (±0.8 rad) are wider and not meant to be reached.
* **Actuators.** Three Dynamixel MX-106 (:data:`morf_drake.robots.servo.MX_106`)
  through :func:`morf_drake.robots.servo.add_servos`: voltage-dependent
  torque-speed envelope, back-EMF as joint damping, reflected rotor inertia as
  armature, optional current limit.
* **Paper I's power drop** ("motor current lowered by 1.5 A", all joints on one
  supply) is reproduced by feeding the ``current_limit`` input of the handles
  with :func:`reduced_current_limit` (stall current at the supply minus
  1.5 A); the servo's firmware default (6.88 A) is above the stall current, so
  lowering *that* by 1.5 A would change nothing.
* **Friction.** Drake combines the coefficients of two touching geometries as
  ``2 μ1 μ2 / (μ1 + μ2)``. ``sled_friction`` is the *effective* skid-floor
  coefficient (the skid's own coefficient is solved for the floor's);
  ``foot_friction`` is the foot's own coefficient (MORF's 7 in the reference
  scene; against the floor's 1.0 this gives 1.75).
* **On a stand** (``on_stand=True``): the sled joints are removed
  (``RemoveJoint``) and the body is welded to the world ``stand_clearance``
  above the floor so that the leg swings freely, like MORF on a stand for the
  frequency-response experiment (mechanisms §4, E2).
* **Mass, friction, name** through the plant API, not the model text: the
  skid and foot materials by SceneGraph ``AssignRole(..., kReplace)``, the
  instance name by ``RenameModelInstance``, ``body_mass`` as a Context
  parameter (``RigidBody.SetMass``) written by
  :meth:`SledLegHandles.set_initial_state` (a Context from
  ``CreateDefaultContext()`` holds the file's body mass).

Plant settings by default: 4 ms, ``lagged``, output ports sampled at
every step (Drake's default), chosen by measurement
(``benchmarks/bench_sled_leg_time_step.py``): walking speed and BC tracking
error stay within 5 % of a 1 ms reference (≈ 2 % and 3.5 % measured), the
frequency-response knee within 0.02 in φ, at about a quarter of the cost;
1/240 s (ticks on plant steps) raises the light leg's BC error by 6 %,
``sap`` moves the heavy leg's knee by 0.056, and with the output ports not
sampled the bundled ``sled_light_dil`` run walks 8.7 % less far in 20 s
(``benchmarks/compare_defaults.py``), beyond the 5 % tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import Joint, ModelInstanceIndex, RigidBody
from pydrake.systems.framework import DiagramBuilder, System

from morf_drake.paths import models_dir
from morf_drake.robots.handles import (  # noqa: F401  (BaseBodyState re-exported)
    BaseBodyState,
    RobotHandles,
    add_base_body_state,
)
from morf_drake.robots.model_text import add_model_file
from morf_drake.robots.selectors import add_joint_selectors
from morf_drake.robots.servo import MX_106, ServoSpec, add_servos, configure_servo_joints
from morf_drake.robots.terrain import ContactMaterial, add_flat_ground, assign_contact_material
from morf_drake.validation import check_choice, check_nonnegative, check_positive, check_range

SLED_LEG_JOINT_NAMES: tuple[str, ...] = ("BC", "CF", "FT")
SLED_JOINT_NAMES: tuple[str, ...] = ("sled_x", "sled_y", "sled_z")
#: The bodies of a sled leg's model instance, in plant order (both variants; a test
#: checks the plant).
SLED_LEG_BODY_NAMES: tuple[str, ...] = (
    "carriage_x",
    "carriage_y",
    "body",
    "coxa",
    "femur",
    "tibia",
)
#: Paper I's power drop: motor current lowered by this much (A), mechanisms §3.2.
PAPER1_CURRENT_DROP = 1.5


@dataclass(frozen=True)
class SledLegVariant:
    """Geometry and mass of one sled-leg robot (mechanisms §3.2)."""

    name: str
    model_file: str
    body_mass: float
    leg_length: float
    bc_range: float
    coxa: float
    femur: float
    tibia: float
    foot_radius: float

    @property
    def bc_amplitude(self) -> float:
        """Largest BC amplitude a pattern should command: half the range (rad)."""
        return 0.5 * self.bc_range


SLED_LEG_VARIANTS: dict[str, SledLegVariant] = {
    "light": SledLegVariant("light", "sled_leg_light.sdf", 1.00, 0.25, 0.45, 0.046, 0.074, 0.121,
                            0.0097),
    "heavy": SledLegVariant("heavy", "sled_leg_heavy.sdf", 2.50, 0.33, 0.50, 0.060, 0.097, 0.160,
                            0.013),
}  # fmt: skip


@dataclass
class SledLegOptions:
    """Options of :func:`add_sled_leg`.

    Attributes:
        variant: ``"light"`` or ``"heavy"``.
        time_step: plant step (s), > 0.
        body_mass: body mass (kg, > 0); ``None`` → the variant's (1.00 / 2.50 kg).
        sled_friction: effective skid-floor Coulomb coefficient, in (0, 2·ground_friction).
        foot_friction: the foot's own Coulomb coefficient (> 0).
        ground_friction: the floor's own Coulomb coefficient (> 0).
        supply_voltage: nominal servo supply (V, > 0), used while the
            ``supply_voltage`` input is unconnected.
        on_stand: weld the body in the air (legs swing freely).
        stand_clearance: height of the foot above the floor on the stand (m, ≥ 0).
        servo: the servo type (default MX-106).
        add_ground: :func:`add_sled_leg` registers the floor (set False if the
            caller adds terrain).
        contact_approximation: the plant's discrete contact approximation
            ("lagged", "similar" or "sap").
        use_sampled_output_ports: the plant's outputs sampled at each step
            (Drake's default) or computed from the state when read (False).
        model_name: name of the model instance.
    """

    variant: str = "light"
    time_step: float = 4e-3
    body_mass: float | None = None
    sled_friction: float = 0.08
    foot_friction: float = 7.0
    ground_friction: float = 1.0
    supply_voltage: float = 12.0
    on_stand: bool = False
    contact_approximation: str = "lagged"
    use_sampled_output_ports: bool = True
    stand_clearance: float = 0.05
    servo: ServoSpec = field(default=MX_106)
    add_ground: bool = True
    model_name: str = ""

    def validate(self) -> SledLegOptions:
        """Check every field; raise ``ValueError`` naming the bad one."""
        check_choice("variant", self.variant, list(SLED_LEG_VARIANTS))
        check_positive("time_step", self.time_step)
        if self.body_mass is not None:
            check_positive("body_mass", self.body_mass)
        check_positive("ground_friction", self.ground_friction)
        check_range(
            "sled_friction", self.sled_friction, 0.0, 2.0 * self.ground_friction,
            low_open=True, high_open=True,
        )  # fmt: skip
        check_positive("foot_friction", self.foot_friction)
        check_positive("supply_voltage", self.supply_voltage)
        check_choice(
            "contact_approximation", self.contact_approximation, ("lagged", "similar", "sap")
        )
        if not isinstance(self.use_sampled_output_ports, bool):
            raise ValueError("use_sampled_output_ports must be True or False")
        check_nonnegative("stand_clearance", self.stand_clearance)
        if not isinstance(self.servo, ServoSpec):
            raise ValueError(f"servo must be a ServoSpec, got {type(self.servo).__name__}")
        return self

    @property
    def spec(self) -> SledLegVariant:
        return SLED_LEG_VARIANTS[self.variant]

    def plant_config(self) -> MultibodyPlantConfig:
        """The plant configuration the sled legs are tuned for (step, approximation, sampling)."""
        return MultibodyPlantConfig(
            time_step=self.time_step,
            discrete_contact_approximation=self.contact_approximation,
            use_sampled_output_ports=self.use_sampled_output_ports,
        )

    def ground_material(self) -> ContactMaterial:
        """The floor: the options' μ, the plant's default point stiffness and dissipation."""
        return ContactMaterial(friction=self.ground_friction, stiffness=None, dissipation=None)


def reduced_current_limit(
    voltage: float, drop: float = PAPER1_CURRENT_DROP, spec: ServoSpec = MX_106
) -> float:
    """Current limit (A) of Paper I's power drop: stall current at ``voltage`` minus ``drop``.

    The stall current is ``τ_stall(V) / k_t``; at 12 V on the MX-106 that is
    3.84 A, so the drop leaves 2.34 A, i.e. a torque bound of 5.1 N·m instead
    of 8.4 N·m.
    """
    check_positive("voltage", voltage)
    check_nonnegative("drop", drop)
    return max(0.0, spec.stall_current(voltage) - drop)


# --------------------------------------------------------------------------- model


def _combined_partner(mu_effective: float, mu_other: float) -> float:
    """μ such that Drake's 2μμ'/(μ+μ') equals ``mu_effective`` against ``mu_other``."""
    return mu_effective * mu_other / (2.0 * mu_other - mu_effective)


def sled_leg_model_file(variant: str) -> str:
    """Path of the variant's SDF file."""
    check_choice("variant", variant, list(SLED_LEG_VARIANTS))
    return str(models_dir() / "sled_leg" / SLED_LEG_VARIANTS[variant].model_file)


@dataclass(kw_only=True)
class SledLegModel:
    """What :func:`add_sled_leg_model` added to a plant (before Finalize).

    Attributes:
        instance: the robot's model instance; body, foot_body: base and tibia.
        sled_joints: the three prismatic sled joints (empty on the stand).
        body_mass: the body mass the options ask for (kg).
        options: the validated options.
    """

    instance: ModelInstanceIndex
    body: RigidBody
    foot_body: RigidBody
    sled_joints: list[Joint]
    body_mass: float
    options: SledLegOptions


@dataclass(kw_only=True)
class SledLegHandles(RobotHandles):
    """:class:`~morf_drake.robots.handles.RobotHandles` of a sled leg (``current_limit`` set).

    Attributes:
        servo: the servo system of BC, CF, FT.
        variant: the :class:`SledLegVariant`; bc_amplitude: its ``bc_range / 2`` (rad).
        foot_body: the tibia (foot) body.
        sled_joints: the three prismatic sled joints (empty on the stand).
        body_mass: body mass of the options (kg), written by :meth:`set_initial_state`.
        options: the validated options.
    """

    servo: System
    variant: SledLegVariant
    bc_amplitude: float
    foot_body: RigidBody
    sled_joints: list[Joint]
    body_mass: float
    options: SledLegOptions

    def set_initial_state(self, root_context) -> None:
        """The options' body mass (a Context parameter); the state is the plant's default."""
        set_sled_leg_body_mass(self, root_context, self.body_mass)

    def block_target(self, name: str) -> tuple[RigidBody, np.ndarray, bool]:
        """``foot`` (the tibia), ``body`` or a link name."""
        if name == "foot":
            return self.foot_body, np.zeros(3), False
        return super().block_target(name)


def add_sled_leg_model(
    plant: MultibodyPlant, scene_graph: SceneGraph, options: SledLegOptions | None = None
) -> SledLegModel:
    """Add a sled-leg robot to ``plant`` (not finalized) and return its :class:`SledLegModel`.

    Parses the variant's SDF, names the instance ``options.model_name`` (if
    given), sets the skid and foot friction, removes the sled joints and
    welds the body on the stand, and prepares BC, CF, FT for the servos.
    Adds no floor (see :func:`add_sled_leg` or :func:`add_ground`).
    """
    options = replace(options) if options is not None else SledLegOptions()
    options.validate()
    if plant.is_finalized():
        raise ValueError("add_sled_leg_model needs a plant that is not finalized yet")
    var = options.spec
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    (instance,) = add_model_file(parser, sled_leg_model_file(options.variant))
    if options.model_name and plant.GetModelInstanceName(instance) != options.model_name:
        plant.RenameModelInstance(instance, options.model_name)
    body = plant.GetBodyByName("body", instance)
    tibia = plant.GetBodyByName("tibia", instance)
    skid = ContactMaterial(
        friction=_combined_partner(options.sled_friction, options.ground_friction),
        stiffness=None,
        dissipation=None,
    )
    foot = ContactMaterial(friction=options.foot_friction, stiffness=None, dissipation=None)
    for link, material in ((body, skid), (tibia, foot)):
        for gid in plant.GetCollisionGeometriesForBody(link):
            assign_contact_material(plant, scene_graph, gid, material)
    sled_joints = [plant.GetJointByName(n, instance) for n in SLED_JOINT_NAMES]
    if options.on_stand:
        X_WB = sled_joints[-1].frame_on_parent().GetFixedPoseInBodyFrame()
        for joint in sled_joints:
            plant.RemoveJoint(joint)
        for name in ("carriage_x", "carriage_y"):
            plant.WeldFrames(
                plant.world_frame(), plant.GetFrameByName(name, instance), RigidTransform()
            )
        X_stand = RigidTransform(
            X_WB.rotation(), X_WB.translation() + [0, 0, options.stand_clearance]
        )
        plant.WeldFrames(plant.world_frame(), body.body_frame(), X_stand)
        sled_joints = []
    configure_servo_joints(plant, instance, SLED_LEG_JOINT_NAMES, options.servo)
    body_mass = var.body_mass if options.body_mass is None else float(options.body_mass)
    return SledLegModel(
        instance=instance,
        body=body,
        foot_body=tibia,
        sled_joints=sled_joints,
        body_mass=body_mass,
        options=options,
    )


def set_sled_leg_body_mass(handles: SledLegHandles, root_context, body_mass: float) -> None:
    """Set the body's mass (kg, > 0; inertia scaled with it) in a Diagram Context."""
    check_positive("body_mass", body_mass)
    ctx = handles.plant.GetMyMutableContextFromRoot(root_context)
    handles.body.SetMass(ctx, float(body_mass))


def add_ground(plant, friction: float) -> None:
    """The floor z = 0 (:func:`~morf_drake.robots.terrain.add_flat_ground`) with the given
    Coulomb coefficient and the plant's default point stiffness and dissipation."""
    add_flat_ground(plant, ContactMaterial(friction=friction, stiffness=None, dissipation=None))


def wire_sled_leg(
    builder: DiagramBuilder, plant: MultibodyPlant, scene_graph: SceneGraph, model: SledLegModel
) -> SledLegHandles:
    """Add the sled leg's MX-106 servos and sensor ports (``plant`` finalized).

    Returns :class:`SledLegHandles` with ``joint_names = ("BC", "CF", "FT")``;
    the body pose output is the body's (not the carriage's).
    """
    if not plant.is_finalized():
        raise ValueError("wire_sled_leg needs a finalized plant (call add_sled_leg_model first)")
    options, instance, body = model.options, model.instance, model.body
    var = options.spec
    name = plant.GetModelInstanceName(instance)
    servo = add_servos(
        builder,
        plant,
        instance,
        SLED_LEG_JOINT_NAMES,
        options.servo,
        nominal_voltage=options.supply_voltage,
        name=f"{name}_servos",
    )
    joints = [plant.GetJointByName(n, instance) for n in SLED_LEG_JOINT_NAMES]
    q_out, v_out = add_joint_selectors(builder, plant, joints, "sled_leg")
    base = add_base_body_state(builder, plant, body)
    mass_bodies = [
        plant.get_body(i)
        for i in plant.GetBodyIndices(instance)
        if plant.get_body(i).name() not in ("carriage_x", "carriage_y")
    ]
    total_mass = model.body_mass + sum(
        b.default_mass() for b in mass_bodies if b.index() != body.index()
    )
    return SledLegHandles(
        plant=plant,
        scene_graph=scene_graph,
        model_instance=instance,
        joint_names=list(SLED_LEG_JOINT_NAMES),
        joint_targets=servo.joint_targets_input_port,
        supply_voltage=servo.supply_voltage_input_port,
        joint_positions=q_out,
        joint_velocities=v_out,
        joint_torques=servo.torque_output_port,
        body_pose=base.body_pose_output_port,
        body_velocity=base.body_velocity_output_port,
        total_mass=float(total_mass),
        body=body,
        nominal_voltage=float(options.supply_voltage),
        servo_spec=options.servo,
        current_limit=servo.current_limit_input_port,
        mass_bodies=mass_bodies,
        servo=servo,
        variant=var,
        bc_amplitude=var.bc_amplitude,
        foot_body=model.foot_body,
        sled_joints=model.sled_joints,
        body_mass=model.body_mass,
        options=options,
    )


def add_sled_leg(builder: DiagramBuilder, options: SledLegOptions | None = None) -> SledLegHandles:
    """Add a plant with a sled-leg robot, its floor and MX-106 servos to ``builder``.

    The plant is configured by :meth:`SledLegOptions.plant_config`; composed
    of :func:`add_sled_leg_model`, the floor (``options.add_ground``),
    ``Finalize`` and :func:`wire_sled_leg`. With a non-default ``body_mass``,
    call :meth:`SledLegHandles.set_initial_state` on the Diagram's Context.
    """
    options = replace(options) if options is not None else SledLegOptions()
    options.validate()
    plant, scene_graph = AddMultibodyPlant(options.plant_config(), builder)
    model = add_sled_leg_model(plant, scene_graph, options)
    if options.add_ground:
        add_flat_ground(plant, options.ground_material())
    plant.Finalize()
    return wire_sled_leg(builder, plant, scene_graph, model)


__all__ = [
    "SLED_LEG_BODY_NAMES",
    "PAPER1_CURRENT_DROP",
    "SLED_JOINT_NAMES",
    "SLED_LEG_JOINT_NAMES",
    "SLED_LEG_VARIANTS",
    "BaseBodyState",
    "SledLegHandles",
    "SledLegModel",
    "SledLegOptions",
    "SledLegVariant",
    "add_base_body_state",
    "add_ground",
    "add_joint_selectors",
    "add_sled_leg",
    "add_sled_leg_model",
    "reduced_current_limit",
    "set_sled_leg_body_mass",
    "sled_leg_model_file",
    "wire_sled_leg",
]
