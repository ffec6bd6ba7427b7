"""The C++ RbfLayer/MotorLayer against the Python (numpy) layers on the same CPG input.

Both pairs are driven by one SO(2) oscillator in one Diagram; every logged
sample of every output must agree within 1e-12, for each encoding, with
modules (sensor fixed, one module disabled, one unconnected), with the
construction weights and after the setters wrote others into the Context.
Random weights differ at every index, so a weight read from a wrong place
fails the comparison.
"""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from morf_drake.systems.motor import MotorLayer, PythonMotorLayer, weight_shape
from morf_drake.systems.premotor import PythonRbfLayer, RbfLayer
from morf_drake.systems.so2 import SO2Oscillator

H = 20
STEPS = 240
MODULES = ("obstacle", "tilt", "wall")


def _pair(b, cpg, rbf_cls, motor_cls, kwargs):
    rbf = b.AddSystem(rbf_cls(H, 0.04))
    motor = b.AddSystem(motor_cls(H, **kwargs))
    b.Connect(cpg.cpg_output_port, rbf.cpg_input_port)
    b.Connect(rbf.kernels_output_port, motor.kernels_input_port)
    b.Connect(rbf.kernels_delayed_output_port, motor.kernels_delayed_input_port)
    ports = [
        rbf.kernels_output_port,
        rbf.kernels_delayed_output_port,
        motor.raw_motor_output_port,
        motor.joint_targets_output_port,
    ]
    return rbf, motor, [LogVectorOutput(p, b, 1 / 60) for p in ports]


def _run(encoding, delayed_legs, use_setters):
    rng = np.random.default_rng(11)
    shape = weight_shape(encoding, H, 6)
    base = rng.normal(scale=0.6, size=shape)
    modules = {m: rng.normal(scale=0.6, size=shape) for m in MODULES}
    kwargs = dict(
        encoding=encoding,
        modules=MODULES,
        delayed_legs=delayed_legs,
        base_weights=np.zeros(shape) if use_setters else base,
        module_weights=None if use_setters else modules,
    )
    b = DiagramBuilder()
    cpg = b.AddSystem(SO2Oscillator(phi=0.05 * math.pi))
    systems = [_pair(b, cpg, PythonRbfLayer, PythonMotorLayer, kwargs)]
    systems.append(_pair(b, cpg, RbfLayer, MotorLayer, kwargs))
    sim = Simulator(b.Build())
    root = sim.get_mutable_context()
    for rbf, motor, _ in systems:
        ctx = motor.GetMyMutableContextFromRoot(root)
        if use_setters:
            motor.set_base_weights(ctx, base)
            for m, w in modules.items():
                motor.set_module_weights(ctx, m, w)
            rbf.set_sigma2(rbf.GetMyMutableContextFromRoot(root), 0.05)
        motor.set_sensor(ctx, "obstacle", [0.8, 0.0, 0.3, 0.5, 0.0, 1.0])
        motor.set_sensor(ctx, "tilt", [0.2, 0.4, 0.6, 0.1, 0.9, 0.3])
        motor.set_enabled(ctx, "tilt", False)  # "wall": sensor unconnected
    sim.AdvanceTo(STEPS / 60)
    return [[log.FindLog(root).data() for log in logs] for _, _, logs in systems]


@pytest.mark.parametrize(
    "encoding, delayed_legs, use_setters",
    [
        ("indirect", None, False),
        ("indirect", None, True),
        ("semi_indirect", None, True),
        ("direct", (0, 4), True),
        ("indirect", (), False),
    ],
)
def test_cxx_layers_equal_the_python_layers(encoding, delayed_legs, use_setters):
    py, cxx = _run(encoding, delayed_legs, use_setters)
    for name, a, b in zip(("kernels", "kernels_delayed", "raw", "targets"), py, cxx, strict=True):
        assert a.shape == b.shape == (a.shape[0], STEPS + 1), name
        np.testing.assert_allclose(b, a, rtol=0.0, atol=1e-12, err_msg=name)
    # The comparison is not vacuous: the joints move, and some are clipped.
    assert np.ptp(py[3], axis=1).max() > 0.1


