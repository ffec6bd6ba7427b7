"""Scenario → Diagram: the one place where mechanisms and robots are wired together.

.. code-block:: text

    CPG (SO(2) | AFDC | Hopf AFO) ──► pattern (linear CPG map | RBF + motor layer)
        ▲                                      │ joint targets
        │ φ                                    ▼
    frequency adapter ◄── tracking error ◄── robot (servos + MultibodyPlant)
    (DL | DIL)            (forward model       │ joint angles (+ sensor noise)
                           with delay, or      ▼
                           amplitudes)        logs → metrics

Simulating a built scenario is ``morf_drake.simulation``; writing its outputs, ``morf_drake.run``.

Every stochastic part takes its seed from ``scenario.seed`` (the sensor-noise
system draws sample k from a generator seeded by (seed, k)), so one seed gives
one result.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import NamedTuple

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Diagram, DiagramBuilder, System
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    MatrixGain,
    Multiplexer,
    VectorLogSink,
)

from morf_drake.build_modules import (
    ModuleSensing,
    ModuleSensors,
    add_foot_contacts,
    add_module_sensing,
    check_module_scenario,
    check_modules,
    check_scene_robot,
    module_rollout_columns,
    scene_modules,
)
from morf_drake.layout import MORF_START_POSTURE, TRIPOD_DELAYED_LEGS
from morf_drake.monitor import RunMonitorSystem, add_run_monitor
from morf_drake.policy.designed_gait import designed_base_weights
from morf_drake.policy.files import read_policy, read_reference_job
from morf_drake.robots import registry as robots_registry
from morf_drake.robots.course import SlowdownZone, add_servo_slowdowns, scene_path
from morf_drake.robots.handles import RobotHandles
from morf_drake.robots.perturbations import (
    BushingHold,
    JointSensorNoise,
    piecewise_constant_source,
)
from morf_drake.robots.scenes import Scene, SceneMorfHandles, add_scenes, as_environments
from morf_drake.scenario import (
    SO2_ADAPTATIONS,
    Afdc,
    DualIntegralLearner,
    DualLearner,
    HopfAfo,
    NoAdaptation,
    Scenario,
    ScenarioError,
    resolve_policy_path,
    scenario_environments,
    scenario_slowdowns,
    validate_scenario,
)
from morf_drake.systems.afdc import AfdcOscillator, command_phase
from morf_drake.systems.cpg_rbf import add_cpg_rbf
from morf_drake.systems.forward_model import ForwardModel
from morf_drake.systems.frequency_adapter import FrequencyAdapter, TrackingErrorAdapter
from morf_drake.systems.hopf import HopfAfo as HopfAfoSystem
from morf_drake.systems.motor import weight_shape
from morf_drake.systems.signal import (
    AmplitudeTrackingError,
    LowPassFilter,
    TrackingError,
    WindowAmplitudeTrackingError,
)
from morf_drake.systems.so2 import SO2Oscillator
from morf_drake.viz.meshcat import add_meshcat_visualizer

#: Frame period of Meshcat recordings (s): 30 frames per second of simulated time.
REPLAY_PERIOD = 1.0 / 30.0

#: Logged columns that only serve to compute others after the run (not in the table).
HIDDEN_COLUMN_PREFIX = "_"

#: Joint types that let a robot's base move over the ground.
MOVING_JOINT_TYPES = ("quaternion_floating", "rpy_floating", "prismatic", "planar")


class ScenarioSkipped(RuntimeError):
    """The scenario cannot run here for a stated reason (e.g. an absent policy file)."""


class PolicySwap(NamedTuple):
    """A policy that replaces the motor layer's weights at ``time`` (a policy swap)."""

    time: float
    base_weights: np.ndarray
    module_weights: dict


@dataclass(kw_only=True)
class ScenarioSystems:
    """The systems of a built scenario a run, a study or a session reads or sets.

    Each is None (or empty) where the scenario has none. ``cpg``: the
    oscillator (SO(2), AFDC or Hopf); ``rbf``, ``motor``: the CPG-RBF
    pattern's RBF and motor layers (the one fused network when both are the
    same system); ``tracking_error``, ``adapter``: the frequency adaptation's
    error and DL/DIL (the one ``TrackingErrorAdapter`` when fused);
    ``forward_model``; ``signal_filters``: {"expected", "actual"} low-pass
    filters before the error; ``policy_swaps``; ``timed_holds``: the base
    hold as the plant's own bushing (switched by the run); ``run_monitor``;
    ``visualizer`` (with Meshcat); ``scenes`` (plates, platforms, targets)
    and ``sensors`` (the module sensing, :class:`~morf_drake.build_modules.ModuleSensors`);
    ``slowdown_zone``: the servo slowdowns' zone system (``perturbations.servo_slowdowns``).
    """

    cpg: System | None = None
    rbf: System | None = None
    motor: System | None = None
    tracking_error: System | None = None
    adapter: System | None = None
    forward_model: ForwardModel | None = None
    signal_filters: dict[str, LowPassFilter] = field(default_factory=dict)
    policy_swaps: list[PolicySwap] = field(default_factory=list)
    timed_holds: list[BushingHold] = field(default_factory=list)
    run_monitor: RunMonitorSystem | None = None
    visualizer: MeshcatVisualizer | None = None
    scenes: list[Scene] = field(default_factory=list)
    sensors: ModuleSensors | None = None
    slowdown_zone: SlowdownZone | None = None


