"""The logged tracking-error columns are what the frequency adapter's error filter consumed."""

import numpy as np
import pytest

from morf_drake.build import build_scenario
from morf_drake.paths import scenarios_dir
from morf_drake.scenario import load_scenario
from morf_drake.simulation import simulate


def _run(*overrides):
    sc = load_scenario(
        scenarios_dir() / "morf_open_loop.yaml",
        ["controller.adaptation=!DualIntegralLearner {}", "duration=1.0", *overrides],
    )
    built = build_scenario(sc)
    return built, simulate(built)


def _raw_from_filtered(filtered, a):
    """raw(n) = (ε_f(n) − a·ε_f(n−1)) / (1 − a), for n ≥ 1."""
    return (filtered[1:] - a * filtered[:-1]) / (1.0 - a)


@pytest.mark.parametrize("variance", [0.01, 0.0])
def test_raw_column_is_what_the_forward_model_error_filter_consumed(variance):
    built, table = _run(f"perturbations.sensor_noise_variance={variance}")
    te = built.tracking_error
    a = te.get_a(te.CreateDefaultContext())
    raw = table["tracking_error"]
    np.testing.assert_allclose(
        raw[1:], _raw_from_filtered(table["tracking_error_filtered"], a), rtol=0, atol=1e-12
    )
    assert np.all(raw >= 0.0)


def test_raw_column_sees_the_sensor_noise_the_adapter_sees():
    _, noisy = _run("perturbations.sensor_noise_variance=0.01")
    _, clean = _run()
    # σ = 0.1 rad of noise on every fed-back joint: E|δ + noise| ≥ 0.08 rad.
    assert np.mean(noisy["tracking_error"]) > 0.07
    assert np.mean(noisy["tracking_error"]) > 2.0 * np.mean(clean["tracking_error"])


def test_amplitude_mode_raw_column_is_the_raw_amplitude_difference():
    built, table = _run(
        "perturbations.sensor_noise_variance=0.01", "controller.tracking_error.form=amplitude"
    )
    extractor = built.tracking_error.expected_amplitude
    a = extractor.get_a(extractor.CreateDefaultContext())
    raw = table["tracking_error"]
    np.testing.assert_allclose(
        raw[1:],
        _raw_from_filtered(table["tracking_error_filtered"], a),
        rtol=0,
        atol=1e-12,
    )
    assert np.any(raw < 0.0)  # signed, A_expected − A_actual; not |target − position|


def test_signal_filter_filters_both_signals_before_the_error():
    built, filtered = _run(
        "perturbations.sensor_noise_variance=0.01", "controller.tracking_error.signal_filter=0.9"
    )
    assert set(built.signal_filters) == {"expected", "actual"}
    _, unfiltered = _run("perturbations.sensor_noise_variance=0.01")
    # The sensor noise (σ = 0.1 rad) is averaged down by the filter: E|δ + noise|
    # falls from ≥ 0.08 rad towards the noise-free error.
    assert np.mean(filtered["tracking_error"][10:]) < 0.5 * np.mean(
        unfiltered["tracking_error"][10:]
    )
    _, none = _run("controller.tracking_error.signal_filter=null")
    _, default = _run()
    np.testing.assert_array_equal(none["tracking_error"], default["tracking_error"])


@pytest.mark.parametrize("value", [1.0, -0.1])
def test_signal_filter_outside_its_range_is_refused(value):
    with pytest.raises(ValueError, match=r"controller\.tracking_error\.signal_filter"):
        load_scenario(
            scenarios_dir() / "morf_open_loop.yaml",
            [f"controller.tracking_error.signal_filter={value}"],
        )
