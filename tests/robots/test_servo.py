"""Servo model: datasheet curves, no-load speed, stall torque, supply changes mid-run."""

import math

import numpy as np
import pytest
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ApplyMultibodyPlantConfig,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import RevoluteJoint, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from morf_drake.robots.servo import (
    AX_12,
    MX_64,
    MX_106,
    SERVO_SPECS,
    XM430_W350,
    DynamixelServo,
    ServoSpec,
    add_servos,
    configure_servo_joints,
    servo_motor_torque,
)


def _one_joint(spec, time_step=1e-3, limits=None, target=3.0):
    """A light link on a vertical revolute joint (no gravity torque) driven by one servo."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step)
    ApplyMultibodyPlantConfig(
        MultibodyPlantConfig(time_step=time_step, discrete_contact_approximation="lagged"),
        plant,
    )
    link = plant.AddRigidBody("link", SpatialInertia.SolidBoxWithMass(0.1, 0.1, 0.02, 0.02))
    joint = plant.AddJoint(
        RevoluteJoint("j", plant.world_frame(), link.body_frame(), [0.0, 0.0, 1.0])
    )
    if limits is not None:
        joint.set_position_limits([limits[0]], [limits[1]])
    inst = plant.GetModelInstanceByName("DefaultModelInstance")
    configure_servo_joints(plant, inst, ["j"], spec)
    plant.Finalize()
    servo = add_servos(builder, plant, inst, ["j"], spec)
    src = builder.AddSystem(ConstantVectorSource([target]))
    builder.Connect(src.get_output_port(), servo.joint_targets_input_port)
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    servo_ctx = servo.GetMyContextFromRoot(ctx)
    plant_ctx = plant.GetMyContextFromRoot(ctx)
    return sim, servo, servo_ctx, plant, plant_ctx, joint


def _steady_speed(sim, plant, plant_ctx, joint, t_end):
    sim.AdvanceTo(t_end)
    return joint.get_angular_rate(plant_ctx)


def test_datasheet_curves_match_spec_points():
    s = XM430_W350
    assert s.stall_torque(15.5) == pytest.approx(5.0, rel=0.01)
    assert s.stall_torque(12.8) == pytest.approx(4.3, rel=0.01)
    assert s.no_load_speed(15.5) == pytest.approx(59.6 * 2 * math.pi / 60, rel=0.01)
    assert s.no_load_speed(12.8) == pytest.approx(49.3 * 2 * math.pi / 60, rel=0.01)
    # Firmware P = 800 gives ≈ 18.7 N·m/rad at 12 V and 23 at 15.5 V (SPEC 3.1).
    assert s.kp(12.0) == pytest.approx(18.7, rel=0.03)
    assert s.kp(15.5) == pytest.approx(23.0, rel=0.03)
    assert s.back_emf_damping == pytest.approx(0.84, rel=0.05)
    for spec in (MX_106, MX_64, AX_12):
        assert spec.stall_torque(12.0) > spec.stall_torque(11.0) > 0
        assert spec.no_load_speed(12.0) > spec.no_load_speed(11.0) > 0
    assert MX_106.reflected_inertia == pytest.approx(0.0266)
    assert set(SERVO_SPECS) == {"XM430-W350", "MX-106", "MX-64", "AX-12A"}
    assert s.stall_torque(0.0) == 0.0


@pytest.mark.parametrize("spec", [XM430_W350, MX_106])
def test_no_load_speed_and_stall_torque_at_nominal(spec):
    v_nom = spec.nominal_voltage
    sim, servo, sctx, plant, pctx, joint = _one_joint(spec, target=1e3)
    w = _steady_speed(sim, plant, pctx, joint, 0.5)
    assert w == pytest.approx(spec.no_load_speed(v_nom), rel=0.10)
    sim, servo, sctx, plant, pctx, joint = _one_joint(spec, limits=(-0.2, 0.2), target=1.0)
    sim.AdvanceTo(0.5)
    assert joint.get_angle(pctx) == pytest.approx(0.2, abs=0.01)
    tau = servo.torque_output_port.Eval(sctx)[0]
    assert tau == pytest.approx(spec.stall_torque(v_nom), rel=0.10)


def test_lowering_supply_mid_run_lowers_speed_and_torque():
    spec = XM430_W350
    sim, servo, sctx, plant, pctx, joint = _one_joint(spec, target=1e3)
    servo.supply_voltage_input_port.FixValue(sctx, [15.5])
    w_high = _steady_speed(sim, plant, pctx, joint, 0.5)
    servo.supply_voltage_input_port.FixValue(sctx, [12.8])
    w_low = _steady_speed(sim, plant, pctx, joint, 1.0)
    rpm = 60 / (2 * math.pi)
    assert w_high * rpm == pytest.approx(59.6, rel=0.10)
    assert w_low * rpm == pytest.approx(49.3, rel=0.10)
    assert w_low / w_high == pytest.approx(49.3 / 59.6, rel=0.05)

    sim, servo, sctx, plant, pctx, joint = _one_joint(spec, limits=(-0.2, 0.2), target=1.0)
    servo.supply_voltage_input_port.FixValue(sctx, [15.5])
    sim.AdvanceTo(0.4)
    t_high = servo.torque_output_port.Eval(sctx)[0]
    servo.supply_voltage_input_port.FixValue(sctx, [12.8])
    sim.AdvanceTo(0.8)
    t_low = servo.torque_output_port.Eval(sctx)[0]
    assert t_high == pytest.approx(5.0, rel=0.10)
    assert t_low == pytest.approx(4.3, rel=0.10)
    assert t_low < t_high


def test_current_limit_caps_torque():
    spec = XM430_W350
    sim, servo, sctx, plant, pctx, joint = _one_joint(spec, limits=(-0.2, 0.2), target=1.0)
    servo.current_limit_input_port.FixValue(sctx, [1.0])
    sim.AdvanceTo(0.4)
    tau = servo.torque_output_port.Eval(sctx)[0]
    assert tau == pytest.approx(spec.torque_constant * 1.0, rel=0.05)
    assert tau < 0.5 * spec.stall_torque(15.5)


def test_stable_and_tracking_at_controller_period():
    """At the 1/60 s plant step the servo still settles on a small step without oscillating."""
    spec = XM430_W350
    sim, servo, sctx, plant, pctx, joint = _one_joint(spec, time_step=1 / 60, target=0.3)
    qs = []
    for k in range(1, 61):
        sim.AdvanceTo(k / 60)
        qs.append(joint.get_angle(pctx))
    assert qs[-1] == pytest.approx(0.3, abs=0.01)
    assert max(qs) < 0.3 * 1.3


def test_bad_input_raises():
    with pytest.raises(ValueError, match="nominal_voltage"):
        DynamixelServo(XM430_W350, 3, nominal_voltage=-1.0)
    with pytest.raises(ValueError, match="num_joints"):
        DynamixelServo(XM430_W350, 0)
    with pytest.raises(ValueError, match="gear_ratio"):
        ServoSpec(
            name="x",
            voltages=(12.0,),
            stall_torques=(1.0,),
            no_load_speeds_rpm=(50.0,),
            gear_ratio=-1.0,
            rotor_inertia=0.0,
            position_gain=1.0,
            torque_constant=1.0,
            current_limit=1.0,
            nominal_voltage=12.0,
            voltage_range=(10.0, 12.0),
            mass=0.1,
        )
    good = dict(
        name="x",
        voltages=(12.0,),
        stall_torques=(1.0,),
        no_load_speeds_rpm=(50.0,),
        gear_ratio=100.0,
        rotor_inertia=0.0,
        position_gain=1.0,
        torque_constant=1.0,
        current_limit=1.0,
        nominal_voltage=12.0,
        voltage_range=(10.0, 12.0),
        mass=0.1,
    )
    for bad in ((12.0, 10.0), (0.0, 12.0), (12.0,)):
        with pytest.raises(ValueError, match="voltage_range"):
            ServoSpec(**{**good, "voltage_range": bad})
    assert MX_106.stall_current(12.0) == pytest.approx(8.4 / 2.19)
    servo = DynamixelServo(XM430_W350, 2)
    ctx = servo.CreateDefaultContext()
    with pytest.raises(ValueError, match="current_limit"):
        servo.set_current_limit(ctx, 0.0)
    servo.set_nominal_voltage(ctx, 12.0)
    servo.joint_targets_input_port.FixValue(ctx, [1.0, -1.0])
    servo.joint_positions_input_port.FixValue(ctx, [0.0, 0.0])
    servo.joint_velocities_input_port.FixValue(ctx, np.zeros(2))
    np.testing.assert_allclose(servo.actuation_output_port.Eval(ctx), [4.1, -4.1], rtol=1e-6)

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 1e-3)
    inst = plant.GetModelInstanceByName("DefaultModelInstance")
    with pytest.raises(ValueError, match="joint_names"):
        configure_servo_joints(plant, inst, ["nope"], XM430_W350)


def _trajectory(spec, n, samples=240, seed=3):
    """A smooth (q_d, q, v, V, I) trajectory: errors from tiny to large, V across and beyond
    the datasheet points, I from negative to above the stall current."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 4.0, samples)
    phase = rng.uniform(0, 2 * np.pi, n)
    q = 0.5 * np.sin(2 * np.pi * 0.7 * t[:, None] + phase)
    scale = 10.0 ** np.interp(t, [0, 2, 4], [-4, 0, -4])  # unsaturated at both ends
    q_d = q + scale[:, None] * np.cos(2 * np.pi * 1.3 * t[:, None] + 2 * phase)
    v = 3.0 * np.cos(2 * np.pi * 0.9 * t[:, None] + phase)
    lo, hi = spec.voltages[0], spec.voltages[-1]
    volts = np.interp(np.sin(2 * np.pi * 0.4 * t), [-1, 1], [0.6 * lo - 1.0, hi + 2.0])
    i_stall = spec.stall_current(hi)
    amps = np.interp(np.cos(2 * np.pi * 0.55 * t), [-1, 1], [-0.5, 1.5 * i_stall])
    return q_d, q, v, volts, amps


