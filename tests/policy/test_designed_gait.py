import math

import numpy as np
import pytest

from morf_drake.policy.designed_gait import CPG_AMPLITUDE, designed_base_weights
from morf_drake.systems.premotor import (
    RbfLayer,
    compute_rbf_centres,
    rbf_activations,
    so2_limit_cycle,
)


def test_fitted_weights_reproduce_the_designed_pattern():
    w = designed_base_weights(
        20, 0.04, bc_amplitude=0.3, cf_offset=2.0, cf_lift=-0.2, ft_offset=-0.5
    )
    assert w.shape == (3, 20)
    centres = compute_rbf_centres(20)
    _, orbit = so2_limit_cycle()
    out = np.array([w @ rbf_activations(o, centres, 0.04) for o in orbit])
    target = np.column_stack(
        [0.3 * orbit[:, 0] / CPG_AMPLITUDE, 2.0 - 0.2 * orbit[:, 1] / CPG_AMPLITUDE]
    )
    assert np.max(np.abs(out[:, :2] - target)) < 0.01
    assert np.allclose(out[:, 2], -0.5, atol=1e-3)


@pytest.mark.parametrize("fit_phi", [0.01 * math.pi, 0.05 * math.pi])
def test_fit_at_another_phi_uses_the_rbf_layer_kernels(fit_phi):
    # The weights drive a default RbfLayer (centres at 0.02π), whatever φ is fitted on.
    w = designed_base_weights(fit_phi=fit_phi, bc_amplitude=0.3, cf_offset=2.0, cf_lift=-0.2)
    _, orbit = so2_limit_cycle(fit_phi)
    centres = RbfLayer().centres
    out = np.array([w @ rbf_activations(o, centres, 0.04) for o in orbit])
    target = np.column_stack(
        [0.3 * orbit[:, 0] / CPG_AMPLITUDE, 2.0 - 0.2 * orbit[:, 1] / CPG_AMPLITUDE]
    )
    assert np.max(np.abs(out[:, :2] - target)) < 0.01


def test_bad_sigma2_is_named():
    with pytest.raises(ValueError, match="sigma2"):
        designed_base_weights(20, 0.0)


def test_the_kept_fit_is_handed_out_as_a_copy():
    w = designed_base_weights()
    kept = w.copy()
    w[:] = 0.0
    assert np.array_equal(designed_base_weights(), kept)
    assert not np.array_equal(designed_base_weights(bc_amplitude=0.2), kept)