@dataclass(kw_only=True)
class BuiltScenario(ScenarioSystems):
    """A built Diagram and what is needed to simulate and read it."""

    scenario: Scenario
    diagram: Diagram
    robot: RobotHandles
    #: (column names, VectorLogSink) of every sink.
    logs: list[tuple[list[str], VectorLogSink]] = field(default_factory=list)
    perturbation_times: list[float] = field(default_factory=list)
    meshcat: Meshcat | None = None
    #: Column order of the run's table (logged columns first, then those
    #: computed after the run from hidden logged columns, e.g. the feet).
    columns: list[str] = field(default_factory=list)
    #: Whether the robot's base can move over the ground (a floating or
    #: sliding base): False for MORF on its stand and for the GummiArm, where
    #: distance, speed and the cost of transport mean nothing.
    walks: bool = False

    def logged_table(self, context) -> dict[str, np.ndarray]:
        """The run's logs in ``context`` so far: ``time`` and one column per logged signal."""
        table: dict[str, np.ndarray] = {}
        for names, sink in self.logs:
            log = sink.FindLog(context)
            if "time" not in table:
                table["time"] = np.array(log.sample_times())
            data = np.array(log.data())
            for i, name in enumerate(names):
                table[name] = data[i, : len(table["time"])]
        return table


def robot_walks(robot: RobotHandles) -> bool:
    """Whether the robot's base can move over the ground (see :attr:`BuiltScenario.walks`)."""
    plant = getattr(robot, "plant", None)
    instance = getattr(robot, "model_instance", None)
    if plant is None or instance is None:
        return robot.body_pose is not None
    for index in plant.GetJointIndices(instance):
        if plant.get_joint(index).type_name() in MOVING_JOINT_TYPES:
            return True
    return False


# --------------------------------------------------------------------------- helpers


def _zoh_source(builder, times, values, name):
    """Piecewise-constant source: ``values[i]`` from ``times[i]`` on, added to ``builder``."""
    src = builder.AddSystem(piecewise_constant_source(times, values))
    src.set_name(name)
    return src


def piecewise_schedule(initial: float, steps: list[tuple[float, float]]):
    """Merge a piecewise-constant schedule into (times, values) starting at t = 0."""
    times, values = [0.0], [initial]
    for t, v in sorted(steps):
        if t <= times[-1]:
            values[-1] = v
        else:
            times.append(t)
            values.append(v)
    return times, values


def _selector(names: list[str], chosen: list[str], what: str) -> np.ndarray:
    rows = []
    for c in chosen:
        if c not in names:
            raise ScenarioError(f"{what}: unknown joint {c!r}; the robot's joints are {names}")
        r = np.zeros(len(names))
        r[names.index(c)] = 1.0
        rows.append(r)
    return np.array(rows)


# --------------------------------------------------------------------------- build


class Logs:
    """VectorLogSinks, one per ``add`` (each with the column names of its entries).

    Kept for Diagrams built outside :func:`build_scenario` that add their
    logs as they go; :func:`build_scenario` uses :class:`SharedLogs`.
    """

    def __init__(self, builder, period: float):
        self.builder, self.period, self.entries = builder, period, []
        self._names: list[list[str]] = []

    def add(self, names: list[str], port, own_sink: bool = False) -> None:
        self._names.append(list(names))
        self.entries.append((list(names), LogVectorOutput(port, self.builder, self.period)))

    def add_computed(self, names: list[str]) -> None:
        """Columns computed after the run (their place in the table's order)."""
        self._names.append(list(names))

    def wants(self, name: str) -> bool:
        """Whether column ``name`` would be logged (all are, here)."""
        return True

    def finish(self) -> list:
        return self.entries

    @property
    def columns(self) -> list[str]:
        """All logged column names in the order they were added."""
        return [c for n in self._names for c in n]


class SharedLogs(Logs):
    """The run's logged columns: one ``Multiplexer`` into one ``VectorLogSink``.

    ``add(names, port)`` adds the port's entries as columns (in that order);
    ``add(..., own_sink=True)`` gives a port its own sink instead (a value a
    study resets in the Context, or an interactive readout, finds its sink
    by the column name). ``finish()`` adds the systems and returns the
    (names, sink) entries.
    """

    def __init__(self, builder, period: float):
        super().__init__(builder, period)
        self._ports: list[tuple[list[str], object, bool]] = []

    def add(self, names: list[str], port, own_sink: bool = False) -> None:
        self._names.append(list(names))
        self._ports.append((list(names), port, own_sink))

    def add_computed(self, names: list[str]) -> None:
        self._names.append(list(names))

    def finish(self) -> list:
        shared = [(n, p) for n, p, own in self._ports if not own]
        if shared:
            mux = self.builder.AddSystem(Multiplexer([p.size() for _, p in shared]))
            mux.set_name("logged_columns")
            for i, (_, port) in enumerate(shared):
                self.builder.Connect(port, mux.get_input_port(i))
            sink = LogVectorOutput(mux.get_output_port(), self.builder, self.period)
            sink.set_name("log")
            self.entries.append(([c for n, _ in shared for c in n], sink))
        for names, port, own in self._ports:
            if own:
                sink = LogVectorOutput(port, self.builder, self.period)
                sink.set_name(f"log_{names[0]}")
                self.entries.append((names, sink))
        return self.entries


class _KeptLogs(SharedLogs):
    """:class:`SharedLogs` that drops the entries none of whose columns ``keep`` wants."""

    def __init__(self, builder, period: float, keep: Callable[[str], bool]):
        super().__init__(builder, period)
        self.keep = keep

    def wants(self, name: str) -> bool:
        return name.startswith(HIDDEN_COLUMN_PREFIX) or bool(self.keep(name))

    def add(self, names: list[str], port, own_sink: bool = False) -> None:
        if any(self.wants(n) for n in names):
            super().add(names, port, own_sink)

    def add_computed(self, names: list[str]) -> None:
        if any(self.keep(n) for n in names):
            super().add_computed(names)


