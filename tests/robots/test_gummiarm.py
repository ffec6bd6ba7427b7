"""GummiArm (SPEC 3.3): sawing from a CPG, stiffness vs co-contraction, blocking, options."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.geometry import MeshcatParams
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, MatrixGain

from morf_drake.measures import measure_amplitude, measure_frequency
from morf_drake.paths import models_dir
from morf_drake.robots.gummiarm import (
    ANTAGONISTIC_JOINTS,
    DEFAULT_TENDON_STIFFNESS,
    GUMMIARM_JOINT_NAMES,
    AntagonistCommand,
    GummiArmOptions,
    add_gummiarm,
    joint_stiffness,
)
from morf_drake.robots.perturbations import BodyHold, connect_spatial_forces
from morf_drake.robots.servo import MX_106
from morf_drake.systems.so2 import SO2Oscillator
from morf_drake.timing import hz_to_phi
from morf_drake.viz.meshcat import add_meshcat_visualizer, start_meshcat


def evaluate(port, root_context):
    """Evaluate an output port of a subsystem from the root Diagram's Context."""
    return port.Eval(port.get_system().GetMyContextFromRoot(root_context))


SHOULDER = GUMMIARM_JOINT_NAMES.index("shoulder_pitch")
ELBOW = GUMMIARM_JOINT_NAMES.index("elbow")
SAW_AMPLITUDE = 0.5  # rad on shoulder pitch and elbow
SAW_HZ = 0.3
BLOCK = (10.0, 13.0)  # s: the forearm is held in place for 3 s
HOLD_STIFFNESS, HOLD_DAMPING = 5000.0, 30.0  # N/m, N·s/m per held point


def sawing_run(block: bool):
    """CPG at 0.3 Hz: shoulder pitch = −A·o0/0.198, elbow = +A·o0/0.198 (forearm level,
    moving back and forth); optionally the forearm is held during BLOCK."""
    builder = DiagramBuilder()
    h = add_gummiarm(builder)
    cpg = builder.AddSystem(SO2Oscillator(phi=hz_to_phi(SAW_HZ)))
    gain = np.zeros((7, 2))
    gain[SHOULDER, 0] = -SAW_AMPLITUDE / 0.198
    gain[ELBOW, 0] = SAW_AMPLITUDE / 0.198
    pattern = builder.AddSystem(MatrixGain(gain))
    builder.Connect(cpg.cpg_output_port, pattern.get_input_port())
    builder.Connect(pattern.get_output_port(), h.joint_targets)
    if block:
        # A hand grips the forearm: two points (elbow end, wrist end) held by spring-dampers.
        holds = [
            BodyHold.connect(
                builder,
                h.plant,
                h.forearm_body,
                *BLOCK,
                point_in_body=p,
                stiffness=HOLD_STIFFNESS,
                damping=HOLD_DAMPING,
            )
            for p in ((0.0, 0.0, 0.0), (0.0795, 0.0, -0.04))
        ]
        connect_spatial_forces(builder, h.plant, [x.spatial_forces_output_port for x in holds])
    log_q = LogVectorOutput(h.joint_positions, builder, 1 / 60)
    log_t = LogVectorOutput(pattern.get_output_port(), builder, 1 / 60)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(BLOCK[1])
    ctx = sim.get_context()
    t = log_q.FindLog(ctx).sample_times()
    q = log_q.FindLog(ctx).data().T
    # Forearm position (elbow end) from the logged joint angles.
    plant_context = h.plant.CreateDefaultContext()
    forearm = h.forearm_body
    p_forearm = []
    for qi in q:
        h.plant.SetPositions(plant_context, h.model_instance, qi)
        p_forearm.append(forearm.EvalPoseInWorld(plant_context).translation())
    return t, q, log_t.FindLog(ctx).data().T, np.array(p_forearm)


def tracking_error(q, target) -> np.ndarray:
    """Sample-wise mean |target − measured| over shoulder pitch and elbow (rad)."""
    return np.mean(np.abs(q[:, [SHOULDER, ELBOW]] - target[:, [SHOULDER, ELBOW]]), axis=1)


@pytest.fixture(scope="module")
def blocked_sawing():
    return sawing_run(block=True)