@pytest.mark.parametrize("spec", [XM430_W350, MX_106, MX_64, AX_12])
def test_servo_system_equals_numpy_law_on_a_trajectory(spec):
    n = 3
    servo = DynamixelServo(spec, n)
    ctx = servo.CreateDefaultContext()
    q_d, q, v, volts, amps = _trajectory(spec, n)
    saturated = unsaturated = 0
    for k in range(len(volts)):
        servo.joint_targets_input_port.FixValue(ctx, q_d[k])
        servo.joint_positions_input_port.FixValue(ctx, q[k])
        servo.joint_velocities_input_port.FixValue(ctx, v[k])
        servo.supply_voltage_input_port.FixValue(ctx, [volts[k]])
        servo.current_limit_input_port.FixValue(ctx, [amps[k]])
        expected = servo_motor_torque(spec, q_d[k], q[k], v[k], volts[k], amps[k])
        tau = servo.actuation_output_port.Eval(ctx)
        np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-9)
        np.testing.assert_allclose(
            servo.torque_output_port.Eval(ctx),
            expected - spec.back_emf_damping * v[k],
            rtol=0,
            atol=1e-9,
        )
        bound = spec.max_torque(volts[k], amps[k])
        saturated += int(np.sum(np.isclose(np.abs(expected), bound) & (bound > 0)))
        unsaturated += int(np.sum(np.abs(expected) < 0.9 * bound))
    assert saturated > 50 and unsaturated > 50