@dataclass(frozen=True)
class PatternWeights:
    """The CPG-RBF pattern's weights and modules when given in Python, not by the policy file.

    ``modules``: the motor layer's modules (None: those of the
    ``perturbations.modules`` windows, the module weights, the policy swaps
    and, with module sensing, the scenes); ``base_weights`` (None: the policy
    file's, else the robot's designed gait); ``module_weights``: {module:
    weights} (None: the policy file's; a module without weights gets zeros).
    """

    modules: Sequence[str] | None = None
    base_weights: np.ndarray | None = None
    module_weights: Mapping[str, np.ndarray] | None = None

    @property
    def given(self) -> bool:
        """Whether any of them is given."""
        return not (
            self.modules is None and self.base_weights is None and self.module_weights is None
        )


def build_scenario(
    scenario: Scenario,
    meshcat: Meshcat | None = None,
    controls=None,
    *,
    keep: Callable[[str], bool] | None = None,
    scenes=(),
    sensing: ModuleSensing | None = None,
    modules: Sequence[str] | None = None,
    base_weights=None,
    module_weights: Mapping[str, object] | None = None,
) -> BuiltScenario:
    """Build the Diagram a scenario describes (does not simulate).

    ``controls`` (optional) replaces the scheduled supply voltage, module
    enables and blocking windows, and the fixed φ of a run without
    adaptation, by sources it adds itself (e.g. Meshcat sliders and buttons,
    :class:`morf_drake.interactive.controls.MeshcatControls`). It provides
    ``supply_voltage_port(builder, initial)``, ``phi_port(builder, phi0)``,
    ``module_enable_port(builder, module, initial)`` (output ports) and
    ``block_force_ports(builder, robot)`` (a list of spatial-force outputs).
    ``keep``: log only some columns (:func:`build_rollout_scenario`).

    Optional sections (for MORF walking):

    * ``scenes``: environments added to the robot's plant
      (:mod:`morf_drake.robots.scenes`: a preset name of
      :data:`~morf_drake.robots.scenes.ENVIRONMENTS`, one environment or a
      sequence); the result's ``scenes`` hold what they added (a height is
      a Context parameter) and the robot's start state applies them.
    * ``sensing``: a :class:`~morf_drake.build_modules.ModuleSensing` wires
      each motor-layer module's sensor and pre-processing into its input
      (``cpg_rbf`` at a fixed φ); the result's ``sensors`` hold them.
      Without ``keep`` it logs :func:`~morf_drake.build_modules.module_rollout_columns`.
    * ``modules``, ``base_weights``, ``module_weights``: the CPG-RBF
      pattern's modules and weights given here instead of by the policy
      file (:class:`PatternWeights`).

    Checks the scenario's values first (:func:`~morf_drake.scenario.validate_scenario`).
    Raises :class:`ScenarioError` for values that only the build can check (a
    joint or body name unknown to the robot, a policy of the wrong size) and
    :class:`ScenarioSkipped` when the policy file is absent and the scenario
    says ``skip_if_missing``.
    """
    weights = PatternWeights(modules, base_weights, module_weights)
    try:
        # A scenario made in Python has not been through load_scenario's checks.
        validate_scenario(scenario, warn=False)
        # Scenes given here take precedence over the scenario's environments.
        envs = as_environments(scenes) or scenario_environments(scenario)
        return _build(scenario, meshcat, controls, keep, envs, sensing, weights)
    except ValueError as e:
        # ScenarioError, or a builder's option check naming the option: name the file.
        where = scenario.source
        if not where or str(e).startswith(where):
            raise ScenarioError(str(e), field=getattr(e, "field", None)) from None
        raise ScenarioError(f"{where}: {e}", field=getattr(e, "field", None)) from None


def build_rollout_scenario(scenario: Scenario, keep) -> BuiltScenario:
    """A learning roll-out's Diagram: :func:`build_scenario`'s, logging only what ``keep`` wants.

    ``keep(name) -> bool`` chooses the logged columns (an entry of several
    columns is logged when any of them is wanted; the robot's hidden
    instance state always is, and only the wanted columns are computed from
    it after the run). Without frequency adaptation nothing reads the
    tracking error, so its systems (selectors, forward model, error) are
    left out, as are the logs of φ and the other unwanted columns, and the
    supply source when nothing schedules the supply. The simulated motion
    is the same as the full Diagram's, bit for bit: only systems that feed
    nothing back, or feed the value the robot has without them, are missing.
    """
    return build_scenario(scenario, keep=keep)


def _scene_hook(add_environments, add_hold):
    """One ``add_scene`` for the plant: the scenes' environments, then the base hold."""
    if add_environments is None:
        return add_hold

    def add(plant, scene_graph) -> None:
        add_environments(plant, scene_graph)
        if add_hold is not None:
            add_hold(plant, scene_graph)

    return add


