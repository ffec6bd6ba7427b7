"""Naming and ordering conventions shared by mechanisms, robots and scenarios (mechanisms §1, 2.7).

Neither a mechanism nor a robot owns these facts, so both import them from here.

* Legs 0, 1, 2 = left front, middle, hind; 3, 4, 5 = right front, middle, hind.
* Joints per leg: BC (body-coxa), CF (coxa-femur), FT (femur-tibia).
* Joint vectors of MORF are **leg-major**: index ``3 * leg + joint`` with joint
  0 = BC, 1 = CF, 2 = FT, i.e. ``BC0, CF0, FT0, BC1, CF1, FT1, ..., FT5``.
"""

from __future__ import annotations

import math

NUM_LEGS: int = 6
JOINT_TYPES: tuple[str, ...] = ("BC", "CF", "FT")
LEFT_LEGS: tuple[int, ...] = (0, 1, 2)
RIGHT_LEGS: tuple[int, ...] = (3, 4, 5)
#: Legs fed the half-period-delayed pattern in the tripod gait (mechanisms §2.7).
TRIPOD_DELAYED_LEGS: tuple[int, ...] = (1, 3, 5)
#: Leg pairs for semi-indirect encoding: front, middle, hind.
LEG_PAIRS: tuple[tuple[int, int], ...] = ((0, 3), (1, 4), (2, 5))

MORF_JOINT_NAMES: tuple[str, ...] = tuple(
    f"{jt}{leg}" for leg in range(NUM_LEGS) for jt in JOINT_TYPES
)


def joint_index(leg: int, joint_type: str) -> int:
    """Index of a joint in a leg-major MORF joint vector."""
    if not 0 <= leg < NUM_LEGS:
        raise ValueError(f"leg must be in [0, {NUM_LEGS - 1}], got {leg}")
    if joint_type not in JOINT_TYPES:
        raise ValueError(f"joint_type must be one of {list(JOINT_TYPES)}, got {joint_type!r}")
    return 3 * leg + JOINT_TYPES.index(joint_type)


def _deg(lo: float, hi: float) -> tuple[float, float]:
    return (math.radians(lo), math.radians(hi))


#: Reference joint-target limits in radians (mechanisms §2.7), per leg, BC/CF/FT.
#: BC limits are those of the joint angle *after* the right-side sign flip.
MORF_BC_LIMITS: tuple[tuple[float, float], ...] = (
    _deg(-110, 22),  # leg 0, front left
    _deg(-22, 22),  # leg 1, middle left
    _deg(-22, 110),  # leg 2, hind left
    _deg(-22, 110),  # leg 3, front right
    _deg(-22, 22),  # leg 4, middle right
    _deg(-110, 22),  # leg 5, hind right
)
MORF_CF_LIMITS: tuple[float, float] = _deg(-60, 130)
MORF_FT_LIMITS: tuple[float, float] = _deg(-175, 0)

#: MORF start posture (mechanisms §2.7): BC = 0, CF = 2.0595 rad, FT = 0.
MORF_START_POSTURE: tuple[float, float, float] = (0.0, 2.0595, 0.0)


def morf_joint_limits() -> list[tuple[float, float]]:
    """Joint-target limits (rad) for the 18 MORF joints in leg-major order."""
    out: list[tuple[float, float]] = []
    for leg in range(NUM_LEGS):
        out += [MORF_BC_LIMITS[leg], MORF_CF_LIMITS, MORF_FT_LIMITS]
    return out
