"""The fused CPG-RBF network (evaluated once per CPG tick, into a register) against the layers.

* On full ``morf_reference_policy`` runs at 4 ms and 16.7 ms the fused
  network's joint targets equal the Python layers' within 1e-12 at every
  logged sample, and a variant fed the CPG's current state instead of its
  next one (one tick late) fails that comparison.
* A counting probe in front of the network shows it evaluated once per tick
  at a 4 ms plant step, where the C++ layers are evaluated at every step.
* Setters, a warm-up and module inputs: the register follows the Context.
"""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from morf_drake import build
from morf_drake.systems import cpg_rbf
from morf_drake.systems.cpg_rbf import CpgRbfNetwork, add_cpg_rbf
from morf_drake.systems.motor import weight_shape
from morf_drake.systems.so2 import SO2Oscillator

H = 20
STEPS = (0.004, 1 / 60)


def _reference_run(step: float, layers: str | None, monkeypatch, duration: float = 1.3):
    """The logged table of morf_reference_policy (``layers`` forced, None: the builder's)."""
    from morf_drake.build import build_scenario
    from morf_drake.paths import scenarios_dir
    from morf_drake.scenario import load_scenario
    from morf_drake.simulation import simulate

    sc = load_scenario(
        scenarios_dir() / "morf_reference_policy.yaml",
        [f"duration={duration}", f"robot.time_step={step}"],
    )
    with monkeypatch.context() as m:
        if layers is not None:
            m.setattr(cpg_rbf, "layers_for_plant_step", lambda *a, **k: layers)
        built = build_scenario(sc)
    return built, simulate(built)


def _targets(table) -> np.ndarray:
    cols = [c for c in table if c.startswith("target_")]
    assert len(cols) == 18
    return np.array([table[c] for c in cols])


def _assert_same_targets(a, b) -> None:
    assert a.shape == b.shape
    np.testing.assert_allclose(b, a, rtol=0.0, atol=1e-12)


@pytest.fixture(scope="module")
def python_runs(reference):
    mp = pytest.MonkeyPatch()
    try:
        return {step: _reference_run(step, "python", mp)[1] for step in STEPS}
    finally:
        mp.undo()


@pytest.mark.parametrize("step", STEPS)
def test_fused_targets_equal_the_python_layers_on_the_reference_policy(
    step, python_runs, monkeypatch
):
    built, fused = _reference_run(step, None, monkeypatch)
    assert isinstance(built.motor, CpgRbfNetwork)
    assert built.rbf is built.motor
    py = _targets(python_runs[step])
    # Every logged sample (60 Hz) of the whole run, the held first second included.
    assert py.shape[1] == round(1.3 * 60) + 1
    _assert_same_targets(py, _targets(fused))
    # Not vacuous: the joints move, and the robot with them (same plant trajectory).
    assert np.ptp(py, axis=1).max() > 0.3
    np.testing.assert_allclose(fused["body_x"], python_runs[step]["body_x"], atol=1e-9)


def test_a_network_one_tick_late_fails_the_comparison(python_runs, monkeypatch):
    """Fed the CPG's current state (not its next), the register lags by one tick."""
    monkeypatch.setattr(cpg_rbf, "cpg_next_port", lambda builder, port: port)
    _, late = _reference_run(STEPS[0], None, monkeypatch)
    py, lagged = _targets(python_runs[STEPS[0]]), _targets(late)
    with pytest.raises(AssertionError):
        _assert_same_targets(py, lagged)
    assert np.abs(lagged - py).max() > 0.01
    # It is exactly the one-tick delay (the open-loop targets depend on the CPG only).
    np.testing.assert_allclose(lagged[:, 1:], py[:, :-1], rtol=0.0, atol=1e-12)


class _CountingProbe(LeafSystem):
    """A pass-through counting its evaluations (default prerequisites: also time)."""

    def __init__(self):
        super().__init__()
        self.count = 0
        self.DeclareVectorInputPort("u", 2)
        self.DeclareVectorOutputPort("y", 2, self._calc)

    def _calc(self, context, output: BasicVector) -> None:
        self.count += 1
        output.SetFromVector(self.get_input_port().Eval(context))