def _build(
    sc: Scenario,
    meshcat,
    controls,
    keep,
    environments: tuple,
    sensing: ModuleSensing | None,
    weights: PatternWeights,
) -> BuiltScenario:
    if sensing is None and sc.module_sensing:
        # The scenario's own module sensing (any adaptation; every column logged).
        sensing = ModuleSensing()
        check_scene_robot(sc)
    elif sensing is not None:
        check_module_scenario(sc)
        if keep is None:
            keep = module_rollout_columns
    elif environments:
        check_scene_robot(sc)
    if weights.given and sc.controller.pattern != "cpg_rbf":
        raise ScenarioError(
            "controller.pattern must be cpg_rbf for given modules, base or module weights"
        )
    builder = DiagramBuilder()
    parts = ScenarioSystems()
    if keep is None:
        logs = SharedLogs(builder, sc.logging.period)
    else:
        logs = _KeptLogs(builder, sc.logging.period, keep)

    holds: list = []
    add_environments, scenes = add_scenes(environments) if environments else (None, [])
    robot = robots_registry.add_robot(
        builder,
        sc.robot,
        plant_config=robots_registry.scenario_plant_config(sc.robot),
        add_scene=_scene_hook(add_environments, base_hold_bushing(sc, controls, holds)),
    )
    if environments:
        robot = SceneMorfHandles.of(robot, scenes)
        for scene in scenes:
            scene.wire(builder)
            # A scene that follows the robot (the course's tracker) and logs columns.
            if hasattr(scene, "connect_robot"):
                scene.connect_robot(builder, robot)
                for columns, port in scene.logged_columns():
                    logs.add(columns, port)
        parts.scenes = scenes
    # The base hold as the plant's own bushing when it is on the robot's base.
    base_held = bool(holds) and robot.body_pose is not None
    if base_held and holds[0].body.index() == robot.body.index():
        parts.timed_holds = holds
    else:
        base_held = False
    names = list(robot.joint_names)

    cpg = _add_cpg(builder, sc, _feedback_command_phase(sc, robot), controls is not None)
    parts.cpg = cpg
    cpg_out = cpg.GetOutputPort("cpg")
    if sc.controller.pattern == "cpg":
        targets = _add_cpg_gait(builder, sc, robot, cpg_out)
    else:
        sensed = scene_modules(environments) if sensing is not None else set()
        targets = _add_rbf_pattern(
            builder,
            sc,
            cpg_out,
            len(names),
            parts,
            controls,
            robot.plant.time_step(),
            given=weights,
            sensed=sensed,
            check=sensing is not None,
        )
    builder.Connect(targets, robot.joint_targets)
    logs.add([f"target_{j}" for j in names], targets)

    measured = _add_sensor_noise(builder, sc, robot)
    if keep is not None and isinstance(sc.controller.adaptation, NoAdaptation):
        phi_port = builder.AddSystem(ConstantVectorSource([sc.controller.phi0])).get_output_port()
    else:
        phi_port = _add_adaptation(builder, sc, names, targets, measured, parts, logs, controls)
    # Own sinks (found by column name) only where something reads them: NA's φ
    # is a constant a study resets in the Context (it finds the source through
    # the sink); φ, the filtered error and the supply are an interactive
    # session's readout. Every other column goes into the one shared sink
    # (each sink is one more publish event per logged sample).
    constant_phi = isinstance(phi_port.get_system(), ConstantVectorSource)
    logs.add(["phi"], phi_port, own_sink=controls is not None or constant_phi)
    logs.add(["cpg_o0", "cpg_o1"], cpg_out)
    if sensing is not None:
        parts.sensors = add_module_sensing(
            builder, sensing, robot, parts.motor, list(parts.motor.modules), scenes, logs
        )

    ptimes = _add_perturbations(builder, sc, robot, logs, controls, base_held=base_held)
    if sc.perturbations.servo_slowdowns:
        zone = add_servo_slowdowns(builder, robot, scenario_slowdowns(sc), scene_path(scenes))
        if "path_position" not in logs.columns:
            logs.add(["path_position"], zone.path_position_output_port)
        logs.add(["servo_extra_damping"], zone.extra_damping_output_port)
        parts.slowdown_zone = zone
    add_robot_logs(sc, robot, logs)
    if sensing is not None:
        parts.sensors.foot_contacts = add_foot_contacts(builder, robot, logs)
    parts.run_monitor = add_run_monitor(builder, robot, sc.robot.name, sc.robot.on_stand)

    if meshcat is not None:
        parts.visualizer = add_meshcat_visualizer(
            builder, robot.scene_graph, meshcat, publish_period=REPLAY_PERIOD
        )

    entries = logs.finish()
    diagram = builder.Build()
    diagram.set_name(f"scenario: {sc.description or sc.robot.name}")
    return BuiltScenario(
        scenario=sc,
        diagram=diagram,
        robot=robot,
        logs=entries,
        perturbation_times=ptimes,
        meshcat=meshcat,
        columns=["time"] + [c for c in logs.columns if not c.startswith(HIDDEN_COLUMN_PREFIX)],
        walks=robot_walks(robot),
        **{f.name: getattr(parts, f.name) for f in fields(ScenarioSystems)},
    )


def _feedback_command_phase(sc: Scenario, robot) -> float:
    """ψ: lag behind o0 of the fed-back joint's command (AFDC/Hopf compare P with it).

    From the gait map for ``pattern: cpg``; for CPG-RBF patterns relative to leg 0's
    same joint: the delayed tripod legs get the pattern half a period later (π).
    """
    names, joint = list(robot.joint_names), sc.controller.tracking_error.joints[0]
    if joint not in names:
        return 0.0  # _add_adaptation reports the unknown joint
    if sc.controller.pattern == "cpg":
        return command_phase(*robots_registry.cpg_gait(sc.robot, robot)[0][names.index(joint)])
    return math.pi if names.index(joint) // 3 in TRIPOD_DELAYED_LEGS else 0.0


def _add_cpg(builder, sc: Scenario, input_phase: float = 0.0, phi_input: bool = False):
    """SO(2) (φ from the adapter for DL/DIL, fixed for NA), AFDC or Hopf AFO.

    AFDC and Hopf get the fed-back joint's command phase ψ and their variant's φ
    range (``controller.adaptation.phi_min/phi_max``).
    """
    ctrl, adapt = sc.controller, sc.controller.adaptation
    if isinstance(adapt, SO2_ADAPTATIONS):
        cpg = SO2Oscillator(
            phi=ctrl.phi0,
            alpha=ctrl.alpha,
            phi_input=phi_input or not isinstance(adapt, NoAdaptation),
        )
    elif isinstance(adapt, Afdc):
        cpg = AfdcOscillator(
            phi0=ctrl.phi0,
            phase_shift=adapt.phase_shift,
            input_phase=input_phase,
            learning_rate=adapt.learning_rate,
            phi_min=adapt.phi_min,
            phi_max=adapt.phi_max,
        )
    else:
        cpg = HopfAfoSystem(
            phi0=ctrl.phi0, input_phase=input_phase, phi_min=adapt.phi_min, phi_max=adapt.phi_max
        )
    cpg = builder.AddSystem(cpg)
    cpg.set_name("cpg")
    return cpg


