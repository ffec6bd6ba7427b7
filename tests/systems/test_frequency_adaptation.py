"""Frequency adaptation with the DL/DIL on a speed-limited joint (SPEC 2.2–2.4)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from morf_drake.measures import settling_time
from morf_drake.systems.frequency_adapter import FrequencyAdapter
from morf_drake.systems.learners import LearnerParameters
from morf_drake.systems.toy_plants import (
    RateLimitedJoint,
    build_rate_limited_loop,
    commanded_speed_limit_phi,
)
from morf_drake.timing import CONTROL_PERIOD, phi_to_hz

V = 3.0  # rad/s: a 0.3 rad command outruns the joint above φ ≈ 0.167 (1.6 Hz)


class Loop:
    """One built loop; each run resets the Context (no rebuilding)."""

    def __init__(self, **kwargs):
        self.h = build_rate_limited_loop(max_speed=V, **kwargs)
        self.sim = Simulator(self.h.diagram)
        self.ctx = self.sim.get_mutable_context()

    def run(self, phi0, segments, edit=None):
        """``segments``: [(duration s, max speed rad/s)]; returns t, φ, ε."""
        h, ctx = self.h, self.ctx
        h.diagram.SetDefaultContext(ctx)
        ctx.SetTime(0.0)
        h.phi_log.FindLog(ctx).Clear()
        h.error_log.FindLog(ctx).Clear()
        h.adapter.set_phi0(h.adapter.GetMyMutableContextFromRoot(ctx), phi0)
        if edit is not None:
            edit(h, ctx)
        self.sim.Initialize()
        plant_ctx = h.plant.GetMyMutableContextFromRoot(ctx)
        t_end = 0.0
        for duration, v in segments:
            h.plant.set_max_speed(plant_ctx, v)
            t_end += duration
            self.sim.AdvanceTo(t_end)
        phi = h.phi_log.FindLog(ctx)
        # Copies: the log's arrays are reused by the next run.
        return (
            phi.sample_times().copy(),
            phi.data()[0].copy(),
            h.error_log.FindLog(ctx).data()[0].copy(),
        )


@pytest.fixture(scope="module")
def dil_loop():
    return Loop(kind="dil", parameters="paper5")


def test_dil_converges_to_one_phi_from_six_starts(dil_loop):
    beta = LearnerParameters.named("paper5").bias
    ends, errors = [], []
    for phi0 in np.linspace(0.05, 0.5, 6):
        t, phi, eps = dil_loop.run(phi0, [(120.0, V)])
        assert phi[0] == pytest.approx(phi0)
        last10 = phi[t >= 110.0]
        assert np.ptp(last10) < 0.01 * last10.mean(), f"φ still moving from φ0={phi0}"
        ends.append(phi[-1])
        errors.append(eps[-1])
    ends = np.array(ends)
    spread = np.ptp(ends) / ends.mean()
    phi_star = ends.mean()
    print(f"\nφ* = {phi_star:.4f} ({phi_to_hz(phi_star):.2f} Hz), spread {100 * spread:.3f} %")
    assert spread < 0.02
    # The tracking error sits at the bias ...
    np.testing.assert_allclose(errors, beta, rtol=0.05)
    # ... just above the frequency at which the command outruns the joint.
    limit = commanded_speed_limit_phi(V)
    assert limit < phi_star < 1.5 * limit


def test_phi_falls_when_the_joint_slows_and_returns_after(dil_loop):
    def settle(name, set_name):
        loop = dil_loop if set_name == "paper5" else Loop(kind="dil", parameters=set_name)
        t, phi, _ = loop.run(0.2, [(40.0, V), (50.0, 0.7 * V), (60.0, V)])
        before, low, after = phi[t < 40.0][-1], phi[t < 90.0][-1], phi[-1]
        seg_low = (t >= 40.0) & (t < 90.0)
        seg_up = t >= 90.0
        s_down = settling_time(t[seg_low], phi[seg_low], low, 0.02 * low) - 40.0
        s_up = settling_time(t[seg_up], phi[seg_up], after, 0.02 * after) - 90.0
        print(
            f"\n{name}: φ* {before:.4f} → {low:.4f} (v −30 %) → {after:.4f}; "
            f"2 % settling {s_down:.1f} s down, {s_up:.1f} s up"
        )
        return before, low, after, s_down, s_up

    before, low, after, s_down, s_up = settle("DIL Paper V", "paper5")
    assert 0.6 < low / before < 0.8  # φ* scales with the speed limit
    assert after == pytest.approx(before, rel=0.02)
    assert s_down < 40.0 and s_up < 50.0  # settled within its segment
    # The faster Paper II set adapts within seconds (thesis: ≈ 5 s on MORF).
    *_, s_down2, s_up2 = settle("DIL Paper II", "paper2_morf")
    assert s_down2 < s_down and s_up2 < s_up
    assert s_down2 < 10.0 and s_up2 < 10.0


def test_dl_started_above_keeps_a_larger_tracking_error_than_dil(dil_loop):
    beta = LearnerParameters.named("paper5").bias
    _, phi_dil, eps_dil = dil_loop.run(0.4, [(120.0, V)])
    _, phi_dl, eps_dl = Loop(kind="dl", parameters="paper5").run(0.4, [(120.0, V)])
    print(
        f"\nfrom φ0 = 0.4: DIL ε−β = {eps_dil[-1] - beta:+.4f}, DL ε−β = {eps_dl[-1] - beta:+.4f}"
    )
    assert abs(eps_dl[-1] - beta) > 5 * abs(eps_dil[-1] - beta)
    assert phi_dl[-1] > phi_dil[-1]  # the DL stays too fast


def test_sweeping_the_bias_in_the_context_equals_rebuilding(dil_loop):
    for bias in (0.01, 0.04):
        swept = dil_loop.run(
            0.3,
            [(15.0, V)],
            edit=lambda h, c, b=bias: h.adapter.set_bias(
                h.adapter.GetMyMutableContextFromRoot(c), b
            ),
        )
        rebuilt = Loop(kind="dil", parameters="paper5", bias=bias).run(0.3, [(15.0, V)])
        for a, b in zip(swept, rebuilt, strict=True):
            np.testing.assert_array_equal(a, b)
    default = dil_loop.run(0.3, [(15.0, V)])
    assert not np.array_equal(default[1], swept[1])


def test_delayed_start_holds_phi0(dil_loop):
    t, phi, _ = dil_loop.run(
        0.3,
        [(5.0, V)],
        edit=lambda h, c: h.adapter.set_start_delay_steps(
            h.adapter.GetMyMutableContextFromRoot(c), 150
        ),
    )
    steps = np.round(t / CONTROL_PERIOD).astype(int)
    # A sample shows the state before that step's update: 150 held updates
    # (steps 0..149) keep φ0, the update of step 150 is the first to learn.
    assert np.all(phi[steps <= 150] == 0.3)
    assert phi[steps == 151][0] < 0.3
    assert phi[-1] < 0.3  # adapting down afterwards (0.3 is too fast for the joint)


def test_anti_windup_at_the_floor_and_recovery():
    loop = Loop(kind="dil", parameters="paper5", phi_min=0.03)
    lstate = []

    t, phi, _ = loop.run(0.2, [(30.0, 0.05)])  # nearly blocked joint
    adapter_ctx = loop.h.adapter.GetMyContextFromRoot(loop.ctx)
    lstate.append(loop.h.adapter.learner_state_output_port.Eval(adapter_ctx).copy())
    loop.sim.AdvanceTo(40.0)
    lstate.append(loop.h.adapter.learner_state_output_port.Eval(adapter_ctx).copy())
    assert phi[-1] == pytest.approx(0.03)
    assert lstate[1][2] == pytest.approx(lstate[0][2], rel=1e-9)  # integral frozen
    # Free the joint again: φ leaves the floor and finds the normal φ*.
    loop.h.plant.set_max_speed(loop.h.plant.GetMyMutableContextFromRoot(loop.ctx), V)
    loop.sim.AdvanceTo(160.0)
    phi_end = loop.h.adapter.get_phi(adapter_ctx)
    assert phi_end > 4 * 0.03
    assert phi_end > commanded_speed_limit_phi(V)


def test_phi_survives_a_reinitialisation_and_reset_returns_to_phi0():
    # φ is a function of the learner state: Simulator.Initialize() in the middle
    # of a run (e.g. after editing the Context) does not snap it back to φ0.
    loop = Loop()
    _, phi, _ = loop.run(0.3, [(20.0, V)])
    adapter, adapter_ctx = loop.h.adapter, loop.h.adapter.GetMyMutableContextFromRoot(loop.ctx)
    assert adapter.get_phi(adapter_ctx) == phi[-1] < 0.25
    loop.sim.Initialize()
    assert adapter.get_phi(adapter_ctx) == phi[-1]
    adapter.reset(adapter_ctx)
    assert adapter.get_phi(adapter_ctx) == 0.3
    np.testing.assert_array_equal(adapter.learner_state_output_port.Eval(adapter_ctx), 0.0)


def test_adapter_phi_output_has_no_feedthrough():
    assert not FrequencyAdapter().HasDirectFeedthrough(0, 0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"phi0": 0.0}, r"phi0 must be in \(0, 3.14159\)"),
        ({"phi0": 4.0}, r"phi0 must be in \(0, 3.14159\)"),
        ({"phi_min": -0.1}, r"phi_min must be in \(0, 3.14159\)"),
        ({"phi_max": math.pi}, r"phi_max must be in \(0, 3.14159\)"),
        ({"phi_min": 0.5, "phi_max": 0.4}, "phi_min must be < phi_max"),
        ({"phi_min": 0.3, "phi_max": 0.3}, "phi_min must be < phi_max"),
        ({"phi0": 0.02}, r"phi0 must be in \[0.03, 1.5708\]"),
        ({"kind": "pid"}, "kind must be one of"),
        ({"start_delay_steps": -1}, r"start_delay_steps must be an integer in \[0, inf\]"),
        ({"parameters": "paper4"}, "learner parameter set must be one of"),
        ({"bias": float("nan")}, "bias"),
    ],
)
def test_bad_adapter_arguments_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        FrequencyAdapter(**kwargs)


def test_bad_adapter_setters_raise():
    adapter = FrequencyAdapter()
    ctx = adapter.CreateDefaultContext()
    with pytest.raises(ValueError, match="phi_min must be < phi_max"):
        adapter.set_phi_bounds(ctx, 0.5, 0.1)
    with pytest.raises(ValueError, match=r"phi0 must be in \(0, 3.14159\)"):
        adapter.set_phi0(ctx, -1.0)
    with pytest.raises(ValueError, match=r"A_f must be in \[0, 1\)"):
        adapter.set_learner_parameter(ctx, "A_f", 1.5)
    with pytest.warns(UserWarning, match="C_f > C_s"):
        adapter.set_learner_parameter(ctx, "C_s", 0.01)
    with pytest.raises(ValueError, match=r"max_speed must be in \(0, inf\)"):
        RateLimitedJoint(max_speed=0.0)


def test_forward_model_delay_must_match_the_plant():
    # Paper V: the forward model carries the system delay so that f and s
    # can be compared sample by sample. With a 4-step transport delay and a
    # matching model the loop finds the same φ* as without delay; a model
    # that ignores the transport delay sees a phase error and runs far slower.
    phi_ref = Loop().run(0.2, [(90.0, V)])[1][-1]
    matched = Loop(transport_delay_steps=4).run(0.2, [(90.0, V)])[1][-1]
    ignored = Loop(transport_delay_steps=4, forward_model_delay_steps=1).run(0.2, [(90.0, V)])
    print(f"\nφ*: no delay {phi_ref:.4f}, matched {matched:.4f}, ignored {ignored[1][-1]:.4f}")
    assert matched == pytest.approx(phi_ref, rel=0.02)
    assert ignored[1][-1] < 0.7 * phi_ref
