"""Motor layer with modules and encodings (SPEC 2.7), driven by SO(2) → RbfLayer."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from morf_drake.layout import morf_joint_limits
from morf_drake.measures import phase_lag, upward_crossings
from morf_drake.policy.files import read_reference_job
from morf_drake.systems.motor import (
    MotorLayer,
    default_delayed_legs,
    num_weights,
    vector_to_weights,
    weights_to_vector,
)
from morf_drake.systems.premotor import RbfLayer
from morf_drake.systems.so2 import SO2Oscillator

H = 20
_k = np.arange(H) / H
#: A smooth, gait-like pattern (not learned): BC swings, CF lifts, FT bends.
GAIT_WEIGHTS = np.array(
    [
        0.4 * np.sin(2 * np.pi * _k),
        0.1 + 0.2 * np.maximum(0.0, np.sin(2 * np.pi * _k + 1.0)),
        -0.05 - 0.1 * np.cos(2 * np.pi * _k),
    ]
)


def build(phi=0.015 * math.pi, **motor_kwargs):
    b = DiagramBuilder()
    cpg = b.AddSystem(SO2Oscillator(phi=phi))
    rbf = b.AddSystem(RbfLayer())
    motor = b.AddSystem(MotorLayer(**motor_kwargs))
    b.Connect(cpg.cpg_output_port, rbf.cpg_input_port)
    b.Connect(rbf.kernels_output_port, motor.kernels_input_port)
    b.Connect(rbf.kernels_delayed_output_port, motor.kernels_delayed_input_port)
    cpg_log = LogVectorOutput(cpg.cpg_output_port, b, 1 / 60)
    raw_log = LogVectorOutput(motor.raw_motor_output_port, b, 1 / 60)
    tgt_log = LogVectorOutput(motor.joint_targets_output_port, b, 1 / 60)
    diagram = b.Build()
    return diagram, motor, (cpg_log, raw_log, tgt_log)


def run(diagram, logs, steps, context=None, setup=None):
    sim = Simulator(diagram, context) if context is not None else Simulator(diagram)
    ctx = sim.get_mutable_context()
    if setup is not None:
        setup(ctx)
    for log in logs:
        log.FindMutableLog(ctx).Clear()
    sim.Initialize()
    sim.AdvanceTo(steps / 60)
    return [log.FindLog(ctx).data().copy() for log in logs]


def best_period(y, guess):
    """Lag (steps, sub-sample) minimising the mean squared difference y(n+L) − y(n)."""
    lags = np.arange(int(0.7 * guess), int(1.3 * guess) + 1)
    err = np.array([np.mean((y[lag:] - y[:-lag]) ** 2) for lag in lags])
    i = int(np.argmin(err))
    a, b, c = err[i - 1], err[i], err[i + 1]
    return lags[i] + 0.5 * (a - c) / (a - 2 * b + c)


def cpg_period(o1):
    n = np.arange(len(o1), dtype=float)
    return float(np.mean(np.diff(upward_crossings(n, o1, level=0.0))))


def test_output_period_equals_cpg_period():
    diagram, _, logs = build(base_weights=GAIT_WEIGHTS)
    o, raw, _ = run(diagram, logs, 800)
    t_cpg = cpg_period(o[1, 100:])
    for ch in (0, 1, 2):
        t_out = best_period(raw[ch, 100:], t_cpg)
        assert t_out == pytest.approx(t_cpg, abs=0.5)


def test_doubling_phi_halves_the_period_and_keeps_the_shape():
    res = []
    for phi in (0.015 * math.pi, 0.03 * math.pi):
        diagram, _, logs = build(phi=phi, base_weights=GAIT_WEIGHTS)
        o, raw, _ = run(diagram, logs, 700)
        n = np.arange(o.shape[1], dtype=float)
        res.append((n, upward_crossings(n, o[1], level=0.0), raw))
    (n1, tc1, m1), (n2, tc2, m2) = res
    t1, t2 = np.mean(np.diff(tc1)), np.mean(np.diff(tc2))
    assert t1 / t2 == pytest.approx(2.0, rel=0.01)
    assert best_period(m2[0, 100:], t2) == pytest.approx(t2, abs=0.5)
    # Time-normalised shape: the fast run's samples over two periods against the
    # slow run interpolated at the same phases.
    start = int(np.ceil(tc2[3]))
    idx = np.arange(start, start + 2 * int(t2))
    s = (idx - tc2[3]) / t2
    for ch in range(3):
        slow = np.interp(tc1[2] + s * t1, n1, m1[ch])
        fast = m2[ch, idx]
        assert np.max(np.abs(slow - fast)) / np.ptp(slow) < 0.02


def test_tripod_legs_are_half_a_period_apart():
    diagram, motor, logs = build(base_weights=GAIT_WEIGHTS)
    assert motor.delayed_legs == (1, 3, 5)
    o, raw, _ = run(diagram, logs, 800)
    raw = raw[:, 150:]
    t = np.arange(raw.shape[1]) / 60
    f = 60 / cpg_period(o[1, 150:])
    for leg in range(6):
        same_group = leg in (0, 2, 4)
        lag = phase_lag(t, raw[0], raw[3 * leg], f)
        if same_group:
            np.testing.assert_array_equal(raw[3 * leg : 3 * leg + 3], raw[0:3])
        else:
            assert abs(lag) == pytest.approx(math.pi, abs=0.02 * math.pi)
            np.testing.assert_array_equal(raw[3 * leg : 3 * leg + 3], raw[3:6])
    # Shifting the delayed leg by half the CPG period reproduces leg 0.
    half = cpg_period(o[1, 150:]) / 2
    n = np.arange(raw.shape[1], dtype=float)
    shifted = np.interp(n[200:500] + half, n, raw[3])
    assert np.max(np.abs(shifted - raw[0, 200:500])) < 0.02 * np.ptp(raw[0])


def test_trot_for_four_legs_and_no_delay_option():
    assert default_delayed_legs(4) == (1, 2)
    assert default_delayed_legs(6) == (1, 3, 5)
    m4 = MotorLayer(num_legs=4, base_weights=GAIT_WEIGHTS)
    ctx = m4.CreateDefaultContext()
    p, pd = np.eye(H)[0], np.eye(H)[10]
    m4.kernels_input_port.FixValue(ctx, p)
    m4.kernels_delayed_input_port.FixValue(ctx, pd)
    raw = m4.raw_motor_output_port.Eval(ctx).reshape(4, 3)
    np.testing.assert_allclose(raw[[0, 3]], GAIT_WEIGHTS[:, 0][None].repeat(2, 0))
    np.testing.assert_allclose(raw[[1, 2]], GAIT_WEIGHTS[:, 10][None].repeat(2, 0))
    # Unlimited joints by default for a non-MORF leg count; right BC flipped.
    tgt = m4.joint_targets_output_port.Eval(ctx).reshape(4, 3)
    np.testing.assert_allclose(tgt[:2], raw[:2])
    np.testing.assert_allclose(tgt[2:, 0], -raw[2:, 0])
    sync = MotorLayer(delayed_legs=(), base_weights=GAIT_WEIGHTS)
    ctx = sync.CreateDefaultContext()
    sync.kernels_input_port.FixValue(ctx, p)  # delayed input left unconnected
    np.testing.assert_allclose(
        sync.raw_motor_output_port.Eval(ctx).reshape(6, 3), np.tile(GAIT_WEIGHTS[:, 0], (6, 1))
    )


def test_encodings_have_60_180_360_weights_and_map_legs():
    assert num_weights("indirect") == 60
    assert num_weights("semi_indirect") == 180
    assert num_weights("direct") == 360
    rng = np.random.default_rng(0)
    p = rng.uniform(0, 1, H)
    for enc, shape in (("indirect", (3, H)), ("semi_indirect", (3, 3, H)), ("direct", (6, 3, H))):
        w = rng.normal(size=shape)
        m = MotorLayer(encoding=enc, base_weights=w, delayed_legs=())
        assert m.num_weights == int(np.prod(shape)) and m.weight_shape == shape
        ctx = m.CreateDefaultContext()
        m.kernels_input_port.FixValue(ctx, p)
        raw = m.raw_motor_output_port.Eval(ctx).reshape(6, 3)
        for leg in range(6):
            wl = w if enc == "indirect" else w[leg % 3] if enc == "semi_indirect" else w[leg]
            np.testing.assert_allclose(raw[leg], wl @ p, rtol=1e-12)
        theta = m.get_parameter_vector(ctx)
        assert theta.shape == (m.num_weights,)
        np.testing.assert_array_equal(vector_to_weights(theta, enc), w)
        np.testing.assert_array_equal(weights_to_vector(w), theta)
    # Indirect flat index j*H + h (the reference convention).
    w = np.arange(60.0).reshape(3, H)
    assert weights_to_vector(w)[1 * H + 7] == w[1, 7]


def test_module_with_zero_sensor_or_disabled_leaves_the_base_output_unchanged():
    rng = np.random.default_rng(1)
    wk = {"obstacle": rng.normal(size=(3, H)), "tilt": rng.normal(size=(3, H))}
    diagram, motor, logs = build(
        base_weights=GAIT_WEIGHTS, modules=("obstacle", "tilt"), module_weights=wk
    )
    base_diagram, _, base_logs = build(base_weights=GAIT_WEIGHTS)
    _, base_raw, base_tgt = run(base_diagram, base_logs, 200)
    s = np.array([0.8, 0.0, 0.0, 0.5, 0.0, 0.0])

    def with_inputs(obstacle, tilt, enable_obstacle=None):
        def setup(root):
            ctx = motor.GetMyMutableContextFromRoot(root)
            if obstacle is not None:
                motor.set_sensor(ctx, "obstacle", obstacle)
            if tilt is not None:
                motor.set_sensor(ctx, "tilt", tilt)
            if enable_obstacle is not None:
                motor.set_enabled(ctx, "obstacle", enable_obstacle)

        return run(diagram, logs, 200, setup=setup)

    cases = [
        with_inputs(None, None),  # unconnected sensors
        with_inputs(np.zeros(6), np.zeros(6)),  # S = 0
        with_inputs(s, np.zeros(6), enable_obstacle=False),  # module disabled online
    ]
    for _, raw, tgt in cases:
        np.testing.assert_array_equal(raw, base_raw)
        np.testing.assert_array_equal(tgt, base_tgt)
    # Positive control: enabled with a non-zero sensor changes exactly the front legs.
    _, raw_on, _ = with_inputs(s, np.zeros(6), enable_obstacle=True)
    diff = np.abs(raw_on - base_raw).max(axis=1).reshape(6, 3)
    assert np.all(diff[[0, 3]] > 1e-3)
    assert np.all(diff[[1, 2, 4, 5]] == 0.0)


def test_module_adds_sensor_scaled_pattern():
    wk = np.random.default_rng(2).normal(size=(3, H))
    m = MotorLayer(
        base_weights=GAIT_WEIGHTS, modules=("tilt",), module_weights={"tilt": wk}, delayed_legs=()
    )
    ctx = m.CreateDefaultContext()
    p = np.random.default_rng(3).uniform(0, 1, H)
    m.kernels_input_port.FixValue(ctx, p)
    s = np.array([0.3, 0.3, 0.3, 0.0, 0.0, 0.0])
    m.set_sensor(ctx, "tilt", s)
    raw = m.raw_motor_output_port.Eval(ctx).reshape(6, 3)
    for leg in range(6):
        np.testing.assert_allclose(raw[leg], (GAIT_WEIGHTS + s[leg] * wk) @ p, rtol=1e-12)


def test_flip_and_limits_are_on_joint_targets_only():
    w = np.zeros((3, H))
    w[0] = 0.05  # BC ≈ Σ P_h · 0.05, large enough to reach the middle legs' ±22° limit
    w[1] = 0.5
    w[2] = 0.1  # FT > 0 is beyond the FT limit [−175°, 0]
    m = MotorLayer(base_weights=w * 10, delayed_legs=())
    ctx = m.CreateDefaultContext()
    m.kernels_input_port.FixValue(ctx, np.full(H, 0.1))
    raw = m.raw_motor_output_port.Eval(ctx)
    tgt = m.joint_targets_output_port.Eval(ctx)
    np.testing.assert_allclose(raw.reshape(6, 3), np.tile([1.0, 10.0, 2.0], (6, 1)))
    lim = np.array(morf_joint_limits())
    expected = np.clip(raw * np.array([1, 1, 1] * 3 + [-1, 1, 1] * 3), lim[:, 0], lim[:, 1])
    np.testing.assert_allclose(tgt, expected)
    assert tgt[3 * 4] == pytest.approx(-math.radians(22))  # right middle BC, flipped, clipped
    assert tgt[3 * 3] == pytest.approx(-math.radians(22))  # right front: [−22°, 110°]
    assert tgt[3 * 5] == pytest.approx(-1.0)  # right hind BC flipped, within [−110°, 22°]
    assert tgt[3 * 0] == pytest.approx(math.radians(22))  # left front: [−110°, 22°]


def test_reference_base_weights_reproduce_the_reference_joint_ranges(reference):
    job = read_reference_job(reference / "cpg_rbfn_framework" / "RL_job_base.json")
    diagram, _, logs = build(phi=0.015 * math.pi, base_weights=job.base_weights)
    _, raw, _ = run(diagram, logs, 700)
    raw = raw[:, 300:]  # after the CPG warm-up
    expected = {0: (-0.43, 0.43), 1: (1.74, 2.11), 2: (-0.59, -0.41)}
    for j, (lo, hi) in expected.items():
        values = raw[j::3]
        assert values.min() == pytest.approx(lo, abs=0.02)
        assert values.max() == pytest.approx(hi, abs=0.02)


def test_context_weight_sweep_matches_rebuilt_diagrams():
    rng = np.random.default_rng(4)
    sweep = [GAIT_WEIGHTS + rng.normal(0, 0.05, (3, H)) for _ in range(3)]
    modules = {"tilt": rng.normal(0, 0.1, (3, H))}
    diagram, motor, logs = build(modules=("tilt",))
    context = diagram.CreateDefaultContext()
    default = context.Clone()
    for w in sweep:
        context.SetTimeStateAndParametersFrom(default)

        def setup(root, w=w):
            ctx = motor.GetMyMutableContextFromRoot(root)
            motor.set_base_weights(ctx, w)
            motor.set_module_weights(ctx, "tilt", modules["tilt"])
            motor.set_sensor(ctx, "tilt", np.full(6, 0.2))

        swept = run(diagram, logs, 240, context=context, setup=setup)
        fresh_diagram, fresh_motor, fresh_logs = build(
            modules=("tilt",), base_weights=w, module_weights=modules
        )

        def fresh_setup(root, fresh_motor=fresh_motor):
            fresh_motor.set_sensor(
                fresh_motor.GetMyMutableContextFromRoot(root), "tilt", np.full(6, 0.2)
            )

        fresh = run(fresh_diagram, fresh_logs, 240, setup=fresh_setup)
        for a, b in zip(swept, fresh, strict=True):
            np.testing.assert_array_equal(a, b)


def test_bad_input_raises_value_error_naming_the_field():
    with pytest.raises(ValueError, match=r"num_kernels must be an integer in \[2, inf\]"):
        MotorLayer(num_kernels=1)
    with pytest.raises(ValueError, match=r"encoding must be one of .*'indirect'"):
        MotorLayer(encoding="centralised")
    with pytest.raises(ValueError, match=r"base_weights must have shape \(3, 20\) for indirect"):
        MotorLayer(base_weights=np.zeros((3, 19)))
    with pytest.raises(ValueError, match=r"module must be one of \['tilt'\]"):
        MotorLayer(modules=("tilt",), module_weights={"obstacle": np.zeros((3, H))})
    with pytest.raises(ValueError, match="module names must be unique"):
        MotorLayer(modules=("tilt", "tilt"))
    with pytest.raises(ValueError, match="reserved"):
        MotorLayer(modules=("kernels",))
    with pytest.raises(ValueError, match=r"num_legs must be an even integer"):
        MotorLayer(num_legs=5)
    with pytest.raises(ValueError, match=r"delayed_legs entry must be an integer in \[0, 5\]"):
        MotorLayer(delayed_legs=(6,))
    with pytest.raises(ValueError, match=r"joint_limits must have shape \(18, 2\)"):
        MotorLayer(joint_limits=np.zeros((6, 2)))
    m = MotorLayer(encoding="semi_indirect", modules=("obstacle",))
    ctx = m.CreateDefaultContext()
    with pytest.raises(ValueError, match=r"shape \(3, 3, 20\) for semi_indirect .* flat vector"):
        m.set_base_weights(ctx, np.zeros((3, H)))
    with pytest.raises(ValueError, match=r"obstacle weights must have shape \(3, 3, 20\)"):
        m.set_module_weights(ctx, "obstacle", np.zeros(60))
    with pytest.raises(ValueError, match=r"module must be one of \['obstacle'\], got 'tilt'"):
        m.set_module_weights(ctx, "tilt", np.zeros((3, 3, H)))
    with pytest.raises(ValueError, match=r"obstacle sensor must have shape \(6,\)"):
        m.set_sensor(ctx, "obstacle", np.zeros(3))
    with pytest.raises(ValueError, match=r"theta must have shape \(360,\)"):
        m.set_parameter_vector(ctx, np.zeros(180), parts=("base", "obstacle"))
    d = MotorLayer(encoding="direct")
    with pytest.raises(ValueError, match=r"shape \(6, 3, 20\) for direct"):
        d.set_base_weights(d.CreateDefaultContext(), np.zeros((3, 3, H)))