def test_sawing_motion_is_tracked(blocked_sawing):
    t, q, target, _ = blocked_sawing
    free = (t >= BLOCK[0] - 2 / SAW_HZ) & (t < BLOCK[0])  # two whole cycles before the block
    err = tracking_error(q[free], target[free]).mean()
    print(f"\nGummiArm sawing at {SAW_HZ} Hz, amplitude {SAW_AMPLITUDE} rad: "
          f"mean tracking error {err:.4f} rad")  # fmt: skip
    assert err < 0.15 * SAW_AMPLITUDE
    for j in (SHOULDER, ELBOW):
        assert measure_frequency(t[free], q[free, j]) == pytest.approx(SAW_HZ, abs=0.02)
        assert measure_amplitude(q[free, j]) > 0.85 * SAW_AMPLITUDE
    # The other joints stay near their (zero) equilibria apart from gravity sag.
    others = [GUMMIARM_JOINT_NAMES.index(j) for j in ("shoulder_yaw", "forearm_roll")]
    assert np.abs(q[free][:, others]).max() < 0.05


def test_blocking_the_forearm_multiplies_the_tracking_error(blocked_sawing):
    t, q, target, p_forearm = blocked_sawing
    free = (t >= BLOCK[0] - 2 / SAW_HZ) & (t < BLOCK[0])
    held = (t >= BLOCK[0] + 0.5) & (t < BLOCK[1])
    e_free = tracking_error(q[free], target[free]).mean()
    e_held = tracking_error(q[held], target[held]).mean()
    print(f"\ntracking error free {e_free:.4f} rad, blocked {e_held:.4f} rad "
          f"(x{e_held / e_free:.1f})")  # fmt: skip
    assert e_held >= 5 * e_free
    # While held, the forearm stays (nearly) where it was gripped; free, it saws back and forth.
    stroke = np.ptp(p_forearm[free, 0])
    drift = np.linalg.norm(p_forearm[held] - p_forearm[held][0], axis=1).max()
    assert stroke > 0.05
    assert drift < 0.2 * stroke


def measure_stiffness(h, sim, body, axis, joint, tau, ccs, settle=4.0):
    """K = 2τ / (q(+τ) − q(−τ)) of ``joint`` under a pure moment ±τ about world ``axis``
    on ``body``, for each co-contraction (q averaged over the last 0.5 s of each hold)."""
    context = sim.get_mutable_context()
    plant_context = h.plant.GetMyMutableContextFromRoot(context)
    command = h.command
    command_context = command.GetMyMutableContextFromRoot(context)
    port = h.plant.get_applied_spatial_force_input_port()
    index = GUMMIARM_JOINT_NAMES.index(joint)
    out = []
    for cc in ccs:
        command.set_co_contraction(command_context, cc)
        q = {}
        for sign in (+1, -1):
            f = ExternallyAppliedSpatialForce()
            f.body_index = body.index()
            f.p_BoBq_B = np.zeros(3)
            f.F_Bq_W = SpatialForce(tau=sign * tau * np.asarray(axis, float), f=np.zeros(3))
            port.FixValue(plant_context, AbstractValue.Make([f]))
            sim.AdvanceTo(context.get_time() + settle - 0.5)
            samples = []
            for _ in range(10):
                sim.AdvanceTo(context.get_time() + 0.05)
                samples.append(evaluate(h.joint_positions, context)[index])
            q[sign] = np.mean(samples)
        out.append(2 * tau / (q[+1] - q[-1]))
    return np.array(out)


@pytest.fixture(scope="module")
def stiffness_table():
    builder = DiagramBuilder()
    h = add_gummiarm(builder)
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(7)))
    builder.Connect(zero.get_output_port(), h.joint_targets)
    sim = Simulator(builder.Build())
    ccs = np.array([0.0, 0.5, 1.0])
    roll_link = h.plant.GetBodyByName("shoulder_roll_link", h.model_instance)
    # Shoulder yaw: a moment about z on the link between the yaw and roll joints loads
    # only the yaw joint, and gravity never loads the (vertical) yaw axis.
    k_yaw = measure_stiffness(h, sim, roll_link, (0, 0, 1), "shoulder_yaw", 0.02, ccs)
    # Elbow: a moment about y on the forearm, around the gravity-loaded posture.
    k_elbow = measure_stiffness(h, sim, h.forearm_body, (0, 1, 0), "elbow", 0.1, ccs)
    return ccs, k_yaw, k_elbow


