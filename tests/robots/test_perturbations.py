"""Perturbation hooks: blocking a foot, joint-sensor noise, supply-voltage schedule."""

import math

import numpy as np
import pytest
from morf_helpers import run_stand
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from morf_drake.robots.morf import MorfOptions, add_morf, set_morf_state
from morf_drake.robots.perturbations import (
    BASE_HOLD_GAINS,
    BodyHold,
    JointSensorNoise,
    supply_voltage_schedule,
)


def test_blocking_a_foot_on_the_stand_raises_bc_error_and_recovers():
    leg, t0, t1 = 0, 2.0, 5.0
    t, target, q = run_stand(0.05, 14.8, duration=8.0, block=(leg, t0, t1))
    err = np.abs(target[3 * leg] - q[3 * leg])

    def mean_err(a, b):
        return err[(t >= a) & (t < b)].mean()

    before, during, after = mean_err(0.9, t0), mean_err(t0 + 0.5, t1), mean_err(t1 + 1.0, 8.0)
    assert during > 5 * before
    assert after < 1.5 * before
    # The other legs are not held.
    other = np.abs(target[9] - q[9])
    assert other[(t >= t0 + 0.5) & (t < t1)].mean() < 2 * other[(t >= 0.9) & (t < t0)].mean()


def test_body_hold_validation_and_window():
    builder = DiagramBuilder()
    robot = add_morf(builder, MorfOptions())
    foot = robot.foot_bodies[0]
    with pytest.raises(ValueError, match="end"):
        BodyHold(robot.plant, foot, 2.0, 1.0)
    with pytest.raises(ValueError, match="stiffness"):
        BodyHold(robot.plant, foot, 0.0, 1.0, stiffness=-1.0)
    hold = BodyHold.connect(builder, robot.plant, foot, 0.5, 1.0)
    builder.Connect(
        hold.spatial_forces_output_port, robot.plant.get_applied_spatial_force_input_port()
    )
    src = builder.AddSystem(ConstantVectorSource(robot.options.joint_positions0()))
    builder.Connect(src.get_output_port(), robot.joint_targets)
    log = LogVectorOutput(hold.active_output_port, builder, 0.05)
    sim = Simulator(builder.Build())
    sim.AdvanceTo(1.5)
    data = log.FindLog(sim.get_context())
    active = data.data()[0]
    times = data.sample_times()
    assert np.all(active[(times > 0.55) & (times < 0.95)] == 1.0)
    assert np.all(active[(times < 0.45) | (times > 1.05)] == 0.0)


def test_blocks_honour_the_given_stiffness_on_the_body_too():
    from morf_drake.robots.registry import add_blocks

    builder = DiagramBuilder()
    robot = add_morf(builder, MorfOptions())
    windows = [("body", 0.0, 1.0, None), ("body", 2.0, 3.0, 1234.0), ("foot0", 2.0, 3.0, 567.0)]
    holds = add_blocks(builder, robot, windows)
    gains = [h.CreateDefaultContext().get_numeric_parameter(0).get_value() for h in holds]
    base = [BASE_HOLD_GAINS[k] for k in ("stiffness", "damping")]
    base_rot = [BASE_HOLD_GAINS[k] for k in ("rotational_stiffness", "rotational_damping")]
    assert list(gains[0]) == pytest.approx(base + base_rot)
    assert list(gains[1]) == pytest.approx([1234.0, base[1]] + base_rot)
    assert gains[2][0] == pytest.approx(567.0) and gains[2][2] == 0.0


def _noise_samples(variance, seed, n_steps=600, size=3):
    noise = JointSensorNoise(size, variance, seed)
    ctx = noise.CreateDefaultContext()
    noise.signal_input_port.FixValue(ctx, np.zeros(size))
    out = []
    for _ in range(n_steps):
        xd = noise.EvalUniquePeriodicDiscreteUpdate(ctx)
        ctx.SetDiscreteState(xd.get_vector().get_value())
        out.append(noise.noisy_output_port.Eval(ctx).copy())
    return np.array(out)


def test_sensor_noise_variance_and_seed():
    a = _noise_samples(0.01, seed=3)
    b = _noise_samples(0.01, seed=3)
    c = _noise_samples(0.01, seed=4)
    assert np.var(a) == pytest.approx(0.01, rel=0.1)
    assert abs(np.mean(a)) < 0.01
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    with pytest.raises(ValueError, match="variance"):
        JointSensorNoise(3, -1.0)


def test_supply_voltage_schedule_is_piecewise_constant():
    src = supply_voltage_schedule([0.0, 10.0, 30.0], [15.5, 12.8, 15.5])
    ctx = src.CreateDefaultContext()
    for t, v in ((0.0, 15.5), (9.99, 15.5), (10.0, 12.8), (29.9, 12.8), (30.0, 15.5), (500, 15.5)):
        ctx.SetTime(t)
        assert src.get_output_port().Eval(ctx)[0] == pytest.approx(v)
    with pytest.raises(ValueError, match="times"):
        supply_voltage_schedule([1.0, 2.0], [12.0, 11.0])
    with pytest.raises(ValueError, match="voltages"):
        supply_voltage_schedule([0.0], [-1.0])


