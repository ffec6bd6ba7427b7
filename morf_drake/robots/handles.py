"""What every robot builder returns (typed handles) and the body-state helper.

Builders add a robot in two steps around ``plant.Finalize()``: a model step
(``add_morf_model``, ``add_sled_leg_model``, ``add_gummiarm_model``) that adds
the robot to a given plant, and a wiring step (``wire_morf``, ...) that adds
servos and sensor ports and returns the robot's handles. The handles are a
:class:`RobotHandles` subclass per robot (:class:`~morf_drake.robots.morf.MorfHandles`,
:class:`~morf_drake.robots.sled_leg.SledLegHandles`,
:class:`~morf_drake.robots.gummiarm.GummiArmHandles`); their ports are ports of
systems inside the user's ``DiagramBuilder``, ready for ``builder.Connect`` or
``builder.ExportInput/ExportOutput``.

:func:`add_base_body_state` gives the pose and velocity of a body that is not
a floating base; the selector helpers every builder uses are in
:mod:`morf_drake.robots.selectors`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex, RigidBody
from pydrake.systems.framework import InputPort, LeafSystem, OutputPort

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.robots.servo import ServoSpec


@dataclass(kw_only=True)
class RobotHandles:
    """Plant and controller-facing ports of one robot in a DiagramBuilder.

    Vector sizes use ``n = len(joint_names)``; angles in rad, torques in N·m.

    Attributes:
        plant: the MultibodyPlant (discrete, SAP), shared with terrain and
            anything else added to it before Finalize.
        scene_graph: its SceneGraph.
        model_instance: the robot's ModelInstanceIndex.
        joint_names: actuated joints, in the order of every joint vector below.
        joint_targets: input (n): desired joint positions (rad) for the servos.
        supply_voltage: input (1): servo supply voltage (V); unconnected → the
            nominal voltage given to the builder.
        joint_positions: output (n): measured joint angles (rad).
        joint_velocities: output (n): joint velocities (rad/s).
        joint_torques: output (n): torque the servos apply (N·m).
        body_pose: output (7): base body pose in world, (qw, qx, qy, qz, x, y, z).
        body_velocity: output (6): base spatial velocity in world (ωx, ωy, ωz, vx, vy, vz).
        total_mass: the robot's total mass (kg) as the options ask for it.
        body: the base body.
        nominal_voltage: supply while ``supply_voltage`` is unconnected (V).
        servo_spec: the servo type whose current limit ``current_limit`` acts
            on (None with no ``current_limit``).
        current_limit: input (1, A) of the servos' current limit (unconnected →
            the firmware default), or None if the robot has none.
        foot_positions: output (3·feet, m) of world foot-sphere centres, or None.
        foot_radius: radius of those foot spheres (m), or None.
        mass_bodies: the bodies whose masses ``total_mass`` sums (see
            :meth:`total_mass_in`).
    """

    plant: MultibodyPlant
    scene_graph: SceneGraph
    model_instance: ModelInstanceIndex
    joint_names: list[str]
    joint_targets: InputPort
    supply_voltage: InputPort
    joint_positions: OutputPort
    joint_velocities: OutputPort
    joint_torques: OutputPort
    body_pose: OutputPort
    body_velocity: OutputPort
    total_mass: float
    body: RigidBody
    nominal_voltage: float
    servo_spec: ServoSpec | None = None
    current_limit: InputPort | None = None
    foot_positions: OutputPort | None = None
    foot_radius: float | None = None
    mass_bodies: list[RigidBody] = field(default_factory=list)

    def total_mass_in(self, root_context) -> float:
        """The robot's mass (kg) in a Diagram Context (masses are Context parameters)."""
        ctx = self.plant.GetMyContextFromRoot(root_context)
        return float(sum(b.get_mass(ctx) for b in self.mass_bodies))

    def nominal_current_limit(self) -> float:
        """The current the servos can draw at the nominal supply (A).

        The smaller of the firmware limit and the stall current
        ``τ_stall(V)/k_t``: Paper I's power drop ("motor current lowered by
        1.5 A") is taken from this value, since a limit above the stall
        current changes nothing.
        """
        spec = self.servo_spec
        if self.current_limit is None or spec is None:
            raise ValueError("this robot's servos have no current-limit input")
        return float(min(spec.current_limit, spec.stall_current(self.nominal_voltage)))

    def block_target(self, name: str) -> tuple[RigidBody, np.ndarray, bool]:
        """(body, point in body frame, holds orientation) for a blocked body name.

        ``"body"`` is the base (held in orientation too); any other name of a
        body of the robot's model instance is held at its origin. Subclasses
        add their own names (MORF's ``foot0`` … ``foot5``, a sled leg's ``foot``).
        """
        if name == "body":
            return self.body, np.zeros(3), True
        if self.plant.HasBodyNamed(name, self.model_instance):
            return self.plant.GetBodyByName(name, self.model_instance), np.zeros(3), False
        raise ValueError(f"perturbations.blocks body {name!r} is not a body of this robot")

    def set_initial_state(self, root_context) -> None:
        """Put the robot in its start state in a Diagram context (the plant's defaults here)."""

    @property
    def extras(self) -> dict:
        """Deprecated: the robot-specific fields as a dict (use the attributes)."""
        base = {f.name for f in fields(RobotHandles)}
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in base}
        for name in ("current_limit", "foot_positions", "body"):
            if getattr(self, name) is not None:
                out[name] = getattr(self, name)
        return out