@pytest.mark.parametrize("implementation", ["fused", "cxx"])
def test_network_evaluations_per_tick_counted_on_a_4ms_walk(
    implementation, reference, monkeypatch
):
    """The fused network is evaluated once per CPG tick; the C++ layers per plant step."""
    probes = []

    def probed(port_of, builder, port):
        probe = builder.AddSystem(_CountingProbe())
        probes.append(probe)
        builder.Connect(port_of(builder, port), probe.get_input_port())
        return probe.get_output_port()

    duration = 1.1
    if implementation == "fused":
        real = cpg_rbf.cpg_next_port
        monkeypatch.setattr(cpg_rbf, "cpg_next_port", lambda b, p: probed(real, b, p))
        built, table = _reference_run(0.004, None, monkeypatch, duration)
    else:
        real_add = cpg_rbf.add_cpg_rbf

        def add(builder, port, *args, **kwargs):
            kwargs["implementation"] = "cxx"
            return real_add(builder, probed(lambda b, p: p, builder, port), *args, **kwargs)

        monkeypatch.setattr(build, "add_cpg_rbf", add)
        built, table = _reference_run(0.004, None, monkeypatch, duration)
    (probe,) = probes
    ticks = math.ceil(duration * 60 - 1e-9)  # t = 0, 1/60, ... before the end
    plant_steps = round(duration / 0.004)
    if implementation == "fused":
        assert ticks <= probe.count <= ticks + 1
    else:
        assert probe.count >= plant_steps
    assert len(table["time"]) == ticks + 1


def _so2_pair(weights, modules=(), **kwargs):
    b = DiagramBuilder()
    cpg = b.AddSystem(SO2Oscillator(phi=0.07 * math.pi))
    out = []
    for impl in ("python", "fused"):
        rbf, motor = add_cpg_rbf(
            b, cpg.cpg_output_port, weights, modules=modules, implementation=impl, **kwargs
        )
        ports = (
            rbf.kernels_output_port,
            rbf.kernels_delayed_output_port,
            motor.raw_motor_output_port,
            motor.joint_targets_output_port,
        )
        out.append((rbf, motor, [LogVectorOutput(p, b, 1 / 60) for p in ports]))
    return cpg, b.Build(), out


def test_setters_and_a_warm_up_move_the_register_at_once():
    """Weights, σ² and a CPG state set in the Context: t = 0 agrees already."""
    rng = np.random.default_rng(4)
    shape = weight_shape("semi_indirect", H, 6)
    cpg, diagram, pairs = _so2_pair(np.zeros(shape), encoding="semi_indirect")
    sim = Simulator(diagram)
    root = sim.get_mutable_context()
    base = rng.normal(scale=0.5, size=shape)
    for rbf, motor, _ in pairs:
        motor.set_base_weights(motor.GetMyMutableContextFromRoot(root), base)
        rbf.set_sigma2(rbf.GetMyMutableContextFromRoot(root), 0.06)
    cpg.set_state(cpg.GetMyMutableContextFromRoot(root), [-0.1, 0.17])
    net = pairs[1][1]
    cpg_rbf.refresh_networks([cpg, net], root)
    sim.AdvanceTo(1.0)
    (_, _, py), (_, _, fused) = pairs
    for name, a, b in zip(("kernels", "delayed", "raw", "targets"), py, fused, strict=True):
        a, b = a.FindLog(root).data(), b.FindLog(root).data()
        np.testing.assert_allclose(b, a, rtol=0.0, atol=1e-12, err_msg=name)
    assert np.ptp(a, axis=1).max() > 0.1
    np.testing.assert_array_equal(net.get_base_weights(net.GetMyContextFromRoot(root)), base)


def test_setters_refresh_the_fused_register_without_refresh_networks():
    """Setting weights or σ² in the Context moves the fused network's outputs at once.

    No ``refresh_networks`` call and no tick: at t = 0 the fused network's
    outputs must be those of the Python layers for the new parameters.
    """
    rng = np.random.default_rng(9)
    shape = weight_shape("semi_indirect", H, 6)
    cpg, diagram, pairs = _so2_pair(np.zeros(shape), encoding="semi_indirect")
    root = diagram.CreateDefaultContext()
    (py_rbf, py_motor, _), (rbf, net, _) = pairs
    fused_ports = (net.raw_motor_output_port, net.joint_targets_output_port)
    before = [p.Eval(net.GetMyContextFromRoot(root)).copy() for p in fused_ports]
    base = rng.normal(scale=0.5, size=shape)
    for motor in (py_motor, net):
        motor.set_base_weights(motor.GetMyMutableContextFromRoot(root), base)
    after_weights = [p.Eval(net.GetMyContextFromRoot(root)).copy() for p in fused_ports]
    for layer in (py_rbf, rbf):
        layer.set_sigma2(layer.GetMyMutableContextFromRoot(root), 0.06)
    py_ports = (py_motor.raw_motor_output_port, py_motor.joint_targets_output_port)
    for a, b in zip(py_ports, fused_ports, strict=True):
        want = a.Eval(py_motor.GetMyContextFromRoot(root))
        have = b.Eval(net.GetMyContextFromRoot(root))
        np.testing.assert_allclose(have, want, rtol=0.0, atol=1e-12)
    assert np.abs(after_weights[1] - before[1]).max() > 1e-3  # the weights moved it
    assert np.abs(have - after_weights[1]).max() > 1e-6  # and σ² moved it again