def test_servo_system_matches_law_in_a_walking_run():
    """Recorded on MORF walking through a supply drop: the servo's torque equals the numpy law."""
    from pydrake.systems.primitives import LogVectorOutput

    from morf_drake.robots.morf import MorfOptions, add_morf
    from morf_drake.robots.perturbations import supply_voltage_schedule

    builder = DiagramBuilder()
    robot = add_morf(builder, MorfOptions())
    servo = robot.extras["servo"]
    t = np.arange(0, 1.2, 1 / 60)
    q0 = MorfOptions().joint_positions0()
    targets = q0[:, None] + 0.4 * np.sin(2 * np.pi * 2.0 * t)[None, :]
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(t, targets)))
    builder.Connect(src.get_output_port(), robot.joint_targets)
    supply = builder.AddSystem(supply_voltage_schedule([0.0, 0.5], [15.5, 11.0]))
    builder.Connect(supply.get_output_port(), robot.supply_voltage)
    current = builder.AddSystem(ConstantVectorSource([1.2]))
    builder.Connect(current.get_output_port(), robot.extras["current_limit"])
    h = MorfOptions().time_step
    logs = [
        LogVectorOutput(p, builder, h)
        for p in (
            src.get_output_port(),
            robot.joint_positions,
            robot.joint_velocities,
            supply.get_output_port(),
            servo.actuation_output_port,
        )
    ]
    diagram = builder.Build()
    sim = Simulator(diagram)
    from morf_drake.robots.morf import set_morf_state

    set_morf_state(robot, sim.get_mutable_context())
    sim.AdvanceTo(1.0)
    q_d, q, v, volts, tau = (np.array(lg.FindLog(sim.get_context()).data()) for lg in logs)
    expected = np.column_stack(
        [
            servo_motor_torque(XM430_W350, q_d[:, k], q[:, k], v[:, k], volts[0, k], 1.2)
            for k in range(q_d.shape[1])
        ]
    )
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-9)
    bound = np.array([XM430_W350.max_torque(x, 1.2) for x in volts[0]])
    assert np.any(np.isclose(np.abs(tau), bound)) and np.any(np.abs(tau) < 0.5 * bound)
    assert set(np.round(volts[0], 6)) == {15.5, 11.0}


