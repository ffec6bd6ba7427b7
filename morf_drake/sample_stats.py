"""Mean ± SD of repeated samples (trials, seeds, runs): computed and written in one place.

Every "mean ± SD" of the package comes from here: the study tables and
figures, the learning-study curves and the learning figures. The SD is the
sample SD (ddof 1); what a single sample's SD is differs by use (0 where a
table shows "no spread", NaN where a figure shows none), so callers say it.
"""

from __future__ import annotations

import math

import numpy as np


def mean_sd(values, single_sd: float = float("nan")) -> tuple[float, float, int]:
    """Mean, sample SD (ddof 1) and count of the finite ``values``.

    ``single_sd``: the SD of a single finite value (there is no spread to
    estimate). No finite value: (NaN, NaN, 0).
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size:
        return float("nan"), float("nan"), 0
    sd = float(np.std(v, ddof=1)) if v.size > 1 else float(single_sd)
    return float(np.mean(v)), sd, int(v.size)


def mean_sd_over(samples, single_sd: float = float("nan")) -> tuple[np.ndarray, np.ndarray, int]:
    """Mean and sample SD over the first axis of ``samples`` (one row per repetition).

    No value is left out (a NaN in any repetition makes that column NaN);
    ``single_sd``: the SD of every column when there is one repetition.
    Returns (mean, sd, repetitions).
    """
    arr = np.asarray(samples, dtype=float)
    n = len(arr)
    sd = arr.std(axis=0, ddof=1) if n > 1 else np.full(arr.shape[1:], float(single_sd))
    return arr.mean(axis=0), sd, n


def format_mean_sd(
    mean: float,
    sd: float,
    n: int | None = None,
    *,
    fmt: str = ".4g",
    sd_fmt: str = "",
    missing: str = "",
) -> str:
    """``mean ± sd`` as text.

    ``fmt``: the format of the mean (and of the SD unless ``sd_fmt``).
    ``n``: the count; with ``n`` given, a single value is shown without its
    SD and no value as ``missing`` (``"n/a"`` if empty). ``missing``: the text
    of a non-finite number (empty: as Python formats it, ``nan``).
    """
    if n is not None and n == 0:
        return missing or "n/a"

    def text(x: float, f: str) -> str:
        return f"{x:{f}}" if not missing or math.isfinite(x) else missing

    if n is not None and n == 1:
        return text(mean, fmt)
    return f"{text(mean, fmt)} ± {text(sd, sd_fmt or fmt)}"