def test_without_refresh_a_warm_up_shows_only_at_time_zero():
    """The register is the network of the Context's CPG state only once refreshed or ticked."""
    weights = np.random.default_rng(6).normal(scale=0.3, size=(3, H))
    cpg, diagram, pairs = _so2_pair(weights)
    sim = Simulator(diagram)
    root = sim.get_mutable_context()
    cpg.set_state(cpg.GetMyMutableContextFromRoot(root), [-0.1, 0.17])
    sim.AdvanceTo(0.5)
    (_, _, py), (_, _, fused) = pairs
    for k in (2, 3):  # raw motor output, joint targets
        a, b = py[k].FindLog(root).data(), fused[k].FindLog(root).data()
        assert np.abs(a[:, 0] - b[:, 0]).max() > 1e-3  # the default state's at t = 0
        np.testing.assert_allclose(b[:, 1:], a[:, 1:], rtol=0.0, atol=1e-12)


def test_module_inputs_from_a_60hz_register_are_read_when_the_layers_read_them():
    """A module fed by a 60 Hz register updated at the same tick (as the sensor
    pre-processing is), one module fixed and disabled, one unconnected: every
    output equals the layers' at every sample (a network sampling its module
    inputs at the tick would read them one tick late)."""
    rng = np.random.default_rng(8)
    modules = ("obstacle", "tilt", "wall")
    mw = {m: rng.normal(scale=0.5, size=(3, H)) for m in modules}
    base = rng.normal(scale=0.5, size=(3, H))
    b = DiagramBuilder()
    cpg = b.AddSystem(SO2Oscillator(phi=0.07 * math.pi))
    sensor_cpg = b.AddSystem(SO2Oscillator(phi=0.31 * math.pi))
    spread = b.AddSystem(MatrixGain(rng.uniform(1.0, 4.0, size=(6, 2))))
    b.Connect(sensor_cpg.cpg_output_port, spread.get_input_port())
    logs = []
    for impl in ("python", "fused"):
        rbf, motor = add_cpg_rbf(
            b,
            cpg.cpg_output_port,
            base,
            modules=modules,
            module_weights=mw,
            implementation=impl,
        )
        b.Connect(spread.get_output_port(), motor.GetInputPort("obstacle"))
        ports = (motor.raw_motor_output_port, motor.joint_targets_output_port)
        logs.append((motor, [LogVectorOutput(p, b, 1 / 60) for p in ports]))
    sensed = LogVectorOutput(spread.get_output_port(), b, 1 / 60)
    sim = Simulator(b.Build())
    root = sim.get_mutable_context()
    for motor, _ in logs:
        ctx = motor.GetMyMutableContextFromRoot(root)
        motor.set_sensor(ctx, "tilt", [0.2, 0.4, 0.6, 0.1, 0.9, 0.3])
        motor.set_enabled(ctx, "tilt", False)
    sim.AdvanceTo(1.0)
    assert np.ptp(sensed.FindLog(root).data(), axis=1).min() > 0.5
    (_, py), (_, fused) = logs
    for a, f in zip(py, fused, strict=True):
        np.testing.assert_allclose(
            f.FindLog(root).data(), a.FindLog(root).data(), rtol=0.0, atol=1e-12
        )


def test_fused_needs_a_cpg_with_a_next_state():
    b = DiagramBuilder()
    from pydrake.systems.primitives import ConstantVectorSource

    src = b.AddSystem(ConstantVectorSource([0.1, 0.0]))
    with pytest.raises(ValueError, match="cpg_next"):
        add_cpg_rbf(b, src.get_output_port(), np.zeros((3, H)), implementation="fused")
    rbf, motor = add_cpg_rbf(b, src.get_output_port(), np.zeros((3, H)))
    assert not isinstance(motor, CpgRbfNetwork)