@pytest.mark.parametrize("layer", ["MotorLayer", "CpgRbfNetwork"])
def test_weight_getters_round_trip_and_defaults(layer):
    from morf_drake.systems.cpg_rbf import CpgRbfNetwork

    rng = np.random.default_rng(3)
    for encoding in ("indirect", "semi_indirect", "direct"):
        shape = weight_shape(encoding, H, 6)
        base, mod = rng.normal(size=shape), rng.normal(size=shape)
        kwargs = dict(encoding=encoding, modules=("obstacle",), base_weights=base)
        m = (MotorLayer if layer == "MotorLayer" else CpgRbfNetwork)(H, **kwargs)
        ctx = m.CreateDefaultContext()
        np.testing.assert_array_equal(m.get_base_weights(ctx), base)
        np.testing.assert_array_equal(m.get_module_weights(ctx, "obstacle"), np.zeros(shape))
        m.set_module_weights(ctx, "obstacle", mod)
        # Setting one set keeps the other's construction value.
        np.testing.assert_array_equal(m.get_base_weights(ctx), base)
        np.testing.assert_array_equal(m.get_module_weights(ctx, "obstacle"), mod)
        theta = rng.normal(size=2 * base.size)
        m.set_parameter_vector(ctx, theta, ("base", "obstacle"))
        np.testing.assert_array_equal(m.get_parameter_vector(ctx, ("base", "obstacle")), theta)
        # A fresh Context has the construction weights again.
        np.testing.assert_array_equal(m.get_base_weights(m.CreateDefaultContext()), base)


def test_static_outputs_and_module_switch_are_exact():
    """Fixed kernels: disabling a module gives the base output bit for bit."""
    rng = np.random.default_rng(5)
    base, mod = rng.normal(size=(3, H)), rng.normal(size=(3, H))
    m = MotorLayer(H, modules=("obstacle",), base_weights=base, module_weights={"obstacle": mod})
    ref = MotorLayer(H, modules=("obstacle",), base_weights=base)
    kernels, delayed = rng.uniform(size=H), rng.uniform(size=H)
    out = []
    for layer in (m, ref):
        ctx = layer.CreateDefaultContext()
        layer.kernels_input_port.FixValue(ctx, kernels)
        layer.kernels_delayed_input_port.FixValue(ctx, delayed)
        layer.set_sensor(ctx, "obstacle", np.full(6, 0.7))
        on = np.array(layer.joint_targets_output_port.Eval(ctx))
        layer.set_enabled(ctx, "obstacle", False)
        out.append((on, np.array(layer.joint_targets_output_port.Eval(ctx))))
    (on, off), (_, ref_off) = out
    np.testing.assert_array_equal(off, ref_off)
    assert np.abs(on - off).max() > 1e-3


def test_build_picks_the_fused_network_and_every_implementation_gives_the_same_run(monkeypatch):
    """A cpg_rbf scenario runs the fused network at 4 ms and 16.7 ms; forcing the C++ or
    the Python layers gives the same joint targets."""
    from morf_drake.build import build_scenario
    from morf_drake.scenario import scenario_from_yaml
    from morf_drake.simulation import simulate
    from morf_drake.systems import cpg_rbf

    def scenario(step):
        text = (
            "duration: 0.3\nrobot: {name: morf, time_step: %r}\n"
            "controller:\n  pattern: cpg_rbf\n  phi0: 0.1\n  adaptation: !NoAdaptation {}\n"
        )
        return scenario_from_yaml(text % step)

    for step in (1 / 60, 0.004):
        assert isinstance(build_scenario(scenario(step)).motor, cpg_rbf.CpgRbfNetwork)
    auto = simulate(build_scenario(scenario(1 / 60)))
    cols = [c for c in auto if c.startswith("target_")]
    assert len(cols) == 18
    a = np.array([auto[c] for c in cols])
    assert np.ptp(a, axis=1).max() > 0.05
    for layers, cls in (("python", PythonMotorLayer), ("cxx", MotorLayer)):
        with monkeypatch.context() as m:
            m.setattr(cpg_rbf, "layers_for_plant_step", lambda *a, layers=layers, **k: layers)
            built = build_scenario(scenario(1 / 60))
        assert isinstance(built.motor, cls)
        forced = simulate(built)
        b = np.array([forced[c] for c in cols])
        np.testing.assert_allclose(a, b, rtol=0.0, atol=1e-12)
    with pytest.raises(ValueError, match="implementation must be one of"):
        cpg_rbf.add_cpg_rbf(None, None, np.zeros((3, H)), implementation="fortran")


def test_layers_for_plant_step():
    from morf_drake.systems.cpg_rbf import layers_for_plant_step

    assert layers_for_plant_step(0.004) == layers_for_plant_step(None) == "fused"
    assert layers_for_plant_step(1 / 60, fused=False) == "cxx"
    assert layers_for_plant_step(0.004, fused=False) == "python"
    assert layers_for_plant_step(1 / 90, fused=False) == "python"
    assert layers_for_plant_step(None, fused=False) == "python"
