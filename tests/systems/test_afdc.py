"""AFDC oscillator (SPEC 2.5): locking to sinusoids, phase shift on a plant, sweeps, errors."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import DiscreteTimeApproximation, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LinearSystem, LogVectorOutput, MatrixGain, Sine
from system_helpers import update

from morf_drake.measures import measure_frequency, phase_lag
from morf_drake.simulation import collect_logs, run_and_collect
from morf_drake.systems.afdc import AFDC_FORMS, AfdcOscillator
from morf_drake.timing import CONTROL_PERIOD, phi_to_hz

T_END = 120.0
WINDOW = 20.0  # measured over the last 20 s


def _sine_diagram(f_ext, amplitude=1.0, **kwargs):
    b = DiagramBuilder()
    afdc = b.AddSystem(AfdcOscillator(**kwargs))
    src = b.AddSystem(Sine(amplitude, 2.0 * math.pi * f_ext, 0.0, 1))
    b.Connect(src.get_output_port(0), afdc.perturbation_input_port)
    logs = {
        "cpg": LogVectorOutput(afdc.cpg_output_port, b, CONTROL_PERIOD),
        "phi": LogVectorOutput(afdc.phi_output_port, b, CONTROL_PERIOD),
        "p": LogVectorOutput(src.get_output_port(0), b, CONTROL_PERIOD),
        "coupling": LogVectorOutput(afdc.coupling_output_port, b, CONTROL_PERIOD),
    }
    return b.Build(), afdc, logs


def _run(diagram, logs, t_end=T_END):
    return run_and_collect(diagram, logs, t_end)


def _lock_figures(r, f_ext):
    t = r["t"]
    m = t >= t[-1] - WINDOW
    f_meas = measure_frequency(t[m], r["cpg"][0, m])
    f_intr = phi_to_hz(float(np.mean(r["phi"][0, m])))
    return m, f_meas, f_intr


@pytest.mark.parametrize("f_ext", [0.3, 0.6, 1.0, 2.0])
def test_locks_to_sinusoid(f_ext):
    diagram, _, logs = _sine_diagram(f_ext, phi0=0.15)
    r = _run(diagram, logs)
    m, f_meas, f_intr = _lock_figures(r, f_ext)
    assert abs(f_meas - f_ext) / f_ext < 0.01, f"measured {f_meas:.4f} Hz"
    assert abs(f_intr - f_ext) / f_ext < 0.05, f"intrinsic {f_intr:.4f} Hz"
    # Phase-locked: the phase between o0 and P is the same in both halves of the window,
    # and with Δφ = 0 it is close to zero.
    t, o0, p = r["t"], r["cpg"][0], r["p"][0]
    half = t[-1] - WINDOW / 2
    lag1 = phase_lag(t[m & (t < half)], o0[m & (t < half)], p[m & (t < half)], f_ext)
    lag2 = phase_lag(t[t >= half], o0[t >= half], p[t >= half], f_ext)
    assert abs(lag1 - lag2) < 0.05
    assert abs(lag2) < 0.1


@pytest.mark.parametrize("amplitude", [0.05, 2.0])
def test_locking_does_not_depend_on_perturbation_amplitude(amplitude):
    f_ext = 0.6
    diagram, _, logs = _sine_diagram(f_ext, amplitude=amplitude, phi0=0.15)
    r = _run(diagram, logs)
    m, f_meas, f_intr = _lock_figures(r, f_ext)
    assert abs(f_meas - f_ext) / f_ext < 0.01
    assert abs(f_intr - f_ext) / f_ext < 0.05
    # The homeostasis brings the drive ε·P to the documented amplitude ρ = 0.5.
    eps = r["coupling"][2, m]
    assert np.mean(eps) * amplitude == pytest.approx(0.5, rel=0.1)


def test_thesis_form_is_biased_at_low_frequency_where_default_is_not():
    """SPEC 2.5's observation, and the reason the default form differs."""
    f_ext = 0.3
    errors = {}
    for form in ("thesis", "homeostatic"):
        diagram, _, logs = _sine_diagram(f_ext, phi0=0.15, form=form)
        _, f_meas, f_intr = _lock_figures(_run(diagram, logs), f_ext)
        assert abs(f_meas - f_ext) / f_ext < 0.01  # both entrain
        errors[form] = abs(f_intr - f_ext) / f_ext
    assert errors["thesis"] > 0.05
    assert errors["homeostatic"] < 0.05


