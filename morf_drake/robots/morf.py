"""MORF hexapod plant builder (mechanisms §3.1; joint conventions mechanisms §1, 2.7).

Two steps around ``plant.Finalize()``, so that MORF, terrain, obstacles and
anything else share one plant configured once:

* :func:`add_morf_model` ``(plant, scene_graph, options) -> MorfModel`` adds the
  model, its contact materials, the stand weld and the servo mechanics;
* :func:`wire_morf` ``(builder, plant, scene_graph, model) -> MorfHandles`` adds
  18 XM430-W350 servo models (:mod:`morf_drake.robots.servo`) and the sensor
  ports after Finalize.

:func:`add_morf` ``(builder, options)`` composes them with a plant configured by
:meth:`MorfOptions.plant_config` (SAP, lagged approximation, point contact) and
the options' terrain.

Model: ``urdf/morf/morf.sdf`` (package ``morf_drake``), the 4.2 kg robot as
:func:`add_morf` builds it by default (masses, inertias, contact materials),
generated with ``urdf/morf/make_sdf.py`` from the decoded reference scene
(``urdf/morf/morf_decoded_scene.sdf``, 3.26 kg: link poses, masses, inertias,
joint axes). Joint names ``BC0, CF0, FT0, ..., FT5``
(``layout.MORF_JOINT_NAMES``), vectors leg-major. Axes: BC +z on all legs (so
a positive BC angle moves a left foot backward and a right foot forward; the
motor layer flips right-side BC commands), CF +x left / −x right, FT opposite
to CF. Limits from ``layout.morf_joint_limits()``. In the start posture (BC 0,
CF 2.0595, FT 0) the femur points up and the tibia down; the body origin
stands ≈ 0.080 m above the ground.

Mass: the reference scene's links total 3.26 kg. The legs (coxa, femur,
tibia with pipe and tip) keep their reference masses (1.456 kg together) and
the body (with the six BC servo housings) takes the rest of ``total_mass``,
its inertia scaled by the same factor, because the missing mass of the real
robot (battery, electronics) sits in the body. ``mass_distribution="uniform"``
instead scales every link's mass and inertia by total_mass / 3.26. Masses are
Context parameters (``RigidBody.SetMass``; Drake's Python API has no setter of
a body's default mass): a Context made by ``CreateDefaultContext()`` holds the
file's 4.2 kg robot, and :func:`set_morf_state` / :meth:`MorfHandles.set_initial_state`
(which ``morf_drake.build`` calls) or :func:`set_morf_mass` write the
options' masses, so a sweep over mass needs no rebuild.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import ModelInstanceIndex, RigidBody
from pydrake.systems.framework import DiagramBuilder, LeafSystem, OutputPort, System
from pydrake.systems.primitives import ConstantVectorSource

from morf_drake.layout import MORF_JOINT_NAMES, MORF_START_POSTURE, NUM_LEGS
from morf_drake.paths import models_dir
from morf_drake.pyleaf import no_witness_lookup
from morf_drake.robots.handles import (
    RobotHandles,
)
from morf_drake.robots.model_text import add_model_file
from morf_drake.robots.selectors import add_joint_selectors, add_selector, add_state_selector
from morf_drake.robots.servo import (
    MORF_SERVO_SPEED_SCALE,
    XM430_W350,
    ServoSpec,
    add_servos,
    configure_servo_joints,
)
from morf_drake.robots.terrain import (
    TERRAINS,
    ContactMaterial,
    add_terrain,
    assign_contact_material,
)
from morf_drake.rotations import roll_pitch_yaw
from morf_drake.validation import check_array, check_choice, check_nonnegative, check_positive

MORF_PACKAGE = "morf_drake"
MORF_SDF_URL = "package://morf_drake/morf/morf.sdf"
#: The decoded reference scene (3.26 kg) that ``morf.sdf`` is generated from.
MORF_DECODED_SCENE_SDF_URL = "package://morf_drake/morf/morf_decoded_scene.sdf"
#: Mass of the body link (body shape and six BC servo housings) in the
#: decoded scene (kg); the legs' masses are the same in both files.
DECODED_BODY_MASS = 1.80667
#: The bodies of MORF's model instance, in plant order (``morf.sdf``; a test checks the plant).
MORF_BODY_NAMES: tuple[str, ...] = (
    "body",
    *(f"{part}_{leg}" for leg in range(NUM_LEGS) for part in ("coxa", "femur", "tibia")),
)
#: Radius of the foot spheres (m), mechanisms §3.1: diameter 0.01874 m.
FOOT_RADIUS = 0.01874 / 2
#: Lifted posture of MORF-D's middle legs (BC, CF, FT): femur up, tibia folded
#: up so that the foot sits ≈ 0.05 m above the body origin's stance height.
MORF_D_LIFTED_POSTURE: tuple[float, float, float] = (0.0, 2.2, -1.9)
MORF_D_LEGS: tuple[int, ...] = (1, 4)
CONTACT_APPROXIMATIONS = ("lagged", "similar", "sap")
MASS_DISTRIBUTIONS = ("body", "uniform")

#: Default plant settings: a step of 1/240 s, a quarter of the 60 Hz controller
#: period, SAP's ``lagged`` approximation and output ports computed when read.
#: The step must divide the controller period. With the former 4 ms (4.17
#: plant steps per tick) the ticks fell 0, 0.67, ..., 3.33 ms after the last
#: plant step in a pattern that repeats every 6 ticks (0.1 s): each tick read
#: a joint state 0-3.3 ms old and its target reached the plant 0.7-4 ms late,
#: by an amount that changed from tick to tick. The amplitude extractor reads
#: every extremum from three samples it takes to be 1/60 s apart, so that
#: jitter put a ripple of SD 0.9e-3 to 1.5e-3 rad into the per-cycle amplitude
#: error of MORF's BC joint on the stand at φ 0.25-0.29 (at most 1.4e-4 at
#: 1/240 s; ``python benchmarks/e3_plant_step_lock.py``); the DIL's gain (6
#: rad/step per rad) made it a φ ripple of ±0.009 rad/step. Where the CPG
#: period is a multiple of 6 ticks (24 ticks at φ = π/12 = 0.2618) the pattern
#: stood still against the gait, the error was read 1.3e-3 rad below its trend,
#: and the DIL could lock there: of E3's 16 φ0 two stayed at 0.2618 for the
#: whole run and one for part of it, the others settled near 0.277; the six φ0
#: finals spread 9.2 %; at 1/240 s they agree (E3's DIL_4ms_plant and DIL
#: rows, and its notes).
#: At 1/240 s a new target reaches the plant one step (4.17 ms) after its
#: tick, every tick alike. The two open-loop gaits stay within 5 % of a 1 ms
#: ``lagged`` run in distance, BC tracking error and CoT (benchmarks/time_step.py,
#: docs/performance.md); the CoT of the CPG gait walking under AFDC is not
#: converged at this step (that one-step delay; benchmarks/cot_plant_step.py).
#: ``sap`` ignores the Hunt–Crossley dissipation of morf.sdf and moves the
#: tripod's CoT by 6.6–6.9 %.
DEFAULT_TIME_STEP = 1.0 / 240.0
DEFAULT_CONTACT_APPROXIMATION = "lagged"
DEFAULT_USE_SAMPLED_OUTPUT_PORTS = False
#: The physical robot's mass (kg), that of ``morf.sdf``.
DEFAULT_TOTAL_MASS = 4.2
#: Contact materials of the reference scene (written into ``morf.sdf`` too):
#: foot μ 7, ground (and body) μ 1, point stiffness (N/m), dissipation (s/m).
DEFAULT_FOOT_FRICTION = 7.0
DEFAULT_GROUND_FRICTION = 1.0
DEFAULT_CONTACT_STIFFNESS = 2.0e4
DEFAULT_CONTACT_DISSIPATION = 10.0


@dataclass
class MorfOptions:
    """Options of :func:`add_morf` (validated by :meth:`validate`).

    Attributes:
        time_step: plant step (s), > 0.
        total_mass: whole robot (kg), > 0 (4.2 kg, the physical robot).
        mass_distribution: "body" (body takes total − legs) or "uniform".
        foot_friction: μ of the sphere feet (reference scene: 7).
        ground_friction: μ of the ground and terrain, and of the body's
            collision boxes (reference scene: 1).
        contact_stiffness: point-contact stiffness of feet and ground (N/m).
        contact_dissipation: Hunt–Crossley dissipation (s/m).
        contact_approximation: SAP approximation: "lagged" (default), "similar", "sap".
        use_sampled_output_ports: the plant's output ports report the values
            sampled at the last step (Drake's default, True) or are computed
            from the current state when read (False: no per-step sampling;
            contact results are then those of the current state).
        on_stand: weld the body in the air at ``stand_height`` (legs free).
        stand_height: body origin height on the stand (m).
        morf_d: MORF-D, middle legs (1, 4) held in ``MORF_D_LIFTED_POSTURE``
            whatever their targets say.
        terrain: "flat" (ground plane z = 0) or "none", added by
            :func:`add_morf`; add obstacles to the plant between
            :func:`add_morf_model` and ``Finalize`` with
            :mod:`morf_drake.robots.terrain`.
        initial_posture: (BC, CF, FT) for every leg, rad (mechanisms §2.7 start posture).
        initial_joint_positions: optional 18 joint angles, overriding the posture.
        initial_xy_yaw: body x, y (m) and yaw (rad) at the start; the height is
            computed so the lowest foot touches z = 0 (on the stand: the
            stand's x, y and yaw at ``stand_height``).
        servo: the servo type (XM430-W350).
        servo_speed_scale: factor in (0, 1] on the servo's datasheet no-load
            speeds (:meth:`ServoSpec.derated`); default the calibrated
            :data:`~morf_drake.robots.servo.MORF_SERVO_SPEED_SCALE`.
        nominal_voltage: supply when the voltage input is unconnected (V);
            14.8 V is the 4-cell LiPo's nominal voltage and gives the
            reference simulation's 4.8 N·m stall torque.
        name: model instance name.
        pre_finalize: deprecated; optional callable(plant) that :func:`add_morf`
            runs before Finalize (compose :func:`add_morf_model` and
            :func:`wire_morf` instead).
    """

    time_step: float = DEFAULT_TIME_STEP
    total_mass: float = DEFAULT_TOTAL_MASS
    mass_distribution: str = "body"
    foot_friction: float = DEFAULT_FOOT_FRICTION
    ground_friction: float = DEFAULT_GROUND_FRICTION
    contact_stiffness: float = DEFAULT_CONTACT_STIFFNESS
    contact_dissipation: float = DEFAULT_CONTACT_DISSIPATION
    contact_approximation: str = DEFAULT_CONTACT_APPROXIMATION
    use_sampled_output_ports: bool = DEFAULT_USE_SAMPLED_OUTPUT_PORTS
    on_stand: bool = False
    stand_height: float = 0.3
    morf_d: bool = False
    terrain: str = "flat"
    initial_posture: tuple[float, float, float] = MORF_START_POSTURE
    initial_joint_positions: Any = None
    initial_xy_yaw: tuple[float, float, float] = (0.0, 0.0, 0.0)
    servo: ServoSpec = XM430_W350
    servo_speed_scale: float = MORF_SERVO_SPEED_SCALE
    nominal_voltage: float = 14.8
    name: str = "morf"
    pre_finalize: Any = field(default=None, repr=False)

    def servo_spec(self) -> ServoSpec:
        """The servo model the joints get: ``servo`` with its top speed scaled by
        ``servo_speed_scale`` (:meth:`ServoSpec.derated`; default the calibrated
        :data:`~morf_drake.robots.servo.MORF_SERVO_SPEED_SCALE`, 1 the datasheet)."""
        return self.servo.derated(self.servo_speed_scale)

    def validate(self) -> MorfOptions:
        check_positive("time_step", self.time_step)
        check_positive("total_mass", self.total_mass)
        check_choice("mass_distribution", self.mass_distribution, MASS_DISTRIBUTIONS)
        check_nonnegative("foot_friction", self.foot_friction)
        check_nonnegative("ground_friction", self.ground_friction)
        check_positive("contact_stiffness", self.contact_stiffness)
        check_nonnegative("contact_dissipation", self.contact_dissipation)
        check_choice("contact_approximation", self.contact_approximation, CONTACT_APPROXIMATIONS)
        if not isinstance(self.use_sampled_output_ports, bool):
            raise ValueError("use_sampled_output_ports must be True or False")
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

    def plant_config(self) -> MultibodyPlantConfig:
        """The plant configuration MORF is tuned for (step, point contact, SAP approximation,
        output sampling); every other field is Drake's default."""
        return MultibodyPlantConfig(
            time_step=self.time_step,
            contact_model="point",
            discrete_contact_approximation=self.contact_approximation,
            use_sampled_output_ports=self.use_sampled_output_ports,
        )

    def ground_material(self) -> ContactMaterial:
        """Contact material of the ground, the terrain and the body's boxes."""
        return ContactMaterial(
            friction=self.ground_friction,
            stiffness=self.contact_stiffness,
            dissipation=self.contact_dissipation,
        )

    def foot_material(self) -> ContactMaterial:
        """Contact material of the six foot spheres."""
        return ContactMaterial(
            friction=self.foot_friction,
            stiffness=self.contact_stiffness,
            dissipation=self.contact_dissipation,
        )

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


@dataclass(kw_only=True)
class MorfModel:
    """What :func:`add_morf_model` added to a plant (before Finalize).

    Attributes:
        instance: MORF's model instance.
        body: the base body; ``tibias``: the six tibia (foot) bodies, leg order.
        foot_offsets: foot-sphere centres in their tibia frames (m).
        link_masses: {body name: mass (kg)} the options ask for (see
            :func:`morf_link_masses`).
        stand_pose: X_WB of the welded body on the stand, else None.
        options: the validated options.
    """

    instance: ModelInstanceIndex
    body: RigidBody
    tibias: list[RigidBody]
    foot_offsets: list[np.ndarray]
    link_masses: dict[str, float]
    stand_pose: RigidTransform | None
    options: MorfOptions


@dataclass(kw_only=True)
class MorfHandles(RobotHandles):
    """:class:`~morf_drake.robots.handles.RobotHandles` of MORF.

    Attributes (beyond the common ones; ``current_limit``, ``foot_positions``
    (18, leg-major world foot-sphere centres, m) and ``foot_radius`` are set):
        servo: the servo system of the 18 joints.
        foot_bodies: the six tibia bodies; foot_offsets: foot centres in their frames (m).
        contact_results: the plant's contact-results output.
        link_masses: {body name: kg} of the options (written by :meth:`set_initial_state`).
        options: the validated options.
    """

    servo: System
    foot_bodies: list[RigidBody]
    foot_offsets: list[np.ndarray]
    contact_results: OutputPort
    link_masses: dict[str, float]
    options: MorfOptions

    def set_initial_state(self, root_context) -> None:
        """The options' masses and start state (:func:`set_morf_state`)."""
        set_morf_state(self, root_context)

    @property
    def instance_state(self) -> OutputPort:
        """The plant's state output of MORF's model instance (q then v)."""
        return self.plant.get_state_output_port(self.model_instance)

    def foot_positions_from_states(self, states: np.ndarray) -> np.ndarray:
        """Foot-sphere centres (samples × 18, m) from logged :attr:`instance_state` rows.

        The values :attr:`foot_positions` gives for those states (computed after
        a run from its log, so that nothing evaluates the feet at the
        controller rate), all samples at once (:class:`FootKinematics`).
        ``states``: samples × the instance's state size (positions first).
        """
        kinematics = self.__dict__.get("_foot_kinematics")  # built once, not a field
        if kinematics is None:
            kinematics = FootKinematics(
                self.plant, self.model_instance, self.foot_bodies, self.foot_offsets
            )
            self._foot_kinematics = kinematics
        return kinematics.positions(states)

    def block_target(self, name: str) -> tuple[RigidBody, np.ndarray, bool]:
        """``foot0`` … ``foot5`` (the foot-sphere centre), ``body`` or a link name."""
        if name.startswith("foot") and not self.plant.HasBodyNamed(name, self.model_instance):
            try:
                leg = int(name[4:])
            except ValueError:
                leg = -1
            if not 0 <= leg < len(self.foot_bodies):
                raise ValueError(
                    f"perturbations.blocks body {name!r}: MORF feet are "
                    f"foot0..foot{len(self.foot_bodies) - 1}"
                )
            return self.foot_bodies[leg], np.asarray(self.foot_offsets[leg]), False
        return super().block_target(name)


def morf_parser(plant) -> Parser:
    """A Parser whose PackageMap knows the ``morf_drake`` package (the installed ``urdf/``)."""
    parser = Parser(plant)
    if not parser.package_map().Contains(MORF_PACKAGE):
        parser.package_map().Add(MORF_PACKAGE, str(models_dir()))
    return parser


def morf_link_masses(plant, instance, total_mass: float, mass_distribution: str) -> dict:
    """{link name: mass (kg)} of MORF for ``total_mass`` and ``mass_distribution``.

    From the model's default (file) masses: with ``"body"`` the legs keep
    theirs and the body takes the rest (at least 0.1 kg); with ``"uniform"``
    every link is the decoded scene's mass times total / 3.26 kg. Each
    body's inertia scales with its mass (``RigidBody.SetMass`` keeps the
    centre of mass and unit inertia).
    """
    check_positive("total_mass", total_mass)
    check_choice("mass_distribution", mass_distribution, MASS_DISTRIBUTIONS)
    links = {plant.get_body(i).name(): plant.get_body(i) for i in plant.GetBodyIndices(instance)}
    legs = sum(b.default_mass() for n, b in links.items() if n != "body")
    if mass_distribution == "body":
        body_mass = total_mass - legs
        if body_mass < 0.1:
            raise ValueError(
                f"total_mass must exceed the legs' {legs:.3f} kg + 0.1 kg with "
                f"mass_distribution='body', got {total_mass!r}"
            )
        return {n: (body_mass if n == "body" else b.default_mass()) for n, b in links.items()}
    scale = total_mass / (legs + DECODED_BODY_MASS)
    return {
        n: scale * (DECODED_BODY_MASS if n == "body" else b.default_mass())
        for n, b in links.items()
    }


def add_morf_model(
    plant: MultibodyPlant, scene_graph: SceneGraph, options: MorfOptions | None = None
) -> MorfModel:
    """Add MORF to ``plant`` (not yet finalized) and return its :class:`MorfModel`.

    Parses ``morf.sdf``, names the instance ``options.name``
    (``RenameModelInstance``), gives the feet and body boxes the options'
    contact materials (SceneGraph ``AssignRole(..., kReplace)``), welds the body
    on the stand if asked, sets the start posture as the joints' defaults and
    prepares the 18 joints for the servos (``configure_servo_joints``). Adds
    no terrain: see :func:`add_morf` or :mod:`morf_drake.robots.terrain`.
    """
    options = (options or MorfOptions()).validate()
    if plant.is_finalized():
        raise ValueError("add_morf_model needs a plant that is not finalized yet")
    parser = morf_parser(plant)
    parser.SetAutoRenaming(True)
    (instance,) = add_model_file(parser, models_dir() / "morf" / "morf.sdf")
    if plant.GetModelInstanceName(instance) != options.name:
        plant.RenameModelInstance(instance, options.name)
    link_masses = morf_link_masses(plant, instance, options.total_mass, options.mass_distribution)
    inspector = scene_graph.model_inspector()
    for i in plant.GetBodyIndices(instance):
        for gid in plant.GetCollisionGeometriesForBody(plant.get_body(i)):
            foot = inspector.GetName(gid).endswith("foot")
            material = options.foot_material() if foot else options.ground_material()
            assign_contact_material(plant, scene_graph, gid, material)
    body = plant.GetBodyByName("body", instance)
    x0, y0, yaw0 = (float(v) for v in options.initial_xy_yaw)
    stand_pose = None
    if options.on_stand:
        stand_pose = RigidTransform(RollPitchYaw(0.0, 0.0, yaw0), [x0, y0, options.stand_height])
        plant.WeldFrames(plant.world_frame(), body.body_frame(), stand_pose)
    for name, q in zip(MORF_JOINT_NAMES, options.joint_positions0(), strict=True):
        plant.GetJointByName(name, instance).set_default_angle(float(q))
    configure_servo_joints(plant, instance, MORF_JOINT_NAMES, options.servo_spec())
    tibias = [plant.GetBodyByName(f"tibia_{i}", instance) for i in range(NUM_LEGS)]
    foot_offsets = [_foot_offset(plant, scene_graph, tibia) for tibia in tibias]
    return MorfModel(
        instance=instance,
        body=body,
        tibias=tibias,
        foot_offsets=foot_offsets,
        link_masses=link_masses,
        stand_pose=stand_pose,
        options=options,
    )


@no_witness_lookup
class FootPositions(LeafSystem):
    """World positions of the six foot-sphere centres, from the plant's body poses.

    Ports:
        body_poses (input, abstract): the plant's ``body_poses`` output.
        foot_positions (output, 18): (x0, y0, z0, x1, ...) in world (m), leg-major.

    State: none. Parameters: none.
    """

    def __init__(self, tibias, foot_offsets):
        super().__init__()
        self._indices = [int(t.index()) for t in tibias]
        self._offsets = [np.asarray(p, float).reshape(3) for p in foot_offsets]
        self.body_poses_input_port = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()])
        )
        self.foot_positions_output_port = self.DeclareVectorOutputPort(
            "foot_positions",
            3 * len(tibias),
            self.CalcFootPositions,
            prerequisites_of_calc={self.body_poses_input_port.ticket()},
        )

    def CalcFootPositions(self, context, output):
        poses = self.body_poses_input_port.Eval(context)
        out = [poses[i] @ p for i, p in zip(self._indices, self._offsets, strict=True)]
        output.SetFromVector(np.concatenate(out))


