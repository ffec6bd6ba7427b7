"""TrackingErrorAdapter: the fused tracking error + frequency adapter equals the pair."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from system_helpers import drive

from morf_drake.systems.frequency_adapter import FrequencyAdapter, TrackingErrorAdapter
from morf_drake.systems.signal import TrackingError

TOL = 0.0  # the same arithmetic in the same order: equal bit for bit


def _pair(kind, size, a, channels, **kw):
    builder = DiagramBuilder()
    te = builder.AddSystem(TrackingError(size, a, channels=channels))
    ad = builder.AddSystem(FrequencyAdapter("paper2_morf", kind=kind, **kw))
    builder.Connect(te.error_output_port, ad.tracking_error_input_port)
    builder.ExportInput(te.expected_input_port, "expected")
    builder.ExportInput(te.actual_input_port, "actual")
    for name, port in (
        ("phi", ad.phi_output_port),
        ("learner_state", ad.learner_state_output_port),
        ("raw_error", te.raw_error_output_port),
        ("latest_error", te.latest_error_output_port),
    ):
        builder.ExportOutput(port, name)
    return builder.Build()


def _ports(system):
    return [system.GetOutputPort(n) for n in ("phi", "learner_state", "raw_error", "latest_error")]


@pytest.mark.parametrize("kind", ["dil", "dl"])
def test_fused_law_equals_tracking_error_driving_the_adapter(kind):
    rng = np.random.default_rng(3)
    n, size = 600, 2
    # Errors far above and below the bias: φ meets both bounds (anti-windup acts).
    offset = np.concatenate([np.full(200, 0.4), np.full(200, 0.0), np.full(200, 0.1)])
    expected = rng.uniform(-0.5, 0.5, (n, size))
    noise = rng.normal(0.0, 0.05, (n, size)) * (offset[:, None] > 0)
    actual = expected + offset[:, None] + noise
    kw = dict(phi0=0.3, phi_min=0.05, phi_max=0.5, bias=0.03, start_delay_steps=7)
    pair = _pair(kind, size, 0.9, [0, 1], **kw)
    fused = TrackingErrorAdapter("paper2_morf", kind=kind, size=size, a=0.9, **kw)
    out = {}
    for name, system in (("pair", pair), ("fused", fused)):
        inputs = {system.GetInputPort("expected"): expected, system.GetInputPort("actual"): actual}
        out[name] = [
            drive(system, inputs, port, record=record)[0]
            for port in _ports(system)
            for record in ("before", "after")
        ]
    for want, have in zip(out["pair"], out["fused"], strict=True):
        np.testing.assert_allclose(have, want, rtol=0, atol=TOL)
    phi = out["fused"][1][:, 0]
    assert phi.min() == 0.05 and phi[399] > phi[199] + 0.05


def test_fused_law_with_channels_1_equals_the_pair_with_channels_1():
    """Only channel 1 of 2 is averaged: channel 0 (here with a large error) is ignored."""
    rng = np.random.default_rng(8)
    n, size = 300, 2
    expected = rng.uniform(-0.5, 0.5, (n, size))
    actual = expected + np.column_stack([np.full(n, 0.4), rng.normal(0.05, 0.02, n)])
    kw = dict(phi0=0.3, phi_min=0.05, phi_max=0.5, bias=0.03, start_delay_steps=3)
    results = {}
    for name, system in (
        ("pair", _pair("dil", size, 0.9, [1], **kw)),
        ("fused", TrackingErrorAdapter("paper2_morf", size=size, a=0.9, channels=[1], **kw)),
        ("both", TrackingErrorAdapter("paper2_morf", size=size, a=0.9, **kw)),
    ):
        inputs = {system.GetInputPort("expected"): expected, system.GetInputPort("actual"): actual}
        results[name] = [drive(system, inputs, port, record="after")[0] for port in _ports(system)]
    for want, have in zip(results["pair"], results["fused"], strict=True):
        np.testing.assert_array_equal(have, want)
    # Channel 0 would change the raw error: the comparison can tell the channels apart.
    raw_fused, raw_both = results["fused"][2][:, 0], results["both"][2][:, 0]
    assert raw_both.mean() > raw_fused.mean() + 0.1


def test_setters_reach_the_fused_law_and_phi_follows_phi0_at_once():
    fused = TrackingErrorAdapter("paper2_morf", phi0=0.3, phi_max=0.6, bias=0.03)
    ctx = fused.CreateDefaultContext()
    assert fused.get_phi(ctx) == 0.3 and fused.get_a(ctx) == 0.996
    fused.set_phi0(ctx, 0.4)
    assert fused.get_phi(ctx) == 0.4
    fused.set_phi_bounds(ctx, 0.1, 0.45)
    assert fused.get_phi(ctx) == 0.4 and fused.get_phi_bounds(ctx) == (0.1, 0.45)
    fused.set_a(ctx, 0.5)
    fused.set_bias(ctx, 0.0)
    fused.expected_input_port.FixValue(ctx, [0.2])
    fused.actual_input_port.FixValue(ctx, [0.0])
    ctx.SetDiscreteState(fused.EvalUniquePeriodicDiscreteUpdate(ctx))
    # raw 0.2, ε = 0.5·0 + 0.5·0.2; the learner stepped on e = 0.1 (bias 0).
    assert fused.raw_error_output_port.Eval(ctx)[0] == pytest.approx(0.2)
    assert fused.latest_error_output_port.Eval(ctx)[0] == pytest.approx(0.1)
    assert fused.get_phi(ctx) < 0.4
    fused.reset(ctx)
    assert fused.get_phi(ctx) == 0.4
    np.testing.assert_array_equal(fused.learner_state_output_port.Eval(ctx), 0.0)
    with pytest.raises(ValueError, match="a"):
        fused.set_a(ctx, 1.0)


def test_scenarios_with_the_forward_model_error_and_a_learner_use_the_fused_law():
    from morf_drake.build import build_scenario
    from morf_drake.paths import scenarios_dir
    from morf_drake.scenario import load_scenario

    sc = load_scenario(scenarios_dir() / "quickstart.yaml", ["duration=1"])
    built = build_scenario(sc)
    fused = built.adapter
    assert isinstance(fused, TrackingErrorAdapter) and built.tracking_error is fused
    assert fused.kind == "dil" and fused.get_phi(fused.CreateDefaultContext()) == 0.45
    assert {"tracking_error", "tracking_error_filtered", "phi"} <= set(built.columns)
    # A separately filtered signal keeps the pair (the fused law has no signal filter).
    filtered = load_scenario(
        scenarios_dir() / "quickstart.yaml",
        ["duration=1", "controller.tracking_error.signal_filter=0.9"],
    )
    pair = build_scenario(filtered)
    assert isinstance(pair.adapter, FrequencyAdapter)
    assert isinstance(pair.tracking_error, TrackingError)