def _add_cpg_gait(builder, sc: Scenario, robot, cpg_out):
    """The robot's CPG gait ``q_d = D·o + y0`` (an AffineSystem), clipped to the joint limits."""
    # Clipped to the joints' limits, as the motor layer does for CPG-RBF patterns.
    return robots_registry.gait(sc.robot, robot).add_to(builder, cpg_out, robot)


def _add_sensor_noise(builder, sc: Scenario, robot):
    """The joint angles the controller sees: measured, plus seeded noise if asked."""
    variance = sc.perturbations.sensor_noise_variance
    if variance <= 0:
        return robot.joint_positions
    noise = builder.AddSystem(JointSensorNoise(len(robot.joint_names), variance, seed=sc.seed))
    noise.set_name("sensor_noise")
    builder.Connect(robot.joint_positions, noise.signal_input_port)
    return noise.noisy_output_port


def _add_adaptation(
    builder, sc, names, targets, measured, parts: ScenarioSystems, logs, controls=None
):
    """Feedback joints → tracking error → frequency adaptation; returns the φ port."""
    ctrl = sc.controller
    adapt = ctrl.adaptation
    sel = _selector(names, list(ctrl.tracking_error.joints), "controller.tracking_error.joints")
    pick_actual = builder.AddSystem(MatrixGain(sel))
    pick_target = builder.AddSystem(MatrixGain(sel))
    builder.Connect(measured, pick_actual.get_input_port())
    builder.Connect(targets, pick_target.get_input_port())
    te = ctrl.tracking_error
    learner = isinstance(adapt, DualLearner | DualIntegralLearner)
    if learner and te.form == "forward_model" and te.signal_filter is None:
        # Paper V's error and the DL/DIL in one law (five systems instead of twelve).
        return _add_fused_adaptation(builder, sc, pick_target, pick_actual, parts, logs, controls)
    error_port = _add_tracking_error(builder, sc, pick_target, pick_actual, sel.shape[0], parts)
    _log_tracking_error(logs, parts.tracking_error, controls)
    cpg = parts.cpg

    if learner:
        adapter = builder.AddSystem(FrequencyAdapter(**_adapter_arguments(sc)))
        adapter.set_name("frequency_adapter")
        parts.adapter = adapter
        builder.Connect(error_port, adapter.GetInputPort("tracking_error"))
        builder.Connect(adapter.GetOutputPort("phi"), cpg.GetInputPort("phi"))
        return adapter.GetOutputPort("phi")
    if isinstance(adapt, Afdc | HopfAfo):
        builder.Connect(pick_actual.get_output_port(), cpg.GetInputPort("perturbation"))
        return cpg.GetOutputPort("phi")
    if controls is not None:
        phi = controls.phi_port(builder, ctrl.phi0)
        builder.Connect(phi, cpg.GetInputPort("phi"))
        return phi
    return builder.AddSystem(ConstantVectorSource([ctrl.phi0])).get_output_port()


def add_robot_logs(sc: Scenario, robot, logs: Logs) -> None:
    """Add the robot's logged columns (``sc.logging``: joints, torques, body, feet) to ``logs``.

    A robot with a logged model-instance state (MORF: ``instance_state`` and
    ``foot_positions_from_states``) logs that state once; its joint angles
    and velocities, the floating body's pose and velocity and the feet are
    computed from it after the run (:func:`add_computed_columns`; the same
    numbers, copied out of the same state), so the log publishes read one
    port of the plant instead of several selectors.
    """
    names = list(robot.joint_names)
    from_state = instance_state_columns(robot) if hasattr(robot, "instance_state") else {}
    if from_state:
        state = robot.instance_state
        logs.add([f"{FEET_STATE_PREFIX}{i}" for i in range(state.size())], state)

    def add(columns: list[str], port) -> None:
        if all(c in from_state for c in columns):
            logs.add_computed(columns)
        else:
            logs.add(columns, port)

    if sc.logging.joints:
        add([f"position_{j}" for j in names], robot.joint_positions)
        add([f"velocity_{j}" for j in names], robot.joint_velocities)
    if sc.logging.torques:
        logs.add([f"torque_{j}" for j in names], robot.joint_torques)
    if not sc.logging.body:
        return
    if robot.body_pose is not None:
        add([f"body_{c}" for c in ("qw", "qx", "qy", "qz", "x", "y", "z")], robot.body_pose)
    if robot.body_velocity is not None:
        add([f"body_{c}" for c in ("wx", "wy", "wz", "vx", "vy", "vz")], robot.body_velocity)
    feet = robot.foot_positions
    if feet is None:
        return
    legs = feet.size() // 3
    feet_names = [f"foot{leg}_{a}" for leg in range(legs) for a in "xyz"]
    if from_state and hasattr(robot, "foot_positions_from_states"):
        # Computed after the run (nothing evaluates the feet at the controller rate).
        logs.add_computed(feet_names)
    else:
        logs.add(feet_names, feet)


