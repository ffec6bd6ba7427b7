"""Amplitude readings over one CPG period (half the range, √2·RMS) on clean and noisy sines."""

import numpy as np
import pytest
from system_helpers import drive

from morf_drake.systems.signal import (
    AmplitudeTrackingError,
    WindowAmplitudeTrackingError,
    window_amplitude,
)

PHI = 0.3  # rad per 1/60 s step: 2π/0.3 ≈ 21 samples per period, MORF's stepping
N_STEPS = 900


def _sine(amplitude, n=N_STEPS, phi=PHI, phase=0.3, offset=0.0):
    return offset + amplitude * np.sin(phi * np.arange(n) + phase)


def test_window_amplitude_of_one_clean_period():
    n = 60  # a whole period of 60 samples
    x = 0.25 * np.sin(2 * np.pi * np.arange(n) / n + 0.4) + 0.7
    assert window_amplitude(x, "rms") == pytest.approx(0.25, rel=1e-12)  # whole period: exact
    # The largest sample is at most π/n of phase from the crest: 1 − cos(π/60) = 0.14 %.
    assert window_amplitude(x, "range") == pytest.approx(0.25, rel=1.4e-3)
    with pytest.raises(ValueError, match="reading"):
        window_amplitude(x, "extremum")


def _error(system, expected, actual):
    inputs = {system.expected_input_port: expected, system.actual_input_port: actual}
    eps, _ = drive(system, inputs, system.error_output_port, record="after")
    return eps[:, 0]


@pytest.mark.parametrize("reading", ["range", "rms"])
def test_clean_sines_give_the_amplitude_difference(reading):
    ex = _sine(0.3)[:, None]
    ac = _sine(0.2, phase=-0.5, offset=0.1)[:, None]  # lagging, offset: neither matters
    eps = _error(WindowAmplitudeTrackingError(1, reading=reading), ex, ac)
    assert eps[-1] == pytest.approx(0.1, abs=0.004)


def test_noisy_sine_window_readings_survive_where_extrema_do_not():
    rng = np.random.default_rng(7)
    sigma = 0.03
    ex = _sine(0.3)[:, None]
    ac = (_sine(0.2, phase=-0.5) + rng.normal(0.0, sigma, N_STEPS))[:, None]
    tail = slice(N_STEPS // 2, None)
    rms = np.mean(_error(WindowAmplitudeTrackingError(1, reading="rms"), ex, ac)[tail])
    rng_ = np.mean(_error(WindowAmplitudeTrackingError(1, reading="range"), ex, ac)[tail])
    ext = np.mean(_error(AmplitudeTrackingError(1), ex, ac)[tail])
    # √2·RMS of A·sin + noise reads √(A² + 2σ²): the error is 0.3 − √(0.2² + 2σ²).
    assert rms == pytest.approx(0.3 - np.sqrt(0.2**2 + 2 * sigma**2), abs=0.006)
    # Half the range is widened by the noise at the crest and trough: below 0.1, by < 3σ.
    assert 0.1 - 3 * sigma < rng_ < 0.1
    # The extremum unit takes noise wiggles for half cycles: its error is far off.
    assert abs(ext - 0.1) > 5 * abs(rms - 0.1)
    assert abs(ext - 0.1) > 0.05


def test_the_window_follows_the_cpg_period():
    # The period halves mid-run (φ 0.15 → 0.3); the window must shrink with it,
    # or a 0.3 amplitude read over two short periods stays right but a drop is late.
    n = N_STEPS
    phase = np.cumsum(np.where(np.arange(n) < n // 2, 0.15, 0.3))
    ex = (0.3 * np.sin(phase))[:, None]
    amp = np.where(np.arange(n) < n // 2 + 100, 0.3, 0.1)
    ac = (amp * np.sin(phase - 0.4))[:, None]
    eps = _error(WindowAmplitudeTrackingError(1, reading="rms", a=0.0), ex, ac)
    # 0.0 before the drop; 0.2 within one period (21 samples) plus a sample after it.
    assert abs(eps[n // 2 + 90]) < 0.01
    assert eps[n // 2 + 100 + 23] == pytest.approx(0.2, abs=0.01)


def test_channels_and_arguments():
    ex = np.column_stack([_sine(0.3), _sine(0.3)])
    ac = np.column_stack([_sine(0.2), _sine(0.3)])
    eps = _error(WindowAmplitudeTrackingError(2, reading="range", channels=[0]), ex, ac)
    assert eps[-1] == pytest.approx(0.1, abs=0.004)
    with pytest.raises(ValueError, match="reading"):
        WindowAmplitudeTrackingError(1, reading="extremum")
