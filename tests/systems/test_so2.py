"""SO(2) oscillator (SPEC 2.1): frequency, amplitude, phase, φ input, sweeps, errors."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from morf_drake.measures import measure_amplitude, measure_frequency, phase_lag, upward_crossings
from morf_drake.simulation import run_and_collect
from morf_drake.systems.so2 import SO2Oscillator
from morf_drake.timing import CONTROL_PERIOD, phi_to_hz


def _build(phi=0.05, alpha=1.01, phi_input=False):
    b = DiagramBuilder()
    cpg = b.AddSystem(SO2Oscillator(phi=phi, alpha=alpha, phi_input=phi_input))
    src = None
    if phi_input:
        src = b.AddSystem(ConstantVectorSource([phi]))
        b.Connect(src.get_output_port(), cpg.phi_input_port)
    log = LogVectorOutput(cpg.cpg_output_port, b, CONTROL_PERIOD)
    return b.Build(), cpg, src, log


def _run(diagram, log, t_end):
    r = run_and_collect(diagram, {"cpg": log}, t_end)
    return r["t"], r["cpg"]


def _steady(phi, alpha=1.01):
    """Settle ≥ 20 s and ≥ 5 periods, then measure over ≥ 10 periods."""
    f0 = phi_to_hz(phi)
    t_settle = max(20.0, 5.0 / f0)
    diagram, _, _, log = _build(phi, alpha)
    t, y = _run(diagram, log, t_settle + 10.0 / f0)
    m = t >= t_settle
    return t[m], y[:, m], f0


@pytest.mark.parametrize("phi", [0.01 * math.pi, 0.05, 0.1, 0.2, 0.27, 0.35])
def test_frequency_follows_phi(phi):
    t, y, f0 = _steady(phi)
    f = measure_frequency(t, y[0])
    assert abs(f - f0) / f0 < 0.01, f"phi={phi}: measured {f:.4f} Hz, expected {f0:.4f} Hz"


@pytest.mark.parametrize("phi", [0.01 * math.pi, 0.1, 0.35])
def test_amplitude_and_quadrature(phi):
    t, y, f0 = _steady(phi)
    for i in (0, 1):
        assert measure_amplitude(y[i]) == pytest.approx(0.198, abs=0.005)
    f = measure_frequency(t, y[0])
    # With W = α[[cos, sin], [−sin, cos]] (thesis eq. 4) o1 leads o0: o0 lags o1 by π/2.
    lag = phase_lag(t, y[1], y[0], f)
    assert lag == pytest.approx(math.pi / 2, abs=0.05)


def _describing_function_amplitude(alpha):
    """Limit-cycle amplitude A predicted by harmonic balance, independent of the system.

    Each neuron sees a near-sinusoid of amplitude αA through tanh; the cycle
    keeps its size where the describing function N of tanh gives
    α · N(αA) = 1, N(a) = (1/π a) ∫₀^{2π} tanh(a sin θ) sin θ dθ.
    """
    theta = np.linspace(0.0, 2 * math.pi, 4000, endpoint=False)

    def gain(a):
        return 2.0 * np.mean(np.tanh(a * np.sin(theta)) * np.sin(theta)) / a

    lo, hi = 1e-4, 5.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if alpha * gain(alpha * mid) > 1.0 else (lo, mid)
    return lo


@pytest.mark.parametrize("alpha, amplitude", [(1.01, 0.198), (1.05, 0.424), (1.2, 0.724)])
def test_alpha_sets_the_amplitude(alpha, amplitude):
    t, y, f0 = _steady(0.1, alpha)
    for i in (0, 1):
        # Measured on this system (literal), and within 2 % of harmonic balance
        # (its error grows with the nonlinearity: 0.3 % at 1.01, 1.4 % at 1.05).
        assert measure_amplitude(y[i]) == pytest.approx(amplitude, abs=0.003)
        assert measure_amplitude(y[i]) == pytest.approx(
            _describing_function_amplitude(alpha), rel=0.02 if alpha < 1.1 else 0.07
        )
    if alpha < 1.1:
        # The frequency stays near φ/(2π)·60 Hz (at α = 1.2 the squashed cycle
        # runs ≈ 30 % slower).
        assert measure_frequency(t, y[0]) == pytest.approx(f0, rel=0.03)


def test_phi_input_changes_frequency_within_one_period():
    phi1, phi2 = 0.05, 0.2
    diagram, cpg, src, log = _build(phi1, phi_input=True)
    sim = Simulator(diagram)
    t_switch = 20.0
    sim.AdvanceTo(t_switch)
    src_ctx = src.GetMyMutableContextFromRoot(sim.get_mutable_context())
    src.get_mutable_source_value(src_ctx).SetFromVector([phi2])
    sim.AdvanceTo(t_switch + 10.0)
    data = log.FindLog(sim.get_context())
    t, y = data.sample_times(), data.data()[0]
    c = upward_crossings(t, y, 0.0)
    before = np.diff(c[(c > t_switch - 8.0) & (c < t_switch)])
    after = np.diff(c[c > t_switch])
    assert np.allclose(before, 1.0 / phi_to_hz(phi1), rtol=0.01)
    # The first full period after the switch already has the new frequency.
    assert c[c > t_switch][0] - t_switch < 1.0 / phi_to_hz(phi1)
    assert after[0] == pytest.approx(1.0 / phi_to_hz(phi2), rel=0.02)
    assert np.allclose(after, 1.0 / phi_to_hz(phi2), rtol=0.02)


def test_context_sweep_matches_rebuilt_diagram():
    diagram, cpg, _, log = _build(0.05, 1.01)
    sim = Simulator(diagram)
    amplitudes = {}
    for phi, alpha in [(0.1, 1.01), (0.2, 1.05), (0.05, 1.2), (0.2, 1.01)]:
        ctx = sim.get_mutable_context()
        ctx.SetTimeStateAndParametersFrom(diagram.CreateDefaultContext())
        sub = cpg.GetMyMutableContextFromRoot(ctx)
        cpg.set_phi(sub, phi)
        cpg.set_alpha(sub, alpha)
        log.FindMutableLog(ctx).Clear()
        sim.Initialize()
        sim.AdvanceTo(5.0)
        swept = log.FindLog(ctx).data().copy()

        d2, _, _, log2 = _build(phi, alpha)
        _, fresh = _run(d2, log2, 5.0)
        assert swept.shape == fresh.shape
        assert np.array_equal(swept, fresh), f"phi={phi}, alpha={alpha}"
        amplitudes[phi, alpha] = measure_amplitude(swept[0, swept.shape[1] // 2 :])
    # The swept α took effect: at the same φ, α = 1.05 more than doubles the
    # amplitude of α = 1.01 (≈ 0.42 vs ≈ 0.198); at φ = 0.05 α = 1.2 is so
    # strong that the network stops at a fixed point instead of oscillating.
    assert amplitudes[0.1, 1.01] == pytest.approx(0.198, abs=0.005)
    assert amplitudes[0.2, 1.01] == pytest.approx(0.198, abs=0.005)
    assert amplitudes[0.2, 1.05] > 2.0 * amplitudes[0.2, 1.01]
    assert amplitudes[0.05, 1.2] < 1e-3


@pytest.mark.parametrize("phi", [0.0, -0.1, math.pi, 4.0])
def test_bad_phi_raises(phi):
    with pytest.raises(ValueError, match=r"phi must be in \(0, 3\.14159\)"):
        SO2Oscillator(phi=phi)
    cpg = SO2Oscillator()
    with pytest.raises(ValueError, match=r"phi must be in \(0, 3\.14159\)"):
        cpg.set_phi(cpg.CreateDefaultContext(), phi)


@pytest.mark.parametrize("alpha", [0.0, -1.0])
def test_bad_alpha_raises(alpha):
    with pytest.raises(ValueError, match=r"alpha must be in \(0, inf\)"):
        SO2Oscillator(alpha=alpha)
    cpg = SO2Oscillator()
    with pytest.raises(ValueError, match=r"alpha must be in \(0, inf\)"):
        cpg.set_alpha(cpg.CreateDefaultContext(), alpha)


@pytest.mark.parametrize("x0", [(0.2,), (0.2, 0.0, 0.0), [[0.2, 0.0]]])
def test_bad_initial_state_raises(x0):
    with pytest.raises(ValueError, match=r"initial_state must have shape \(2,\)"):
        SO2Oscillator(initial_state=x0)


def test_bad_period_raises():
    with pytest.raises(ValueError, match=r"period must be in \(0, inf\)"):
        SO2Oscillator(period=-CONTROL_PERIOD)
