"""What PIBB learns: a parameter vector θ and how it becomes motor-layer weights.

* ``indirect`` (60 for MORF), ``semi_indirect`` (180), ``direct`` (360): θ is
  the motor layer's base weight set flattened in its documented C order
  (``morf_drake.systems.motor``); the task's initial weights (3, H) are given
  to every leg pair / leg.
* ``cpg_only`` (the Paper III baseline, 6 parameters): an amplitude and an
  offset per joint group, θ = (a_BC, a_CF, a_FT, b_BC, b_CF, b_FT), pattern
  ``q_j = b_j + a_j · s_j(n)/A`` with s = o0 for BC and o1 for CF and FT and
  A the SO(2) amplitude — the CPG's own signals, no phase-tuned kernels. It
  runs on the same indirect motor layer: the pattern is expressed by the
  linear map θ → W (3, H) that least-squares fits each basis pattern over the
  limit cycle at the run's φ (:func:`cpg_only_basis`; residual ≈ 1e-3 of
  the amplitude), so one Diagram serves every encoding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from morf_drake.systems.motor import JOINTS_PER_LEG, weight_shape
from morf_drake.systems.premotor import (
    DEFAULT_NUM_KERNELS,
    DEFAULT_SIGMA2,
    compute_rbf_centres,
    rbf_activations,
    so2_limit_cycle,
)
from morf_drake.validation import check_array, check_choice

LEARNED_ENCODINGS = ("indirect", "semi_indirect", "direct", "cpg_only")
#: SO(2) limit-cycle amplitude at α = 1.01 (mechanisms §2.1).
CPG_AMPLITUDE = 0.198


def motor_encoding(encoding: str) -> str:
    """The MotorLayer encoding that runs a learned encoding."""
    check_choice("encoding", encoding, LEARNED_ENCODINGS)
    return "indirect" if encoding == "cpg_only" else encoding


def cpg_only_basis(
    phi: float,
    num_kernels: int = DEFAULT_NUM_KERNELS,
    sigma2: float = DEFAULT_SIGMA2,
    alpha: float = 1.01,
) -> np.ndarray:
    """Basis B (6, 3, H): W = Σ_p θ_p B_p realises the CPG-only pattern (module docstring)."""
    centres = compute_rbf_centres(num_kernels)
    _, orbit = so2_limit_cycle(phi, alpha)
    P = np.array([rbf_activations(o, centres, sigma2) for o in orbit])  # (N, H)
    gram = P.T @ P + 1e-9 * np.eye(num_kernels)
    signals = {0: orbit[:, 0] / CPG_AMPLITUDE, 1: orbit[:, 1] / CPG_AMPLITUDE}
    source = (0, 1, 1)  # BC ← o0, CF ← o1, FT ← o1
    basis = np.zeros((6, JOINTS_PER_LEG, num_kernels))
    for j in range(JOINTS_PER_LEG):
        basis[j, j] = np.linalg.solve(gram, P.T @ signals[source[j]])
        basis[3 + j, j] = np.linalg.solve(gram, P.T @ np.ones(len(orbit)))
    return basis


@dataclass
class Encoding:
    """θ ↔ base weights for one encoding, number of kernels and legs."""

    name: str
    num_kernels: int = DEFAULT_NUM_KERNELS
    num_legs: int = 6
    phi: float = 0.015 * math.pi
    sigma2: float = DEFAULT_SIGMA2

    def __post_init__(self):
        self.name = check_choice("encoding", self.name, LEARNED_ENCODINGS)
        self.motor = motor_encoding(self.name)
        self.shape = weight_shape(self.motor, self.num_kernels, self.num_legs)
        self._basis = (
            cpg_only_basis(self.phi, self.num_kernels, self.sigma2)
            if self.name == "cpg_only"
            else None
        )

    @property
    def dimension(self) -> int:
        return 6 if self.name == "cpg_only" else int(np.prod(self.shape))

    def weights(self, theta) -> np.ndarray:
        """θ → base weights in the MotorLayer's shape."""
        theta = check_array("theta", theta, (self.dimension,))
        if self._basis is not None:
            return np.tensordot(theta, self._basis, axes=1)
        return theta.reshape(self.shape).copy()

    def theta_from_weights(self, indirect_weights) -> np.ndarray:
        """Initial θ from an indirect weight set (3, H) (copied to every pair / leg).

        Not available for ``cpg_only`` (give its six numbers instead).
        """
        w = check_array("initial weights", indirect_weights, (JOINTS_PER_LEG, self.num_kernels))
        if self.name == "cpg_only":
            raise ValueError("cpg_only takes initial.cpg_only (6 numbers), not weights")
        if self.name == "indirect":
            return w.ravel().copy()
        return np.broadcast_to(w, self.shape).ravel().copy()
