"""Adaptive-frequency Hopf oscillator: free run, locking to sinusoids, sweeps, errors."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, Sine

from morf_drake.measures import measure_amplitude, measure_frequency, phase_lag
from morf_drake.simulation import collect_logs, run_and_collect
from morf_drake.systems.hopf import HopfAfo
from morf_drake.timing import CONTROL_PERIOD, phi_to_hz

T_END = 120.0
WINDOW = 20.0


def _diagram(f_ext, amplitude=1.0, **kwargs):
    b = DiagramBuilder()
    afo = b.AddSystem(HopfAfo(**kwargs))
    src = b.AddSystem(Sine(amplitude, 2.0 * math.pi * f_ext, 0.0, 1))
    b.Connect(src.get_output_port(0), afo.perturbation_input_port)
    logs = {
        "cpg": LogVectorOutput(afo.cpg_output_port, b, CONTROL_PERIOD),
        "phi": LogVectorOutput(afo.phi_output_port, b, CONTROL_PERIOD),
        "omega": LogVectorOutput(afo.omega_output_port, b, CONTROL_PERIOD),
    }
    return b.Build(), afo, logs


def _run(diagram, logs, t_end=T_END):
    return run_and_collect(diagram, logs, t_end)


def test_free_run_matches_phi_and_amplitude():
    phi0 = 0.1
    diagram, _, logs = _diagram(1.0, amplitude=0.0, phi0=phi0)
    r = _run(diagram, logs, 20.0)
    t = r["t"]
    m = t >= 10.0
    f = measure_frequency(t[m], r["cpg"][0, m])
    assert f == pytest.approx(phi_to_hz(phi0), rel=0.01)
    for i in (0, 1):
        assert measure_amplitude(r["cpg"][i, m]) == pytest.approx(0.198, rel=0.01)
    # Drop-in for SO(2): cpg[1] leads cpg[0] by π/2.
    assert phase_lag(t[m], r["cpg"][1, m], r["cpg"][0, m], f) == pytest.approx(
        math.pi / 2, abs=0.05
    )
    # Without input ω does not move; phi = ω·dt.
    np.testing.assert_allclose(r["phi"][0], phi0)
    np.testing.assert_allclose(r["omega"][0], phi0 / CONTROL_PERIOD)


@pytest.mark.parametrize("f_ext", [0.3, 0.6, 1.0, 2.0])
def test_locks_to_sinusoid(f_ext):
    """Tolerances: CPG frequency within 1 %, mean ω/2π over the last 20 s within 3 %."""
    diagram, _, logs = _diagram(f_ext, phi0=0.15)
    r = _run(diagram, logs)
    t = r["t"]
    m = t >= t[-1] - WINDOW
    f_meas = measure_frequency(t[m], r["cpg"][0, m])
    f_omega = float(np.mean(r["omega"][0, m])) / (2.0 * math.pi)
    assert abs(f_meas - f_ext) / f_ext < 0.01, f"measured {f_meas:.4f} Hz"
    assert abs(f_omega - f_ext) / f_ext < 0.03, f"omega/2pi {f_omega:.4f} Hz"
    np.testing.assert_allclose(r["phi"][0], r["omega"][0] * CONTROL_PERIOD)


def test_classic_form_locks_at_one_hertz():
    diagram, _, logs = _diagram(1.0, phi0=0.15, relative=False, coupling=3.0)
    r = _run(diagram, logs, 60.0)
    t = r["t"]
    m = t >= 40.0
    assert measure_frequency(t[m], r["cpg"][0, m]) == pytest.approx(1.0, rel=0.01)
    assert np.mean(r["omega"][0, m]) / (2 * math.pi) == pytest.approx(1.0, rel=0.03)


def test_context_sweep_matches_rebuilt_diagram():
    f_ext = 0.6
    diagram, afo, logs = _diagram(f_ext, phi0=0.15)
    sim = Simulator(diagram)
    for coupling, rate in ((0.1, 0.5), (0.5, 0.2)):
        ctx = sim.get_mutable_context()
        ctx.SetTimeStateAndParametersFrom(diagram.CreateDefaultContext())
        sub = afo.GetMyMutableContextFromRoot(ctx)
        afo.set_coupling(sub, coupling)
        afo.set_learning_rate(sub, rate)
        for lg in logs.values():
            lg.FindMutableLog(ctx).Clear()
        sim.Initialize()
        sim.AdvanceTo(10.0)
        swept = collect_logs(sim, logs)
        d2, _, logs2 = _diagram(f_ext, phi0=0.15, coupling=coupling, learning_rate=rate)
        fresh = _run(d2, logs2, 10.0)
        for k in ("cpg", "omega"):
            assert np.array_equal(swept[k], fresh[k]), f"coupling={coupling}: {k}"


@pytest.mark.parametrize("phi0", [0.0, -0.1, math.pi, 4.0])
def test_bad_phi_raises(phi0):
    with pytest.raises(ValueError, match=r"phi0 must be in \(0, 3\.14159\)"):
        HopfAfo(phi0=phi0)
    afo = HopfAfo()
    with pytest.raises(ValueError, match=r"phi must be in \(0, 3\.14159\)"):
        afo.set_phi(afo.CreateDefaultContext(), phi0)


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("gamma", 0.0, r"gamma must be in \(0, inf\)"),
        ("mu", -1.0, r"mu must be in \(0, inf\)"),
        ("coupling", -0.3, r"coupling must be in \[0, inf\)"),
        ("learning_rate", -0.3, r"learning_rate must be in \[0, inf\)"),
        ("amplitude", 0.0, r"amplitude must be in \(0, inf\)"),
    ],
)
def test_bad_parameter_raises(name, value, message):
    with pytest.raises(ValueError, match=message):
        HopfAfo(**{name: value})
    afo = HopfAfo()
    with pytest.raises(ValueError, match=message):
        getattr(afo, f"set_{name}")(afo.CreateDefaultContext(), value)


def test_bad_construction_raises():
    with pytest.raises(ValueError, match=r"initial_state must have shape \(2,\)"):
        HopfAfo(initial_state=(1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"substeps must be an integer in \[1, inf\]"):
        HopfAfo(substeps=0)
    with pytest.raises(ValueError, match=r"phi_min must be < phi_max"):
        HopfAfo(phi_min=0.5, phi_max=0.2)
    afo = HopfAfo()
    with pytest.raises(ValueError, match="name must be one of"):
        afo.get_parameter(afo.CreateDefaultContext(), "omega")


def test_input_phase_pi_takes_an_anti_phase_input_as_its_own():
    """ψ = π with −F gives the trajectory ψ = 0 gives with F (the AFO in a rotated frame)."""
    d0, _, logs0 = _diagram(0.8, amplitude=1.0, phi0=0.15)
    ref = _run(d0, logs0, 30.0)
    b = DiagramBuilder()
    afo = b.AddSystem(HopfAfo(phi0=0.15, input_phase=math.pi))
    src = b.AddSystem(Sine(-1.0, 2.0 * math.pi * 0.8, 0.0, 1))
    b.Connect(src.get_output_port(0), afo.perturbation_input_port)
    logs = {"phi": LogVectorOutput(afo.phi_output_port, b, CONTROL_PERIOD)}
    anti = _run(b.Build(), logs, 30.0)
    np.testing.assert_allclose(anti["phi"], ref["phi"], rtol=1e-9, atol=1e-12)
    # ψ = 0 with −F is a different (mis-phased) drive.
    b2 = DiagramBuilder()
    afo2 = b2.AddSystem(HopfAfo(phi0=0.15, input_phase=0.0, relative=False, coupling=3.0))
    src2 = b2.AddSystem(Sine(-1.0, 2.0 * math.pi * 0.8, 0.0, 1))
    b2.Connect(src2.get_output_port(0), afo2.perturbation_input_port)
    logs2 = {"phi": LogVectorOutput(afo2.phi_output_port, b2, CONTROL_PERIOD)}
    assert not np.allclose(_run(b2.Build(), logs2, 5.0)["phi"], ref["phi"][:, :301])


def test_phi_stays_in_the_declared_range():
    from morf_drake.systems.frequency_adapter import DEFAULT_PHI_MAX

    # A huge learning rate and a strong input push ω hard; the range holds it.
    for f_ext, bound in ((25.0, DEFAULT_PHI_MAX), (0.01, 0.05)):
        diagram, afo, logs = _diagram(
            f_ext, amplitude=5.0, phi0=0.2, phi_min=0.05, relative=False, coupling=50.0
        )
        r = _run(diagram, logs, 20.0)
        assert r["phi"].min() >= 0.05 - 1e-12 and r["phi"].max() <= DEFAULT_PHI_MAX + 1e-12
        assert np.isclose(r["phi"], bound).any()
    assert HopfAfo().get_parameter(HopfAfo().CreateDefaultContext(), "phi_max") == DEFAULT_PHI_MAX
