"""The C++ (SymbolicVectorSystem) mechanisms equal their numpy laws on recorded trajectories.

Each system is stepped by hand with a varying input sequence (random, seeded)
and compared, step by step, with the pure-numpy law it replaced: within
1e-12 over hundreds of steps (the expressions group some sums differently,
so the last digit may differ).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from system_helpers import drive, update

from morf_drake.systems.afdc import PARAMETER_NAMES, AfdcOscillator, afdc_step
from morf_drake.systems.frequency_adapter import FrequencyAdapter
from morf_drake.systems.learners import LearnerParameters, dual_learner_step
from morf_drake.systems.signal import TrackingError, lpf_step
from morf_drake.systems.so2 import SO2Oscillator, so2_step

TOL = 1e-12


def test_so2_with_a_varying_phi_equals_so2_step():
    rng = np.random.default_rng(7)
    phi = rng.uniform(0.05, 0.6, 600)
    cpg = SO2Oscillator(phi=0.3, alpha=1.07, initial_state=(0.15, -0.05), phi_input=True)
    got, _ = drive(cpg, {cpg.phi_input_port: phi}, cpg.cpg_output_port, record="after")
    o = np.array([0.15, -0.05])
    for k in range(len(phi)):
        o = so2_step(o, phi[k], 1.07)
        np.testing.assert_allclose(got[k], o, rtol=0, atol=TOL)


def test_so2_parameters_and_state_setters_reach_the_law():
    cpg = SO2Oscillator(phi=0.2)
    ctx = cpg.CreateDefaultContext()
    cpg.set_phi(ctx, 0.4)
    cpg.set_alpha(ctx, 1.2)
    cpg.set_state(ctx, [0.1, 0.3])
    np.testing.assert_array_equal(cpg.cpg_output_port.Eval(ctx), [0.1, 0.3])
    update(cpg, ctx, 3)
    o = np.array([0.1, 0.3])
    for _ in range(3):
        o = so2_step(o, 0.4, 1.2)
    np.testing.assert_allclose(cpg.get_state(ctx), o, rtol=0, atol=TOL)
    np.testing.assert_allclose(cpg.cpg_output_port.Eval(ctx), o, rtol=0, atol=TOL)


def _adapter_reference(errors, params, kind, phi0, lo, hi, bias, delay):
    """The frequency adapter's update as it was written in Python (per step: φ, state)."""
    coeffs = params.coefficients()
    use_integral = kind == "dil"
    xf = xs = integral = 0.0
    out = []
    for n, eps in enumerate(errors):
        if n >= delay:
            e = eps - bias
            fast, slow, new_integral = dual_learner_step(
                xf, xs, integral, e, coeffs, use_integral=use_integral
            )
            phi = phi0 - (fast + slow)
            if use_integral and ((phi < lo and e > 0.0) or (phi > hi and e < 0.0)):
                a_f, a_s, b_f, b_s, c_f, c_s = coeffs
                fast = a_f * xf + b_f * e + c_f * integral
                slow = a_s * xs + b_s * e + c_s * integral
                new_integral = integral
            xf, xs, integral = fast, slow, new_integral
        out.append([min(max(phi0 - (xf + xs), lo), hi), xf, xs, integral])
    return np.array(out)


@pytest.mark.parametrize("kind", ["dil", "dl"])
def test_frequency_adapter_equals_the_python_law_with_windup_and_delay(kind):
    rng = np.random.default_rng(11)
    # Errors well above and below the bias: φ hits both bounds (anti-windup active).
    errors = np.concatenate([rng.uniform(0.1, 0.3, 200), rng.uniform(-0.3, -0.1, 200)])
    errors = np.concatenate([errors, rng.normal(0.02, 0.05, 200)])
    params = LearnerParameters.named("paper2_morf")
    lo, hi, phi0, bias, delay = 0.1, 0.5, 0.3, 0.02, 25
    adapter = FrequencyAdapter(
        params,
        kind=kind,
        phi0=phi0,
        phi_min=lo,
        phi_max=hi,
        bias=bias,
        start_delay_steps=delay,
    )
    ports = [adapter.phi_output_port, adapter.learner_state_output_port]
    inputs = {adapter.tracking_error_input_port: errors}
    got, _ = drive(adapter, inputs, ports[0], record="after")
    state, _ = drive(adapter, inputs, ports[1], record="after")
    want = _adapter_reference(errors, params, kind, phi0, lo, hi, bias, delay)
    assert want[:, 0].min() == lo and want[:, 0].max() == hi  # both bounds reached
    np.testing.assert_allclose(got[:, 0], want[:, 0], rtol=0, atol=TOL)
    np.testing.assert_allclose(state, want[:, 1:], rtol=0, atol=TOL)
    if kind == "dl":
        assert np.all(state[:, 2] == 0.0)


def test_frequency_adapter_context_setters_reach_the_law():
    adapter = FrequencyAdapter("paper5", phi0=0.2)
    ctx = adapter.CreateDefaultContext()
    adapter.set_bias(ctx, -0.05)
    adapter.set_phi_bounds(ctx, 0.05, 0.9)
    adapter.set_phi0(ctx, 0.4)
    adapter.set_start_delay_steps(ctx, 3)
    adapter.set_learner_parameters(ctx, "paper1")
    assert adapter.get_phi(ctx) == 0.4
    errors = np.full(40, 0.01)
    got, _ = drive(
        adapter,
        {adapter.tracking_error_input_port: errors},
        adapter.phi_output_port,
        ctx,
        record="after",
    )
    want = _adapter_reference(
        errors, LearnerParameters.named("paper1"), "dil", 0.4, 0.05, 0.9, -0.05, 3
    )
    np.testing.assert_allclose(got[:, 0], want[:, 0], rtol=0, atol=TOL)
    adapter.reset(ctx)
    assert adapter.get_phi(ctx) == 0.4