class FootKinematics:
    """World positions of points on bodies from a model instance's positions, many samples at once.

    The chain from each body to the world is read from the plant once:
    revolute joints (rotation about the joint's axis), a quaternion-floating
    joint (the quaternion normalised, as Drake's mobilizer does) and joints
    without positions (welds: a fixed transform). For N samples the points
    are then transformed with numpy, N at a time, instead of setting a plant
    Context and evaluating the body poses N times (≈ 40 µs per sample for
    MORF's six feet). A test checks it against the plant's body poses.

    Args:
        plant: the finalized plant; instance: the model instance whose
        positions are given; bodies: one body per point; offsets: the
        points in their bodies' frames (m).
    """

    def __init__(self, plant: MultibodyPlant, instance, bodies, offsets):
        nq = plant.num_positions()
        index = plant.GetPositionsFromArray(instance, np.arange(nq, dtype=float))
        local = {int(round(g)): i for i, g in enumerate(index)}
        self.num_positions = len(local)
        by_child = {}
        for i in plant.GetJointIndices():
            joint = plant.get_joint(i)
            by_child[int(joint.child_body().index())] = joint
        world = int(plant.world_body().index())
        ctx = plant.CreateDefaultContext()
        self._chains = []
        for body, offset in zip(bodies, offsets, strict=True):
            chain = []
            b = body
            while int(b.index()) != world:
                joint = by_child[int(b.index())]
                parent = joint.parent_body()
                X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
                X_MC = joint.frame_on_child().GetFixedPoseInBodyFrame().inverse()
                kind = joint.type_name()
                if joint.num_positions() == 0:
                    X = plant.CalcRelativeTransform(ctx, parent.body_frame(), b.body_frame())
                    chain.append(("fixed", _rt(X), None, None))
                elif kind == "revolute":
                    axis = np.asarray(joint.revolute_axis(), float)
                    chain.append(
                        ("revolute", _rt(X_PF), (axis, local[joint.position_start()]), _rt(X_MC))
                    )
                elif kind == "quaternion_floating":
                    start = local[joint.position_start()]
                    chain.append(("quaternion", _rt(X_PF), start, _rt(X_MC)))
                else:
                    raise ValueError(f"FootKinematics: joint {joint.name()} of type {kind}")
                b = parent
            self._chains.append((np.asarray(offset, float).reshape(3), chain))

    def positions(self, states: np.ndarray) -> np.ndarray:
        """Points in world (samples × 3·points, m) from rows of the instance's positions.

        ``states`` may hold the velocities after the positions (they are ignored).
        """
        q = np.atleast_2d(np.asarray(states, float))[:, : self.num_positions]
        out = np.empty((q.shape[0], 3 * len(self._chains)))
        for k, (offset, chain) in enumerate(self._chains):
            p = np.broadcast_to(offset, (q.shape[0], 3))
            for kind, X_PF, arg, X_MC in chain:
                if kind == "fixed":
                    p = _apply(X_PF, p)
                elif kind == "revolute":
                    axis, i = arg
                    p = _apply(X_PF, _rotate_about(axis, q[:, i], _apply(X_MC, p)))
                else:
                    quat, xyz = q[:, arg : arg + 4], q[:, arg + 4 : arg + 7]
                    p = _apply(X_PF, _rotate_by_quaternion(quat, _apply(X_MC, p)) + xyz)
            out[:, 3 * k : 3 * k + 3] = p
        return out


