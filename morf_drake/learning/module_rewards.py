"""Rewards of the sub-behaviour modules (mechanisms §2.10; thesis Paper IV eqs. 7–14).

Every module reward has the form of the base-walking reward (eq. 6) with its
own weights and extra terms:

    R = w_d·d − (w_γ·min(γ, 8) + w_ξ·ξ + w_ς·ς + Σ w_x·x)

over the roll-out samples at ``t ≥ start`` (1.3 s: after the 1 s hold and the
settling that follows). Sub-rewards (SI units, rad):

* d: displacement of the body origin along its heading at ``start``.
* γ (instability): ``120·std(z) + 3·mean|ψ − ψ₀| + 4·mean|θ| + 4·mean|ϕ|``
  (body height z, yaw ψ, pitch θ, roll ϕ; the reference code's weighting),
  capped at 8.
* ξ (body height error): ``max(0, 1 − c̄/0.025)`` with c̄ the mean clearance,
  body origin height minus its height when the body rests on the ground
  (MORF: 0.0345 m, half the main body box).
* ς (slippage): per leg, the fraction of its contact samples in which the
  foot moves faster than 0.025 m/s horizontally; the worst leg. Contact from
  ``foot_in_contact_<leg>`` (the plant's contacts, right on raised terrain)
  when logged, else ``foot_contact_<leg>``.
* τµ, τσ (body posture): mean |ϕ| and variance of ϕ (the tilt about the
  walking axis).
* δ (directional): mean |heading error| (``heading_error`` column), over
  the samples where the target is there (``target_visible``, if logged).
* λy (high, narrow): the smallest lateral distance between the feet of a
  left–right leg pair (front, middle, hind), across the body's heading,
  over the window ("minimum body width").
* λz (high, low): the smallest body clearance over the window ("minimum
  body height").
* d_z (wall): the rise of the body origin over the window (climb height).

Weights (Paper IV; ``MODULE_REWARD_WEIGHTS``):

=========  ====  ====  ====  ====  =====================================
module     w_d   w_γ   w_ξ   w_ς   extra
=========  ====  ====  ====  ====  =====================================
obstacle   0.5   1     0     0.5   —                          (eq. 7)
tilt       2     1     0     0.5   + 40·τµ + 10·τσ            (eq. 8)
direction  0.1   1     3     1     + 6·δ                      (eq. 9)
high       3     10    0     1     − 2·λy − 15·λz             (eq. 10)
low        3     10    0     1     + 60·λz                    (eq. 11)
narrow     3     10    0     1     + 60·λy                    (eq. 12)
pipe       5     1     0     0.75  —                          (eq. 13)
wall       0.6   1     0     0.75  − 6·d_z                    (eq. 14)
=========  ====  ====  ====  ====  =====================================

(Extra terms sit inside the subtracted bracket: a negative weight rewards
the quantity. Eq. 13 names λy but gives it no weight; it is left out.)

:func:`module_reward` returns every raw sub-reward, its weighted
contribution ``w_<name>`` and the total ``reward``, all floats.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields

import numpy as np

from morf_drake.learning import rewards
from morf_drake.learning.rewards import SLIP_SPEED
from morf_drake.validation import check_choice

#: MORF's body-origin height when the body rests on the ground (m): half the
#: main body box (0.069 m, mechanisms §3.1); the base-walking reward's.
BODY_REST_HEIGHT = rewards.MORF_BODY_REST_HEIGHT
#: Statistics skip the samples before this time (s), mechanisms §2.10; the base-walking reward's.
STATS_START = rewards.RewardSettings.start
#: Left–right leg pairs (front, middle, hind) of MORF's leg order.
BILATERAL_PAIRS = ((0, 3), (1, 4), (2, 5))


@dataclass(frozen=True)
class ModuleRewardWeights:
    """The weights of one module reward (see the module docstring for the terms)."""

    distance: float = 0.0
    instability: float = 1.0
    height_error: float = 0.0
    slippage: float = 0.0
    tilt_mean: float = 0.0
    tilt_variance: float = 0.0
    heading_error: float = 0.0
    min_width: float = 0.0
    min_height: float = 0.0
    climb: float = 0.0
    instability_cap: float = 8.0


MODULE_REWARD_WEIGHTS: dict[str, ModuleRewardWeights] = {
    "obstacle": ModuleRewardWeights(distance=0.5, slippage=0.5),
    "tilt": ModuleRewardWeights(distance=2.0, slippage=0.5, tilt_mean=40.0, tilt_variance=10.0),
    "direction": ModuleRewardWeights(
        distance=0.1, height_error=3.0, slippage=1.0, heading_error=6.0
    ),
    "high": ModuleRewardWeights(
        distance=3.0, instability=10.0, slippage=1.0, min_width=-2.0, min_height=-15.0
    ),
    "low": ModuleRewardWeights(distance=3.0, instability=10.0, slippage=1.0, min_height=60.0),
    "narrow": ModuleRewardWeights(distance=3.0, instability=10.0, slippage=1.0, min_width=60.0),
    "pipe": ModuleRewardWeights(distance=5.0, slippage=0.75),
    "wall": ModuleRewardWeights(distance=0.6, slippage=0.75, climb=-6.0),
}

#: Sub-reward name of each weight field (the order of the returned dict).
_TERMS = (
    "instability",
    "height_error",
    "slippage",
    "tilt_mean",
    "tilt_variance",
    "heading_error",
    "min_width",
    "min_height",
    "climb",
)


def _col(table: Mapping[str, np.ndarray], name: str) -> np.ndarray:
    if name not in table:
        raise ValueError(f"the roll-out's table has no column {name!r}")
    return np.asarray(table[name], dtype=float)


def stats_window(table: Mapping[str, np.ndarray], start: float = STATS_START) -> np.ndarray:
    """Boolean mask of the samples at ``t ≥ start`` (at least two, else ``ValueError``)."""
    _col(table, "time")
    return rewards.stats_window(table, start)


def displacement(table, keep) -> float:
    """d: displacement (m) of the body origin along its heading at the window's start."""
    _col(table, "body_yaw")
    return rewards.displacement_along_heading(table, keep)