def test_voltage_drop_mid_run_slows_a_morf_joint():
    """Through add_morf: a schedule 15.5 → 12.8 V lowers the reachable BC speed at once."""
    builder = DiagramBuilder()
    robot = add_morf(builder, MorfOptions(on_stand=True))
    q = robot.options.joint_positions0()
    q[0] = 1e3  # BC0 commanded far away: runs at the no-load speed (hits its limit later)
    src = builder.AddSystem(ConstantVectorSource(q))
    builder.Connect(src.get_output_port(), robot.joint_targets)
    volts = builder.AddSystem(supply_voltage_schedule([0.0, 0.2], [15.5, 12.8]))
    builder.Connect(volts.get_output_port(), robot.supply_voltage)
    log = LogVectorOutput(robot.joint_velocities, builder, 0.01)
    sim = Simulator(builder.Build())
    # start BC0 near its lower limit (−110°) so it has room to run
    q0 = robot.options.joint_positions0()
    q0[0] = -1.9
    set_morf_state(robot, sim.get_mutable_context(), q0)
    sim.AdvanceTo(0.35)
    data = log.FindLog(sim.get_context())
    v, t = data.data()[0], data.sample_times()
    v_high = v[(t > 0.12) & (t < 0.2)].mean()
    v_low = v[(t > 0.27) & (t < 0.34)].mean()
    assert v_high * 60 / (2 * np.pi) == pytest.approx(59.6, rel=0.10)
    assert v_low / v_high == pytest.approx(49.3 / 59.6, rel=0.07)


@pytest.mark.parametrize("sampled", [False, True], ids=["computed_when_read", "sampled"])
def test_body_hold_captures_at_the_first_step_after_start_and_has_no_per_step_update(sampled):
    """The capture is at the first multiple of the plant step at or after ``start``; two
    one-shot events, no update at every plant step. The anchor is the held point as the
    plant's pose output gives it then: with output ports computed when read (MORF's
    default) where the point is at that time, before the plant's step at it; with sampled
    output ports where that step puts it."""
    builder = DiagramBuilder()
    options = MorfOptions(use_sampled_output_ports=sampled)
    robot = add_morf(builder, options)
    foot = robot.foot_bodies[0]
    offset = robot.extras["foot_offsets"][0]
    h = options.time_step
    start, end = 0.301, 0.6
    calls = {"Capture": 0, "Release": 0}

    class CountingHold(BodyHold):
        def Capture(self, context, discrete_state):
            calls["Capture"] += 1
            super().Capture(context, discrete_state)

        def Release(self, context, discrete_state):
            calls["Release"] += 1
            super().Release(context, discrete_state)

    hold = CountingHold.connect(builder, robot.plant, foot, start, end, point_in_body=offset)
    builder.Connect(
        hold.spatial_forces_output_port, robot.plant.get_applied_spatial_force_input_port()
    )
    src = builder.AddSystem(ConstantVectorSource(options.joint_positions0() + 0.2))
    builder.Connect(src.get_output_port(), robot.joint_targets)
    sim = Simulator(builder.Build())
    ctx = sim.get_mutable_context()
    set_morf_state(robot, ctx)
    first_step = math.ceil(start / h - 1e-9) * h  # 0.304 at 4 ms, 73/240 s at 1/240 s
    assert hold.capture_time == pytest.approx(first_step) and hold.capture_time >= start
    assert hold.release_time == pytest.approx(0.6)
    hctx = hold.GetMyContextFromRoot(ctx)
    pctx = robot.plant.GetMyContextFromRoot(ctx)

    def foot_position():
        return robot.plant.CalcPointsPositions(
            pctx, foot.body_frame(), offset.reshape(3, 1), robot.plant.world_frame()
        ).ravel()

    sim.AdvanceTo(hold.capture_time - 0.5 * h)
    p_before = foot_position()
    assert hold.spatial_forces_output_port.Eval(hctx) == []
    assert hctx.get_discrete_state(0).get_value()[7] == 0.0
    sim.AdvanceTo(hold.capture_time + 0.5 * h)
    x = hctx.get_discrete_state(0).get_value()
    p_after = foot_position()
    assert np.linalg.norm(p_after - p_before) > 1e-8  # the foot moved in that step
    np.testing.assert_allclose(x[:3], p_after if sampled else p_before, rtol=0, atol=1e-12)
    assert x[7] == 1.0 and len(hold.spatial_forces_output_port.Eval(hctx)) == 1
    sim.AdvanceTo(end + 0.5 * h)
    assert hold.spatial_forces_output_port.Eval(hctx) == []
    assert hctx.get_discrete_state(0).get_value()[7] == 0.0
    assert hold.active_output_port.Eval(hctx)[0] == 0.0
    sim.AdvanceTo(1.0)
    assert calls == {"Capture": 1, "Release": 1}  # no update at every plant step
