"""Each robot's CPG gait: the two SO(2) outputs → joint targets, with its sign conventions.

A hand-built Diagram needs the map a scenario's ``pattern: cpg`` uses
(``morf_drake.build`` takes it from here too)::

    from morf_drake.robots.gaits import cpg_gait

    gait = cpg_gait("morf")                  # or cpg_gait(handles) after add_morf
    targets = gait.add_to(builder, cpg.GetOutputPort("cpg"), handles)
    builder.Connect(targets, handles.joint_targets)

The gait is affine, ``q_d = D · (o0, o1) + y0`` (rad), with ``o`` the SO(2)
outputs (limit-cycle amplitude :data:`CPG_AMPLITUDE` at α = 1.01, o1 leading
o0 by π/2). ``y0`` is the **stance posture** (the targets at o = 0, around
which the joints swing); the **start posture** is where the robot's joints
are at t = 0.

Conventions per robot (what walks forward, i.e. towards world +x):

* **MORF** (18 joints, leg-major ``BC0, CF0, FT0, BC1, …``; legs 0–2 left
  front/middle/hind, 3–5 right): BC swings ±A rad with o0 (A:
  :data:`MORF_BC_AMPLITUDE`, 0.30; ``robot.bc_amplitude``), CF lifts the
  foot by up to 0.25 rad with o1, FT holds 0. Legs 1, 3, 5 run half a period
  late (the tripod: −o), and the right legs' BC is negated because BC turns
  about +z on both sides. Forward: ``direction=+1`` (the default); −1 negates
  every BC row and walks backward. Start and stance posture: BC 0,
  CF 2.0595 rad, FT 0 per leg (:data:`~morf_drake.layout.MORF_START_POSTURE`).
* **Sled legs** (``BC, CF, FT``, the leg on the body's left side): BC swings
  ± half the variant's range (0.225 rad light, 0.25 rad heavy) with o0;
  CF = −0.05 − 1.5·o1 (the foot lifts while BC swings forward); FT −0.3.
  Positive BC swings the foot backward, so BC rising in stance pushes the
  body forward: ``direction=+1`` walks +x. Start posture: all joints 0.
* **GummiArm** (7 joints, :data:`~morf_drake.robots.GUMMIARM_JOINT_NAMES`):
  sawing, shoulder pitch −0.5 and elbow +0.5 rad per CPG amplitude of o0 (in
  antiphase, so the forearm stays level); the other joints hold 0. It does
  not walk; ``direction=-1`` swaps the two signs.

Numbers only: this module imports no mechanism (``morf_drake.robots.registry``
delegates to it), and the one Drake system it adds is an ``AffineSystem``
followed by a ``Saturation`` to the joint limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from morf_drake.layout import (
    MORF_BC_LIMITS,
    MORF_JOINT_NAMES,
    MORF_START_POSTURE,
    NUM_LEGS,
    RIGHT_LEGS,
    TRIPOD_DELAYED_LEGS,
)
from morf_drake.robots.gummiarm import GummiArmHandles
from morf_drake.robots.gummiarm_drive import GUMMIARM_JOINT_NAMES
from morf_drake.robots.morf import MorfHandles
from morf_drake.robots.sled_leg import SLED_LEG_JOINT_NAMES, SLED_LEG_VARIANTS, SledLegHandles

#: Robots with a CPG gait, by scenario name.
GAIT_ROBOTS: tuple[str, ...] = ("morf", "sled_light", "sled_heavy", "gummiarm")

#: SO(2) limit-cycle amplitude at α = 1.01 (mechanisms §2.1), to turn CPG units into radians.
CPG_AMPLITUDE = 0.198

#: MORF's tripod gait (rad): BC swings ±MORF_BC_AMPLITUDE with o0 (positive BC
#: moves the foot backward after the right-side flip), CF lifts the foot with
#: o1 while BC swings forward, FT stays at MORF_FT_OFFSET.
#:
#: MORF_BC_AMPLITUDE is our own choice (the thesis never states MORF's BC
#: swing); the scenario field ``robot.bc_amplitude`` changes it. It was the
#: first candidate for calibrating the stand knee of Paper II Fig. 9, and was
#: not chosen: ``studies/calibrate_morf_knee_bc_amplitude.yaml`` shows the
#: knee stays above the published 0.27 for every swing inside the reference
#: controller's ±22° BC target limit (:data:`MORF_BC_AMPLITUDE_MAX`); the
#: servos' top speed is calibrated instead
#: (:data:`~morf_drake.robots.servo.MORF_SERVO_SPEED_SCALE`).
MORF_BC_AMPLITUDE = 0.30
#: Largest BC swing (rad) every leg's BC target range holds around BC = 0 (22°).
MORF_BC_AMPLITUDE_MAX = min(min(-lo, hi) for lo, hi in MORF_BC_LIMITS)
MORF_CF_LIFT = -0.25
MORF_FT_OFFSET = 0.0

#: GummiArm sawing amplitude on shoulder pitch and elbow (rad).
GUMMIARM_SAW_AMPLITUDE = 0.5

#: Sled legs: CF = SLED_CF_STANCE + SLED_CF_LIFT_GAIN · o1, FT = SLED_FT_STANCE (rad).
SLED_CF_STANCE, SLED_FT_STANCE, SLED_CF_LIFT_GAIN = -0.05, -0.3, -1.5


@dataclass(frozen=True)
class CpgGait:
    """One robot's CPG gait ``q_d = matrix · (o0, o1) + offset`` (rad).

    Attributes:
        robot: scenario robot name (``morf``, ``sled_light``, ``sled_heavy``, ``gummiarm``).
        joint_names: the robot's actuated joints, in joint-vector order.
        matrix: D, shape (n, 2), rad per CPG unit (columns o0, o1).
        offset: y0, shape (n,), rad: the stance posture (targets at o = 0).
        start_posture: joint angles (rad, n) the robot starts from.
        direction: +1 the gait walks forward (world +x), −1 backward.
    """

    robot: str
    joint_names: tuple[str, ...]
    matrix: np.ndarray
    offset: np.ndarray
    start_posture: np.ndarray
    direction: int = 1

    def targets(self, o) -> np.ndarray:
        """Joint targets (rad, n) for CPG outputs ``o = (o0, o1)``."""
        return self.matrix @ np.asarray(o, dtype=float) + self.offset

    def row(self, joint: str) -> np.ndarray:
        """(gain on o0, gain on o1) of one joint (rad per CPG unit)."""
        return self.matrix[list(self.joint_names).index(joint)].copy()

    def add_to(self, builder, cpg_output_port, handles=None, *, name: str = "cpg_gait"):
        """Add the map (a Drake ``AffineSystem``) fed by ``cpg_output_port``; return its output.

        With ``handles`` (the robot's :class:`~morf_drake.robots.RobotHandles`)
        the targets are clipped to the plant's joint limits by a ``Saturation``
        named ``joint_limits``, as scenarios do; the returned port is then the
        clipped one, ready for ``builder.Connect(port, handles.joint_targets)``.
        """
        from pydrake.systems.primitives import AffineSystem, Saturation

        n = len(self.joint_names)
        gait = builder.AddSystem(
            AffineSystem(
                A=np.zeros((0, 0)),
                B=np.zeros((0, 2)),
                f0=np.zeros(0),
                C=np.zeros((n, 0)),
                D=self.matrix,
                y0=self.offset,
                time_period=0.0,
            )
        )
        gait.set_name(name)
        builder.Connect(cpg_output_port, gait.get_input_port())
        if handles is None:
            return gait.get_output_port()
        lower, upper = joint_limits(handles)
        clip = builder.AddSystem(Saturation(lower, upper))
        clip.set_name("joint_limits")
        builder.Connect(gait.get_output_port(), clip.get_input_port())
        return clip.get_output_port()


def joint_limits(handles) -> tuple[np.ndarray, np.ndarray]:
    """Position limits (rad) of the robot's actuated joints, from the plant, in vector order."""
    plant, inst = handles.plant, handles.model_instance
    lo, hi = [], []
    for joint_name in handles.joint_names:
        joint = plant.GetJointByName(joint_name, inst)
        lo.append(float(joint.position_lower_limits()[0]))
        hi.append(float(joint.position_upper_limits()[0]))
    return np.array(lo), np.array(hi)


def robot_name(handles) -> str:
    """The scenario robot name of a robot's handles (``morf``, ``sled_light``, …)."""
    if isinstance(handles, MorfHandles):
        return "morf"
    if isinstance(handles, SledLegHandles):
        return f"sled_{handles.variant.name}"
    if isinstance(handles, GummiArmHandles):
        return "gummiarm"
    raise TypeError(f"cpg_gait: no gait for handles of type {type(handles).__name__}")


def cpg_gait(robot, direction: int = 1, *, bc_amplitude: float | None = None) -> CpgGait:
    """The CPG gait of ``robot``: a robot name (see :data:`GAIT_ROBOTS`) or its handles.

    ``direction``: +1 (default) walks forward, −1 backward (the BC rows
    negated; on the GummiArm the sawing signs swapped). ``bc_amplitude``:
    MORF's BC swing (rad, > 0); ``None``: :data:`MORF_BC_AMPLITUDE`; the
    other robots take none. Raises ``ValueError``
    for an unknown robot name, a direction other than ±1 or a BC amplitude
    that is not positive or is given for another robot.
    """
    if direction not in (1, -1):
        raise ValueError(f"direction must be 1 (forward) or -1 (backward), got {direction!r}")
    if isinstance(robot, str):
        name = robot
    else:
        name = robot_name(robot)
    if name not in GAIT_ROBOTS:
        raise ValueError(f"robot must be one of {list(GAIT_ROBOTS)}, got {name!r}")
    if bc_amplitude is not None and name != "morf":
        raise ValueError(f"bc_amplitude: only MORF's gait takes one, got robot {name!r}")
    if name == "morf":
        a_bc = MORF_BC_AMPLITUDE if bc_amplitude is None else float(bc_amplitude)
        if not a_bc > 0.0:
            raise ValueError(f"bc_amplitude must be > 0 rad, got {bc_amplitude!r}")
        D, y0 = _morf_gait(a_bc)
        joints, start = MORF_JOINT_NAMES, y0.copy()
        bc_rows = list(range(0, 3 * NUM_LEGS, 3))
    elif name.startswith("sled_"):
        a = SLED_LEG_VARIANTS[name.split("_")[1]].bc_amplitude / CPG_AMPLITUDE
        D = np.array([[a, 0.0], [0.0, SLED_CF_LIFT_GAIN], [0.0, 0.0]])
        y0 = np.array([0.0, SLED_CF_STANCE, SLED_FT_STANCE])
        joints, start, bc_rows = SLED_LEG_JOINT_NAMES, np.zeros(3), [0]
    else:
        joints = GUMMIARM_JOINT_NAMES
        a = GUMMIARM_SAW_AMPLITUDE / CPG_AMPLITUDE
        D, y0 = np.zeros((len(joints), 2)), np.zeros(len(joints))
        D[joints.index("shoulder_pitch")] = [-a, 0.0]
        D[joints.index("elbow")] = [a, 0.0]
        start = np.zeros(len(joints))
        bc_rows = [joints.index("shoulder_pitch"), joints.index("elbow")]
    if not isinstance(robot, str) and tuple(robot.joint_names) != tuple(joints):
        raise ValueError(
            f"cpg_gait: the handles' joints {list(robot.joint_names)} are not {name}'s "
            f"{list(joints)}"
        )
    D[bc_rows] *= direction
    return CpgGait(name, tuple(joints), D, y0, start, direction)


def _morf_gait(bc_amplitude: float) -> tuple[np.ndarray, np.ndarray]:
    """(D, y0) of MORF's tripod: BC with o0, CF lift with o1, tripod −o, right BC flipped."""
    a = bc_amplitude / CPG_AMPLITUDE
    c = MORF_CF_LIFT / CPG_AMPLITUDE
    D, y0 = np.zeros((3 * NUM_LEGS, 2)), np.zeros(3 * NUM_LEGS)
    for leg in range(NUM_LEGS):
        s = -1.0 if leg in TRIPOD_DELAYED_LEGS else 1.0  # half a period: −o
        flip = -1.0 if leg in RIGHT_LEGS else 1.0  # right-side BC sign flip
        D[3 * leg] = [flip * s * a, 0.0]
        D[3 * leg + 1] = [0.0, s * c]
        y0[3 * leg : 3 * leg + 3] = [MORF_START_POSTURE[0], MORF_START_POSTURE[1], MORF_FT_OFFSET]
    return D, y0
