"""Roll-out rewards (mechanisms §2.10): functions of a roll-out's logged signals.

A reward is a callable ``reward(table, settings) -> dict`` where ``table`` is
the roll-out's logged table (``morf_drake.simulation.simulate``: a ``time`` column
and named columns, see :data:`SIGNALS`) and ``settings`` a
:class:`RewardSettings`. It returns the sub-rewards (raw, unweighted, by
name), their weighted contributions (``w_<name>``) and the total under the
key ``"reward"``. Every entry is a float, so each roll-out's row in
``learning.csv`` carries all of them.

Rewards are registered by name in :data:`REWARDS` (:func:`register_reward`),
so a module reward defined elsewhere plugs in by registering itself;
learning tasks name theirs in ``reward.name``.

Base walking (Paper IV eq. 6; reference weighting), statistics over
``t ≥ settings.start`` (1.3 s):

    R = w_d·d − (w_γ·min(γ, γ_max) + w_ξ·ξ + w_ς·ς) [− w_c·c]

* d: displacement (m) of the body along its heading at ``start``.
* γ: ``120·std(z) + 3·mean|ψ − ψ(start)| + 4·mean|θ| + 4·mean|ϕ|`` (body
  height z in m, yaw ψ, pitch θ, roll ϕ in rad), capped at γ_max = 8.
* ξ: ``max(0, 1 − mean(h)/0.025)`` with h the body's clearance, the body
  origin's height minus ``body_rest_height`` (the origin's height when the
  body lies on the ground; MORF: half the main body box, 0.0345 m).
* ς: per leg, the fraction of its ground-contact samples in which the foot
  moves faster than 0.025 m/s horizontally; the worst leg (0..1).
* c (Paper III, optional, ``collision_weight > 0``): ``(1 − min(D, D_max)/D_max)^20``
  with D the smallest distance between neighbouring feet on one side over
  the roll-out and D_max = ``collision_distance``; capped at 1.

Paper III's weighting (w1 = 3, w2 = 1, w3 = 20, w4 = 1, instability cap 1.5)
is the settings' values changed, e.g. ``RewardSettings(slip_weight=1,
instability_cap=1.5, height_weight=0, collision_weight=1)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from morf_drake.metrics import G_PAPERS, mechanical_power

#: Columns a reward may read (those present in the roll-out's table).
SIGNALS = (
    "time",
    "body_x, body_y, body_z (m); body_roll, body_pitch, body_yaw (rad); body_v*/w*",
    "foot<leg>_x/y/z (m), foot_contact_<leg>, foot_slip_<leg> (0/1)",
    "position_/velocity_/torque_/target_<joint> (rad, rad/s, N·m, rad)",
    "cpg_o0, cpg_o1, phi; module sensor columns when the roll-out logs them",
)

#: Horizontal foot speed above which a foot in contact slips (m/s, mechanisms §2.10).
SLIP_SPEED = 0.025
#: Height of MORF's body origin above the ground when the body lies on it (m):
#: half the main body box (0.069 m, mechanisms §3.1).
MORF_BODY_REST_HEIGHT = 0.0345


@dataclass(frozen=True)
class RewardSettings:
    """Weights and constants of a reward (defaults: base walking, Paper IV eq. 6)."""

    start: float = 1.3
    distance_weight: float = 3.0
    instability_weight: float = 1.0
    height_weight: float = 3.0
    slip_weight: float = 0.75
    instability_cap: float = 8.0
    height_reference: float = 0.025
    body_rest_height: float = MORF_BODY_REST_HEIGHT
    slip_speed: float = SLIP_SPEED
    collision_weight: float = 0.0
    collision_distance: float = 0.05
    collision_exponent: float = 20.0
    #: γ's inner weights: std(height), |Δyaw|, |pitch|, |roll| (reference code).
    instability_terms: tuple[float, float, float, float] = (120.0, 3.0, 4.0, 4.0)


RewardFunction = Callable[[Mapping[str, np.ndarray], RewardSettings], dict]
#: Rewards by name (see :func:`register_reward`).
REWARDS: dict[str, RewardFunction] = {}


def register_reward(name: str, function: RewardFunction | None = None):
    """Register ``function`` as reward ``name`` (usable as a decorator)."""

    def _add(f):
        REWARDS[name] = f
        return f

    return _add(function) if function is not None else _add


def get_reward(name: str) -> RewardFunction:
    if name not in REWARDS:
        raise ValueError(f"reward.name must be one of {sorted(REWARDS)}, got {name!r}")
    return REWARDS[name]


def stats_window(table: Mapping[str, np.ndarray], start: float) -> np.ndarray:
    """Boolean mask of the samples at ``t ≥ start`` (at least two, else ``ValueError``)."""
    t = np.asarray(table["time"], dtype=float)
    keep = t >= start - 1e-9
    if keep.sum() < 2:
        raise ValueError(
            f"the roll-out's log has fewer than 2 samples after t = {start:g} s "
            f"(it ends at {t[-1] if t.size else 0:g} s)"
        )
    return keep


def displacement_along_heading(table, keep) -> float:
    """Displacement (m) along the body's heading at the window's start."""
    x, y = np.asarray(table["body_x"])[keep], np.asarray(table["body_y"])[keep]
    yaw0 = float(np.asarray(table["body_yaw"])[keep][0]) if "body_yaw" in table else 0.0
    return float((x[-1] - x[0]) * math.cos(yaw0) + (y[-1] - y[0]) * math.sin(yaw0))


def instability(table, keep, terms=(120.0, 3.0, 4.0, 4.0)) -> float:
    """γ before the cap: weighted std(height), mean |yaw change|, mean |pitch|, mean |roll|."""
    z = np.asarray(table["body_z"])[keep]
    yaw = np.unwrap(np.asarray(table["body_yaw"])[keep])
    pitch = np.asarray(table["body_pitch"])[keep]
    roll = np.asarray(table["body_roll"])[keep]
    a, b, c, d = terms
    return float(
        a * np.std(z)
        + b * np.mean(np.abs(yaw - yaw[0]))
        + c * np.mean(np.abs(pitch))
        + d * np.mean(np.abs(roll))
    )


def foot_legs(table) -> list[int]:
    legs = []
    while f"foot{len(legs)}_x" in table:
        legs.append(len(legs))
    return legs


def slippage(table, keep, speed: float = SLIP_SPEED, foot_radius: float | None = None) -> float:
    """Worst leg's fraction of ground-contact samples with horizontal foot speed > ``speed``.

    Contact from the ``foot_in_contact_<leg>`` (the module sensors') or
    ``foot_contact_<leg>`` columns when logged, else (with
    ``foot_radius``) the foot sphere within 1 mm of the ground.
    """
    t = np.asarray(table["time"], dtype=float)
    worst = 0.0
    if not foot_legs(table):
        raise ValueError("slippage needs the foot<leg>_x/y columns of the roll-out's table")
    for leg in foot_legs(table):
        names = (f"foot_in_contact_{leg}", f"foot_contact_{leg}")
        name = next((n for n in names if n in table), "")
        if name:
            contact = np.asarray(table[name]) > 0.5
        elif foot_radius is not None:
            contact = np.asarray(table[f"foot{leg}_z"]) < foot_radius + 1e-3
        else:
            raise ValueError("slippage needs foot_contact_<leg> columns or a foot radius")
        vx = np.gradient(np.asarray(table[f"foot{leg}_x"]), t)
        vy = np.gradient(np.asarray(table[f"foot{leg}_y"]), t)
        c = contact[keep]
        if c.sum() == 0:
            continue
        slipping = c & (np.hypot(vx, vy)[keep] > speed)
        worst = max(worst, float(slipping.sum() / c.sum()))
    return worst


def min_neighbour_foot_distance(table, keep) -> float:
    """Smallest distance (m) between neighbouring feet on one side (front–middle, middle–hind)."""
    legs = foot_legs(table)
    half = len(legs) // 2
    pts = {
        leg: np.column_stack([np.asarray(table[f"foot{leg}_{a}"])[keep] for a in "xyz"])
        for leg in legs
    }
    best = math.inf
    for side in (range(half), range(half, len(legs))):
        side = list(side)
        for a, b in zip(side[:-1], side[1:], strict=True):
            best = min(best, float(np.min(np.linalg.norm(pts[a] - pts[b], axis=1))))
    return best


@register_reward("base_walking")
def base_walking_reward(table: Mapping[str, np.ndarray], settings: RewardSettings) -> dict:
    """Base walking (Paper IV eq. 6), with Paper III's collision term as an option."""
    s = settings
    keep = stats_window(table, s.start)
    d = displacement_along_heading(table, keep)
    gamma_raw = instability(table, keep, s.instability_terms)
    gamma = min(gamma_raw, s.instability_cap)
    clearance = float(np.mean(np.asarray(table["body_z"])[keep])) - s.body_rest_height
    xi = max(0.0, 1.0 - clearance / s.height_reference)
    slip = slippage(table, keep, s.slip_speed)
    out = {
        "distance": d,
        "instability": gamma,
        "instability_raw": gamma_raw,
        "height_error": xi,
        "slippage": slip,
        "w_distance": s.distance_weight * d,
        "w_instability": s.instability_weight * gamma,
        "w_height_error": s.height_weight * xi,
        "w_slippage": s.slip_weight * slip,
    }
    total = out["w_distance"] - (out["w_instability"] + out["w_height_error"] + out["w_slippage"])
    if s.collision_weight > 0:
        dist = min_neighbour_foot_distance(table, keep)
        frac = min(dist, s.collision_distance) / s.collision_distance
        coll = min(1.0, (1.0 - frac) ** s.collision_exponent)
        out["collision"] = coll
        out["w_collision"] = s.collision_weight * coll
        total -= out["w_collision"]
    out["reward"] = float(total)
    return out


def gait_metrics(table: Mapping[str, np.ndarray], start: float, total_mass: float) -> dict:
    """Speed (m/s), mean mechanical power (W) and cost of transport (mechanisms §2.11)."""
    keep = stats_window(table, start)
    t = np.asarray(table["time"])[keep]
    d = displacement_along_heading(table, keep)
    speed = d / (t[-1] - t[0])
    power = mechanical_power(table)
    p = float(np.mean(power[keep])) if power is not None else float("nan")
    cot = p / (total_mass * G_PAPERS * speed) if speed > 1e-6 else float("nan")
    return {"speed": float(speed), "power": p, "cot": float(cot)}


# --------------------------------------------------------------------------- Paper V


@dataclass(frozen=True)
class Paper5Weights:
    """The weights of one of Paper V's rewards (eqs. 7–9): w_d, w_γ, w_ξ, w_ς, w_δ."""

    distance: float
    instability: float
    height_error: float
    slippage: float
    heading_error: float = 0.0


#: Paper V's rewards (thesis Paper V, Sect. 3.1): the base pattern Wb0 (eq. 7),
#: the steering module Wb1 (eq. 8) and the step-climbing module Wb2 (eq. 9).
#: Eq. 9 writes a w_δ·δ term but gives no w_δ (and says the step reward is the
#: base's "with the exclusion of ξ"): w_δ = 0 there. These are Paper IV's
#: base (eq. 6), directional (eq. 9) and obstacle (eq. 7) weights.
PAPER5_WEIGHTS: dict[str, Paper5Weights] = {
    "paper5_base": Paper5Weights(3.0, 1.0, 3.0, 0.75),
    "paper5_steering": Paper5Weights(0.1, 1.0, 3.0, 1.0, 6.0),
    "paper5_step": Paper5Weights(0.5, 1.0, 0.0, 0.5),
}


def mean_abs_heading_error(table, keep) -> float:
    """δ: mean |heading error| (rad) over the window where the target is there."""
    e = np.abs(np.asarray(table["heading_error"], dtype=float))
    mask = keep.copy()
    if "target_visible" in table:
        mask &= np.asarray(table["target_visible"]) > 0.5
    return float(np.mean(e[mask])) if mask.any() else 0.0


def paper5_reward(
    table: Mapping[str, np.ndarray], settings: RewardSettings, weights: Paper5Weights
) -> dict:
    """R = w_d·d − (w_γ·min(γ, γ_max) + w_ξ·ξ + w_ς·ς + w_δ·δ) (Paper V eqs. 7–9).

    d, γ, ξ, ς as :func:`base_walking_reward` (``settings``: the window
    start, cap, reference height, slip speed); δ: :func:`mean_abs_heading_error`
    (only for a non-zero w_δ; needs the ``heading_error`` column). The terms
    with a zero weight are left out of the result.
    """
    s, w = settings, weights
    keep = stats_window(table, s.start)
    d = displacement_along_heading(table, keep)
    out = {"distance": d, "w_distance": w.distance * d}
    total = w.distance * d
    gamma_raw = instability(table, keep, s.instability_terms)
    terms = {
        "instability": (w.instability, lambda: min(gamma_raw, s.instability_cap)),
        "height_error": (
            w.height_error,
            lambda: max(
                0.0,
                1.0
                - (float(np.mean(np.asarray(table["body_z"])[keep])) - s.body_rest_height)
                / s.height_reference,
            ),
        ),
        "slippage": (w.slippage, lambda: slippage(table, keep, s.slip_speed)),
        "heading_error": (w.heading_error, lambda: mean_abs_heading_error(table, keep)),
    }
    for name, (weight, value) in terms.items():
        if weight == 0.0:
            continue
        v = float(value())
        out[name] = v
        out[f"w_{name}"] = weight * v
        total -= weight * v
    out["instability_raw"] = gamma_raw
    out["reward"] = float(total)
    return out


def _paper5(name: str) -> RewardFunction:
    def reward(table: Mapping[str, np.ndarray], settings: RewardSettings) -> dict:
        return paper5_reward(table, settings, PAPER5_WEIGHTS[name])

    reward.__name__ = f"{name}_reward"
    reward.__doc__ = f"Paper V's reward {name} (:data:`PAPER5_WEIGHTS`)."
    return reward


for _name in PAPER5_WEIGHTS:
    register_reward(_name, _paper5(_name))