@pytest.mark.parametrize("form", ["homeostatic", "thesis", "lab"])
def test_afdc_equals_afdc_step(form):
    rng = np.random.default_rng(5)
    t = np.arange(500)
    p_in = 0.4 * np.sin(0.25 * t) + 0.05 * rng.normal(size=t.size)
    afdc = AfdcOscillator(0.3, form=form, phase_shift=0.6, input_phase=math.pi)
    ports = [afdc.cpg_output_port, afdc.phi_output_port, afdc.coupling_output_port]
    inputs = {afdc.perturbation_input_port: p_in}
    cpg, ctx = drive(afdc, inputs, ports[0], record="after")
    phi, _ = drive(afdc, inputs, ports[1], record="after")
    coupling, _ = drive(afdc, inputs, ports[2], record="after")
    q = np.array([afdc.get_parameter(ctx, n) for n in PARAMETER_NAMES])
    params = afdc.parameters
    o = np.array([0.2012, 0.0, 0.0])
    ph = 0.3
    w = np.array([params.beta_init, params.gamma_init, params.epsilon_init])
    # The lab set's ε runs away (see AFDC_FORMS), which amplifies rounding
    # differences beyond 1e-12 within 200 steps: it is compared step by step
    # from the system's own state (below) only.
    steps = 0 if form == "lab" else t.size
    for k in range(steps):
        o, ph, w = afdc_step(o, ph, w, p_in[k], q)
        np.testing.assert_allclose(cpg[k], o[:2], rtol=0, atol=TOL)
        np.testing.assert_allclose(phi[k, 0], ph, rtol=0, atol=TOL)
        np.testing.assert_allclose(coupling[k], w, rtol=0, atol=TOL)
    fresh = afdc.CreateDefaultContext()
    for k in range(t.size):
        x = afdc._law.get_state(afdc, fresh)
        afdc.perturbation_input_port.FixValue(fresh, [p_in[k]])
        update(afdc, fresh)
        o, ph, w = afdc_step(x[:3], x[3], x[4:], p_in[k], q)
        np.testing.assert_allclose(
            afdc._law.get_state(afdc, fresh), [*o, ph, *w], rtol=1e-13, atol=TOL
        )


def test_afdc_state_setters_reach_the_law():
    afdc = AfdcOscillator(0.3)
    ctx = afdc.CreateDefaultContext()
    afdc.set_phi(ctx, 0.2)
    afdc.set_state(ctx, [0.1, -0.1])
    afdc.set_coupling(ctx, [0.01, 0.2, 0.7])
    afdc.set_phase_shift(ctx, 0.3)
    assert afdc.get_phi(ctx) == 0.2
    np.testing.assert_array_equal(afdc.cpg_output_port.Eval(ctx), [0.1, -0.1])
    np.testing.assert_array_equal(afdc.coupling_output_port.Eval(ctx), [0.01, 0.2, 0.7])
    got, _ = drive(
        afdc, {afdc.perturbation_input_port: [0.3]}, afdc.phi_output_port, ctx, record="after"
    )
    q = np.array([afdc.get_parameter(ctx, n) for n in PARAMETER_NAMES])
    _, ph, _ = afdc_step(np.array([0.1, -0.1, 0.0]), 0.2, np.array([0.01, 0.2, 0.7]), 0.3, q)
    assert got[0, 0] == pytest.approx(ph, abs=TOL)


def test_tracking_error_equals_the_filtered_mean_of_three_channels():
    rng = np.random.default_rng(2)
    n = 300
    expected, actual = rng.normal(size=(n, 4)), rng.normal(size=(n, 4))
    te = TrackingError(size=4, a=0.97, channels=[0, 2, 3])
    inputs = {te.expected_input_port: expected, te.actual_input_port: actual}
    got, _ = drive(te, inputs, te.error_output_port, record="before")
    eps = 0.0
    for k in range(n):
        raw = float(np.mean(np.abs(expected[k, [0, 2, 3]] - actual[k, [0, 2, 3]])))
        eps = lpf_step(eps, raw, 0.97)
        assert got[k, 0] == pytest.approx(eps, abs=TOL)


def test_a_fused_discrete_law_refuses_a_non_zero_initial_state():
    """The fused form's SymbolicVectorSystem starts from zero: a non-zero ``initial`` raises."""
    from pydrake.symbolic import Variable
    from pydrake.systems.framework import DiagramBuilder

    from morf_drake.systems.symbolic import DiscreteLaw

    x, u = Variable("x"), Variable("u")
    builder = DiagramBuilder()
    with pytest.raises(ValueError, match="fused form starts from zero state"):
        DiscreteLaw(builder, "law", [x], [0.5], [[u]], [x + u], 0.1, outputs=[x])
    # Zero is accepted and the law runs from it.
    law = DiscreteLaw(builder, "ok", [x], [0.0], [[u]], [x + u], 0.1, outputs=[2 * x])
    builder.ExportInput(law.law.get_input_port(), "u")
    builder.ExportOutput(law.output_port, "y")
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    diagram.get_input_port().FixValue(ctx, [1.0])
    assert diagram.get_output_port().Eval(ctx)[0] == 0.0
