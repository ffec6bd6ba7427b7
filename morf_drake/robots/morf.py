"""MORF hexapod plant builder (SPEC 3.1; joint conventions SPEC 1, 2.7).

``add_morf(builder, MorfOptions(...))`` adds a discrete MultibodyPlant (SAP,
lagged contact approximation, point contact with sphere feet) with MORF, a
terrain, 18 XM430-W350 servo models (:mod:`morf_drake.robots.servo`) and the
sensor ports of :class:`~morf_drake.robots.handles.RobotHandles`.

Model: ``urdf/morf/morf.sdf`` (package ``morf_drake``), generated from the
decoded reference scene (link poses, masses, inertias, joint axes). Joint
names ``BC0, CF0, FT0, ..., FT5`` (``layout.MORF_JOINT_NAMES``), vectors
leg-major. Axes: BC +z on all legs (so a positive BC angle moves a left foot
backward and a right foot forward; the motor layer flips right-side BC
commands), CF +x left / −x right, FT opposite to CF. Limits from
``layout.morf_joint_limits()``. In the start posture (BC 0, CF 2.0595, FT 0)
the femur points up and the tibia down; the body origin stands ≈ 0.080 m
above the ground.

Mass: the reference scene's links total 3.26 kg. The legs (coxa, femur,
tibia with pipe and tip) keep their reference masses (1.456 kg together) and
the body (with the six BC servo housings) takes the rest of ``total_mass``,
its inertia scaled by the same factor, because the missing mass of the real
robot (battery, electronics) sits in the body. ``mass_distribution="uniform"``
instead scales every link's mass and inertia by total_mass / 3.26.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import Adder, ConstantVectorSource, MatrixGain

from morf_drake.layout import MORF_JOINT_NAMES, MORF_START_POSTURE, NUM_LEGS
from morf_drake.paths import models_dir
from morf_drake.robots.handles import RobotHandles, add_joint_selectors, add_state_selector
from morf_drake.robots.servo import XM430_W350, ServoSpec, add_servos, configure_servo_joints
from morf_drake.robots.terrain import TERRAINS, ContactMaterial, add_flat_ground
from morf_drake.validation import check_array, check_choice, check_nonnegative, check_positive

MORF_PACKAGE = "morf_drake"
MORF_SDF_URL = "package://morf_drake/morf/morf.sdf"
#: Radius of the foot spheres (m), SPEC 3.1: diameter 0.01874 m.
FOOT_RADIUS = 0.01874 / 2
#: Lifted posture of MORF-D's middle legs (BC, CF, FT): femur up, tibia folded
#: up so that the foot sits ≈ 0.05 m above the body origin's stance height.
MORF_D_LIFTED_POSTURE: tuple[float, float, float] = (0.0, 2.2, -1.9)
MORF_D_LEGS: tuple[int, ...] = (1, 4)
CONTACT_APPROXIMATIONS = ("lagged", "similar", "sap")
MASS_DISTRIBUTIONS = ("body", "uniform")

#: Default plant step (s): the largest step whose walking speed, BC tracking
#: error and CoT stay within 5 % of a 1 ms run (benchmarks/time_step.py,
#: table in docs/robots.md).
DEFAULT_TIME_STEP = 0.004


@dataclass
class MorfOptions:
    """Options of :func:`add_morf` (validated by :meth:`validate`).

    Attributes:
        time_step: plant step (s), > 0.
        total_mass: whole robot (kg), > 0 (4.2 kg, the physical robot).
        mass_distribution: "body" (body takes total − legs) or "uniform".
        foot_friction: μ of the sphere feet (reference scene: 7).
        ground_friction: μ of the ground and terrain (reference scene: 1).
        contact_stiffness: point-contact stiffness of feet and ground (N/m).
        contact_dissipation: Hunt–Crossley dissipation (s/m).
        contact_approximation: SAP approximation: "lagged" (default), "similar", "sap".
        on_stand: weld the body in the air at ``stand_height`` (legs free).
        stand_height: body origin height on the stand (m).
        morf_d: MORF-D, middle legs (1, 4) held in ``MORF_D_LIFTED_POSTURE``
            whatever their targets say.
        terrain: "flat" (ground plane z = 0) or "none"; add obstacles with
            ``pre_finalize`` and :mod:`morf_drake.robots.terrain`.
        initial_posture: (BC, CF, FT) for every leg, rad (SPEC 2.7 start posture).
        initial_joint_positions: optional 18 joint angles, overriding the posture.
        initial_xy_yaw: body x, y (m) and yaw (rad) at the start; the height is
            computed so the lowest foot touches z = 0 (on the stand: the
            stand's x, y and yaw at ``stand_height``).
        servo: the servo type (XM430-W350).
        nominal_voltage: supply when the voltage input is unconnected (V);
            14.8 V is the 4-cell LiPo's nominal voltage and gives the
            reference simulation's 4.8 N·m stall torque.
        name: model instance name.
        pre_finalize: optional callable(plant) run before Finalize (terrain, extra bodies).
    """

    time_step: float = DEFAULT_TIME_STEP
    total_mass: float = 4.2
    mass_distribution: str = "body"
    foot_friction: float = 7.0
    ground_friction: float = 1.0
    contact_stiffness: float = 2.0e4
    contact_dissipation: float = 10.0
    contact_approximation: str = "lagged"
    on_stand: bool = False
    stand_height: float = 0.3
    morf_d: bool = False
    terrain: str = "flat"
    initial_posture: tuple[float, float, float] = MORF_START_POSTURE
    initial_joint_positions: Any = None
    initial_xy_yaw: tuple[float, float, float] = (0.0, 0.0, 0.0)
    servo: ServoSpec = XM430_W350
    nominal_voltage: float = 14.8
    name: str = "morf"
    pre_finalize: Any = field(default=None, repr=False)

    def validate(self) -> MorfOptions:
        check_positive("time_step", self.time_step)
        check_positive("total_mass", self.total_mass)
        check_choice("mass_distribution", self.mass_distribution, MASS_DISTRIBUTIONS)
        check_nonnegative("foot_friction", self.foot_friction)
        check_nonnegative("ground_friction", self.ground_friction)
        check_positive("contact_stiffness", self.contact_stiffness)
        check_nonnegative("contact_dissipation", self.contact_dissipation)
        check_choice("contact_approximation", self.contact_approximation, CONTACT_APPROXIMATIONS)
        check_positive("stand_height", self.stand_height)
        check_choice("terrain", self.terrain, TERRAINS)
        check_array("initial_posture", self.initial_posture, (3,))
        if self.initial_joint_positions is not None:
            check_array("initial_joint_positions", self.initial_joint_positions, (18,))
        check_array("initial_xy_yaw", self.initial_xy_yaw, (3,))
        if not isinstance(self.servo, ServoSpec):
            raise ValueError(f"servo must be a ServoSpec, got {type(self.servo).__name__}")
        check_positive("nominal_voltage", self.nominal_voltage)
        if not self.name:
            raise ValueError("name must be a non-empty string")
        return self

    def joint_positions0(self) -> np.ndarray:
        """The 18 initial joint angles (leg-major), MORF-D's middle legs lifted."""
        if self.initial_joint_positions is not None:
            q = np.array(self.initial_joint_positions, float)
        else:
            q = np.tile(np.asarray(self.initial_posture, float), NUM_LEGS)
        if self.morf_d:
            for leg in MORF_D_LEGS:
                q[3 * leg : 3 * leg + 3] = MORF_D_LIFTED_POSTURE
        return q


def _leg_bodies() -> list[str]:
    return [f"{seg}_{i}" for i in range(NUM_LEGS) for seg in ("coxa", "femur", "tibia")]


def _morf_sdf_text(parser: Parser, options: MorfOptions) -> tuple[str, float]:
    """SDF text with masses rescaled and contact materials on the feet; returns (text, mass)."""
    path = parser.package_map().ResolveUrl(MORF_SDF_URL)
    tree = ET.parse(path)
    root = tree.getroot()
    links = {lk.get("name"): lk for lk in root.iter("link")}
    masses = {n: float(lk.find("inertial/mass").text) for n, lk in links.items()}
    total_ref = sum(masses.values())
    leg_mass = sum(masses[n] for n in _leg_bodies())
    if options.mass_distribution == "body":
        body_mass = options.total_mass - leg_mass
        if body_mass < 0.1:
            raise ValueError(
                f"total_mass must exceed the legs' {leg_mass:.3f} kg + 0.1 kg with "
                f"mass_distribution='body', got {options.total_mass!r}"
            )
        scale = {n: 1.0 for n in links}
        scale["body"] = body_mass / masses["body"]
    else:
        scale = {n: options.total_mass / total_ref for n in links}
    for n, lk in links.items():
        inertial = lk.find("inertial")
        inertial.find("mass").text = repr(masses[n] * scale[n])
        for el in inertial.find("inertia"):
            el.text = repr(float(el.text) * scale[n])
    ns = "drake"
    root.set("xmlns:drake", "http://drake.mit.edu")
    for lk in links.values():
        for col in lk.iter("collision"):
            foot = col.get("name") == "foot"
            mu = options.foot_friction if foot else options.ground_friction
            props = ET.SubElement(col, f"{ns}:proximity_properties")
            for tag, val in (
                ("mu_dynamic", mu),
                ("mu_static", mu),
                ("point_contact_stiffness", options.contact_stiffness),
                ("hunt_crossley_dissipation", options.contact_dissipation),
            ):
                ET.SubElement(props, f"{ns}:{tag}").text = repr(float(val))
    text = ET.tostring(root, encoding="unicode")
    return text, sum(masses[n] * scale[n] for n in links)


def morf_parser(plant) -> Parser:
    """A Parser whose PackageMap knows the ``morf_drake`` package (the installed ``urdf/``)."""
    parser = Parser(plant)
    if not parser.package_map().Contains(MORF_PACKAGE):
        parser.package_map().Add(MORF_PACKAGE, str(models_dir()))
    return parser


class FootPositions(LeafSystem):
    """World positions of the six foot-sphere centres (output ``foot_positions``, 18, m).

    Input ``state``: the plant state. Leg-major (x0, y0, z0, x1, ...).
    """

    def __init__(self, plant, tibias, foot_offsets):
        super().__init__()
        self._plant = plant
        self._context = plant.CreateDefaultContext()
        self._frames = [t.body_frame() for t in tibias]
        self._offsets = [np.asarray(p, float).reshape(3, 1) for p in foot_offsets]
        nx = plant.num_multibody_states()
        self.state_input_port = self.DeclareVectorInputPort("state", nx)
        self.foot_positions_output_port = self.DeclareVectorOutputPort(
            "foot_positions",
            3 * len(tibias),
            self.CalcFootPositions,
            prerequisites_of_calc={self.state_input_port.ticket()},
        )

    def CalcFootPositions(self, context, output):
        self._plant.SetPositionsAndVelocities(self._context, self.state_input_port.Eval(context))
        world = self._plant.world_frame()
        out = [
            self._plant.CalcPointsPositions(self._context, f, p, world).ravel()
            for f, p in zip(self._frames, self._offsets, strict=True)
        ]
        output.SetFromVector(np.concatenate(out))


def add_morf(builder, options: MorfOptions | None = None) -> RobotHandles:
    """Add MORF (plant, scene graph, terrain, servos, sensor ports) to ``builder``.

    Returns :class:`RobotHandles`; ``extras`` holds:

    * ``servo``: the :class:`~morf_drake.robots.servo.DynamixelServo`;
    * ``current_limit``: its current-limit input (A, unconnected → firmware default);
    * ``foot_positions``: output (18), world foot-sphere centres (m);
    * ``foot_bodies``: the six tibia bodies, ``foot_offsets``: foot centres in
      their frames; ``body``: the base body; ``options``: the options used;
    * ``contact_results``: the plant's contact-results output.
    """
    options = (options or MorfOptions()).validate()
    config = MultibodyPlantConfig(
        time_step=options.time_step,
        contact_model="point",
        discrete_contact_approximation=options.contact_approximation,
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    parser = morf_parser(plant)
    parser.SetAutoRenaming(True)
    text, total_mass = _morf_sdf_text(parser, options)
    (instance,) = parser.AddModelsFromString(text, "sdf")
    if plant.GetModelInstanceName(instance) != options.name:
        plant.RenameModelInstance(instance, options.name)
    body = plant.GetBodyByName("body", instance)
    ground = ContactMaterial(
        friction=options.ground_friction,
        stiffness=options.contact_stiffness,
        dissipation=options.contact_dissipation,
    )
    if options.terrain == "flat":
        add_flat_ground(plant, ground)
    x0, y0, yaw0 = (float(v) for v in options.initial_xy_yaw)
    if options.on_stand:
        X_WB_stand = RigidTransform(RollPitchYaw(0.0, 0.0, yaw0), [x0, y0, options.stand_height])
        plant.WeldFrames(plant.world_frame(), body.body_frame(), X_WB_stand)
    if options.pre_finalize is not None:
        options.pre_finalize(plant)
    configure_servo_joints(plant, instance, MORF_JOINT_NAMES, options.servo)
    plant.Finalize()

    joints = [plant.GetJointByName(n, instance) for n in MORF_JOINT_NAMES]
    q0 = options.joint_positions0()
    for joint, q in zip(joints, q0, strict=True):
        joint.set_default_angle(float(q))
    tibias = [plant.GetBodyByName(f"tibia_{i}", instance) for i in range(NUM_LEGS)]
    foot_offsets = [_foot_offset(plant, scene_graph, instance, i) for i in range(NUM_LEGS)]
    if not options.on_stand:
        height = standing_height(plant, instance, q0, foot_offsets)
        X_WB0 = RigidTransform(RollPitchYaw(0.0, 0.0, yaw0), [x0, y0, height])
        plant.SetDefaultFloatingBaseBodyPose(body, X_WB0)

    servo = add_servos(
        builder,
        plant,
        instance,
        MORF_JOINT_NAMES,
        options.servo,
        nominal_voltage=options.nominal_voltage,
        name=f"{options.name}_servos",
    )
    targets_port = servo.joint_targets_input_port
    if options.morf_d:
        keep = np.eye(18)
        lifted = np.zeros(18)
        for leg in MORF_D_LEGS:
            for k in range(3):
                keep[3 * leg + k, 3 * leg + k] = 0.0
                lifted[3 * leg + k] = MORF_D_LIFTED_POSTURE[k]
        mask = builder.AddSystem(MatrixGain(keep))
        mask.set_name(f"{options.name}_morf_d_mask")
        const = builder.AddSystem(ConstantVectorSource(lifted))
        add = builder.AddSystem(Adder(2, 18))
        builder.Connect(mask.get_output_port(), add.get_input_port(0))
        builder.Connect(const.get_output_port(), add.get_input_port(1))
        builder.Connect(add.get_output_port(), targets_port)
        targets_port = mask.get_input_port()

    q_port, v_port = add_joint_selectors(builder, plant, joints, options.name)
    if options.on_stand:
        X = X_WB_stand
        pose = np.concatenate([X.rotation().ToQuaternion().wxyz(), X.translation()])
        pose_port = builder.AddSystem(ConstantVectorSource(pose)).get_output_port()
        vel_port = builder.AddSystem(ConstantVectorSource(np.zeros(6))).get_output_port()
    else:
        q_start = body.floating_positions_start()
        v_start = plant.num_positions() + body.floating_velocities_start_in_v()
        pose_port = add_state_selector(
            builder, plant, range(q_start, q_start + 7), f"{options.name}_body_pose"
        )
        vel_port = add_state_selector(
            builder, plant, range(v_start, v_start + 6), f"{options.name}_body_velocity"
        )

    feet = builder.AddSystem(FootPositions(plant, tibias, foot_offsets))
    feet.set_name(f"{options.name}_foot_positions")
    builder.Connect(plant.get_state_output_port(), feet.state_input_port)

    return RobotHandles(
        plant=plant,
        scene_graph=scene_graph,
        model_instance=instance,
        joint_names=list(MORF_JOINT_NAMES),
        joint_targets=targets_port,
        supply_voltage=servo.supply_voltage_input_port,
        joint_positions=q_port,
        joint_velocities=v_port,
        joint_torques=servo.torque_output_port,
        body_pose=pose_port,
        body_velocity=vel_port,
        total_mass=float(total_mass),
        extras={
            "servo": servo,
            "current_limit": servo.current_limit_input_port,
            "foot_positions": feet.foot_positions_output_port,
            "foot_bodies": tibias,
            "foot_offsets": foot_offsets,
            "body": body,
            "options": options,
            "contact_results": plant.get_contact_results_output_port(),
        },
    )


def _foot_offset(plant, scene_graph, instance, leg: int) -> np.ndarray:
    """Centre of leg ``leg``'s foot sphere in its tibia frame (from the collision geometry)."""
    inspector = scene_graph.model_inspector()
    tibia = plant.GetBodyByName(f"tibia_{leg}", instance)
    for gid in plant.GetCollisionGeometriesForBody(tibia):
        if inspector.GetName(gid).endswith("foot"):
            return inspector.GetPoseInFrame(gid).translation().copy()
    raise RuntimeError(f"tibia_{leg} has no foot collision geometry")


def standing_height(plant, instance, joint_positions, foot_offsets) -> float:
    """Body-origin height at which the lowest foot sphere touches z = 0 (level body)."""
    ctx = plant.CreateDefaultContext()
    for name, q in zip(MORF_JOINT_NAMES, joint_positions, strict=True):
        plant.GetJointByName(name, instance).set_angle(ctx, float(q))
    body = plant.GetBodyByName("body", instance)
    zs = []
    for leg in range(NUM_LEGS):
        tibia = plant.GetBodyByName(f"tibia_{leg}", instance)
        p = plant.CalcPointsPositions(
            ctx, tibia.body_frame(), foot_offsets[leg].reshape(3, 1), body.body_frame()
        )
        zs.append(float(p[2, 0]))
    return -min(zs) + FOOT_RADIUS


def set_morf_state(
    handles: RobotHandles,
    root_context,
    joint_positions=None,
    body_xyz_yaw=None,
    joint_velocities=None,
) -> None:
    """Set MORF's joint angles (18, leg-major) and base pose in a Diagram context.

    ``joint_positions`` defaults to the options' initial posture; ``body_xyz_yaw``
    (x, y, z, yaw) defaults to the options' x, y, yaw and the standing height
    for those joint angles. Base velocity and joint velocities are zeroed
    unless ``joint_velocities`` is given.
    """
    plant, instance = handles.plant, handles.model_instance
    options: MorfOptions = handles.extras["options"]
    ctx = plant.GetMyMutableContextFromRoot(root_context)
    q = options.joint_positions0() if joint_positions is None else joint_positions
    q = check_array("joint_positions", q, (18,))
    v = np.zeros(18) if joint_velocities is None else joint_velocities
    v = check_array("joint_velocities", v, (18,))
    for name, qi, vi in zip(MORF_JOINT_NAMES, q, v, strict=True):
        joint = plant.GetJointByName(name, instance)
        joint.set_angle(ctx, float(qi))
        joint.set_angular_rate(ctx, float(vi))
    if options.on_stand:
        return
    if body_xyz_yaw is None:
        x, y, yaw = options.initial_xy_yaw
        z = standing_height(plant, instance, q, handles.extras["foot_offsets"])
    else:
        x, y, z, yaw = check_array("body_xyz_yaw", body_xyz_yaw, (4,))
    body = handles.extras["body"]
    plant.SetFreeBodyPose(ctx, body, RigidTransform(RollPitchYaw(0, 0, yaw), [x, y, z]))
    plant.SetFreeBodySpatialVelocity(ctx, body, SpatialVelocity(np.zeros(3), np.zeros(3)))


def body_roll_pitch_yaw(pose7) -> np.ndarray:
    """(roll, pitch, yaw) of a body pose 7-vector (qw, qx, qy, qz, x, y, z)."""
    from morf_drake.rotations import roll_pitch_yaw

    return roll_pitch_yaw(np.asarray(pose7, float)[:4])


__all__ = [
    "DEFAULT_TIME_STEP",
    "MORF_D_LIFTED_POSTURE",
    "MorfOptions",
    "add_morf",
    "body_roll_pitch_yaw",
    "morf_parser",
    "set_morf_state",
    "standing_height",
]
