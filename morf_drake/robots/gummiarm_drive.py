"""GummiArm drives: joint names, the antagonistic command, the tendon model, one supply.

The systems :func:`~morf_drake.robots.gummiarm.add_gummiarm` wires (mechanisms §3.3); the
model they implement is described in :mod:`morf_drake.robots.gummiarm`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from morf_drake.pyleaf import no_witness_lookup
from morf_drake.robots.servo import (
    AX_12,
    MX_64,
    MX_106,
    ServoSpec,
)
from morf_drake.validation import check_array, check_nonnegative, check_positive, check_range

GUMMIARM_JOINT_NAMES: tuple[str, ...] = (
    "shoulder_yaw",
    "shoulder_roll",
    "shoulder_pitch",
    "upperarm_roll",
    "elbow",
    "forearm_roll",
    "wrist_pitch",
)
#: Joints driven by a flexor/extensor tendon pair, in the order of the co-contraction vector.
ANTAGONISTIC_JOINTS: tuple[str, ...] = (
    "shoulder_yaw",
    "shoulder_roll",
    "shoulder_pitch",
    "elbow",
    "wrist_pitch",
)
DIRECT_JOINTS: tuple[str, ...] = ("upperarm_roll", "forearm_roll")
#: Default tendon stiffness k (N·m/rad²) per antagonistic joint.
DEFAULT_TENDON_STIFFNESS: dict[str, float] = {
    "shoulder_yaw": 1.0,
    "shoulder_roll": 2.0,
    "shoulder_pitch": 2.0,
    "elbow": 1.5,
    "wrist_pitch": 0.3,
}
#: Servo type of each antagonistic joint's motor pair and of the direct joints.
DEFAULT_SERVOS: dict[str, ServoSpec] = {
    "shoulder_yaw": MX_106,
    "shoulder_roll": MX_106,
    "shoulder_pitch": MX_106,
    "elbow": MX_64,
    "wrist_pitch": AX_12,
    "upperarm_roll": AX_12,
    "forearm_roll": AX_12,
}


def per_joint(name: str, value, joints: Sequence[str], default: Mapping[str, float] | None):
    """A float, a sequence in ``joints`` order, or a {joint: value} map → array."""
    if isinstance(value, Mapping):
        unknown = [k for k in value if k not in joints]
        if unknown:
            raise ValueError(f"{name}: unknown joint name(s) {unknown}; allowed {list(joints)}")
        base = dict(default) if default is not None else {}
        missing = [j for j in joints if j not in value and j not in base]
        if missing:
            raise ValueError(f"{name}: no value for joint(s) {missing}")
        base.update(value)
        return np.array([float(base[j]) for j in joints])
    if np.ndim(value) == 0:
        return np.full(len(joints), float(value))
    return check_array(name, value, (len(joints),))


def joint_stiffness(
    co_contraction: float,
    tendon_stiffness: float,
    pretension: float = 0.1,
    servo_range: float = 2 * math.pi,
    motor_stiffness: float | None = None,
) -> float:
    """Static stiffness (N·m/rad) of an antagonistic joint at its equilibrium, both tendons taut.

    Tendon pair alone: ``K(cc) = (R²/4)·k·(cc·π/2 + s0)``. With ``motor_stiffness``
    (the position servos' K_p at the motor, N·m/rad) the two motor loops act in
    series with their tendons: ``K = 2 (R/4)² k' / (1 + k'/K_p)``, with the
    tendon's local stiffness ``k' = 2k·(cc·π/2 + s0)``.
    """
    cc = check_range("co_contraction", co_contraction, 0.0, 1.0)
    k = check_positive("tendon_stiffness", tendon_stiffness)
    r4 = check_positive("servo_range", servo_range) / 4.0
    k_local = 2.0 * k * (cc * math.pi / 2.0 + check_nonnegative("pretension", pretension))
    if motor_stiffness is None:
        return 2.0 * r4**2 * k_local
    return (
        2.0
        * r4**2
        * k_local
        / (1.0 + k_local / check_positive("motor_stiffness", motor_stiffness))
    )


# --------------------------------------------------------------------------- systems


@no_witness_lookup
class AntagonistCommand(LeafSystem):
    """Joint targets and co-contraction → motor targets (mechanisms §3.3 equilibrium mapping).

    .. code-block:: text

                          ┌───────────────────┐
        joint_targets ───►│                   ├────► motor_targets (2·m + d)
        co_contraction* ─►│ AntagonistCommand │
                          └───────────────────┘

    Ports:
        joint_targets (input, 7): equilibrium eq (rad) of each antagonistic
            joint, position target (rad) of each direct joint, in
            :data:`GUMMIARM_JOINT_NAMES` order.
        co_contraction (input, m = 5, optional): cc per antagonistic joint,
            clipped to [0, 1]; unconnected → the ``co_contraction`` parameter.
        motor_targets (output, 2·m + d): for each antagonistic joint
            (flexor, extensor) motor angles ``∓eq·R/4 + cc·π/2`` (motor rad),
            then the direct joints' targets (rad).

    State: none. Parameters (Context): co_contraction (5, in [0, 1]).
    """

    def __init__(self, co_contraction, servo_range: float = 2.0 * math.pi):
        super().__init__()
        cc = check_array("co_contraction", co_contraction, (len(ANTAGONISTIC_JOINTS),))
        for c in cc:
            check_range("co_contraction", c, 0.0, 1.0)
        self._r4 = check_positive("servo_range", servo_range) / 4.0
        self._antagonistic = [GUMMIARM_JOINT_NAMES.index(j) for j in ANTAGONISTIC_JOINTS]
        self._direct = [GUMMIARM_JOINT_NAMES.index(j) for j in DIRECT_JOINTS]
        self._cc = self.DeclareNumericParameter(BasicVector(cc))
        self.joint_targets_input_port = self.DeclareVectorInputPort(
            "joint_targets", len(GUMMIARM_JOINT_NAMES)
        )
        self.co_contraction_input_port = self.DeclareVectorInputPort(
            "co_contraction", len(ANTAGONISTIC_JOINTS)
        )
        n_out = 2 * len(ANTAGONISTIC_JOINTS) + len(DIRECT_JOINTS)
        self.motor_targets_output_port = self.DeclareVectorOutputPort(
            "motor_targets",
            n_out,
            self.CalcMotorTargets,
            prerequisites_of_calc={self.all_input_ports_ticket(), self.all_parameters_ticket()},
        )

    def get_co_contraction(self, context) -> np.ndarray:
        return context.get_numeric_parameter(self._cc).get_value().copy()

    def set_co_contraction(self, context, co_contraction) -> None:
        cc = per_joint("co_contraction", co_contraction, ANTAGONISTIC_JOINTS, None)
        for c in cc:
            check_range("co_contraction", c, 0.0, 1.0)
        context.get_mutable_numeric_parameter(self._cc).SetFromVector(cc)

    def co_contraction(self, context) -> np.ndarray:
        """cc in use: the input (clipped to [0, 1]) when connected, else the parameter."""
        if self.co_contraction_input_port.HasValue(context):
            return np.clip(self.co_contraction_input_port.Eval(context), 0.0, 1.0)
        return context.get_numeric_parameter(self._cc).get_value()

    def CalcMotorTargets(self, context, output):
        q_d = self.joint_targets_input_port.Eval(context)
        eq = q_d[self._antagonistic]
        wind = self.co_contraction(context) * (math.pi / 2.0)
        out = np.empty(output.size())
        out[0 : 2 * len(eq) : 2] = -eq * self._r4 + wind
        out[1 : 2 * len(eq) : 2] = eq * self._r4 + wind
        out[2 * len(eq) :] = q_d[self._direct]
        output.SetFromVector(out)


@no_witness_lookup
class TendonDrive(LeafSystem):
    """Quadratic elastic tendon pairs between motor rotors and links (model in the module doc).

    Ports:
        state (input, nq + nv): the plant's state.
        generalized_force (output, nv): tendon forces for the plant's
            ``applied_generalized_force`` input (N·m on link and motor joints).
        joint_torques (output, m): tendon torque τ_q on each antagonistic link
            joint (N·m).
        tensions (output, 2·m): (T_f, T_e) per joint, N·m at the motor pulley.

    State: none (reads the plant state; explicit coupling).

    Parameters (Context):
        tendon_stiffness k (m, N·m/rad², > 0), tendon_pretension s0 (m, rad, ≥ 0).
    """

    def __init__(
        self,
        plant,
        link_joints,
        flexor_joints,
        extensor_joints,
        tendon_stiffness,
        tendon_pretension,
        servo_range: float = 2.0 * math.pi,
    ):
        super().__init__()
        m = len(link_joints)
        k = check_array("tendon_stiffness", tendon_stiffness, (m,))
        s0 = check_array("tendon_pretension", np.broadcast_to(tendon_pretension, (m,)), (m,))
        for x in k:
            check_positive("tendon_stiffness", x)
        for x in s0:
            check_nonnegative("tendon_pretension", x)
        self._r4 = check_positive("servo_range", servo_range) / 4.0
        self._nq, self._nv = plant.num_positions(), plant.num_velocities()
        self._q_link = np.array([j.position_start() for j in link_joints])
        self._q_f = np.array([j.position_start() for j in flexor_joints])
        self._q_e = np.array([j.position_start() for j in extensor_joints])
        self._v_link = np.array([j.velocity_start() for j in link_joints])
        self._v_f = np.array([j.velocity_start() for j in flexor_joints])
        self._v_e = np.array([j.velocity_start() for j in extensor_joints])
        self._k = self.DeclareNumericParameter(BasicVector(k))
        self._s0 = self.DeclareNumericParameter(BasicVector(np.array(s0)))
        self.state_input_port = self.DeclareVectorInputPort("state", self._nq + self._nv)
        prereq = {self.state_input_port.ticket(), self.all_parameters_ticket()}
        self.generalized_force_output_port = self.DeclareVectorOutputPort(
            "generalized_force", self._nv, self.CalcGeneralizedForce, prerequisites_of_calc=prereq
        )
        self.joint_torques_output_port = self.DeclareVectorOutputPort(
            "joint_torques", m, self.CalcJointTorques, prerequisites_of_calc=prereq
        )
        self.tensions_output_port = self.DeclareVectorOutputPort(
            "tensions", 2 * m, self.CalcTensions, prerequisites_of_calc=prereq
        )

    def set_tendon_stiffness(self, context, k) -> None:
        k = check_array(
            "tendon_stiffness", np.broadcast_to(k, (len(self._q_link),)), (len(self._q_link),)
        )
        for x in k:
            check_positive("tendon_stiffness", x)
        context.get_mutable_numeric_parameter(self._k).SetFromVector(k)

    def get_tendon_stiffness(self, context) -> np.ndarray:
        return context.get_numeric_parameter(self._k).get_value().copy()

    def _tensions(self, context):
        x = self.state_input_port.Eval(context)
        k = context.get_numeric_parameter(self._k).get_value()
        s0 = context.get_numeric_parameter(self._s0).get_value()
        q = x[self._q_link]
        s_f = x[self._q_f] + self._r4 * q + s0
        s_e = x[self._q_e] - self._r4 * q + s0
        return k * np.maximum(s_f, 0.0) ** 2, k * np.maximum(s_e, 0.0) ** 2

    def CalcGeneralizedForce(self, context, output):
        t_f, t_e = self._tensions(context)
        tau = np.zeros(self._nv)
        tau[self._v_link] = self._r4 * (t_e - t_f)
        tau[self._v_f] = -t_f
        tau[self._v_e] = -t_e
        output.SetFromVector(tau)

    def CalcJointTorques(self, context, output):
        t_f, t_e = self._tensions(context)
        output.SetFromVector(self._r4 * (t_e - t_f))

    def CalcTensions(self, context, output):
        t_f, t_e = self._tensions(context)
        out = np.empty(2 * len(t_f))
        out[0::2], out[1::2] = t_f, t_e
        output.SetFromVector(out)


@no_witness_lookup
class SupplyVoltage(LeafSystem):
    """One supply for several servo groups: the input when connected, else the nominal voltage.

    Ports:
        supply_voltage (input, 1, optional): V. supply (output, 1): V.
    Parameters (Context): nominal_voltage (V, > 0).
    """

    def __init__(self, nominal_voltage: float):
        super().__init__()
        self._v = self.DeclareNumericParameter(
            BasicVector([check_positive("nominal_voltage", nominal_voltage)])
        )
        self.supply_voltage_input_port = self.DeclareVectorInputPort("supply_voltage", 1)
        self.supply_output_port = self.DeclareVectorOutputPort(
            "supply",
            1,
            self.CalcSupply,
            prerequisites_of_calc={self.all_input_ports_ticket(), self.all_parameters_ticket()},
        )

    def CalcSupply(self, context, output):
        if self.supply_voltage_input_port.HasValue(context):
            output.SetFromVector(self.supply_voltage_input_port.Eval(context))
        else:
            output.SetFromVector(context.get_numeric_parameter(self._v).get_value())


# --------------------------------------------------------------------------- builder