def test_phase_shift_with_external_sinusoid():
    f_ext = 1.0
    diagram, _, logs = _sine_diagram(f_ext, phi0=0.15, phase_shift=0.2 * math.pi)
    r = _run(diagram, logs)
    m, f_meas, _ = _lock_figures(r, f_ext)
    assert abs(f_meas - f_ext) / f_ext < 0.01
    lag = phase_lag(r["t"][m], r["cpg"][0, m], r["p"][0, m], f_ext)
    assert lag == pytest.approx(0.2 * math.pi, abs=0.05 * math.pi)


def _second_order_plant(fn_hz, zeta):
    """Unit-gain ωn²/(s² + 2ζωn s + ωn²), zero-order-hold discretised at 60 Hz."""
    wn = 2.0 * math.pi * fn_hz
    A = np.array([[0.0, 1.0], [-(wn**2), -2.0 * zeta * wn]])
    B = np.array([[0.0], [wn**2]])
    C = np.array([[1.0, 0.0]])
    return DiscreteTimeApproximation(LinearSystem(A, B, C, np.zeros((1, 1))), CONTROL_PERIOD)


def _plant_lag(plant, f_hz):
    """Phase lag (rad) of the discrete plant at ``f_hz``."""
    z = np.exp(1j * 2.0 * math.pi * f_hz * CONTROL_PERIOD)
    h = (plant.C() @ np.linalg.solve(z * np.eye(2) - plant.A(), plant.B()))[0, 0]
    return -float(np.angle(h))


def _plant_loop(
    command_gain: float, input_phase: float, t_end=T_END, fn_hz=2.0, zeta=0.5, **kwargs
):
    """o0 → ``command_gain`` → second-order plant → P → AFDC (Δφ = 0.2π)."""
    b = DiagramBuilder()
    afdc = b.AddSystem(
        AfdcOscillator(phi0=0.15, phase_shift=0.2 * math.pi, input_phase=input_phase, **kwargs)
    )
    pick = b.AddSystem(MatrixGain(np.array([[command_gain, 0.0]])))
    plant = b.AddSystem(_second_order_plant(fn_hz, zeta))
    b.Connect(afdc.cpg_output_port, pick.get_input_port())
    b.Connect(pick.get_output_port(), plant.get_input_port())
    b.Connect(plant.get_output_port(), afdc.perturbation_input_port)
    logs = {
        "cpg": LogVectorOutput(afdc.cpg_output_port, b, CONTROL_PERIOD),
        "phi": LogVectorOutput(afdc.phi_output_port, b, CONTROL_PERIOD),
        "cmd": LogVectorOutput(pick.get_output_port(), b, CONTROL_PERIOD),
        "p": LogVectorOutput(plant.get_output_port(), b, CONTROL_PERIOD),
    }
    return _run(b.Build(), logs, t_end)


@pytest.mark.parametrize(("fn_hz", "zeta"), [(2.0, 0.5), (3.0, 0.3)])
def test_phase_shift_on_second_order_plant(fn_hz, zeta):
    """o0 → plant → P: AFDC settles where the plant lags the command by Δφ = 0.2π."""
    r = _plant_loop(1.0, 0.0, fn_hz=fn_hz, zeta=zeta)
    plant = _second_order_plant(fn_hz, zeta)
    t = r["t"]
    m = t >= t[-1] - WINDOW
    f = measure_frequency(t[m], r["cpg"][0, m])
    lag = phase_lag(t[m], r["cpg"][0, m], r["p"][0, m], f)
    assert lag == pytest.approx(0.2 * math.pi, abs=0.05 * math.pi), f"lag {lag / math.pi:.3f}π"
    # The frequency it chose is the one at which this plant lags by 0.2π.
    assert _plant_lag(plant, f) == pytest.approx(0.2 * math.pi, abs=0.05 * math.pi)
    f_lo, f_hi = 0.05, 5.0
    for _ in range(50):  # bisection for the frequency of 0.2π lag
        mid = 0.5 * (f_lo + f_hi)
        f_lo, f_hi = (mid, f_hi) if _plant_lag(plant, mid) < 0.2 * math.pi else (f_lo, mid)
    assert f == pytest.approx(f_lo, rel=0.05)


