"""E12: the obstacle module switched off mid-run leaves the motor output of the controller
without it, bit for bit; the study's short variant runs."""

import csv

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator

from morf_drake.build import build_scenario
from morf_drake.cli import main
from morf_drake.policy.designed_gait import designed_base_weights
from morf_drake.scenario import EnvironmentConfig, ModuleWindow, Scenario
from morf_drake.scenario.schema import ControllerConfig, PolicyConfig
from morf_drake.timing import CONTROL_PERIOD

RNG = np.random.default_rng(12)
BASE = designed_base_weights()
#: Module weights that are not anyone's learned ones (random, large enough to matter).
WEIGHTS = {m: 0.5 * RNG.standard_normal((3, 20)) for m in ("direction", "obstacle", "tilt")}
OFF = (0.3, 0.55)  # the obstacle module's fault window (s)


def _scenario(window: bool) -> Scenario:
    sc = Scenario(
        duration=0.7,
        controller=ControllerConfig(pattern="cpg_rbf", phi0=0.1, policy=PolicyConfig()),
        environments=[
            # The plate right ahead: the head sensor sees it from the first steps,
            # so the obstacle module is acting when it is switched off.
            EnvironmentConfig("plate", {"x_start": 0.3}),
            EnvironmentConfig("platform"),
            EnvironmentConfig("target_right", {"appear_time": 0.0}),
        ],
        module_sensing=True,
    )
    if window:
        sc.perturbations.modules = [ModuleWindow("obstacle", OFF[0], OFF[1], enabled=False)]
    return sc


def _layout(ctx) -> tuple:
    """The sizes of a Context's state and numeric parameters (equal: copyable)."""
    discrete = tuple(
        ctx.get_discrete_state(i).size() for i in range(ctx.num_discrete_state_groups())
    )
    params = tuple(
        ctx.get_numeric_parameter(i).size() for i in range(ctx.num_numeric_parameter_groups())
    )
    return (
        ctx.num_continuous_states(),
        discrete,
        ctx.num_abstract_states(),
        params,
        ctx.num_abstract_parameters(),
    )


def _copy_state(src_diagram, src_ctx, dst_diagram, dst_ctx) -> None:
    """Copy every same-named leaf system's state and parameters from one Diagram to another."""
    by_name = {s.get_name(): s for s in src_diagram.GetSystems()}
    for system in dst_diagram.GetSystems():
        other = by_name.get(system.get_name())
        if other is None or isinstance(system, SceneGraph):
            continue  # the SceneGraph: its own geometry ids, no state of the run
        a = other.GetMyContextFromRoot(src_ctx)
        b = system.GetMyMutableContextFromRoot(dst_ctx)
        if isinstance(system, MultibodyPlant):
            # Its abstract state names the other SceneGraph's geometry: q and v only.
            system.SetPositionsAndVelocities(b, other.GetPositionsAndVelocities(a))
        elif _layout(a) == _layout(b):
            b.SetStateAndParametersFrom(a)
        # else: a Diagram of another structure (the network), refreshed by the caller.
    dst_ctx.SetTime(src_ctx.get_time())


def test_obstacle_module_off_is_the_controller_without_it_bit_for_bit():
    """Run with all three modules until the fault, then run on beside the same controller
    built without the obstacle module from the same state: equal targets while it is off."""
    with_module = build_scenario(_scenario(window=True), base_weights=BASE, module_weights=WEIGHTS)
    without = build_scenario(
        _scenario(window=False),
        modules=("direction", "tilt"),
        base_weights=BASE,
        module_weights={k: v for k, v in WEIGHTS.items() if k != "obstacle"},
    )
    assert "obstacle" in with_module.motor.modules
    assert "obstacle" not in without.motor.modules
    ctx_a = with_module.diagram.CreateDefaultContext()
    with_module.robot.set_initial_state(ctx_a)
    sim_a = Simulator(with_module.diagram, ctx_a)
    sim_a.Initialize()
    sim_a.AdvanceTo(OFF[0] - 0.5 * CONTROL_PERIOD)
    obstacle = with_module.sensors.preprocessing["obstacle"]
    sensed = obstacle.sensor_output_port.Eval(obstacle.GetMyContextFromRoot(ctx_a))
    # Its sensor reads the plate and its weights are not zero: it would change the output.
    assert np.any(sensed), "the obstacle module must be acting when it is switched off"
    # The fault starts here (the events at this time not yet handled by either run).
    sim_a.AdvanceTo(OFF[0])

    ctx_b = without.diagram.CreateDefaultContext()
    _copy_state(with_module.diagram, ctx_a, without.diagram, ctx_b)
    without.motor.refresh(without.motor.GetMyMutableContextFromRoot(ctx_b))
    sim_b = Simulator(without.diagram, ctx_b)

    def targets(built, ctx):
        port = built.motor.GetOutputPort("joint_targets")
        return np.array(port.Eval(built.motor.GetMyContextFromRoot(ctx)))

    steps = 0
    t = OFF[0] + 0.5 * CONTROL_PERIOD
    while t < OFF[1] - CONTROL_PERIOD:
        sim_a.AdvanceTo(t)
        sim_b.AdvanceTo(t)
        np.testing.assert_array_equal(targets(with_module, ctx_a), targets(without, ctx_b))
        steps += 1
        t += CONTROL_PERIOD
    assert steps >= 12
    # The sensor still sees the plate while its module is off (a fault of the module's
    # use, not of the plant), and the module acts again once re-enabled.
    sim_a.AdvanceTo(OFF[1] + 1.5 * CONTROL_PERIOD)
    sim_b.AdvanceTo(OFF[1] + 1.5 * CONTROL_PERIOD)
    sensed = obstacle.sensor_output_port.Eval(obstacle.GetMyContextFromRoot(ctx_a))
    if np.any(sensed):
        assert not np.array_equal(targets(with_module, ctx_a), targets(without, ctx_b))


SHORT = [
    "base.duration=1.0",
    "seeds=1",
    'conditions=[{name: fault, set: ["perturbations.modules=[{module: obstacle, '
    'start: 0.4, end: 0.8, enabled: false}]"]}]',
]


def test_e12_short_variant_runs_with_the_module_switched_off_and_on(tmp_path, study_argv):
    assert main(study_argv("e12_obstacle_course.yaml", tmp_path, SHORT)) == 0
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert [r["status"] for r in rows] == ["ok"], [r["error"] for r in rows]
    assert "perturbations.modules" in (tmp_path / "study.yaml").read_text()
    report = (tmp_path / "report.md").read_text()
    assert "Published vs ours" in report and "figures/body_x.png" in report
