"""The parameter tables the code carries, pinned to SPEC (reference/SPEC.md) number by number.

Every expected value is written out here as it stands in the SPEC (section
cited), not imported from the code, so a changed coefficient fails a test.
"""

import dataclasses
import math

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from morf_drake.simulation import run_and_collect
from morf_drake.systems import frequency_adapter, premotor, signal
from morf_drake.systems.afdc import AFDC_FORMS, AfdcOscillator, AfdcParameters
from morf_drake.systems.frequency_adapter import FrequencyAdapter
from morf_drake.systems.hopf import HopfAfo
from morf_drake.systems.learners import (
    LEARNER_COEFFICIENTS,
    LEARNER_PARAMETER_SETS,
    DualIntegralLearner,
    LearnerParameters,
)
from morf_drake.systems.so2 import SO2_REFERENCE_INITIAL_STATE, SO2Oscillator
from morf_drake.timing import CONTROL_PERIOD, CONTROL_RATE_HZ

# SPEC 2.4, table "Parameter sets": A_f, A_s, B_f, B_s, C_f, C_s, bias β.
SPEC_2_4 = {
    "paper1": (0.2, 0.4, 0.2, 0.02, 8.0e-3, 8.0e-4, 5.0e-2),
    "paper2_morf": (0.6, 0.9, 0.8, 0.4, 0.015, 0.005, 0.008),
    "paper2_gummiarm": (0.3, 0.45, 0.4, 0.2, 0.0075, 0.0025, 0.008),
    "paper5": (0.35, 0.7, 0.2, 0.02, 0.001, 0.0001, 0.02),
    # The SPEC gives no β for the reference code (it floors φ at 0.03); the
    # code uses Paper V's 0.02, the paper that code implements.
    "reference_code": (0.42, 0.84, 0.21, 0.021, 0.0021, 0.00021, 0.02),
}
# Not in the SPEC: Smith, Ghazizadeh & Shadmehr (2006), the per-trial dual-rate
# model (A_f 0.92, A_s 0.996, B_f 0.03, B_s 0.004), no integral, no bias.
SMITH_2006 = (0.92, 0.996, 0.03, 0.004, 0.0, 0.0, 0.0)


def _as_tuple(p: LearnerParameters):
    return (*(getattr(p, n) for n in LEARNER_COEFFICIENTS), p.bias)


@pytest.mark.parametrize("name", [*SPEC_2_4, "smith2006"])
def test_learner_sets_are_the_spec_table(name):
    want = SMITH_2006 if name == "smith2006" else SPEC_2_4[name]
    # Exact: the table's decimal literals, not approximately.
    assert _as_tuple(LearnerParameters.named(name)) == want
    assert _as_tuple(LEARNER_PARAMETER_SETS[name]) == want


def test_no_other_learner_sets():
    assert set(LEARNER_PARAMETER_SETS) == {*SPEC_2_4, "smith2006"}
    assert LEARNER_COEFFICIENTS == ("A_f", "A_s", "B_f", "B_s", "C_f", "C_s")


@pytest.mark.parametrize("name", ["paper5", "reference_code"])
def test_learner_systems_load_the_named_set_into_the_context(name):
    learner = DualIntegralLearner(name)
    got = learner.get_coefficients(learner.CreateDefaultContext())
    np.testing.assert_array_equal(got, SPEC_2_4[name][:6])
    adapter = FrequencyAdapter(name)
    ctx = adapter.CreateDefaultContext()
    np.testing.assert_array_equal(adapter.get_coefficients(ctx), SPEC_2_4[name][:6])
    assert adapter.get_bias(ctx) == SPEC_2_4[name][6]


def test_frequency_adaptation_defaults():
    # SPEC 2.4: the reference code floors φ at 0.03 (and Paper V is the default set).
    adapter = FrequencyAdapter()
    ctx = adapter.CreateDefaultContext()
    assert frequency_adapter.DEFAULT_PHI_MIN == 0.03
    assert adapter.get_phi_bounds(ctx)[0] == 0.03
    np.testing.assert_array_equal(adapter.get_coefficients(ctx), SPEC_2_4["paper5"][:6])
    # SPEC 2.6: the reference code ran the CPG at φ = 0.015π.
    assert adapter.get_phi0(ctx) == pytest.approx(0.015 * math.pi, rel=1e-15)


def test_timing_and_so2_defaults():
    # SPEC 1: controller rate 60 Hz.
    assert CONTROL_RATE_HZ == 60.0
    assert CONTROL_PERIOD == pytest.approx(1 / 60, rel=1e-15)
    # SPEC 2.1: α = 1.01, o(0) = (0.2012, 0); SPEC 2.6: run-time φ = 0.015π.
    assert SO2_REFERENCE_INITIAL_STATE == (0.2012, 0.0)
    cpg = SO2Oscillator()
    ctx = cpg.CreateDefaultContext()
    assert cpg.get_alpha(ctx) == 1.01
    assert cpg.get_phi(ctx) == pytest.approx(0.015 * math.pi, rel=1e-15)
    np.testing.assert_array_equal(cpg.get_state(ctx), [0.2012, 0.0])
    np.testing.assert_array_equal(cpg.cpg_output_port.Eval(ctx), [0.2012, 0.0])
    assert cpg.period == pytest.approx(1 / 60, rel=1e-15)


