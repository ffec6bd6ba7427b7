"""One call from a scenario and environments to a CPG-RBF MORF Diagram with sensor-driven modules.

.. code-block:: text

    SO(2) CPG ─► RbfLayer ─► MotorLayer ─────────────────► MORF (servos + plant
                               ▲ obstacle ▲ tilt ▲ direction    + environments)
                               │          │      │                 │
        ObstacleSensing ◄─ HeadDistanceSensor ◄── SceneGraph query ┤
        BodyPostureSensing ◄─ BodyOrientation.roll ◄── body pose ──┤
        DirectionalSensing ◄─ yaw, TargetBearing ◄── body pose, target

:func:`build_module_scenario` returns a :class:`~morf_drake.build.BuiltScenario`,
so :func:`morf_drake.simulation.simulate` runs it (and a learning roll-out reuses it:
set weights with ``motor.set_module_weights`` in the Context, heights with
``scene.set_height``, then simulate again). It reads from the scenario the
robot (MORF), ``controller.phi0``, ``alpha``, ``warmup_steps``,
``hold_time`` and ``policy`` (encoding, kernels, σ², base weights from
``policy.file`` unless given), ``perturbations.modules`` (enable windows:
switching a module off online), ``logging`` and ``duration``; the
CPG runs at a fixed φ (NoAdaptation).

Logged columns, beyond those of ``build_scenario`` (``body_*``,
``foot<leg>_*``, ``target_<joint>``, ``position_/velocity_/torque_<joint>``,
``cpg_o0/o1``, ``phi``): ``foot_in_contact_<leg>`` (plant contact, valid on
raised terrain), ``imu_roll``, ``imu_yaw`` (rad), and per module
``head_distance`` (m), ``head_detection`` (obstacle); ``heading_error``,
``target_bearing`` (rad), ``target_visible`` (direction); and
``sensor_<module>_<leg>`` (the S_k fed to the motor layer).
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from morf_drake import build
from morf_drake.build import BuiltScenario
from morf_drake.robots import registry as robots_registry
from morf_drake.robots.morf import MorfHandles
from morf_drake.robots.scenes import ENVIRONMENTS, add_scenes, environment
from morf_drake.scenario import NoAdaptation, Scenario, ScenarioError, resolve_policy_path
from morf_drake.systems import module_sensors, sensing
from morf_drake.systems.motor import REFERENCE_MODULES

#: Modules with a sensor of their own (SPEC 2.8); the others take an activation.
SENSOR_MODULES: tuple[str, ...] = ("obstacle", "tilt", "direction")
#: Advanced modules (SPEC 2.8): binary activation (1 while enabled).
ACTIVATION_MODULES: tuple[str, ...] = tuple(
    m for m in REFERENCE_MODULES if m not in SENSOR_MODULES
)


#: Sign conventions of the reference implementation, found by running its
#: learned module weight sets in these environments (docs/modules.md): its
#: tilt is positive with the right side up (our roll, right-handed about the
#: forward axis, is positive with the left side up), and its heading error
#: is positive with the target to the left (ours, yaw − bearing with yaw
#: counter-clockwise, is positive with the target to the right). With the
#: signs of SPEC 2.8 as written, the reference tilt module doubles the roll
#: on the platform and the directional module turns away from the target.
REFERENCE_ROLL_SIGN = -1.0
REFERENCE_HEADING_SIGN = -1.0
#: DirectionalSensing's own gain (1.2, SPEC 2.8), given its sign here.
_DIRECTIONAL_GAIN = inspect.signature(sensing.DirectionalSensing).parameters["gain"].default


@dataclass(kw_only=True)
class SceneMorfHandles(MorfHandles):
    """MORF's handles whose start state also applies the scenes' adjustments (a platform)."""

    scenes: list = field(default_factory=list)

    def set_initial_state(self, root_context) -> None:
        super().set_initial_state(root_context)
        for scene in self.scenes:
            scene.set_robot_state(self, root_context)


def _environments(envs) -> tuple:
    if isinstance(envs, str):
        return environment(envs)
    if callable(envs):
        return (envs,)
    return tuple(envs)


def _policy_weights(sc: Scenario):
    """(base weights, {module: weights}) from ``controller.policy.file`` (or None, {})."""
    from morf_drake.policy.files import read_policy, read_reference_job

    pol = sc.controller.policy
    if not pol.file:
        return None, {}
    path = resolve_policy_path(sc)
    if not path.is_file():
        raise ScenarioError(f"controller.policy.file: policy file not found: {path}")
    try:
        policy = read_policy(path)
        return policy.base_weights, dict(policy.modules)
    except (ValueError, KeyError):
        return read_reference_job(path, num_kernels=pol.kernels).base_weights, {}


def _check(sc: Scenario) -> None:
    if sc.robot.name != "morf" or sc.robot.on_stand:
        raise ScenarioError("robot.name: module environments need MORF walking (not on the stand)")
    if sc.controller.pattern != "cpg_rbf":
        raise ScenarioError("controller.pattern must be cpg_rbf for module environments")
    if not isinstance(sc.controller.adaptation, NoAdaptation):
        raise ScenarioError("controller.adaptation must be NoAdaptation for module environments")


def build_module_scenario(
    scenario: Scenario,
    environments="flat",
    modules: Sequence[str] | None = None,
    *,
    base_weights=None,
    module_weights: Mapping[str, object] | None = None,
    roll_sign: float = REFERENCE_ROLL_SIGN,
    heading_sign: float = REFERENCE_HEADING_SIGN,
    meshcat=None,
) -> BuiltScenario:
    """MORF with the environments, the module sensors and their motor-layer modules.

    ``environments``: a preset name of
    :data:`~morf_drake.robots.scenes.ENVIRONMENTS`, one environment
    or a sequence. ``modules``: motor-layer modules to add (default: those
    the environments train, and those with weights). ``base_weights``: the
    base pattern (default: the scenario's policy file); ``module_weights``:
    {module: weights} (default: the policy file's; missing ones are 0).
    ``roll_sign``, ``heading_sign``: ±1, the sign of the roll fed to body
    posture (``BodyPostureSensing.roll_sign``) and of the heading error fed
    to the directional module (its gain's sign); the defaults are the
    reference implementation's conventions (:data:`REFERENCE_ROLL_SIGN`),
    under which its learned weight sets work, so that policies swap between
    the two; +1, +1 are SPEC 2.8's signs as written.
    ``systems`` of the result holds ``cpg``, ``rbf``, ``motor``, the sensor
    systems (``head_sensor``, ``orientation``, ``target_bearing``,
    ``<module>_sensing``), ``scenes`` (list), ``run_monitor`` and, with a
    base hold, ``timed_holds`` (the C++ bushing hold the run switches).
    """
    from morf_drake.monitor import add_run_monitor
    from morf_drake.systems.cpg_rbf import add_cpg_rbf
    from morf_drake.systems.so2 import SO2Oscillator

    _check(scenario)
    signs = []
    for name, value in (("roll_sign", roll_sign), ("heading_sign", heading_sign)):
        if value not in (1, -1):
            raise ValueError(f"{name} must be one of [-1, 1], got {value!r}")
        signs.append(float(value))
    sc, ctrl = scenario, scenario.controller
    envs = _environments(environments)
    file_base, file_modules = _policy_weights(sc)
    base = file_base if base_weights is None else base_weights
    if base is None:
        raise ScenarioError("controller.policy.file: give base weights or a policy file")
    weights = dict(file_modules if module_weights is None else module_weights)
    wanted = set(weights) | {w.module for w in sc.perturbations.modules}
    wanted |= {e.module for e in envs if getattr(e, "module", None)}
    modules = sorted(wanted) if modules is None else list(modules)
    for m in modules:
        if m not in REFERENCE_MODULES:
            raise ScenarioError(f"modules: {m!r} must be one of {list(REFERENCE_MODULES)}")

    builder = DiagramBuilder()
    add_environments, scenes = add_scenes(envs)
    # The base hold (controller.hold_time) as the plant's own C++ bushing,
    # switched by the run (as build_scenario's): no Python at the plant rate.
    holds: list = []
    add_hold = build.base_hold_bushing(sc, None, holds)

    def add_scene(plant, scene_graph) -> None:
        add_environments(plant, scene_graph)
        if add_hold is not None:
            add_hold(plant, scene_graph)

    robot = robots_registry.add_robot(builder, sc.robot, add_scene=add_scene)
    robot = SceneMorfHandles(**{f.name: getattr(robot, f.name) for f in fields(robot)})
    robot.scenes = scenes
    for scene in scenes:
        scene.wire(builder)
    systems: dict = {"scenes": scenes}
    logs = build.SharedLogs(builder, sc.logging.period)

    cpg = builder.AddSystem(SO2Oscillator(phi=ctrl.phi0, alpha=ctrl.alpha))
    cpg.set_name("cpg")
    rbf, motor = add_cpg_rbf(
        builder,
        cpg.cpg_output_port,
        base,
        encoding=ctrl.policy.encoding,
        modules=modules,
        module_weights={k: v for k, v in weights.items() if k in modules},
        num_kernels=ctrl.policy.kernels,
        sigma2=ctrl.policy.sigma2,
    )
    # The fused network is both (rbf is motor): it keeps the name "motor".
    rbf.set_name("rbf")
    motor.set_name("motor")
    systems.update(cpg=cpg, rbf=rbf, motor=motor)
    targets = motor.GetOutputPort("joint_targets")
    builder.Connect(targets, robot.joint_targets)
    names = list(robot.joint_names)
    logs.add([f"target_{j}" for j in names], targets)
    logs.add(["cpg_o0", "cpg_o1"], cpg.cpg_output_port)
    logs.add(["phi"], builder.AddSystem(ConstantVectorSource([ctrl.phi0])).get_output_port())

    _add_module_sensing(builder, robot, motor, modules, scenes, systems, logs, signs)
    _add_enable_schedules(builder, sc, motor, modules)
    _add_robot_logs(builder, sc, robot, logs)
    if ctrl.hold_time > 0:
        if len(holds) != 1:
            raise ScenarioError("controller.hold_time: the plant has no single body named 'body'")
        systems["timed_holds"] = holds
    systems["run_monitor"] = add_run_monitor(builder, robot, "morf", False)
    if meshcat is not None:
        from morf_drake.build import REPLAY_PERIOD
        from morf_drake.viz.meshcat import add_meshcat_visualizer

        systems["visualizer"] = add_meshcat_visualizer(
            builder, robot.scene_graph, meshcat, publish_period=REPLAY_PERIOD
        )
    entries = logs.finish()
    diagram = builder.Build()
    label = "+".join(type(e).__name__ for e in envs) or "flat"
    diagram.set_name(f"module scenario: {label}, modules {', '.join(modules) or 'none'}")
    return BuiltScenario(sc, diagram, robot, systems, entries, [], meshcat)


def _target_scene(scenes):
    found = [s for s in scenes if s.module == "direction" and hasattr(s, "target_position")]
    if not found:
        raise ScenarioError(
            "modules: 'direction' needs a target environment (e.g. environments='target_right')"
        )
    return found[0]


def _add_module_sensing(builder, robot, motor, modules, scenes, systems, logs, signs) -> None:
    """Raw sensor → pre-processing → the motor layer's module input, per module."""
    legs = motor.num_legs
    orientation = builder.AddSystem(module_sensors.BodyOrientation())
    orientation.set_name("orientation")
    builder.Connect(robot.body_pose, orientation.body_pose_input_port)
    systems["orientation"] = orientation
    logs.add(["imu_roll"], orientation.roll_output_port)
    logs.add(["imu_yaw"], orientation.yaw_output_port)
    for m in modules:
        if m == "obstacle":
            head = builder.AddSystem(
                module_sensors.HeadDistanceSensor.for_body(robot.plant, robot.body)
            )
            head.set_name("head_sensor")
            builder.Connect(robot.scene_graph.get_query_output_port(), head.get_input_port())
            pre = builder.AddSystem(sensing.ObstacleSensing(num_legs=legs))
            builder.Connect(head.detection_output_port, pre.input_port)
            systems["head_sensor"] = head
            logs.add(["head_distance"], head.distance_output_port)
            logs.add(["head_detection"], head.detection_output_port)
        elif m == "tilt":
            pre = builder.AddSystem(sensing.BodyPostureSensing(num_legs=legs, roll_sign=signs[0]))
            builder.Connect(orientation.roll_output_port, pre.roll_input_port)
        elif m == "direction":
            target = _target_scene(scenes)
            bearing = builder.AddSystem(module_sensors.TargetBearing())
            bearing.set_name("target_bearing")
            builder.Connect(robot.body_pose, bearing.body_pose_input_port)
            builder.Connect(target.target_position, bearing.target_input_port)
            builder.Connect(target.target_visible, bearing.target_visible_input_port)
            gain = signs[1] * _DIRECTIONAL_GAIN
            pre = builder.AddSystem(sensing.DirectionalSensing(num_legs=legs, gain=gain))
            builder.Connect(orientation.yaw_output_port, pre.yaw_input_port)
            builder.Connect(bearing.bearing_output_port, pre.bearing_input_port)
            systems["target_bearing"] = bearing
            logs.add(["heading_error"], bearing.heading_error_output_port)
            logs.add(["target_bearing"], bearing.bearing_output_port)
            logs.add(["target_visible"], target.target_visible)
        else:  # advanced module: activation 1 (its enable input switches it)
            pre = builder.AddSystem(sensing.ActivationSensing(num_legs=legs))
            on = builder.AddSystem(ConstantVectorSource([1.0]))
            builder.Connect(on.get_output_port(), pre.activation_input_port)
        pre.set_name(f"{m}_sensing")
        systems[f"{m}_sensing"] = pre
        builder.Connect(pre.sensor_output_port, motor.get_sensor_input_port(m))
        logs.add([f"sensor_{m}_{k}" for k in range(legs)], pre.sensor_output_port)


def _add_enable_schedules(builder, sc: Scenario, motor, modules) -> None:
    """``perturbations.modules`` windows → each module's enable input (as ``build_scenario``)."""
    from morf_drake.robots.perturbations import piecewise_constant_source

    for m in modules:
        windows = [w for w in sc.perturbations.modules if w.module == m]
        if not windows:
            continue
        outside = 0.0 if any(w.enabled for w in windows) else 1.0
        steps = [(w.start, float(w.enabled)) for w in windows]
        times, values = build.piecewise_schedule(
            outside, steps + [(w.end, outside) for w in windows]
        )
        src = builder.AddSystem(piecewise_constant_source(times, values))
        src.set_name(f"enable_{m}")
        builder.Connect(src.get_output_port(), motor.get_enable_input_port(m))


def _add_robot_logs(builder, sc: Scenario, robot, logs) -> None:
    """``build_scenario``'s robot columns, and the feet's plant contacts."""
    build.add_robot_logs(sc, robot, logs)
    legs = robot.foot_positions.size() // 3
    contacts = builder.AddSystem(module_sensors.FootContacts(robot.foot_bodies))
    contacts.set_name("foot_contacts")
    builder.Connect(robot.contact_results, contacts.contact_results_input_port)
    logs.add([f"foot_in_contact_{k}" for k in range(legs)], contacts.contact_output_port)


def module_scenario(
    duration: float, *, policy_file: str = "", hold_time: float = 1.0, seed: int = 0, **robot
) -> Scenario:
    """A Scenario for :func:`build_module_scenario`: MORF, cpg_rbf at φ = 0.015π, body held."""
    import math

    from morf_drake.scenario import ControllerConfig, PolicyConfig, RobotConfig

    return Scenario(
        description="module roll-out",
        duration=float(duration),
        seed=seed,
        robot=RobotConfig(name="morf", **robot),
        controller=ControllerConfig(
            pattern="cpg_rbf",
            phi0=0.015 * math.pi,
            hold_time=hold_time,
            policy=PolicyConfig(file=policy_file),
        ),
    )


def sensor_columns(table: Mapping[str, np.ndarray], module: str) -> np.ndarray:
    """The (legs, N) ``sensor_<module>_<leg>`` columns of a roll-out's table."""
    rows = []
    while f"sensor_{module}_{len(rows)}" in table:
        rows.append(np.asarray(table[f"sensor_{module}_{len(rows)}"]))
    if not rows:
        raise ValueError(f"the table has no sensor_{module}_<leg> columns")
    return np.array(rows)


__all__ = [
    "ACTIVATION_MODULES",
    "ENVIRONMENTS",
    "SENSOR_MODULES",
    "SceneMorfHandles",
    "build_module_scenario",
    "module_scenario",
    "sensor_columns",
]