def test_context_sweep_of_learning_rate_matches_rebuilt_diagram():
    f_ext = 0.6
    diagram, afdc, logs = _sine_diagram(f_ext, phi0=0.15)
    sim = Simulator(diagram)
    for mu in (0.5, 4.0):
        ctx = sim.get_mutable_context()
        ctx.SetTimeStateAndParametersFrom(diagram.CreateDefaultContext())
        afdc.set_learning_rate(afdc.GetMyMutableContextFromRoot(ctx), mu)
        for lg in logs.values():
            lg.FindMutableLog(ctx).Clear()
        sim.Initialize()
        sim.AdvanceTo(10.0)
        swept = collect_logs(sim, logs)

        d2, _, logs2 = _sine_diagram(f_ext, phi0=0.15, learning_rate=mu)
        fresh = _run(d2, logs2, 10.0)
        for k in ("cpg", "phi", "coupling"):
            assert np.array_equal(swept[k], fresh[k]), f"learning_rate={mu}: {k}"
    # Different learning rates give different φ trajectories (the sweep did something).
    assert not np.array_equal(
        swept["phi"], _run(*_sine_diagram(f_ext, phi0=0.15)[::2], 10.0)["phi"]
    )


def test_forms_and_outputs():
    assert set(AFDC_FORMS) == {"homeostatic", "thesis", "lab"}
    afdc = AfdcOscillator(phi0=0.1, form="lab")
    ctx = afdc.CreateDefaultContext()
    np.testing.assert_array_equal(afdc.coupling_output_port.Eval(ctx), [0.0, 1.0, 0.1])
    assert afdc.phi_output_port.Eval(ctx)[0] == 0.1
    np.testing.assert_array_equal(afdc.cpg_output_port.Eval(ctx), [0.2012, 0.0])
    assert afdc.get_parameter(ctx, "learning_rate") == 1.0


def test_phi_is_clamped_to_floor_and_ceiling():
    afdc = AfdcOscillator(phi0=0.1, phi_min=0.05, phi_max=0.2, learning_rate=200.0)
    ctx = afdc.CreateDefaultContext()
    for p, bound in ((5.0, 0.2), (-5.0, 0.05)):  # push φ up, then down, hard
        afdc.perturbation_input_port.FixValue(ctx, [p])
        afdc.set_state(ctx, [0.0, 0.2])
        values = []
        for _ in range(600):
            update(afdc, ctx)
            values.append(afdc.get_phi(ctx))
        assert 0.05 <= min(values) and max(values) <= 0.2
        assert bound in values


@pytest.mark.parametrize("phi0", [0.0, -0.2, math.pi, 3.5])
def test_bad_phi_raises(phi0):
    with pytest.raises(ValueError, match=r"phi0 must be in \(0, 3\.14159\)"):
        AfdcOscillator(phi0=phi0)
    afdc = AfdcOscillator()
    with pytest.raises(ValueError, match=r"phi must be in \(0, 3\.14159\)"):
        afdc.set_phi(afdc.CreateDefaultContext(), phi0)


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("alpha", 0.0, r"alpha must be in \(0, inf\)"),
        ("alpha", -1.01, r"alpha must be in \(0, inf\)"),
        ("learning_rate", -1.0, r"learning_rate must be in \[0, inf\)"),
        ("decay_beta", -0.01, r"decay_beta must be in \[0, 1\]"),
        ("decay_epsilon", 1.5, r"decay_epsilon must be in \[0, 1\]"),
        ("homeostasis_rate", -0.002, r"homeostasis_rate must be in \[0, inf\)"),
        ("drive_amplitude", 0.0, r"drive_amplitude must be in \(0, inf\)"),
        ("phase_shift", 4.0, r"phase_shift must be in \[-3\.14159, 3\.14159\]"),
    ],
)
def test_bad_parameter_raises(name, value, message):
    with pytest.raises(ValueError, match=message):
        AfdcOscillator(**{name: value})
    afdc = AfdcOscillator()
    with pytest.raises(ValueError, match=message):
        afdc.set_parameter(afdc.CreateDefaultContext(), name, value)