def _rt(X: RigidTransform) -> tuple[np.ndarray, np.ndarray]:
    return np.array(X.rotation().matrix()), np.array(X.translation())


def _apply(X, p: np.ndarray) -> np.ndarray:
    """``X · p`` for rows p (R p + t)."""
    R, t = X
    return p @ R.T + t


def _rotate_about(axis: np.ndarray, angle: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Rows p rotated about the unit ``axis`` by ``angle`` (one per row; Rodrigues)."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return p * c + np.cross(axis, p) * s + np.outer(p @ axis, axis) * (1.0 - c)


def _rotate_by_quaternion(wxyz: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Rows p rotated by the (not necessarily unit) quaternions (w, x, y, z) of the rows."""
    w, x, y, z = wxyz.T
    s = 2.0 / (w * w + x * x + y * y + z * z)
    R = np.empty((wxyz.shape[0], 3, 3))
    R[:, 0, 0] = 1.0 - s * (y * y + z * z)
    R[:, 0, 1] = s * (x * y - w * z)
    R[:, 0, 2] = s * (x * z + w * y)
    R[:, 1, 0] = s * (x * y + w * z)
    R[:, 1, 1] = 1.0 - s * (x * x + z * z)
    R[:, 1, 2] = s * (y * z - w * x)
    R[:, 2, 0] = s * (x * z - w * y)
    R[:, 2, 1] = s * (y * z + w * x)
    R[:, 2, 2] = 1.0 - s * (x * x + y * y)
    return np.einsum("nij,nj->ni", R, p)


def wire_morf(
    builder: DiagramBuilder, plant: MultibodyPlant, scene_graph: SceneGraph, model: MorfModel
) -> MorfHandles:
    """Add MORF's servos and sensor ports to ``builder`` (``plant`` finalized).

    Sets the default base pose so that the lowest foot touches z = 0 at the
    options' x, y, yaw (not on the stand). Returns :class:`MorfHandles`.
    """
    if not plant.is_finalized():
        raise ValueError("wire_morf needs a finalized plant (call add_morf_model first)")
    options, instance, body = model.options, model.instance, model.body
    q0 = options.joint_positions0()
    if not options.on_stand:
        x0, y0, yaw0 = (float(v) for v in options.initial_xy_yaw)
        height = standing_height(plant, instance, q0, model.foot_offsets)
        plant.SetDefaultFloatingBaseBodyPose(
            body, RigidTransform(RollPitchYaw(0.0, 0.0, yaw0), [x0, y0, height])
        )

    servo = add_servos(
        builder,
        plant,
        instance,
        MORF_JOINT_NAMES,
        options.servo_spec(),
        nominal_voltage=options.nominal_voltage,
        name=f"{options.name}_servos",
    )
    targets_port = servo.joint_targets_input_port
    if options.morf_d:
        # Input 0: the 18 targets; input 1: the lifted posture of the middle legs.
        lifted = {3 * leg + k: MORF_D_LIFTED_POSTURE[k] for leg in MORF_D_LEGS for k in range(3)}
        const = builder.AddSystem(ConstantVectorSource(list(lifted.values())))
        const.set_name(f"{options.name}_morf_d_posture")
        rows = list(lifted)
        picks = [(1, rows.index(r)) if r in lifted else (0, r) for r in range(18)]
        mask = add_selector(
            builder, [18, const.get_output_port()], picks, f"{options.name}_morf_d_mask"
        )
        builder.Connect(mask.get_output_port(0), targets_port)
        targets_port = mask.get_input_port(0)

    joints = [plant.GetJointByName(n, instance) for n in MORF_JOINT_NAMES]
    q_port, v_port = add_joint_selectors(builder, plant, joints, options.name)
    if options.on_stand:
        X = model.stand_pose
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

    feet = builder.AddSystem(FootPositions(model.tibias, model.foot_offsets))
    feet.set_name(f"{options.name}_foot_positions")
    builder.Connect(plant.get_body_poses_output_port(), feet.body_poses_input_port)

    return MorfHandles(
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
        total_mass=float(sum(model.link_masses.values())),
        body=body,
        nominal_voltage=float(options.nominal_voltage),
        servo_spec=options.servo_spec(),
        current_limit=servo.current_limit_input_port,
        foot_positions=feet.foot_positions_output_port,
        foot_radius=float(FOOT_RADIUS),
        mass_bodies=[plant.get_body(i) for i in plant.GetBodyIndices(instance)],
        servo=servo,
        foot_bodies=model.tibias,
        foot_offsets=model.foot_offsets,
        contact_results=plant.get_contact_results_output_port(),
        link_masses=dict(model.link_masses),
        options=options,
    )


def add_morf(builder: DiagramBuilder, options: MorfOptions | None = None) -> MorfHandles:
    """Add a plant with MORF, its terrain, servos and sensor ports to ``builder``.

    The plant is configured by :meth:`MorfOptions.plant_config`; composed of
    :func:`add_morf_model`, :func:`~morf_drake.robots.terrain.add_terrain`
    (``options.terrain`` with ``options.ground_material()``), ``Finalize`` and
    :func:`wire_morf`. Returns :class:`MorfHandles`. With a non-default
    ``total_mass``, call :func:`set_morf_state` (or :func:`set_morf_mass`) on
    the Diagram's Context: the plant's default Context holds the file's 4.2 kg.
    """
    options = (options or MorfOptions()).validate()
    plant, scene_graph = AddMultibodyPlant(options.plant_config(), builder)
    model = add_morf_model(plant, scene_graph, options)
    add_terrain(plant, options.terrain, options.ground_material())
    if options.pre_finalize is not None:
        warnings.warn(
            "MorfOptions.pre_finalize is deprecated: compose add_morf_model, your "
            "additions to the plant, plant.Finalize() and wire_morf instead",
            DeprecationWarning,
            stacklevel=2,
        )
        options.pre_finalize(plant)
    plant.Finalize()
    return wire_morf(builder, plant, scene_graph, model)


def _foot_offset(plant, scene_graph, tibia) -> np.ndarray:
    """Centre of the tibia's foot sphere in its frame (from the collision geometry)."""
    inspector = scene_graph.model_inspector()
    for gid in plant.GetCollisionGeometriesForBody(tibia):
        if inspector.GetName(gid).endswith("foot"):
            return inspector.GetPoseInFrame(gid).translation().copy()
    raise RuntimeError(f"{tibia.name()} has no foot collision geometry")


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


def set_morf_mass(
    handles: MorfHandles,
    root_context,
    total_mass: float,
    mass_distribution: str | None = None,
) -> dict[str, float]:
    """Set MORF's link masses in a Diagram Context (no rebuild); returns {link: kg}.

    ``mass_distribution`` defaults to the options'. Inertias scale with each
    link's mass (``RigidBody.SetMass``); the standing height does not depend
    on mass. Call it after :func:`set_morf_state` (which writes the options'
    masses).
    """
    plant, instance = handles.plant, handles.model_instance
    dist = handles.options.mass_distribution if mass_distribution is None else mass_distribution
    masses = morf_link_masses(plant, instance, total_mass, dist)
    ctx = plant.GetMyMutableContextFromRoot(root_context)
    for name, mass in masses.items():
        plant.GetBodyByName(name, instance).SetMass(ctx, float(mass))
    return masses


def set_morf_state(
    handles: MorfHandles,
    root_context,
    joint_positions=None,
    body_xyz_yaw=None,
    joint_velocities=None,
) -> None:
    """Set MORF's options' masses, joint angles (18, leg-major) and base pose in a Context.

    ``joint_positions`` defaults to the options' initial posture; ``body_xyz_yaw``
    (x, y, z, yaw) defaults to the options' x, y, yaw and the standing height
    for those joint angles. Base velocity and joint velocities are zeroed
    unless ``joint_velocities`` is given. The link masses are those of the
    options (``handles.link_masses``).
    """
    plant, instance = handles.plant, handles.model_instance
    options: MorfOptions = handles.options
    ctx = plant.GetMyMutableContextFromRoot(root_context)
    for name, mass in handles.link_masses.items():
        plant.GetBodyByName(name, instance).SetMass(ctx, float(mass))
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
        z = standing_height(plant, instance, q, handles.foot_offsets)
    else:
        x, y, z, yaw = check_array("body_xyz_yaw", body_xyz_yaw, (4,))
    body = handles.body
    plant.SetFreeBodyPose(ctx, body, RigidTransform(RollPitchYaw(0, 0, yaw), [x, y, z]))
    plant.SetFreeBodySpatialVelocity(ctx, body, SpatialVelocity(np.zeros(3), np.zeros(3)))


def body_roll_pitch_yaw(pose7) -> np.ndarray:
    """(roll, pitch, yaw) of a body pose 7-vector (qw, qx, qy, qz, x, y, z)."""
    return roll_pitch_yaw(np.asarray(pose7, float)[:4])


__all__ = [
    "MORF_BODY_NAMES",
    "DEFAULT_TIME_STEP",
    "DEFAULT_TOTAL_MASS",
    "MORF_D_LIFTED_POSTURE",
    "FootPositions",
    "MorfHandles",
    "MorfModel",
    "MorfOptions",
    "add_morf",
    "add_morf_model",
    "body_roll_pitch_yaw",
    "morf_link_masses",
    "morf_parser",
    "set_morf_mass",
    "set_morf_state",
    "standing_height",
    "wire_morf",
]