def instance_state_columns(robot) -> dict[str, int]:
    """{column: index in the robot's ``instance_state``} of the columns it holds.

    ``position_<joint>``, ``velocity_<joint>`` for every joint (single-dof
    joints), and ``body_qw`` … ``body_z``, ``body_wx`` … ``body_vz`` when the
    base body floats (the order of the ``body_pose`` / ``body_velocity``
    ports). Empty for a robot without an instance-state port.
    """
    port = getattr(robot, "instance_state", None)
    if port is None:
        return {}
    plant, instance = robot.plant, robot.model_instance
    nq = plant.num_positions()
    q_local = plant.GetPositionsFromArray(instance, np.arange(nq, dtype=float))
    v_local = plant.GetVelocitiesFromArray(
        instance, np.arange(plant.num_velocities(), dtype=float)
    )
    q_of = {int(round(g)): i for i, g in enumerate(q_local)}
    v_of = {int(round(g)): i + len(q_local) for i, g in enumerate(v_local)}
    out: dict[str, int] = {}
    for name in robot.joint_names:
        joint = plant.GetJointByName(name, instance)
        if joint.num_positions() != 1 or joint.num_velocities() != 1:
            return {}
        out[f"position_{name}"] = q_of[joint.position_start()]
        out[f"velocity_{name}"] = v_of[joint.velocity_start()]
    body = getattr(robot, "body", None)
    if body is not None and body.is_floating_base_body():
        q0, v0 = body.floating_positions_start(), body.floating_velocities_start_in_v()
        for k, c in enumerate(("qw", "qx", "qy", "qz", "x", "y", "z")):
            out[f"body_{c}"] = q_of[q0 + k]
        for k, c in enumerate(("wx", "wy", "wz", "vx", "vy", "vz")):
            out[f"body_{c}"] = v_of[v0 + k]
    return out


#: Hidden columns of the robot instance's state the foot positions are computed from.
FEET_STATE_PREFIX = HIDDEN_COLUMN_PREFIX + "instance_state_"


def add_computed_columns(built: BuiltScenario, table: dict) -> None:
    """Fill the columns computed after the run from the logged instance state
    (joints, body, feet; see :func:`add_robot_logs`) and drop the hidden ones."""
    hidden = [k for k in table if k.startswith(FEET_STATE_PREFIX)]
    if hidden:
        states = np.column_stack([table[k] for k in hidden])
        wanted = set(built.columns) if built.columns else None
        for name, i in instance_state_columns(built.robot).items():
            if wanted is None or name in wanted:
                table[name] = states[:, i].copy()
        if hasattr(built.robot, "foot_positions_from_states") and (
            wanted is None or "foot0_x" in wanted
        ):
            feet = built.robot.foot_positions_from_states(states)
            legs = feet.shape[1] // 3
            names = [f"foot{leg}_{a}" for leg in range(legs) for a in "xyz"]
            for i, name in enumerate(names):
                table[name] = feet[:, i]
    for k in [k for k in table if k.startswith(HIDDEN_COLUMN_PREFIX)]:
        del table[k]
    if built.columns:
        order = [c for c in built.columns if c in table]
        rest = [c for c in table if c not in set(order)]
        reordered = {c: table[c] for c in order + rest}
        table.clear()
        table.update(reordered)


def _add_rbf_pattern(
    builder,
    sc: Scenario,
    cpg_out,
    n: int,
    parts: ScenarioSystems,
    controls,
    plant_step,
    *,
    given: PatternWeights,
    sensed: set[str],
    check: bool,
):
    """RBF premotor layer + motor layer with the scenario's policy (mechanisms §2.6–2.7).

    The implementation is the cheapest available for the plant step
    (``cpg_rbf.layers_for_plant_step``): the fused network (once per
    controller step, rbf and motor are the one system) with an SO(2) CPG.
    ``given``: modules and weights given in Python (they take precedence over
    the policy file's; with base weights the scenario's encoding holds);
    ``sensed``: modules the scenes train (added to the default modules);
    ``check``: check the module names (module sensing wires each).
    """
    pol = sc.controller.policy
    encoding = pol.encoding
    windows = {m.module for m in sc.perturbations.modules}
    file_modules: dict = {}
    base = None
    if pol.file:
        path = resolve_policy_path(sc)
        if not path.is_file():
            if pol.skip_if_missing:
                raise ScenarioSkipped(f"policy file not found: {path} (skip_if_missing is set)")
            raise ScenarioError(f"controller.policy.file: policy file not found: {path}")
        # A project policy file states its own encoding.
        file_base, file_modules, file_encoding = _read_policy_file(path, pol.kernels)
        if given.base_weights is None:
            base, encoding = file_base, file_encoding
    if given.base_weights is not None:
        base = given.base_weights
    elif base is None:
        # The robot's own CPG gait, as RBF weights (MORF's numbers).
        base = designed_base_weights(
            pol.kernels,
            pol.sigma2,
            bc_amplitude=robots_registry.morf_bc_amplitude(sc.robot),
            cf_offset=MORF_START_POSTURE[1],
            cf_lift=robots_registry.MORF_CF_LIFT,
            ft_offset=robots_registry.MORF_FT_OFFSET,
        )
        # The same pattern for every leg pair / leg in the other encodings.
        base = np.broadcast_to(base, weight_shape(encoding, pol.kernels)).copy()
    module_weights = dict(file_modules if given.module_weights is None else given.module_weights)
    swaps = _policy_swaps(sc, encoding, np.shape(base))
    swapped = set().union(*(m for _, _, m in swaps))
    if given.modules is not None:
        check_modules(given.modules)
        modules = list(given.modules)
        modules += sorted(swapped - set(modules))
    else:
        modules = sorted(windows | set(module_weights) | sensed | swapped)
    if check:
        check_modules(modules)
    rbf, motor = add_cpg_rbf(
        builder,
        cpg_out,
        base,
        encoding=encoding,
        modules=modules,
        module_weights={k: v for k, v in module_weights.items() if k in modules},
        num_kernels=pol.kernels,
        sigma2=pol.sigma2,
        plant_step=plant_step,
    )
    # The fused network is both (rbf is motor): it keeps the name "motor".
    rbf.set_name("rbf")
    motor.set_name("motor")
    if motor.num_legs * 3 != n:
        raise ScenarioError(
            f"controller.pattern: cpg_rbf drives {motor.num_legs * 3} joints, the robot has {n}"
        )
    parts.rbf, parts.motor = rbf, motor
    parts.policy_swaps = swaps
    for m in modules:
        windows_m = [w for w in sc.perturbations.modules if w.module == m]
        # A module with an "enabled" window is off outside its windows; one
        # with only "disabled" windows is on outside them. A module with no
        # window is on: its enable input stays unconnected (the motor layer
        # reads that as enabled) unless the controls switch it.
        outside = 0.0 if any(w.enabled for w in windows_m) else 1.0
        steps = []
        for w in windows_m:
            steps += [(w.start, float(w.enabled)), (w.end, outside)]
        times, values = piecewise_schedule(outside, steps)
        if controls is not None:
            enable = controls.module_enable_port(builder, m, values[0])
        elif windows_m:
            enable = _zoh_source(builder, times, values, f"enable_{m}").get_output_port()
        else:
            continue
        builder.Connect(enable, motor.GetInputPort(f"enable_{m}"))
    return motor.GetOutputPort("joint_targets")


