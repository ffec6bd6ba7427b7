"""The CPG-RBF layers' outputs against a plain numpy evaluation of SPEC 2.6–2.7 on a recorded run.

The RBF and motor layers compute their outputs in place and, for the indirect
encoding, as one matrix product; this test recomputes every logged sample
from the logged CPG state with the textbook formulas (per-leg weight tensors,
kernels of o and −o, modules scaled per leg, flip, clip) and requires the
joint targets to agree within 1e-12.
"""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from morf_drake.layout import morf_joint_limits
from morf_drake.systems.motor import MotorLayer, weight_shape
from morf_drake.systems.premotor import RbfLayer, rbf_activations
from morf_drake.systems.so2 import SO2Oscillator

H = 20
STEPS = 400


def reference_targets(cpg, centres, sigma2, encoding, base, modules, sensors, delayed):
    """Joint targets (3L, N) from the CPG samples (2, N): SPEC eqs. 3 and 5, sample by sample."""
    n = 6
    set_of_leg = {"indirect": [0] * n, "semi_indirect": [i % 3 for i in range(n)]}.get(
        encoding, list(range(n))
    )

    def per_leg(w):
        w = np.asarray(w).reshape(weight_shape(encoding, H, n))
        return np.stack([w if encoding == "indirect" else w[set_of_leg[leg]] for leg in range(n)])

    w = per_leg(base)
    for name, s in sensors.items():
        w = w + np.asarray(s)[:, None, None] * per_leg(modules[name])
    lim = np.asarray(morf_joint_limits())
    flip = np.ones(3 * n)
    flip[[9, 12, 15]] = -1.0
    out = np.empty((3 * n, cpg.shape[1]))
    for i in range(cpg.shape[1]):
        p = rbf_activations(cpg[:, i], centres, sigma2)
        pd = rbf_activations(-cpg[:, i], centres, sigma2)
        raw = np.array([w[leg] @ (pd if leg in delayed else p) for leg in range(n)]).ravel()
        out[:, i] = np.clip(flip * raw, lim[:, 0], lim[:, 1])
    return out


@pytest.mark.parametrize(
    "encoding, with_module",
    [("indirect", False), ("indirect", True), ("semi_indirect", True), ("direct", False)],
)
def test_joint_targets_equal_the_numpy_formulas_on_a_run(encoding, with_module):
    rng = np.random.default_rng(7)
    shape = weight_shape(encoding, H, 6)
    base = rng.normal(scale=0.5, size=shape)
    modules = {"obstacle": rng.normal(scale=0.5, size=shape)} if with_module else {}
    b = DiagramBuilder()
    cpg = b.AddSystem(SO2Oscillator(phi=0.015 * math.pi))
    rbf = b.AddSystem(RbfLayer())
    motor = b.AddSystem(
        MotorLayer(
            H, encoding, tuple(modules), base_weights=np.zeros(shape), module_weights=modules
        )
    )
    b.Connect(cpg.cpg_output_port, rbf.cpg_input_port)
    b.Connect(rbf.kernels_output_port, motor.kernels_input_port)
    b.Connect(rbf.kernels_delayed_output_port, motor.kernels_delayed_input_port)
    cpg_log = LogVectorOutput(cpg.cpg_output_port, b, 1 / 60)
    tgt_log = LogVectorOutput(motor.joint_targets_output_port, b, 1 / 60)
    diagram = b.Build()
    sim = Simulator(diagram)
    root = sim.get_mutable_context()
    ctx = motor.GetMyMutableContextFromRoot(root)
    # Weights and σ² set in the Context, as a learning roll-out does.
    motor.set_parameter_vector(ctx, base.ravel())
    rbf.set_sigma2(rbf.GetMyMutableContextFromRoot(root), 0.05)
    sensors = {}
    if with_module:
        sensors["obstacle"] = np.array([0.8, 0.0, 0.3, 0.5, 0.0, 1.0])
        motor.set_sensor(ctx, "obstacle", sensors["obstacle"])
    sim.AdvanceTo(STEPS / 60)
    cpg_data = cpg_log.FindLog(root).data()
    targets = tgt_log.FindLog(root).data()
    assert targets.shape == (18, STEPS + 1)
    expected = reference_targets(
        cpg_data, rbf.centres, 0.05, encoding, base, modules, sensors, motor.delayed_legs
    )
    # Not a constant or a clipped rail: the run moves the joints.
    assert np.ptp(targets, axis=1).max() > 0.1
    np.testing.assert_allclose(targets, expected, rtol=0.0, atol=1e-12)