def test_co_contraction_raises_joint_stiffness_monotonically(stiffness_table):
    ccs, k_yaw, k_elbow = stiffness_table
    k = DEFAULT_TENDON_STIFFNESS["shoulder_yaw"]
    k_tendons = [joint_stiffness(cc, k) for cc in ccs]
    k_model = [joint_stiffness(cc, k, motor_stiffness=MX_106.kp(12.0)) for cc in ccs]
    print("\n  cc    K_shoulder_yaw (model; tendons alone)   K_elbow   [N·m/rad]")
    for row in zip(ccs, k_yaw, k_model, k_tendons, k_elbow, strict=True):
        print("  {:.2f}  {:8.2f}  ({:6.2f}; {:6.2f})          {:7.2f}".format(*row))
    assert np.all(np.diff(k_yaw) > 0)
    assert np.all(np.diff(k_elbow) > 0)
    assert k_yaw[-1] > 5 * k_yaw[0]
    assert k_elbow[-1] > 2 * k_elbow[0]
    # Without gravity load the yaw joint matches the series model: tendon pair softened
    # by the motors' position servos.
    for measured, model in zip(k_yaw, k_model, strict=True):
        assert measured == pytest.approx(model, rel=0.05)


def test_co_contraction_input_overrides_the_default():
    command = AntagonistCommand(np.full(5, 0.5))
    context = command.CreateDefaultContext()
    eq = np.array([0.1, 0.2, 0.3, 9.0, 0.4, -9.0, 0.5])
    command.joint_targets_input_port.FixValue(context, eq)
    out = command.motor_targets_output_port.Eval(context)
    r4 = math.pi / 2  # servo range 2π / 4
    for i, j in enumerate(ANTAGONISTIC_JOINTS):
        e = eq[GUMMIARM_JOINT_NAMES.index(j)]
        assert out[2 * i] == pytest.approx(-e * r4 + 0.5 * math.pi / 2)
        assert out[2 * i + 1] == pytest.approx(e * r4 + 0.5 * math.pi / 2)
    assert out[10:] == pytest.approx([9.0, -9.0])  # direct joints pass through
    command.co_contraction_input_port.FixValue(context, [1.0, 0.0, 2.0, -1.0, 0.25])
    out = command.motor_targets_output_port.Eval(context)
    wind = (out[0::2][:5] + out[1::2][:5]) / 2
    assert wind == pytest.approx(np.array([1.0, 0.0, 1.0, 0.0, 0.25]) * math.pi / 2)


def test_gummiarm_model_and_handles():
    assert (models_dir() / "gummiarm" / "gummiarm.sdf").is_file()
    builder = DiagramBuilder()
    h = add_gummiarm(builder)
    assert h.joint_names == list(GUMMIARM_JOINT_NAMES)
    # SPEC 3.3 link masses (+ the hand, the 1 kg base and the tiny motor rotors).
    arm = sum(
        h.plant.GetBodyByName(b, h.model_instance).default_mass()
        for b in ("shoulder_yaw_link", "shoulder_roll_link", "upper_arm",
                  "upper_arm_roll_link", "forearm", "forearm_roll_link")
    )  # fmt: skip
    assert arm == pytest.approx(0.42 + 0.29 + 0.10 + 0.24 + 0.09 + 0.21)
    assert h.plant.num_positions() == 7 + 2 * len(ANTAGONISTIC_JOINTS)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    h.joint_targets.FixValue(h.joint_targets.get_system().GetMyContextFromRoot(context),
                             np.zeros(7))  # fmt: skip
    # Elbow joint origin from SPEC 3.3: (0, 0.01475, −0.19105) below the upper-arm roll joint.
    pc = h.plant.GetMyContextFromRoot(context)
    p_roll = h.plant.GetBodyByName("upper_arm_roll_link").EvalPoseInWorld(pc).translation()
    p_forearm = h.plant.GetBodyByName("forearm").EvalPoseInWorld(pc).translation()
    assert p_forearm - p_roll == pytest.approx([0.0, 0.01475, -0.19105])
    assert evaluate(h.body_pose, context)[4:] == pytest.approx([0.0, 0.0, 0.4])
    assert evaluate(h.joint_torques, context).shape == (7,)