@pytest.mark.parametrize("volts", [12.0, 15.5])
def test_unsaturated_position_gain_follows_the_supply(volts):
    """K_p(V) = position_gain · τ_stall(V) for a small error, at the supply in use (SPEC 3.1:
    ≈ 18.7 N·m/rad at 12 V and 23 at 15.5 V), not at the nominal 14.8 V."""
    spec = XM430_W350
    servo = DynamixelServo(spec, 2)
    ctx = servo.CreateDefaultContext()
    err = np.array([1e-3, -2e-3])
    servo.joint_targets_input_port.FixValue(ctx, err)
    servo.joint_positions_input_port.FixValue(ctx, np.zeros(2))
    servo.joint_velocities_input_port.FixValue(ctx, np.zeros(2))
    servo.supply_voltage_input_port.FixValue(ctx, [volts])
    gain = servo.actuation_output_port.Eval(ctx) / err
    spec_value = {12.0: 18.7, 15.5: 23.0}[volts]
    np.testing.assert_allclose(gain, spec_value, rtol=0.03)
    np.testing.assert_allclose(gain, spec.position_gain * spec.stall_torque(volts), rtol=1e-12)
    nominal_gain = spec.kp(spec.nominal_voltage)
    assert abs(gain[0] - nominal_gain) > 0.03 * nominal_gain


def test_unconnected_supply_and_current_use_the_parameters():
    spec = XM430_W350
    servo = DynamixelServo(spec, 1, nominal_voltage=12.0)
    ctx = servo.CreateDefaultContext()
    assert servo.get_nominal_voltage(ctx) == 12.0
    assert servo.get_current_limit(ctx) == spec.current_limit
    servo.joint_targets_input_port.FixValue(ctx, [1.0])
    servo.joint_positions_input_port.FixValue(ctx, [0.0])
    servo.joint_velocities_input_port.FixValue(ctx, [0.0])
    assert servo.supply(ctx) == 12.0 and servo.current(ctx) == spec.current_limit
    assert servo.actuation_output_port.Eval(ctx)[0] == pytest.approx(spec.stall_torque(12.0))
    ctx = servo.CreateDefaultContext()
    servo.set_current_limit(ctx, 1.0)
    servo.set_nominal_voltage(ctx, 15.5)
    servo.joint_targets_input_port.FixValue(ctx, [1.0])
    servo.joint_positions_input_port.FixValue(ctx, [0.0])
    servo.joint_velocities_input_port.FixValue(ctx, [0.0])
    assert servo.actuation_output_port.Eval(ctx)[0] == pytest.approx(spec.torque_constant)
    ctx = servo.CreateDefaultContext()
    servo.supply_voltage_input_port.FixValue(ctx, [11.1])
    servo.joint_targets_input_port.FixValue(ctx, [1.0])
    servo.joint_positions_input_port.FixValue(ctx, [0.0])
    servo.joint_velocities_input_port.FixValue(ctx, [0.0])
    assert servo.supply(ctx) == 11.1
    assert servo.actuation_output_port.Eval(ctx)[0] == pytest.approx(3.8)
