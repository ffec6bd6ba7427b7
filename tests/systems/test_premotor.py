"""RBF premotor layer (SPEC 2.6)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from morf_drake.simulation import collect_logs
from morf_drake.systems.premotor import (
    HalfPeriodDelay,
    RbfLayer,
    compute_rbf_centres,
    rbf_activations,
    so2_limit_cycle,
)
from morf_drake.systems.so2 import SO2Oscillator, so2_step
from morf_drake.timing import CONTROL_PERIOD


def test_limit_cycle_period_matches_frequency_rule():
    # f ≈ φ/(2π)·60 Hz → T ≈ 2π/φ steps (SPEC 1); the nonlinearity adds < 1 %.
    for phi in (0.015 * math.pi, 0.02 * math.pi, 0.05 * math.pi):
        period, orbit = so2_limit_cycle(phi)
        assert period == pytest.approx(2 * math.pi / phi, rel=0.01)
        radius = np.hypot(orbit[:, 0], orbit[:, 1])
        assert radius.mean() == pytest.approx(0.198, abs=0.003)


def test_centres_lie_on_the_limit_cycle_evenly_in_time():
    phi = 0.02 * math.pi
    centres = compute_rbf_centres(20, phi)
    assert centres.shape == (20, 2)
    period, orbit = so2_limit_cycle(phi)
    # On the cycle: every centre is within 1e-3 of some orbit sample's curve.
    dist = np.min(np.linalg.norm(orbit[:, None, :] - centres[None, :, :], axis=2), axis=0)
    step_len = 0.198 * phi  # distance between consecutive orbit samples
    assert np.all(dist < 0.6 * step_len)
    # Evenly in time: stepping the map T/H ≈ 5 steps from centre h lands near h+1.
    steps = period / 20
    n = int(round(steps))
    for h in range(20):
        o = centres[h]
        for _ in range(n):
            o = so2_step(o, phi, 1.01)
        target = centres[(h + 1) % 20]
        assert np.linalg.norm(o - target) < (abs(steps - n) + 0.1) * step_len
    # First centre at the upward zero crossing of o1, where o0 is at its minimum.
    assert centres[0, 1] == pytest.approx(0.0, abs=1e-3)
    assert centres[0, 0] < -0.19


def test_rbf_layer_output_peaks_at_its_centre():
    rbf = RbfLayer()
    ctx = rbf.CreateDefaultContext()
    c = rbf.centres
    for h in (0, 7, 13):
        rbf.cpg_input_port.FixValue(ctx, c[h])
        p = rbf.kernels_output_port.Eval(ctx)
        assert p.shape == (20,)
        assert np.argmax(p) == h
        assert p[h] == pytest.approx(1.0)
        np.testing.assert_allclose(p, rbf_activations(c[h], c, 0.04))
        # The delayed output is the activation at −o: the kernel half a cycle away.
        pd = rbf.kernels_delayed_output_port.Eval(ctx)
        assert np.argmax(pd) == (h + 10) % 20


def test_sigma2_and_centres_are_context_parameters():
    rbf = RbfLayer(num_kernels=10)
    ctx = rbf.CreateDefaultContext()
    o = np.array([0.1, 0.05])
    rbf.cpg_input_port.FixValue(ctx, o)
    p_default = rbf.kernels_output_port.Eval(ctx).copy()
    rbf.set_sigma2(ctx, 0.01)
    p_narrow = rbf.kernels_output_port.Eval(ctx)
    np.testing.assert_allclose(p_narrow, p_default**4, rtol=1e-12)
    assert rbf.get_sigma2(ctx) == 0.01
    rbf.set_centres(ctx, np.zeros((10, 2)))
    np.testing.assert_allclose(
        rbf.kernels_output_port.Eval(ctx), np.exp(-(o @ o) / 0.01) * np.ones(10)
    )


def test_rbf_bad_input_raises_value_error_naming_the_field():
    with pytest.raises(ValueError, match=r"num_kernels must be an integer in \[2, inf\]"):
        RbfLayer(num_kernels=1)
    with pytest.raises(ValueError, match=r"sigma2 must be in \(0, inf\)"):
        RbfLayer(sigma2=0.0)
    with pytest.raises(ValueError, match=r"sigma2 must be in \(0, inf\)"):
        RbfLayer(sigma2=-0.04)
    with pytest.raises(ValueError, match=r"centres must have shape \(20, 2\)"):
        RbfLayer(centres=np.zeros((19, 2)))
    with pytest.raises(ValueError, match=r"phi must be in \(0, 3.14159\)"):
        compute_rbf_centres(20, phi=0.0)
    with pytest.raises(ValueError, match="does not oscillate"):
        so2_limit_cycle(0.02 * math.pi, alpha=0.9)
    rbf = RbfLayer()
    ctx = rbf.CreateDefaultContext()
    with pytest.raises(ValueError, match="sigma2"):
        rbf.set_sigma2(ctx, 0.0)


def _delay_run(phi, steps):
    b = DiagramBuilder()
    cpg = b.AddSystem(SO2Oscillator(phi=phi))
    delay = b.AddSystem(HalfPeriodDelay())
    b.Connect(cpg.cpg_output_port, delay.cpg_input_port)
    logs = {
        "cpg": LogVectorOutput(cpg.cpg_output_port, b, CONTROL_PERIOD),
        "delayed": LogVectorOutput(delay.cpg_delayed_output_port, b, CONTROL_PERIOD),
    }
    sim = Simulator(b.Build())
    sim.AdvanceTo(steps * CONTROL_PERIOD)
    r = collect_logs(sim, logs)
    d = delay.get_delay(delay.GetMyContextFromRoot(sim.get_context()))
    return d, [r["cpg"], r["delayed"]]


def test_half_period_delay_line_tracks_the_period_and_matches_the_mirror():
    d, (o, od) = _delay_run(0.015 * math.pi, 600)
    period, _ = so2_limit_cycle(0.015 * math.pi)
    assert abs(d - period / 2) <= 1.0
    # Exactly the CPG output d steps earlier (after the first two maxima).
    np.testing.assert_array_equal(od[:, 400:], o[:, 400 - d : o.shape[1] - d])
    # Half a period away is −o on the SO(2) cycle, within the integer rounding.
    assert np.max(np.abs(od[:, 400:] + o[:, 400:])) < 0.198 * 0.015 * math.pi * 1.0
    d_fast, _ = _delay_run(0.03 * math.pi, 300)
    assert abs(d_fast - period / 4) <= 1.0


def test_kept_orbits_and_centres_are_handed_out_as_copies():
    """The limit cycle and the centres are computed once per argument set; callers own theirs."""
    period, orbit = so2_limit_cycle(0.05 * np.pi)
    first = orbit.copy()
    orbit[:] = 9.0
    assert so2_limit_cycle(0.05 * np.pi)[1] == pytest.approx(first)
    assert so2_limit_cycle(0.05 * np.pi)[0] == period
    centres = compute_rbf_centres(20, 0.05 * np.pi)
    kept = centres.copy()
    centres[:] = 0.0
    assert np.array_equal(compute_rbf_centres(20, 0.05 * np.pi), kept)
    # Another φ is another orbit: the cache is per argument set.
    assert not np.array_equal(compute_rbf_centres(20, 0.02 * np.pi), kept)