def test_one_supply_input_feeds_every_servo_group():
    builder = DiagramBuilder()
    h = add_gummiarm(builder, GummiArmOptions(supply_voltage=11.1))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    servos = h.servos
    assert set(servos) == {"MX-106", "MX-64", "AX-12A", "direct"}
    for servo in servos.values():  # unconnected → the nominal voltage
        assert servo.supply(servo.GetMyContextFromRoot(context)) == pytest.approx(11.1)
    h.supply_voltage.FixValue(h.supply_voltage.get_system().GetMyContextFromRoot(context), [9.0])
    for servo in servos.values():
        assert servo.supply(servo.GetMyContextFromRoot(context)) == pytest.approx(9.0)


def test_gummiarm_renders_in_meshcat():
    meshcat = start_meshcat(MeshcatParams(host="localhost", port=0))
    builder = DiagramBuilder()
    h = add_gummiarm(builder)
    add_meshcat_visualizer(builder, h.scene_graph, meshcat)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.ForcedPublish(context)
    for body in ("base", "upper_arm", "forearm", "hand"):
        assert meshcat.HasPath(f"/drake/visualizer/gummiarm/{body}")
    assert not meshcat.HasPath("/drake/visualizer/gummiarm/no_such_body")


@pytest.mark.parametrize(
    "field, value, match",
    [
        ("time_step", 0.0, "time_step"),
        ("time_step", -1e-3, "time_step"),
        ("co_contraction", 1.5, "co_contraction"),
        ("co_contraction", -0.1, "co_contraction"),
        ("co_contraction", [0.5, 0.5, 0.5, 0.5, 1.2], "co_contraction"),
        ("co_contraction", {"knee": 0.5}, "co_contraction"),
        ("tendon_stiffness", -1.0, "tendon_stiffness"),
        ("tendon_stiffness", {"elbow": 0.0}, "tendon_stiffness"),
        ("tendon_stiffness", {"wrist_yaw": 1.0}, "wrist_yaw"),
        ("tendon_pretension", -0.1, "tendon_pretension"),
        ("servo_range", 0.0, "servo_range"),
        ("encoder_damping", -1.0, "encoder_damping"),
        ("supply_voltage", -12.0, "supply_voltage"),
        ("servos", {"knee": None}, "servos"),
    ],
)
def test_bad_options_raise_value_error_naming_the_option(field, value, match):
    with pytest.raises(ValueError, match=match):
        add_gummiarm(DiagramBuilder(), GummiArmOptions(**{field: value}))


def test_set_co_contraction_checks_range():
    command = AntagonistCommand(np.full(5, 0.5))
    context = command.CreateDefaultContext()
    with pytest.raises(ValueError, match="co_contraction"):
        command.set_co_contraction(context, 1.1)
    with pytest.raises(ValueError, match="co_contraction"):
        AntagonistCommand(np.full(5, -0.5))
    with pytest.raises(ValueError, match="co_contraction"):
        joint_stiffness(2.0, 1.0)


def test_model_names_and_two_robots_in_one_plant():
    """Renames go through RenameModelInstance; arm and sled leg share one plant."""
    from pydrake.multibody.plant import AddMultibodyPlant

    from morf_drake.robots.gummiarm import (
        GummiArmHandles,
        add_gummiarm_model,
        wire_gummiarm,
    )
    from morf_drake.robots.sled_leg import (
        SledLegHandles,
        SledLegOptions,
        add_sled_leg_model,
        wire_sled_leg,
    )

    builder = DiagramBuilder()
    arm_opts = GummiArmOptions(model_name="left_arm")
    plant, scene_graph = AddMultibodyPlant(arm_opts.plant_config(), builder)
    arm = add_gummiarm_model(plant, scene_graph, arm_opts)
    sled = add_sled_leg_model(plant, scene_graph, SledLegOptions(model_name="sled", on_stand=True))
    plant.Finalize()
    h_arm = wire_gummiarm(builder, plant, scene_graph, arm)
    h_sled = wire_sled_leg(builder, plant, scene_graph, sled)
    assert isinstance(h_arm, GummiArmHandles) and isinstance(h_sled, SledLegHandles)
    assert plant.GetModelInstanceName(h_arm.model_instance) == "left_arm"
    assert plant.GetModelInstanceName(h_sled.model_instance) == "sled"
    assert plant.HasModelInstanceNamed("left_arm_motors_mx106")
    assert not plant.HasModelInstanceNamed("gummiarm")
    # On the stand the sled joints are gone: only the leg's three joints move.
    assert h_sled.sled_joints == []
    assert plant.num_positions(h_sled.model_instance) == 3
    diagram = builder.Build()
    assert diagram.GetSubsystemByName("left_arm_command") is h_arm.command
