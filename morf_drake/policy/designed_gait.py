"""A designed CPG-RBF base gait: RBF weights fitted to a sinusoidal tripod pattern.

Used when a scenario asks for the CPG-RBF pattern without a policy file, so the
premotor/motor chain can run (and be compared with the plain CPG gait) on a
machine without learned weights. The target pattern, per leg before the
right-side BC flip, over one CPG period:

    BC(n) = bc_amplitude · o0(n) / A,   CF(n) = cf_offset + cf_lift · o1(n) / A,
    FT(n) = ft_offset,

with A ≈ 0.198 the SO(2) amplitude, i.e. the same pattern as the robot's
``cpg`` gait (``morf_drake.robots.registry``). The weights W (3 × H) minimise
Σ_n ‖W·P(o(n)) − target(n)‖² + λ‖W‖² over the limit cycle at ``fit_phi``
(ridge λ keeps them smooth); the fitted pattern scales with φ like any CPG-RBF
pattern (mechanisms §2.6).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from morf_drake.systems.premotor import (
    DEFAULT_NUM_KERNELS,
    DEFAULT_SIGMA2,
    compute_rbf_centres,
    rbf_activations,
    so2_limit_cycle,
)
from morf_drake.validation import check_nonnegative, check_positive

#: SO(2) limit-cycle amplitude at α = 1.01 (mechanisms §2.1).
CPG_AMPLITUDE = 0.198


def designed_base_weights(
    num_kernels: int = DEFAULT_NUM_KERNELS,
    sigma2: float = DEFAULT_SIGMA2,
    *,
    bc_amplitude: float = 0.30,
    cf_offset: float = 2.0595,
    cf_lift: float = -0.25,
    ft_offset: float = 0.0,
    fit_phi: float = 0.02 * math.pi,
    ridge: float = 1e-6,
) -> np.ndarray:
    """Indirect-encoding base weights (3, H), rows BC, CF, FT, for the pattern above.

    The kernels are those of a default :class:`~morf_drake.systems.premotor.RbfLayer`
    (centres at its default φ); ``fit_phi`` only chooses the orbit fitted on.
    The fit is kept per argument set for the process (each call gets its own
    copy): every MORF Diagram built without a policy file asks for it.
    """
    sigma2 = check_positive("sigma2", sigma2)
    check_nonnegative("ridge", ridge)
    fit = _designed_base_weights(
        num_kernels,
        *map(float, (sigma2, bc_amplitude, cf_offset, cf_lift, ft_offset, fit_phi, ridge)),
    )
    return fit.copy()


@functools.lru_cache(maxsize=64)
def _designed_base_weights(
    num_kernels, sigma2, bc_amplitude, cf_offset, cf_lift, ft_offset, fit_phi, ridge
) -> np.ndarray:
    """:func:`designed_base_weights` of checked arguments (cached, read-only)."""
    centres = compute_rbf_centres(num_kernels)
    _, orbit = so2_limit_cycle(fit_phi)
    P = np.array([rbf_activations(o, centres, sigma2) for o in orbit])  # (N, H)
    target = np.column_stack(
        [
            bc_amplitude * orbit[:, 0] / CPG_AMPLITUDE,
            cf_offset + cf_lift * orbit[:, 1] / CPG_AMPLITUDE,
            np.full(len(orbit), ft_offset),
        ]
    )  # (N, 3)
    A = P.T @ P + ridge * np.eye(num_kernels)
    W = np.linalg.solve(A, P.T @ target).T.copy()  # (3, H)
    W.flags.writeable = False
    return W