def instability(table, keep) -> float:
    """γ before the cap: 120·std(z) + 3·mean|ψ − ψ₀| + 4·mean|θ| + 4·mean|ϕ|."""
    for name in ("body_z", "body_yaw", "body_pitch", "body_roll"):
        _col(table, name)
    return rewards.instability(table, keep)


def slippage(table, keep, speed: float = SLIP_SPEED) -> float:
    """ς: the worst leg's fraction of contact samples with horizontal foot speed > ``speed``."""
    return rewards.slippage(table, keep, speed)


def min_lateral_foot_distance(table, keep) -> float:
    """λy: smallest distance (m) across the heading between the feet of a left–right pair."""
    yaw = _col(table, "body_yaw")[keep]
    nx, ny = -np.sin(yaw), np.cos(yaw)  # the body's left direction in world
    best = math.inf
    for a, b in BILATERAL_PAIRS:
        dx = _col(table, f"foot{a}_x")[keep] - _col(table, f"foot{b}_x")[keep]
        dy = _col(table, f"foot{a}_y")[keep] - _col(table, f"foot{b}_y")[keep]
        best = min(best, float(np.min(np.abs(dx * nx + dy * ny))))
    return best


def _heading_error(table, keep) -> float:
    e = np.abs(_col(table, "heading_error"))
    mask = keep.copy()
    if "target_visible" in table:
        mask &= _col(table, "target_visible") > 0.5
    return float(np.mean(e[mask])) if mask.any() else 0.0


def module_reward(
    table: Mapping[str, np.ndarray],
    module: str | ModuleRewardWeights,
    start: float = STATS_START,
    body_rest_height: float = BODY_REST_HEIGHT,
) -> dict[str, float]:
    """The reward of ``module`` (a name of :data:`MODULE_REWARD_WEIGHTS`, or weights).

    ``table``: a roll-out's logged table (``morf_drake.simulation.simulate`` of a
    :func:`~morf_drake.build.build_scenario` Diagram with scenes and module
    sensing). Returns ``distance`` and the sub-rewards with a non-zero
    weight (raw), their contributions ``w_<name>`` (``w_distance`` added,
    the others subtracted) and ``reward``; ``instability_raw`` is γ before
    the cap.
    """
    if isinstance(module, str):
        check_choice("module", module, tuple(MODULE_REWARD_WEIGHTS))
        w = MODULE_REWARD_WEIGHTS[module]
    else:
        w = module
    keep = stats_window(table, start)
    z = _col(table, "body_z")[keep]
    roll = _col(table, "body_roll")[keep]
    gamma_raw = instability(table, keep)
    values = {
        "instability": lambda: min(gamma_raw, w.instability_cap),
        "height_error": lambda: max(0.0, 1.0 - (float(np.mean(z)) - body_rest_height) / 0.025),
        "slippage": lambda: slippage(table, keep),
        "tilt_mean": lambda: float(np.mean(np.abs(roll))),
        "tilt_variance": lambda: float(np.var(roll)),
        "heading_error": lambda: _heading_error(table, keep),
        "min_width": lambda: min_lateral_foot_distance(table, keep),
        "min_height": lambda: float(np.min(z)) - body_rest_height,
        "climb": lambda: float(z[-1] - z[0]),
    }
    d = displacement(table, keep)
    out = {"distance": d, "w_distance": w.distance * d}
    total = w.distance * d
    for name in _TERMS:
        weight = getattr(w, name)
        if weight == 0.0:
            continue
        value = float(values[name]())
        out[name] = value
        out[f"w_{name}"] = weight * value
        total -= weight * value
    out["instability_raw"] = gamma_raw
    out["reward"] = float(total)
    return out


def reward_function(module: str):
    """``reward(table, settings=None) -> dict`` of ``module``, for a learning task's registry.

    ``settings`` may carry ``start`` (s) and ``body_rest_height`` (m); others
    are ignored (a module's weights are :data:`MODULE_REWARD_WEIGHTS`).
    """
    check_choice("module", module, tuple(MODULE_REWARD_WEIGHTS))

    def reward(table: Mapping[str, np.ndarray], settings=None) -> dict[str, float]:
        start = getattr(settings, "start", STATS_START)
        rest = getattr(settings, "body_rest_height", BODY_REST_HEIGHT)
        return module_reward(table, module, start=start, body_rest_height=rest)

    reward.__name__ = f"{module}_reward"
    return reward


for _module in MODULE_REWARD_WEIGHTS:
    # A learning task names a module's reward by the module: reward: {name: obstacle}.
    rewards.register_reward(_module, reward_function(_module))


def weights_table() -> list[dict]:
    """One row per module: its name and weights (for reports)."""
    return [
        {"module": m, **{f.name: getattr(w, f.name) for f in fields(w)}}
        for m, w in MODULE_REWARD_WEIGHTS.items()
    ]


__all__ = [
    "BODY_REST_HEIGHT",
    "MODULE_REWARD_WEIGHTS",
    "STATS_START",
    "ModuleRewardWeights",
    "displacement",
    "instability",
    "min_lateral_foot_distance",
    "module_reward",
    "reward_function",
    "slippage",
    "stats_window",
    "weights_table",
]