def _read_policy_file(path, kernels: int) -> tuple[np.ndarray, dict, str]:
    """(base weights, module weights, encoding) of a project or reference policy file."""
    try:
        policy = read_policy(path)
        return policy.base_weights, dict(policy.modules), policy.encoding
    except (ValueError, KeyError):
        job = read_reference_job(path, num_kernels=kernels)
        return job.base_weights, {}, job.encoding


def _policy_swaps(sc: Scenario, encoding: str, shape) -> list[PolicySwap]:
    """[(time, base weights, module weights)] of ``perturbations.policy_swaps``, checked."""
    out = []
    for i, sw in enumerate(sc.perturbations.policy_swaps):
        key = f"perturbations.policy_swaps[{i}].file"
        path = resolve_policy_path(sc, sw.file)
        if not path.is_file():
            raise ScenarioError(f"{key}: policy file not found: {path}")
        try:
            base, modules, enc = _read_policy_file(path, sc.controller.policy.kernels)
        except (ValueError, KeyError) as e:
            raise ScenarioError(f"{key}: {path} is not a policy file: {e}") from None
        if enc != encoding or np.shape(base) != tuple(shape):
            raise ScenarioError(
                f"{key}: {path} has encoding {enc} with weights {np.shape(base)}; "
                f"the run's motor layer has {encoding} with {tuple(shape)}"
            )
        out.append(PolicySwap(float(sw.time), np.asarray(base, dtype=float), modules))
    return out


def apply_policy_weights(built: BuiltScenario, context, base, modules: dict) -> None:
    """Set a policy's weights in the motor layer of ``built`` (root ``context``).

    ``base`` replaces the base weights; every module of the layer gets its
    weights from ``modules``, or zeros when they have none (so the motor
    output is the one a run with this policy from the start gives).
    """
    motor = built.motor
    mctx = motor.GetMyMutableContextFromRoot(context)
    motor.set_base_weights(mctx, base)
    for name in motor.modules:
        w = modules.get(name)
        motor.set_module_weights(mctx, name, np.zeros(motor.weight_shape) if w is None else w)


def forward_model_delay_steps(sc: Scenario) -> int:
    """Forward-model delay d in controller steps: the scenario's, else the robot's identified d."""
    d = sc.controller.tracking_error.forward_model_delay
    return d if d is not None else robots_registry.forward_model_delay(sc.robot)


def _adapter_arguments(sc: Scenario) -> dict:
    """The frequency adapter's constructor arguments from a DL/DIL scenario."""
    ctrl, adapt = sc.controller, sc.controller.adaptation
    return dict(
        parameters=adapt.parameter_set,
        kind="dil" if isinstance(adapt, DualIntegralLearner) else "dl",
        phi0=ctrl.phi0,
        phi_min=adapt.phi_min,
        phi_max=adapt.phi_max,
        bias=adapt.bias,  # None: the parameter set's own
        start_delay_steps=adapt.start_delay_steps,
    )


def _log_tracking_error(logs: Logs, error, controls) -> None:
    """The error's logged columns: what its latest update consumed and produced (from state)."""
    logs.add(["tracking_error"], error.raw_error_output_port)
    logs.add(
        ["tracking_error_filtered"], error.latest_error_output_port, own_sink=controls is not None
    )


def _add_fused_adaptation(
    builder, sc: Scenario, pick_target, pick_actual, parts: ScenarioSystems, logs, controls
):
    """Forward model, then Paper V's error and the DL/DIL as one
    :class:`~morf_drake.systems.frequency_adapter.TrackingErrorAdapter`; returns the φ port.

    The same numbers as the ``TrackingError`` → ``FrequencyAdapter`` pair in
    five C++ systems instead of twelve; the built scenario's ``tracking_error``
    and ``adapter`` are both this system (it has both's setters).
    """
    te = sc.controller.tracking_error
    k = pick_target.get_output_port().size()
    expected = _add_forward_model(builder, sc, pick_target, forward_model_delay_steps(sc), parts)
    fused = builder.AddSystem(TrackingErrorAdapter(**_adapter_arguments(sc), size=k, a=te.filter))
    fused.set_name("frequency_adapter")
    builder.Connect(expected, fused.expected_input_port)
    builder.Connect(pick_actual.get_output_port(), fused.actual_input_port)
    parts.tracking_error = parts.adapter = fused
    _log_tracking_error(logs, fused, controls)
    builder.Connect(fused.phi_output_port, parts.cpg.GetInputPort("phi"))
    return fused.phi_output_port