@no_witness_lookup
class BaseBodyState(LeafSystem):
    """Pose and spatial velocity of one body as plain vectors (for the robot handles).

    Ports:
        body_poses (input, abstract): the plant's ``body_poses`` output.
        body_spatial_velocities (input, abstract): the plant's
            ``body_spatial_velocities`` output.
        body_pose (output, 7): (qw, qx, qy, qz, x, y, z) of the body in world (m).
        body_velocity (output, 6): (ωx, ωy, ωz, vx, vy, vz) in world (rad/s, m/s).

    State: none. Parameters: none.
    """

    def __init__(self, body_index):
        super().__init__()
        self._index = int(body_index)
        self.body_poses_input_port = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()])
        )
        self.body_spatial_velocities_input_port = self.DeclareAbstractInputPort(
            "body_spatial_velocities", AbstractValue.Make([SpatialVelocity()])
        )
        self.body_pose_output_port = self.DeclareVectorOutputPort(
            "body_pose",
            7,
            self.CalcBodyPose,
            prerequisites_of_calc={self.body_poses_input_port.ticket()},
        )
        self.body_velocity_output_port = self.DeclareVectorOutputPort(
            "body_velocity",
            6,
            self.CalcBodyVelocity,
            prerequisites_of_calc={self.body_spatial_velocities_input_port.ticket()},
        )

    def CalcBodyPose(self, context, output):
        X = self.body_poses_input_port.Eval(context)[self._index]
        q = X.rotation().ToQuaternion()
        output.SetFromVector(np.r_[q.w(), q.x(), q.y(), q.z(), X.translation()])

    def CalcBodyVelocity(self, context, output):
        V = self.body_spatial_velocities_input_port.Eval(context)[self._index]
        output.SetFromVector(V.get_coeffs())


def add_base_body_state(builder, plant, body) -> BaseBodyState:
    """Add a :class:`BaseBodyState` for ``body`` wired to ``plant``."""
    system = builder.AddSystem(BaseBodyState(body.index()))
    system.set_name(f"{body.name()}_state")
    builder.Connect(plant.get_body_poses_output_port(), system.body_poses_input_port)
    builder.Connect(
        plant.get_body_spatial_velocities_output_port(), system.body_spatial_velocities_input_port
    )
    return system
