"""Signal measurements shared by tests, metrics and studies.

These work on sampled time series (``t`` in seconds, ``y`` any unit) and make
no assumption about where the samples came from (a VectorLogSink, a CSV).
"""

from __future__ import annotations

import numpy as np


def _as_1d(name: str, x) -> np.ndarray:
    a = np.asarray(x, dtype=float).ravel()
    if a.size < 3:
        raise ValueError(f"{name} needs at least 3 samples, got {a.size}")
    return a


def upward_crossings(t, y, level: float | None = None) -> np.ndarray:
    """Times at which ``y`` crosses ``level`` upward (linear interpolation).

    ``level`` defaults to the mean of ``y``.
    """
    t = _as_1d("t", t)
    y = _as_1d("y", y)
    if level is None:
        level = float(np.mean(y))
    s = y - level
    idx = np.nonzero((s[:-1] < 0.0) & (s[1:] >= 0.0))[0]
    frac = -s[idx] / (s[idx + 1] - s[idx])
    return t[idx] + frac * (t[idx + 1] - t[idx])


def measure_frequency(t, y, level: float | None = None) -> float:
    """Mean frequency in Hz from upward crossings of ``level`` (default: mean).

    Returns ``nan`` when fewer than two crossings are present.
    """
    c = upward_crossings(t, y, level)
    if c.size < 2:
        return float("nan")
    return float((c.size - 1) / (c[-1] - c[0]))


def measure_amplitude(y) -> float:
    """Half the peak-to-peak value of ``y``."""
    y = _as_1d("y", y)
    return 0.5 * float(np.max(y) - np.min(y))


def cycle_amplitude(t, y, cycle_starts) -> float:
    """Mean over whole cycles of half the peak-to-peak value (mechanisms §2.3).

    ``cycle_starts``: the times the cycles start (e.g. :func:`upward_crossings`
    of the CPG's output); with fewer than two, half the peak-to-peak of all of ``y``.
    """
    if len(cycle_starts) < 2:
        return 0.5 * float(np.max(y) - np.min(y))
    amps = []
    for a, b in zip(cycle_starts[:-1], cycle_starts[1:], strict=True):
        m = (t >= a) & (t < b)
        if m.sum() >= 2:
            amps.append(0.5 * float(np.max(y[m]) - np.min(y[m])))
    return float(np.mean(amps)) if amps else 0.5 * float(np.max(y) - np.min(y))


def phase_of(t, y, frequency_hz: float) -> float:
    """Phase (rad) of the ``frequency_hz`` component of ``y`` (complex demodulation).

    Use over a whole number of periods for an unbiased value.
    """
    t = _as_1d("t", t)
    y = _as_1d("y", y)
    z = np.sum((y - np.mean(y)) * np.exp(-2j * np.pi * frequency_hz * t))
    return float(np.angle(z))


def phase_lag(t, reference, delayed, frequency_hz: float) -> float:
    """How far ``delayed`` lags ``reference`` at ``frequency_hz``, wrapped to (−π, π]."""
    d = phase_of(t, reference, frequency_hz) - phase_of(t, delayed, frequency_hz)
    return float(np.angle(np.exp(1j * d)))


def settling_time(t, y, final: float, band: float) -> float:
    """First time after which ``y`` stays within ``final ± band`` until the end.

    Returns ``nan`` when the last sample is outside the band.
    """
    t = _as_1d("t", t)
    y = _as_1d("y", y)
    outside = np.abs(y - final) > band
    if outside[-1]:
        return float("nan")
    if not outside.any():
        return float(t[0])
    last = int(np.nonzero(outside)[0][-1])
    return float(t[last + 1])


def lag_errors(command, actual, max_lag: int) -> np.ndarray:
    """Mean |command(n − d) − actual(n)| for d = 0 … ``max_lag`` samples (same sampling).

    ``command``, ``actual``: (N,) or (N, k) samples (k signals averaged);
    every lag is scored over the same samples n ≥ ``max_lag``.
    """
    c = np.asarray(command, dtype=float)
    a = np.asarray(actual, dtype=float)
    if c.shape != a.shape or c.ndim not in (1, 2):
        raise ValueError(
            f"command and actual must have one shape (N,) or (N, k), got {c.shape} and {a.shape}"
        )
    max_lag = int(max_lag)
    if max_lag < 0 or c.shape[0] <= max_lag + 1:
        raise ValueError(f"max_lag must be in [0, {c.shape[0] - 2}], got {max_lag}")
    n = c.shape[0]
    return np.array(
        [float(np.mean(np.abs(c[max_lag - d : n - d] - a[max_lag:]))) for d in range(max_lag + 1)]
    )


def best_lag(command, actual, max_lag: int) -> int:
    """The delay d (samples) that minimises :func:`lag_errors`: the forward model's d."""
    return int(np.argmin(lag_errors(command, actual, max_lag)))
