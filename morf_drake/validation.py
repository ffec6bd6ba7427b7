"""Argument checks that raise ``ValueError`` naming the field and its allowed range.

Every public constructor and setter validates its inputs with these helpers so
that a user sees, e.g., ``phi must be in (0, 3.14159), got 4.0`` instead of a
traceback from inside Drake.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np


def _fmt(x: float) -> str:
    if x == math.inf:
        return "inf"
    if x == -math.inf:
        return "-inf"
    return f"{x:.6g}"


def check_range(
    name: str,
    value: float,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
    note: str = "",
) -> float:
    """Return ``float(value)`` if it lies in the interval, else raise ``ValueError``.

    ``low_open``/``high_open`` exclude the bound. The message names ``name`` and
    the interval in the usual bracket notation, followed by ``note`` (units,
    where the bounds come from) in parentheses.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    # An infinite bound is always open: ±inf itself is not a valid value.
    lo_ok = v > low if (low_open or low == -math.inf) else v >= low
    hi_ok = v < high if (high_open or high == math.inf) else v <= high
    if not (lo_ok and hi_ok) or math.isnan(v):
        lb = "(" if low_open or low == -math.inf else "["
        hb = ")" if high_open or high == math.inf else "]"
        why = f" ({note})" if note else ""
        raise ValueError(
            f"{name} must be in {lb}{_fmt(low)}, {_fmt(high)}{hb}{why}, got {value!r}"
        )
    return v


def check_positive(name: str, value: float) -> float:
    """``value > 0``."""
    return check_range(name, value, 0.0, math.inf, low_open=True)


def check_nonnegative(name: str, value: float) -> float:
    """``value >= 0``."""
    return check_range(name, value, 0.0, math.inf)


def check_int(name: str, value: int, low: int | None = None, high: int | None = None) -> int:
    """An integer within ``[low, high]`` (either bound optional)."""
    try:
        is_integer = not isinstance(value, bool) and float(value).is_integer()
    except (TypeError, ValueError):
        is_integer = False
    if not is_integer:
        raise ValueError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        lo = "-inf" if low is None else str(low)
        hi = "inf" if high is None else str(high)
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return v


def check_phi(name: str, value: float) -> float:
    """The SO(2) frequency parameter φ, which must lie in the open interval (0, π)."""
    return check_range(name, value, 0.0, math.pi, low_open=True, high_open=True)


def check_array(
    name: str, value: Sequence[float] | np.ndarray, shape: tuple[int, ...]
) -> np.ndarray:
    """A float array of exactly ``shape``; a size-matching flat array is not reshaped."""
    arr = np.asarray(value, dtype=float)
    if arr.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must contain only finite numbers")
    return arr


def check_choice(name: str, value: str, allowed: Sequence[str]) -> str:
    """One of a fixed set of names."""
    if value not in allowed:
        raise ValueError(f"{name} must be one of {sorted(allowed)}, got {value!r}")
    return value


def warn(message: str) -> None:
    """Emit a ``UserWarning`` attributed to the caller's caller."""
    warnings.warn(message, UserWarning, stacklevel=3)
