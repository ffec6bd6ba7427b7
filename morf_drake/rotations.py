"""Quaternion → roll-pitch-yaw, the one place it is done (with normalisation first).

A discrete MultibodyPlant integrates a floating base's quaternion without
renormalising it: its norm drifts (MORF walking: |q| = 1.00039 after 20 s,
1.0011 after 60 s of ``morf_open_loop``). Drake normalises before it uses the
quaternion, so the dynamics are unaffected, but a logged (qw, qx, qy, qz) is
not a unit quaternion; normalise before deriving angles.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RollPitchYaw


def normalized_wxyz(q) -> np.ndarray:
    """``q`` (…, 4) as (qw, qx, qy, qz) divided by its norm (rows, for a 2-D array)."""
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def roll_pitch_yaw(q) -> np.ndarray:
    """(roll, pitch, yaw) in rad of a quaternion (qw, qx, qy, qz), or (N, 3) of N rows."""
    q = normalized_wxyz(q)
    if q.ndim == 1:
        return RollPitchYaw(Quaternion(q)).vector()
    return np.array([RollPitchYaw(Quaternion(row)).vector() for row in q]).reshape(-1, 3)


__all__ = ["normalized_wxyz", "roll_pitch_yaw"]