def test_rbf_and_filter_defaults():
    # SPEC 2.6: H = 20 kernels, σ² = 0.04, centres sampled on the α = 1.01,
    # φ = 0.02π cycle.
    assert premotor.DEFAULT_NUM_KERNELS == 20
    assert premotor.DEFAULT_SIGMA2 == 0.04
    assert premotor.DEFAULT_CENTRE_PHI == pytest.approx(0.02 * math.pi, rel=1e-15)
    assert premotor.DEFAULT_CENTRE_ALPHA == 1.01
    # SPEC 2.3: reference-code LPF coefficients a = 0.90 (signals), 0.996 (error).
    assert signal.SIGNAL_FILTER_COEFFICIENT == 0.90
    assert signal.ERROR_FILTER_COEFFICIENT == 0.996


def _afdc_fields(p: AfdcParameters) -> dict:
    return dataclasses.asdict(p)


def test_afdc_lab_form_is_the_spec_reference_set():
    # SPEC 2.5, "Reference values used in the lab's MORF/AMOS controllers":
    # α = 1.01, μ = 1, β0 = 0, γ0 = 1, ε0 = 0.01, (A_β, A_γ, A_ε) = (−1, −1, +1),
    # B = 0.01 for all three, initial γ = 1, ε = 0.1, β = 0.
    got = _afdc_fields(AFDC_FORMS["lab"])
    want = {
        "alpha": 1.01,
        "learning_rate": 1.0,
        "beta0": 0.0,
        "gamma0": 1.0,
        "epsilon0": 0.01,
        "hebb_beta": -1.0,
        "hebb_gamma": -1.0,
        "hebb_epsilon": 1.0,
        "decay_beta": 0.01,
        "decay_gamma": 0.01,
        "decay_epsilon": 0.01,
        "beta_init": 0.0,
        "gamma_init": 1.0,
        "epsilon_init": 0.1,
        # Not in the lab code: no homeostasis, no phase shift.
        "homeostasis_rate": 0.0,
        "phase_shift": 0.0,
    }
    assert {k: got[k] for k in want} == want


def test_afdc_thesis_form_is_the_spec_check():
    # SPEC 2.5, thesis form: κ = 1, τ = 100, η = 0.1, H2→H0 = 0.1 (fixed),
    # ε0 = 0.5; hebb = −κ/τ, decay = 1/τ on the synapses into H2.
    kappa, tau = 1.0, 100.0
    got = _afdc_fields(AFDC_FORMS["thesis"])
    want = {
        "alpha": 1.01,
        "learning_rate": 0.1,
        "hebb_beta": -kappa / tau,
        "decay_beta": 1 / tau,
        "hebb_epsilon": -kappa / tau,
        "decay_epsilon": 1 / tau,
        "epsilon0": 0.5,
        "epsilon_init": 0.5,
        "hebb_gamma": 0.0,
        "decay_gamma": 0.0,
        "gamma0": 0.1,
        "gamma_init": 0.1,
        "homeostasis_rate": 0.0,
        "phase_shift": 0.0,
    }
    assert {k: got[k] for k in want} == want


def test_afdc_default_form_and_its_context():
    # The default ("homeostatic") form: its own documented numbers (not in the
    # SPEC, chosen to lock over 0.3–2 Hz): μ = 2, hebb_β = −5, decay_β = 0.001,
    # γ fixed at 0.1, ε0 = ε(0) = 0.5, h = 0.002, ρ = 0.5, ε_max = 50.
    assert AFDC_FORMS["homeostatic"] == AfdcParameters()
    want = {
        "alpha": 1.01,
        "learning_rate": 2.0,
        "hebb_beta": -5.0,
        "decay_beta": 0.001,
        "hebb_gamma": 0.0,
        "gamma0": 0.1,
        "gamma_init": 0.1,
        "epsilon0": 0.5,
        "epsilon_init": 0.5,
        "homeostasis_rate": 0.002,
        "drive_amplitude": 0.5,
        "epsilon_max": 50.0,
    }
    got = _afdc_fields(AfdcParameters())
    assert {k: got[k] for k in want} == want
    for form in ("lab", "thesis", "homeostatic"):
        afdc = AfdcOscillator(form=form)
        ctx = afdc.CreateDefaultContext()
        for name, value in _afdc_fields(AFDC_FORMS[form]).items():
            assert afdc.get_parameter(ctx, name) == value, (form, name)


def test_hopf_defaults():
    # Righetti's AFO (SPEC 2.5 "simpler baseline"): the documented defaults,
    # γ = 10, μ = 1, ε = K = 0.3, relative coupling, output scaled to SO(2)'s
    # amplitude 0.198 (SPEC 2.1).
    afo = HopfAfo()
    ctx = afo.CreateDefaultContext()
    want = {
        "gamma": 10.0,
        "mu": 1.0,
        "coupling": 0.3,
        "learning_rate": 0.3,
        "relative": 1.0,
        "amplitude": 0.198,
    }
    assert {k: afo.get_parameter(ctx, k) for k in want} == want
    # The amplitude is what reaches the output: on the limit cycle r² = μ.
    builder = DiagramBuilder()
    builder.AddSystem(afo)
    zero = builder.AddSystem(ConstantVectorSource([0.0]))
    builder.Connect(zero.get_output_port(), afo.perturbation_input_port)
    log = LogVectorOutput(afo.cpg_output_port, builder, CONTROL_PERIOD)
    cpg = run_and_collect(builder.Build(), {"cpg": log}, 5.0)["cpg"]
    assert np.abs(cpg[0, -120:]).max() == pytest.approx(0.198, rel=0.01)