def _add_tracking_error(
    builder, sc: Scenario, pick_target, pick_actual, k: int, parts: ScenarioSystems
):
    """The tracking error ε fed to the frequency adapter (mechanisms §2.2–2.3).

    ``forward_model`` (Paper V): the forward model delays the command by d steps
    and ε = LPF(mean |expected − actual|). ``amplitude`` (Papers I/II): the
    forward model is a plain gain and ε = A_expected − A_actual, the amplitudes
    read from extrema (``amplitude_reading: extremum``) or over the last CPG
    period (``range``, ``rms``: :class:`WindowAmplitudeTrackingError`).
    """
    te = sc.controller.tracking_error
    if te.form == "forward_model":
        delay, error = forward_model_delay_steps(sc), TrackingError(k, te.filter)
    elif te.amplitude_reading == "extremum":
        delay, error = 0, AmplitudeTrackingError(k)
    else:
        delay, error = 0, WindowAmplitudeTrackingError(k, reading=te.amplitude_reading)
    expected = _add_forward_model(builder, sc, pick_target, delay, parts)
    error = builder.AddSystem(error)
    error.set_name("tracking_error")
    actual = pick_actual.get_output_port()
    if te.signal_filter is not None:
        # The same single-pole filter on both signals before the error (mechanisms §2.3).
        filtered = []
        for side, port in (("expected", expected), ("actual", actual)):
            lpf = LowPassFilter(te.signal_filter, k)
            lpf = builder.AddNamedSystem(f"{side}_signal_filter", lpf)
            builder.Connect(port, lpf.get_input_port(0))
            parts.signal_filters[side] = lpf
            filtered.append(lpf.get_output_port(0))
        expected, actual = filtered
    builder.Connect(expected, error.GetInputPort("expected"))
    builder.Connect(actual, error.GetInputPort("actual"))
    parts.tracking_error = error
    return error.GetOutputPort("error")


def _add_forward_model(builder, sc: Scenario, pick_target, delay: int, parts: ScenarioSystems):
    """The forward model (gain, ``delay`` controller steps) on the picked targets; its output."""
    k = pick_target.get_output_port().size()
    fm = builder.AddSystem(
        ForwardModel(sc.controller.tracking_error.forward_model_gain, delay, size=k)
    )
    fm.set_name("forward_model")
    builder.Connect(pick_target.get_output_port(), fm.GetInputPort("command"))
    parts.forward_model = fm
    return fm.GetOutputPort("expected")


def base_hold_bushing(sc: Scenario, controls, holds: list):
    """``add_scene`` for the plant: the base hold (controller.hold_time) as a C++ bushing.

    Before Finalize it adds a :class:`~morf_drake.robots.perturbations.BushingHold`
    on the robot's body named ``body`` to ``holds``; the run switches it
    (the built scenario's ``timed_holds``). Not with ``controls`` (an interactive loop
    has no segments) nor without a hold: then None.
    """
    if controls is not None or not sc.controller.hold_time > 0:
        return None

    def add(plant, scene_graph) -> None:
        found = [
            plant.GetBodyByName("body", ModelInstanceIndex(i))
            for i in range(plant.num_model_instances())
            if plant.HasBodyNamed("body", ModelInstanceIndex(i))
        ]
        if len(found) == 1:
            holds.append(BushingHold.for_base(plant, found[0], 0.0, sc.controller.hold_time))

    return add


def _add_perturbations(
    builder, sc: Scenario, robot, logs: Logs, controls=None, base_held: bool = False
) -> list[float]:
    """Supply and current schedules, blocking windows; returns the event times.

    With ``controls`` the supply and the blocks come from it, not the schedules.
    """
    per = sc.perturbations
    times_out: list[float] = []
    v_nom = robots_registry.nominal_voltage(robot)
    times, values = piecewise_schedule(v_nom, [(s.time, s.voltage) for s in per.supply])
    if controls is not None:
        supply = controls.supply_voltage_port(builder, values[0])
    elif per.supply or logs.wants("supply_voltage"):
        supply = _zoh_source(builder, times, values, "supply_voltage").get_output_port()
        times_out += [s.time for s in per.supply]
    else:
        # Nothing schedules nor logs the supply: the servos' input stays
        # unconnected, which gives them the same nominal voltage.
        supply = None
    if supply is not None:
        builder.Connect(supply, robot.supply_voltage)
        logs.add(["supply_voltage"], supply, own_sink=controls is not None)
    if per.current:
        i_nom = robots_registry.nominal_current_limit(robot)
        times, values = piecewise_schedule(
            i_nom, [(c.time, i_nom - c.reduction) for c in per.current]
        )
        src = _zoh_source(builder, times, values, "current_limit")
        builder.Connect(src.get_output_port(), robot.current_limit)
        logs.add(["current_limit"], src.get_output_port())
        times_out += [c.time for c in per.current]
    windows = [(b.body, b.start, b.end, b.stiffness) for b in per.blocks]
    if controls is not None:
        windows = []  # the controls' switched holds block instead
    hold = sc.controller.hold_time
    if hold > 0 and robot.body_pose is not None and not base_held:
        windows.append(("body", 0.0, hold, None))
    switched = controls.block_force_ports(builder, robot) if controls is not None else []
    if windows or switched:
        robots_registry.add_blocks(builder, robot, windows, extra_ports=switched)
        if controls is None:
            for w in per.blocks:
                times_out += [w.start, w.end]
    return times_out