def test_bad_construction_raises():
    with pytest.raises(ValueError, match=r"initial_state must have shape \(2,\)"):
        AfdcOscillator(initial_state=(0.2, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"form must be one of"):
        AfdcOscillator(form="nachstedt")
    with pytest.raises(ValueError, match=r"unknown AFDC parameter"):
        AfdcOscillator(kappa=1.0)
    with pytest.raises(ValueError, match=r"phi_min must be < phi_max"):
        AfdcOscillator(phi_min=0.3, phi_max=0.2)
    with pytest.raises(ValueError, match=r"hebb_beta must be in \(-inf, inf\)"):
        AfdcOscillator(hebb_beta=float("inf"))
    afdc = AfdcOscillator()
    ctx = afdc.CreateDefaultContext()
    with pytest.raises(ValueError, match=r"learning_rate must be in \[0, inf\)"):
        afdc.set_learning_rate(ctx, -8.0)
    with pytest.raises(ValueError, match=r"phi_max must be > phi_min \(0\.005\)"):
        afdc.set_parameter(ctx, "phi_max", 0.001)
    with pytest.raises(ValueError, match="epsilon_init is the initial coupling state"):
        afdc.set_parameter(ctx, "epsilon_init", 0.2)
    with pytest.raises(ValueError, match="name must be one of"):
        afdc.get_parameter(ctx, "kappa")


# -- a joint in anti-phase: the command phase ψ and the declared φ range ------------


@pytest.mark.parametrize(
    ("gains", "expected"),
    [
        ((1.0, 0.0), 0.0),
        ((-2.0, 0.0), math.pi),
        ((0.0, 1.0), -0.5 * math.pi),
        ((1.0, 1.0), -0.25 * math.pi),
    ],
)
def test_command_phase_matches_so2_signals(gains, expected):
    from morf_drake.systems.afdc import command_phase
    from morf_drake.systems.so2 import SO2_REFERENCE_INITIAL_STATE, so2_step

    assert command_phase(*gains) == pytest.approx(expected)
    o = np.array(SO2_REFERENCE_INITIAL_STATE, float)
    rows = []
    for _ in range(1200):
        o = so2_step(o, 0.1, 1.01)
        rows.append(o)
    o = np.array(rows)
    t = np.arange(len(o)) * CONTROL_PERIOD
    cmd = gains[0] * o[:, 0] + gains[1] * o[:, 1]
    f = measure_frequency(t, o[:, 0])
    lag = phase_lag(t, o[:, 0], cmd, f)
    assert abs(np.angle(np.exp(1j * (lag - expected)))) < 0.02, lag
    with pytest.raises(ValueError, match="does not depend on the CPG"):
        command_phase(0.0, 0.0)


def test_joint_in_anti_phase_locks_when_taken_with_its_command_phase():
    """A joint driven by −o0 (a tripod-delayed leg) locks where one driven by o0 does."""
    in_phase = _plant_loop(1.0, 0.0)
    anti = _plant_loop(-1.0, math.pi)
    t = anti["t"]
    m = t >= t[-1] - WINDOW
    phi_in, phi_anti = in_phase["phi"][0, m], anti["phi"][0, m]
    assert np.mean(phi_anti) == pytest.approx(np.mean(phi_in), rel=0.02)
    assert np.ptp(phi_anti) < 0.05 * np.mean(phi_anti)  # locked, not drifting
    # The plant lags its own command (−o0) by Δφ, as on an in-phase joint.
    f = measure_frequency(t[m], anti["cpg"][0, m])
    lag = phase_lag(t[m], anti["cmd"][0, m], anti["p"][0, m], f)
    assert lag == pytest.approx(0.2 * math.pi, abs=0.05 * math.pi)


def test_joint_in_anti_phase_without_its_phase_runs_to_the_ceiling_and_no_further():
    """Taken against o0, the anti-phase joint drives φ up; the declared range holds it."""
    phi_max = 0.6
    r = _plant_loop(-1.0, 0.0, t_end=60.0, phi_max=phi_max)
    phi = r["phi"][0]
    assert phi.max() <= phi_max
    assert phi[-1] == pytest.approx(phi_max)  # the runaway the command phase removes


def test_default_phi_range_is_declared_and_enforced():
    from morf_drake.systems.frequency_adapter import DEFAULT_PHI_MAX

    afdc = AfdcOscillator(phi0=0.1, learning_rate=200.0)
    ctx = afdc.CreateDefaultContext()
    assert afdc.get_parameter(ctx, "phi_max") == DEFAULT_PHI_MAX == pytest.approx(math.pi / 2)
    afdc.perturbation_input_port.FixValue(ctx, [5.0])
    afdc.set_state(ctx, [0.0, 0.2])
    phis = []
    for _ in range(600):
        update(afdc, ctx)
        phis.append(afdc.get_phi(ctx))
    assert max(phis) == pytest.approx(DEFAULT_PHI_MAX)
    with pytest.raises(ValueError, match=r"input_phase must be in \[-3\.14159"):
        AfdcOscillator(input_phase=4.0)
