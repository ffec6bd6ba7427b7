"""Encodings: θ ↔ motor-layer weights; the CPG-only baseline on the indirect layer."""

import math

import numpy as np
import pytest

from morf_drake.learning.encodings import CPG_AMPLITUDE, Encoding
from morf_drake.systems.premotor import compute_rbf_centres, rbf_activations, so2_limit_cycle


def test_dimensions():
    assert Encoding("indirect").dimension == 60
    assert Encoding("semi_indirect").dimension == 180
    assert Encoding("direct").dimension == 360
    assert Encoding("cpg_only").dimension == 6
    with pytest.raises(ValueError, match="encoding must be one of"):
        Encoding("sparse")


def test_initial_weights_are_copied_to_every_pair_and_leg():
    w = np.arange(60.0).reshape(3, 20)
    semi = Encoding("semi_indirect")
    ws = semi.weights(semi.theta_from_weights(w))
    assert ws.shape == (3, 3, 20)
    for pair in range(3):
        np.testing.assert_array_equal(ws[pair], w)
    direct = Encoding("direct")
    wd = direct.weights(direct.theta_from_weights(w))
    assert wd.shape == (6, 3, 20)
    np.testing.assert_array_equal(wd[5], w)


def test_cpg_only_pattern_is_amplitude_times_cpg_signal_plus_offset():
    phi = 0.015 * math.pi
    enc = Encoding("cpg_only", phi=phi)
    theta = np.array([0.3, -0.25, 0.1, 0.05, 2.0, -0.4])
    w = enc.weights(theta)
    assert w.shape == (3, 20)
    centres = compute_rbf_centres(20)
    _, orbit = so2_limit_cycle(phi)
    out = np.array([w @ rbf_activations(o, centres, 0.04) for o in orbit])  # (N, 3)
    expected = np.column_stack(
        [
            0.05 + 0.3 * orbit[:, 0] / CPG_AMPLITUDE,
            2.0 - 0.25 * orbit[:, 1] / CPG_AMPLITUDE,
            -0.4 + 0.1 * orbit[:, 1] / CPG_AMPLITUDE,
        ]
    )
    # The kernels express the CPG's own waves to within a few mrad.
    assert np.max(np.abs(out - expected)) < 0.01
    # Linear in θ.
    np.testing.assert_allclose(enc.weights(2 * theta), 2 * w, rtol=1e-12)
    with pytest.raises(ValueError, match="cpg_only"):
        enc.theta_from_weights(np.zeros((3, 20)))
