"""Scenario files: typed dataclasses read and written with ``pydrake.common.yaml``.

A scenario describes one run: the robot and its options, the controller chain,
what happens to them (a perturbation schedule), how long, and what is logged.
``morf_drake.build`` turns a :class:`Scenario` into a Diagram.

Conventions of the schema:

* ``None`` (YAML ``null``, or the key left out) means "the default of the
  system that owns the value": the robot's plant step, mass, friction and
  supply, the robot's identified forward-model delay, the learner parameter
  set's bias. :func:`resolve_defaults` replaces every such ``None`` by the
  value actually used; :func:`dump_scenario` writes that resolved scenario.
* The frequency-adaptation mechanism is a tagged union, as Drake's
  ``hardware_sim`` does for its model drivers: ``adaptation:
  !DualIntegralLearner {parameter_set: paper2_morf, bias: 0.03}``; the
  settings of one mechanism live only in its own type.
* Defaults are imported from the systems that own them (the controller
  period, the error filter, the adapter's φ bounds, the AFDC phase shift).

Reading a file checks every key and type against the schema first, so that an
unknown key, a duplicate key or a wrong type is reported with its dotted path
and the file's name; then every value is range-checked against physical limits
(:func:`validate_scenario`): errors name the dotted field, the file and the
allowed range. All such problems raise :class:`ScenarioError` (a
``ValueError``) before anything is built or simulated. Values that are legal
but have no effect (an event after the end of the run) give a
:class:`ScenarioWarning`.
"""

import copy
import dataclasses
import functools
import inspect
import math
import re
import typing
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig

from morf_drake.systems.afdc import AfdcParameters
from morf_drake.systems.cpg_rbf import add_cpg_rbf
from morf_drake.systems.frequency_adapter import DEFAULT_PHI_MAX, DEFAULT_PHI_MIN
from morf_drake.systems.hopf import HopfAfo as HopfAfoSystem
from morf_drake.systems.learners import LEARNER_PARAMETER_SETS
from morf_drake.systems.motor import ENCODINGS
from morf_drake.systems.premotor import DEFAULT_NUM_KERNELS, DEFAULT_SIGMA2
from morf_drake.systems.signal import ERROR_FILTER_COEFFICIENT
from morf_drake.systems.so2 import SO2Oscillator
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_choice, check_int, check_range

ROBOTS = ("morf", "sled_light", "sled_heavy", "gummiarm")
PATTERNS = ("cpg", "cpg_rbf")
ERROR_FORMS = ("forward_model", "amplitude")
TERRAINS = ("flat",)

#: Longest run a scenario may ask for (s).
MAX_DURATION = 3600.0
#: Smallest plant step a scenario may ask for (s); the largest is the controller period.
MIN_TIME_STEP = 1e-5


class ScenarioError(ValueError):
    """A scenario file or value a user can fix; the message says what and where.

    ``field`` is the dotted key at fault, when there is one.
    """

    def __init__(self, message: str, field: str | None = None):
        super().__init__(message)
        self.field = field


class ScenarioWarning(UserWarning):
    """A legal scenario value that has no effect (e.g. an event after the end of the run)."""


def _default_of(function, name: str):
    """The default value of ``function``'s keyword ``name`` (a default lives once)."""
    return inspect.signature(function).parameters[name].default


# --------------------------------------------------------------------------- schema


@dataclass
class RobotConfig:
    """Which robot and how it is built (SPEC 3).

    Every ``None`` means the robot's own default (stated in the resolved file).

    ``name``: one of ``morf``, ``sled_light``, ``sled_heavy``, ``gummiarm``.
    ``time_step``: plant step (s), in [1e-5, 1/60] (no larger than the
    controller period); default: the robot's measured one (MORF 4 ms).
    ``total_mass``: kg (MORF: the whole robot, default 4.2; sled legs: the
    body); the GummiArm takes none.
    ``friction``: Coulomb coefficient of MORF's ground (0 is frictionless,
    up to 10) or of a sled leg's skid on the floor (in (0, 2)); the GummiArm
    takes none.
    ``supply_voltage``: nominal servo supply (V) within the servos' operating
    range (MORF's XM430-W350: 10–16 V, default 14.8).
    ``on_stand``: body held in the air (legs free).
    ``middle_legs_lifted``: MORF-D (SPEC 3.1).
    ``plant``: Drake's ``MultibodyPlantConfig`` for the robot's plant
    (contact model, discrete contact approximation, penetration allowance,
    …); ``None``: the robot's own (MORF: point contact, SAP lagged). Its
    ``time_step`` applies when ``robot.time_step`` is ``None``; a
    ``robot.time_step`` that is set takes precedence. The step must be in
    [1e-5, 1/60] s either way (the plant stays discrete).
    """

    name: str = "morf"
    time_step: float | None = None
    total_mass: float | None = None
    friction: float | None = None
    supply_voltage: float | None = None
    on_stand: bool = False
    middle_legs_lifted: bool = False
    terrain: str = "flat"
    plant: MultibodyPlantConfig | None = None


@dataclass
class PolicyConfig:
    """CPG-RBF weights (SPEC 2.6–2.7).

    ``file``: a policy file, either the project's format or the reference
    CPG-RBFN-framework JSON (``ParameterSet``); a relative path is resolved
    against the scenario file's folder. Empty: the built-in default gait.
    ``skip_if_missing``: when the file is absent the run is skipped with a
    clear message instead of failing (for files outside the project).
    """

    file: str = ""
    encoding: str = _default_of(add_cpg_rbf, "encoding")
    kernels: int = DEFAULT_NUM_KERNELS
    sigma2: float = DEFAULT_SIGMA2
    skip_if_missing: bool = False


@dataclass
class TrackingErrorConfig:
    """The tracking error ε of the fed-back joints (SPEC 2.2–2.3).

    Computed and logged for every mechanism; DL and DIL adapt φ on it, AFDC
    and the Hopf AFO take the joints' angles as their perturbation input.

    ``joints``: joint names whose measured angles are fed back.
    ``form``: ``forward_model`` (Paper V: delayed forward model, LPF of the
    mean absolute error) or ``amplitude`` (Papers I/II post-processing).
    ``forward_model_delay``: d in controller steps (SPEC 2.2); ``None``: the
    robot's identified delay (``morf_drake.robots.registry``; MORF: 2 steps).
    ``forward_model_gain``: expected/commanded amplitude ratio.
    ``filter``: coefficient of the error's low-pass filter, in [0, 1).
    ``signal_filter``: coefficient a of a single-pole low-pass filter applied
    to both the expected and the measured signal before the error is formed
    (SPEC 2.3: the reference code used a = 0.90 on the signals), in [0, 1);
    ``None``: no signal filter (the signals go straight into the error). The
    same filter on both sides keeps a noise-free error's sign; it attenuates
    both amplitudes alike (by ≈ 0.33 at φ = 0.30 for a = 0.9), so a bias is
    read against the filtered amplitudes.
    """

    joints: list[str] = field(default_factory=lambda: ["BC0"])
    form: str = "forward_model"
    forward_model_delay: int | None = None
    forward_model_gain: float = 1.0
    filter: float = ERROR_FILTER_COEFFICIENT
    signal_filter: float | None = None


@dataclass
class NoAdaptation:
    """NA: the SO(2) CPG runs at the fixed ``controller.phi0``."""


@dataclass
class _LearnerConfig:
    """Settings shared by the dual learner and the dual integral learner (SPEC 2.4).

    ``parameter_set``: a named learner set (see
    ``morf_drake.systems.learners.LEARNER_PARAMETER_SETS``).
    ``bias``: β (rad) subtracted from the tracking error; ``None``: the
    parameter set's own. Negative values are honoured.
    ``phi_min``, ``phi_max``: φ clamp (rad per controller step), in (0, π).
    ``start_delay_steps``: controller steps before the learner starts.
    """

    parameter_set: str = "paper5"
    bias: float | None = None
    phi_min: float = DEFAULT_PHI_MIN
    phi_max: float = DEFAULT_PHI_MAX
    start_delay_steps: int = 0


@dataclass
class DualLearner(_LearnerConfig):
    """DL frequency adaptation of the SO(2) CPG (no integral term)."""


@dataclass
class DualIntegralLearner(_LearnerConfig):
    """DIL frequency adaptation of the SO(2) CPG (settles where ε = β)."""


@dataclass
class Afdc:
    """Adaptive frequency oscillator with dynamic coupling (SPEC 2.5) as the CPG.

    ``phase_shift``: desired phase shift Δφ (rad) in [−π, π].
    ``phi_min``, ``phi_max``: φ clamp (rad per controller step), in (0, π).
    """

    phase_shift: float = AfdcParameters.phase_shift
    phi_min: float = AfdcParameters.phi_min
    phi_max: float = AfdcParameters.phi_max


@dataclass
class HopfAfo:
    """Adaptive Hopf oscillator as the CPG (a comparison mechanism).

    ``phi_min``, ``phi_max``: clamp of ω·dt (rad per controller step), in (0, π).
    """

    phi_min: float = _default_of(HopfAfoSystem, "phi_min")
    phi_max: float = _default_of(HopfAfoSystem, "phi_max")


#: The frequency-adaptation mechanism; the YAML tag is the class name.
Adaptation = NoAdaptation | DualLearner | DualIntegralLearner | Afdc | HopfAfo
ADAPTATIONS: tuple[type, ...] = typing.get_args(Adaptation)
#: Mechanisms that drive the SO(2) oscillator (the others bring their own CPG).
SO2_ADAPTATIONS = (NoAdaptation, DualLearner, DualIntegralLearner)


@dataclass
class ControllerConfig:
    """The controller chain: CPG → pattern → joint targets, with adaptation.

    ``pattern``: ``cpg`` (joint targets a fixed linear map of the CPG outputs,
    the robot's default gait) or ``cpg_rbf`` (RBF premotor + motor layer with
    ``policy``). ``phi0``: initial φ (rad per controller step); ``alpha``:
    SO(2) α, in (1, 2] (the oscillation dies out for α ≤ 1).
    ``warmup_steps``: CPG steps run before t = 0 (the reference warmed up
    301–600 steps; SO(2) mechanisms only); ``hold_time``: s during which a
    walking robot's body is held fixed (reference 1.0 s).
    """

    pattern: str = "cpg"
    phi0: float = _default_of(SO2Oscillator, "phi")
    alpha: float = _default_of(SO2Oscillator, "alpha")
    warmup_steps: int = 0
    hold_time: float = 0.0
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    tracking_error: TrackingErrorConfig = field(default_factory=TrackingErrorConfig)
    adaptation: Adaptation = field(default_factory=NoAdaptation)


@dataclass
class SupplyStep:
    """From ``time`` (s) on, the supply is ``voltage`` (V, within the servos' range)."""

    time: float = 0.0
    voltage: float = 15.5


@dataclass
class CurrentStep:
    """From ``time`` (s) on, the servo current is limited to ``reduction`` (A) below nominal.

    Nominal is the current the servos draw at stall at the nominal supply (or
    the firmware limit, if lower); the reduction must stay below it.
    ``reduction: 0`` restores it.
    """

    time: float = 0.0
    reduction: float = 0.0


@dataclass
class BlockWindow:
    """Hold ``body`` in place from ``start`` to ``end`` (s) with a spring of ``stiffness`` N/m."""

    body: str = ""
    start: float = 0.0
    end: float = 0.0
    stiffness: float = 2000.0


@dataclass
class ModuleWindow:
    """Switch motor-layer ``module`` off (``enabled: false``) or on from ``start`` to ``end``.

    A module with an ``enabled: true`` window is off outside its windows; a
    module with only ``enabled: false`` windows is on outside them.
    """

    module: str = ""
    start: float = 0.0
    end: float = 0.0
    enabled: bool = False


@dataclass
class PolicySwap:
    """From ``time`` (s) on, the CPG-RBF motor layer runs the weights of policy ``file``.

    ``file``: a policy file like ``controller.policy.file`` (the project's
    format or the reference JSON; a relative path from the scenario's
    folder); its encoding and kernel count must be the run's. The swap sets
    the motor layer's weight parameters in the Context between simulation
    segments; the CPG and every state carry on.
    """

    time: float = 0.0
    file: str = ""


@dataclass
class PerturbationConfig:
    """What happens to the robot during the run (events listed in time order)."""

    supply: list[SupplyStep] = field(default_factory=list)
    current: list[CurrentStep] = field(default_factory=list)
    blocks: list[BlockWindow] = field(default_factory=list)
    modules: list[ModuleWindow] = field(default_factory=list)
    policy_swaps: list[PolicySwap] = field(default_factory=list)
    sensor_noise_variance: float = 0.0


@dataclass
class LoggingConfig:
    """What is recorded, every ``period`` seconds (default: the controller period)."""

    period: float = CONTROL_PERIOD
    joints: bool = True
    torques: bool = True
    body: bool = True


@dataclass
class Scenario:
    """One run: robot, controller, perturbations, duration, seed, logging."""

    description: str = ""
    duration: float = 10.0
    seed: int = 0
    robot: RobotConfig = field(default_factory=RobotConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    perturbations: PerturbationConfig = field(default_factory=PerturbationConfig)
    logging: LoggingConfig = field(default_factory=LoggingConfig)
    #: The folder relative policy paths are resolved against (not serialised).
    base_dir: str = ""
    #: Where the scenario was read from, for messages (not serialised, not compared).
    source: str = field(default="", compare=False)

    def validate(self) -> "Scenario":
        """Range-check every field (:func:`validate_scenario`); return self."""
        validate_scenario(self)
        return self


#: Scenario fields that describe where it was read from, not the run.
_RUNTIME_FIELDS = ("base_dir", "source")


# --------------------------------------------------------------------------- robot facts


@dataclass(frozen=True)
class RobotFacts:
    """What validation and resolution need to know about a robot, without building it.

    ``defaults``: the value each ``RobotConfig`` option field takes when it is
    ``None`` (only the fields the robot takes). ``supply_range``: the servos'
    operating supply range (V; the intersection over the robot's servo types).
    ``servos``: the servo type names. ``current_limit``: firmware current limit
    (A), or ``None`` if the robot has no current-limit input. ``joint_names``:
    the actuated joints, in joint-vector order.
    """

    defaults: dict
    supply_range: tuple[float, float]
    servos: tuple[str, ...]
    current_limit: float | None
    stall_current: typing.Callable[[float], float]
    joint_names: tuple[str, ...]


@functools.cache
def robot_facts(name: str) -> RobotFacts:
    """The :class:`RobotFacts` of robot ``name`` (from the builders' option defaults)."""
    from morf_drake.robots import registry

    check_choice("robot.name", name, ROBOTS)
    if name == "morf":
        from morf_drake.layout import MORF_JOINT_NAMES as joints
        from morf_drake.robots.morf import MorfOptions

        opts, kind = MorfOptions(), "morf"
        servos = [opts.servo]
        has_current = True
    elif name in ("sled_light", "sled_heavy"):
        from morf_drake.robots.sled_leg import SLED_LEG_JOINT_NAMES as joints
        from morf_drake.robots.sled_leg import SLED_LEG_VARIANTS, SledLegOptions

        opts, kind = SledLegOptions(variant=name.split("_")[1]), "sled"
        if opts.body_mass is None:
            opts.body_mass = SLED_LEG_VARIANTS[opts.variant].body_mass
        servos = [opts.servo]
        has_current = True
    else:
        from morf_drake.robots.gummiarm import GUMMIARM_JOINT_NAMES as joints
        from morf_drake.robots.gummiarm import GummiArmOptions
        from morf_drake.robots.gummiarm_drive import DEFAULT_SERVOS

        opts, kind = GummiArmOptions(), "gummiarm"
        servos = list({**DEFAULT_SERVOS, **dict(opts.servos)}.values())
        has_current = False
    # RobotConfig field -> the builder option it sets (registry's table).
    option_of = registry._OPTION_FIELDS[kind]
    defaults = {f: float(getattr(opts, o)) for f, o in option_of.items()}
    low = max(s.voltage_range[0] for s in servos)
    high = min(s.voltage_range[1] for s in servos)
    spec = servos[0]
    return RobotFacts(
        defaults=defaults,
        supply_range=(low, high),
        servos=tuple(dict.fromkeys(s.name for s in servos)),
        current_limit=float(spec.current_limit) if has_current else None,
        stall_current=spec.stall_current,
        joint_names=tuple(joints),
    )


def nominal_current(name: str, supply_voltage: float) -> float:
    """The servos' current at the nominal supply: min(firmware limit, stall current) (A)."""
    facts = robot_facts(name)
    if facts.current_limit is None:
        raise ValueError(f"robot {name!r} has no current-limit input")
    return float(min(facts.current_limit, facts.stall_current(supply_voltage)))


# --------------------------------------------------------------------------- resolution


def mechanism_tag(adaptation) -> str:
    """The YAML tag of an adaptation config, e.g. ``!DualIntegralLearner``."""
    return f"!{type(adaptation).__name__}"


def resolve_defaults(scenario: Scenario) -> Scenario:
    """A copy of ``scenario`` with every ``None`` replaced by the value actually used."""
    from morf_drake.robots import registry

    sc = copy.deepcopy(scenario)
    facts = robot_facts(sc.robot.name)
    if sc.robot.time_step is None and sc.robot.plant is not None:
        sc.robot.time_step = float(sc.robot.plant.time_step)
    for name, value in facts.defaults.items():
        if getattr(sc.robot, name) is None:
            setattr(sc.robot, name, value)
    te = sc.controller.tracking_error
    if te.forward_model_delay is None:
        te.forward_model_delay = int(registry.forward_model_delay(sc.robot))
    adapt = sc.controller.adaptation
    if isinstance(adapt, _LearnerConfig) and adapt.bias is None:
        adapt.bias = float(LEARNER_PARAMETER_SETS[adapt.parameter_set].bias)
    return sc


# --------------------------------------------------------------------------- checks


class _Checker:
    """Runs the range checks, turning each failure into a :class:`ScenarioError` with its field."""

    def range(self, name, value, low=-math.inf, high=math.inf, **kw) -> float:
        try:
            return check_range(name, value, low, high, **kw)
        except ValueError as e:
            raise ScenarioError(str(e), field=name) from None

    def integer(self, name, value, low=None, high=None) -> int:
        try:
            return check_int(name, value, low, high)
        except ValueError as e:
            raise ScenarioError(str(e), field=name) from None

    def choice(self, name, value, allowed) -> str:
        try:
            return check_choice(name, value, allowed)
        except ValueError as e:
            raise ScenarioError(str(e), field=name) from None

    @staticmethod
    def fail(name: str, message: str):
        raise ScenarioError(f"{name} {message}", field=name)


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _check_events(c: _Checker, name: str, times: list[float], duration: float, notes: list):
    """Step times: ≥ 0, strictly increasing as listed; at or after the end warned."""
    for i, t in enumerate(times):
        c.range(f"{name}[{i}].time", t, 0.0, math.inf, note="s")
        if i and t == times[i - 1]:
            c.fail(
                f"{name}[{i}].time",
                f"is {_fmt(t)} s, the same as {name}[{i - 1}].time: two steps at one time "
                "are ambiguous; keep one",
            )
        if i and t < times[i - 1]:
            c.fail(
                f"{name}[{i}].time",
                f"is {_fmt(t)} s, before {name}[{i - 1}].time = {_fmt(times[i - 1])} s: "
                "list the steps in time order",
            )
        if t >= duration:
            notes.append(
                f"{name}[{i}].time = {_fmt(t)} s is at or after the end of the run "
                f"(duration {_fmt(duration)} s): it has no effect"
            )


def _check_windows(c: _Checker, name: str, windows, key: str, duration: float, notes: list):
    """Windows: 0 ≤ start < end; windows of one body/module listed in order, not overlapping."""
    last: dict[str, tuple[int, float]] = {}
    for i, w in enumerate(windows):
        c.range(f"{name}[{i}].start", w.start, 0.0, math.inf, note="s")
        c.range(f"{name}[{i}].end", w.end, w.start, math.inf, low_open=True, note="s, after start")
        who = getattr(w, key)
        if who in last:
            j, end = last[who]
            if w.start < end:
                c.fail(
                    f"{name}[{i}].start",
                    f"is {_fmt(w.start)} s, before {name}[{j}].end = {_fmt(end)} s of the same "
                    f"{key} {who!r}: list its windows in time order, without overlap",
                )
        last[who] = (i, w.end)
        if w.start >= duration:
            notes.append(
                f"{name}[{i}].start = {_fmt(w.start)} s is at or after the end of the run "
                f"(duration {_fmt(duration)} s): the window has no effect"
            )


def validate_scenario(s: Scenario, *, warn: bool = True) -> None:
    """Range-check every field against physical limits; raise :class:`ScenarioError`.

    Each error names the dotted field and the allowed range. With ``warn``,
    values that have no effect (events after the end) give a
    :class:`ScenarioWarning`, once every check has passed.
    """
    c = _Checker()
    notes: list[str] = []
    c.range("duration", s.duration, 0.0, MAX_DURATION, low_open=True, note="s")
    c.integer("seed", s.seed, 0, 2**31 - 1)
    _validate_robot(c, s.robot)
    _validate_controller(c, s)
    hold, adapt = s.controller.hold_time, s.controller.adaptation
    if hold and hold >= s.duration:
        notes.append(
            f"controller.hold_time = {_fmt(hold)} s holds the body for the whole run "
            f"(duration {_fmt(s.duration)} s)"
        )
    if (
        isinstance(adapt, _LearnerConfig)
        and adapt.start_delay_steps * CONTROL_PERIOD >= s.duration
    ):
        notes.append(
            f"controller.adaptation.start_delay_steps = {adapt.start_delay_steps} starts the "
            f"learner at {_fmt(adapt.start_delay_steps * CONTROL_PERIOD)} s, at or after the "
            f"end of the run (duration {_fmt(s.duration)} s): φ stays at phi0"
        )
    facts = robot_facts(s.robot.name)
    used = resolve_defaults(s)
    _validate_perturbations(c, s, used, facts, notes)
    c.range(
        "logging.period",
        s.logging.period,
        used.robot.time_step,
        1.0,
        note="s; from the plant step to 1 s",
    )
    for message in notes if warn else ():
        warnings.warn(message, ScenarioWarning, stacklevel=2)


def _check_block_body(c: _Checker, name: str, body: str, robot: str) -> None:
    """A block's body must be one the robot has (checked at load, before any build)."""
    from morf_drake.robots import registry

    special, links = registry.block_names(robot)
    if body not in special and body not in links:
        c.fail(
            name,
            f"must name a body of robot {robot!r}: one of {', '.join(special)} or a link "
            f"({', '.join(links)}), got {body!r}",
        )


def _validate_robot(c: _Checker, r: RobotConfig) -> None:
    c.choice("robot.name", r.name, ROBOTS)
    c.choice("robot.terrain", r.terrain, TERRAINS)
    facts = robot_facts(r.name)
    for name in ("time_step", "total_mass", "friction", "supply_voltage"):
        if getattr(r, name) is not None and name not in facts.defaults:
            takes = ", ".join(f"robot.{f}" for f in facts.defaults)
            c.fail(f"robot.{name}", f"is not an option of robot {r.name!r}; it takes {takes}")
    if r.time_step is not None:
        c.range(
            "robot.time_step",
            r.time_step,
            MIN_TIME_STEP,
            CONTROL_PERIOD,
            note="s; no larger than the controller period 1/60 s",
        )
    elif r.plant is not None:
        c.range(
            "robot.plant.time_step",
            r.plant.time_step,
            MIN_TIME_STEP,
            CONTROL_PERIOD,
            note="s; no larger than the controller period 1/60 s (robot.time_step is unset)",
        )
    if r.total_mass is not None:
        if r.name == "morf":
            c.range("robot.total_mass", r.total_mass, 2.0, 20.0, note="kg; MORF's legs are 1.46")
        else:
            c.range("robot.total_mass", r.total_mass, 0.1, 20.0, note="kg, the sled leg's body")
    if r.friction is not None:
        if r.name == "morf":
            c.range("robot.friction", r.friction, 0.0, 10.0, note="ground Coulomb μ; 0: ice")
        else:
            c.range(
                "robot.friction",
                r.friction,
                0.0,
                2.0,
                low_open=True,
                high_open=True,
                note="effective skid-floor Coulomb μ",
            )
    if r.supply_voltage is not None:
        lo, hi = facts.supply_range
        c.range(
            "robot.supply_voltage",
            r.supply_voltage,
            lo,
            hi,
            note=f"V, the {'/'.join(facts.servos)} supply range",
        )


def _validate_controller(c: _Checker, s: Scenario) -> None:
    ctrl = s.controller
    c.choice("controller.pattern", ctrl.pattern, PATTERNS)
    c.range("controller.phi0", ctrl.phi0, 0.0, math.pi, low_open=True, high_open=True)
    c.range(
        "controller.alpha",
        ctrl.alpha,
        1.0,
        2.0,
        low_open=True,
        note="the SO(2) oscillation dies out for alpha <= 1",
    )
    c.integer("controller.warmup_steps", ctrl.warmup_steps, 0, 100_000)
    c.range("controller.hold_time", ctrl.hold_time, 0.0, MAX_DURATION, note="s")
    p = ctrl.policy
    c.choice("controller.policy.encoding", p.encoding, ENCODINGS)
    c.integer("controller.policy.kernels", p.kernels, 2, 200)
    c.range("controller.policy.sigma2", p.sigma2, 0.0, 1.0, low_open=True)
    te = ctrl.tracking_error
    if not te.joints:
        c.fail("controller.tracking_error.joints", "must name at least one joint")
    joints = robot_facts(s.robot.name).joint_names
    for i, j in enumerate(te.joints):
        c.choice(f"controller.tracking_error.joints[{i}]", j, joints)
    c.choice("controller.tracking_error.form", te.form, ERROR_FORMS)
    if te.forward_model_delay is not None:
        c.integer("controller.tracking_error.forward_model_delay", te.forward_model_delay, 0, 60)
    c.range(
        "controller.tracking_error.forward_model_gain",
        te.forward_model_gain,
        0.0,
        2.0,
        low_open=True,
    )
    c.range("controller.tracking_error.filter", te.filter, 0.0, 1.0, high_open=True)
    if te.signal_filter is not None:
        c.range(
            "controller.tracking_error.signal_filter", te.signal_filter, 0.0, 1.0, high_open=True
        )
    a = ctrl.adaptation
    tag = mechanism_tag(a)
    if not isinstance(a, ADAPTATIONS):
        c.fail("controller.adaptation", f"must be one of {_tags()}, got {type(a).__name__}")
    if ctrl.warmup_steps and not isinstance(a, SO2_ADAPTATIONS):
        c.fail(
            "controller.warmup_steps",
            "runs the SO(2) CPG ahead: it needs controller.adaptation !NoAdaptation, "
            f"!DualLearner or !DualIntegralLearner, got {tag}",
        )
    if hasattr(a, "phi_min"):
        for name in ("phi_min", "phi_max"):
            c.range(
                f"controller.adaptation.{name}",
                getattr(a, name),
                0.0,
                math.pi,
                low_open=True,
                high_open=True,
            )
        if a.phi_min >= a.phi_max:
            c.fail(
                "controller.adaptation.phi_min",
                f"must be below controller.adaptation.phi_max, got {a.phi_min} >= {a.phi_max}",
            )
        c.range(
            "controller.phi0",
            ctrl.phi0,
            a.phi_min,
            a.phi_max,
            note=f"between the {tag} adaptation's phi_min and phi_max",
        )
    if isinstance(a, _LearnerConfig):
        c.choice(
            "controller.adaptation.parameter_set",
            a.parameter_set,
            tuple(LEARNER_PARAMETER_SETS),
        )
        if a.bias is not None:
            c.range("controller.adaptation.bias", a.bias, -1.0, 1.0, note="rad")
        c.integer("controller.adaptation.start_delay_steps", a.start_delay_steps, 0, 10_000_000)
    elif isinstance(a, Afdc):
        c.range("controller.adaptation.phase_shift", a.phase_shift, -math.pi, math.pi, note="rad")
    if s.perturbations.modules and ctrl.pattern != "cpg_rbf":
        c.fail(
            "perturbations.modules",
            "switches motor-layer modules: it needs controller.pattern cpg_rbf, "
            f"got {ctrl.pattern!r}",
        )
    if s.perturbations.policy_swaps and ctrl.pattern != "cpg_rbf":
        c.fail(
            "perturbations.policy_swaps",
            f"swaps CPG-RBF weights: it needs controller.pattern cpg_rbf, got {ctrl.pattern!r}",
        )


def _validate_perturbations(c: _Checker, s: Scenario, used: Scenario, facts, notes: list):
    per = s.perturbations
    lo, hi = facts.supply_range
    _check_events(c, "perturbations.supply", [x.time for x in per.supply], s.duration, notes)
    for i, st in enumerate(per.supply):
        c.range(
            f"perturbations.supply[{i}].voltage",
            st.voltage,
            lo,
            hi,
            note=f"V, the {'/'.join(facts.servos)} supply range",
        )
    if per.current and facts.current_limit is None:
        c.fail(
            "perturbations.current",
            f"needs a current-limit input; robot {s.robot.name!r} has none",
        )
    _check_events(c, "perturbations.current", [x.time for x in per.current], s.duration, notes)
    if per.current:
        i_nom = nominal_current(s.robot.name, used.robot.supply_voltage)
        for i, st in enumerate(per.current):
            c.range(
                f"perturbations.current[{i}].reduction",
                st.reduction,
                0.0,
                i_nom,
                high_open=True,
                note=f"A, below the servos' {_fmt(i_nom)} A at "
                f"{_fmt(used.robot.supply_voltage)} V",
            )
    for i, b in enumerate(per.blocks):
        if not b.body:
            c.fail(f"perturbations.blocks[{i}].body", "must name a body")
        _check_block_body(c, f"perturbations.blocks[{i}].body", b.body, s.robot.name)
        c.range(
            f"perturbations.blocks[{i}].stiffness",
            b.stiffness,
            0.0,
            1e6,
            low_open=True,
            note="N/m",
        )
    _check_windows(c, "perturbations.blocks", per.blocks, "body", s.duration, notes)
    for i, m in enumerate(per.modules):
        if not m.module:
            c.fail(f"perturbations.modules[{i}].module", "must name a module")
    _check_windows(c, "perturbations.modules", per.modules, "module", s.duration, notes)
    swaps = per.policy_swaps
    _check_events(c, "perturbations.policy_swaps", [x.time for x in swaps], s.duration, notes)
    for i, sw in enumerate(swaps):
        if not sw.file:
            c.fail(f"perturbations.policy_swaps[{i}].file", "must name a policy file")
    c.range(
        "perturbations.sensor_noise_variance",
        per.sensor_noise_variance,
        0.0,
        0.1,
        note="rad²",
    )


# --------------------------------------------------------------------------- YAML


#: YAML 1.2 floats that YAML 1.1 (PyYAML) reads as strings, e.g. ``1e-3``.
_FLOAT_12 = re.compile(r"^[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?$")


class _Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 floats (``1e-3``) and ``!Tag`` mappings as ``_tag`` items."""


# Tried after YAML 1.1's own int and float resolvers, so integers stay integers.
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+.0123456789"))


def _construct_tagged(loader, tag_suffix, node):
    if isinstance(node, yaml.ScalarNode) and node.value == "":
        data = {}
    elif isinstance(node, yaml.MappingNode):
        data = loader.construct_mapping(node, deep=True)
    else:
        raise yaml.constructor.ConstructorError(
            None,
            None,
            f"the tag !{tag_suffix} needs a mapping, e.g. !{tag_suffix} {{}}",
            node.start_mark,
        )
    data["_tag"] = f"!{tag_suffix}"
    return data


_Loader.add_multi_constructor("!", _construct_tagged)


class _Dumper(yaml.SafeDumper):
    """SafeDumper writing ``_tag`` items back as ``!Tag`` mappings."""

    def represent_dict(self, data):
        if "_tag" in data:
            data = dict(data)
            tag = data.pop("_tag")
            return self.represent_mapping(tag, data)
        return super().represent_dict(data)


_Dumper.add_representer(dict, _Dumper.represent_dict)


def _dump_raw(raw) -> str:
    return yaml.dump(raw, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100)


def _yaml_error(e: yaml.YAMLError) -> str:
    mark = getattr(e, "problem_mark", None)
    problem = getattr(e, "problem", None) or str(e).splitlines()[0]
    if mark is not None:
        return f"line {mark.line + 1}, column {mark.column + 1}: {problem}"
    return problem


def _check_duplicates(node, path: str, source: str) -> None:
    if isinstance(node, yaml.MappingNode):
        seen: dict = {}
        for key_node, value_node in node.value:
            key = key_node.value
            dotted = f"{path}.{key}" if path else str(key)
            if key in seen:
                raise ScenarioError(
                    f"{source}: duplicate key '{dotted}' (lines {seen[key] + 1} and "
                    f"{key_node.start_mark.line + 1}); keep one",
                    field=dotted,
                )
            seen[key] = key_node.start_mark.line
            _check_duplicates(value_node, dotted, source)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _check_duplicates(item, f"{path}[{i}]", source)


def _parse_yaml(text: str, source: str, what: str = "not valid YAML"):
    """Raw data of one YAML document (None if empty); duplicate keys rejected."""
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_duplicates(node, "", source)
        return loader.construct_document(node)
    except yaml.YAMLError as e:
        raise ScenarioError(f"{source}: {what}: {_yaml_error(e)}") from None
    finally:
        loader.dispose()


# --------------------------------------------------------------------------- key walker


def _tags() -> str:
    return ", ".join(f"!{t.__name__}" for t in ADAPTATIONS)


def _old_adaptation_hint(raw: dict, source: str) -> str:
    """The new-style text for an old flat ``adaptation: {mechanism: dil, ...}`` mapping."""
    names = {"none": "NoAdaptation", "dl": "DualLearner", "dil": "DualIntegralLearner"}
    names.update({"afdc": "Afdc", "hopf": "HopfAfo"})
    mech = str(raw.get("mechanism", "none"))
    tag = names.get(mech, "DualIntegralLearner")
    own = {"NoAdaptation": (), "HopfAfo": (), "Afdc": ("phase_shift",)}.get(
        tag, tuple(f.name for f in dataclasses.fields(_LearnerConfig))
    )
    moved = {
        "feedback_joints": "joints",
        "error": "form",
        "forward_model_delay": "forward_model_delay",
        "forward_model_gain": "forward_model_gain",
        "error_filter": "filter",
    }
    inner = {k: v for k, v in raw.items() if k in own and v != -1}
    te = {moved[k]: v for k, v in raw.items() if k in moved and v != -1}

    def flow(d: dict) -> str:
        return yaml.safe_dump(d, default_flow_style=True, width=10_000).strip()

    value = f"!{tag} {flow(inner) if inner else '{}'}"
    if "--set" in source:
        text = f"--set 'controller.adaptation={value}'"
        if te:
            text += f" --set 'controller.tracking_error={flow(te)}'"
        return text
    text = f"adaptation: {value}"
    if te:
        text += f" and tracking_error: {flow(te)} under controller"
    return text


def _check_keys(raw, schema, path: str, source: str, current=None):
    """Walk raw YAML data against the schema; report unknown keys and wrong types.

    Understands dataclasses, ``list[...]``, ``Optional[...]`` and unions of
    dataclasses (chosen by a ``!Tag``; untagged: the type of ``current`` if
    given, else the first type). Returns ``raw``, with the tag made explicit
    on union mappings.
    """
    origin = typing.get_origin(schema)
    args = typing.get_args(schema)
    if origin in (typing.Union, type(int | None)):
        options = [a for a in args if a is not type(None)]
        if raw is None:
            if len(options) < len(args):
                return raw
            raise ScenarioError(f"{source}: '{path}' must not be null", field=path)
        if len(options) == 1:
            return _check_keys(raw, options[0], path, source, current)
        return _check_union(raw, options, path, source, current)
    if dataclasses.is_dataclass(schema):
        if not isinstance(raw, dict):
            where = f"'{path}'" if path else "the document root"
            raise ScenarioError(f"{source}: {where} must be a mapping, got {raw!r}", field=path)
        if path.endswith("adaptation") and schema in ADAPTATIONS and "mechanism" in raw:
            raise ScenarioError(
                f"{source}: '{path}' uses the old flat form (mechanism: "
                f"{raw['mechanism']}); write {_old_adaptation_hint(raw, source)}",
                field=path,
            )
        if "_tag" in raw and schema not in ADAPTATIONS:
            raise ScenarioError(
                f"{source}: '{path or 'the document root'}' takes no tag, got {raw['_tag']}",
                field=path,
            )
        hints = typing.get_type_hints(schema)
        names = [f.name for f in dataclasses.fields(schema) if f.name not in _RUNTIME_FIELDS]
        for key, value in raw.items():
            dotted = f"{path}.{key}" if path else str(key)
            if key == "_tag":
                continue
            if key not in names:
                allowed = ", ".join(names) if names else "none"
                owner = f" of !{schema.__name__}" if schema in ADAPTATIONS else ""
                raise ScenarioError(
                    f"{source}: unknown key '{dotted}'{owner}; allowed keys here: {allowed}",
                    field=dotted,
                )
            sub = getattr(current, key, None) if current is not None else None
            raw[key] = _check_keys(value, hints[key], dotted, source, sub)
        return raw
    if hasattr(schema, "__fields__") and not dataclasses.is_dataclass(schema):
        # A Drake config struct (e.g. MultibodyPlantConfig): its keys.
        if not isinstance(raw, dict):
            raise ScenarioError(f"{source}: '{path}' must be a mapping, got {raw!r}", field=path)
        names = [f.name for f in schema.__fields__]
        for key in raw:
            if key not in names:
                dotted = f"{path}.{key}"
                raise ScenarioError(
                    f"{source}: unknown key '{dotted}'; allowed keys here: {', '.join(names)}",
                    field=dotted,
                )
        return raw
    if origin is list:
        if not isinstance(raw, list):
            raise ScenarioError(f"{source}: '{path}' must be a list, got {raw!r}", field=path)
        (item,) = args
        return [_check_keys(v, item, f"{path}[{i}]", source) for i, v in enumerate(raw)]
    if schema in (float, int):
        if isinstance(raw, bool) or not isinstance(raw, int | float):
            raise ScenarioError(f"{source}: '{path}' must be a number, got {raw!r}", field=path)
        if schema is int and not float(raw).is_integer():
            raise ScenarioError(f"{source}: '{path}' must be an integer, got {raw!r}", field=path)
    elif schema is bool and not isinstance(raw, bool):
        raise ScenarioError(f"{source}: '{path}' must be true or false, got {raw!r}", field=path)
    elif schema is str and not isinstance(raw, str):
        raise ScenarioError(f"{source}: '{path}' must be a string, got {raw!r}", field=path)
    return raw


def _check_union(raw, options, path: str, source: str, current):
    if not isinstance(raw, dict):
        if isinstance(raw, str) and raw.lower() in ("none", "dl", "dil", "afdc", "hopf"):
            hint = _old_adaptation_hint({"mechanism": raw.lower()}, source)
            raise ScenarioError(
                f"{source}: '{path}' is a tagged mechanism now; write {hint}", field=path
            )
        raise ScenarioError(
            f"{source}: '{path}' must be a tagged mapping, one of "
            f"{', '.join('!' + o.__name__ + ' {...}' for o in options)}; got {raw!r}",
            field=path,
        )
    tag = raw.get("_tag")
    if tag is None:
        chosen = type(current) if type(current) in options else options[0]
        raw = {"_tag": f"!{chosen.__name__}", **raw}
    else:
        by_name = {f"!{o.__name__}": o for o in options}
        if tag not in by_name:
            raise ScenarioError(
                f"{source}: '{path}' has the unknown tag {tag}; allowed: {', '.join(by_name)}",
                field=path,
            )
        chosen = by_name[tag]
    sub = current if isinstance(current, chosen) else None
    return _check_keys(raw, chosen, path, source, sub)


# --------------------------------------------------------------------------- reading


def resolve_scenario_path(name: str | Path) -> Path:
    """A path as given, or the name of a bundled scenario (with or without .yaml)."""
    from morf_drake.paths import scenarios_dir

    p = Path(name)
    if p.is_file():
        return p
    text = str(name)
    if "/" not in text:
        bundled = scenarios_dir() / (text if text.endswith(".yaml") else f"{text}.yaml")
        if bundled.is_file():
            return bundled
    if p.is_dir():
        raise ScenarioError(f"scenario file {name} is a folder, not a YAML file")
    raise ScenarioError(
        f"scenario file not found: {name} (not a file, nor a bundled scenario; "
        "see `morf-drake list`)"
    )


def scenario_description(path: str | Path) -> str:
    """The first line of a scenario file's ``description`` (read without checking the rest)."""
    path = resolve_scenario_path(path)
    raw = _parse_yaml(path.read_text(), str(path))
    text = str(raw.get("description", "")) if isinstance(raw, dict) else ""
    lines = text.strip().splitlines()
    return lines[0] if lines else ""


def _typed(raw: dict, source: str, defaults: Scenario | None = None) -> Scenario:
    """Load checked raw data (tags explicit) with ``yaml_load_typed`` on top of ``defaults``."""
    try:
        return yaml_load_typed(
            schema=Scenario,
            data=_dump_raw(raw),
            defaults=defaults if defaults is not None else Scenario(),
        )
    except (RuntimeError, ValueError, TypeError, AssertionError) as e:
        raise ScenarioError(f"{source}: {e}") from None


def _from_text(text: str, source: str) -> Scenario:
    raw = _parse_yaml(text, source)
    if raw is None:
        raise ScenarioError(
            f"{source}: the scenario file is empty; give at least the robot, e.g. "
            "`robot: {name: morf}` (or `{}` to run every default)"
        )
    if not isinstance(raw, dict):
        raise ScenarioError(f"{source}: the document root must be a mapping, got {raw!r}")
    raw = _check_keys(raw, Scenario, "", source, Scenario())
    return _typed(raw, source)


_KEY_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[[0-9]+\])*)$")


def split_dotted_key(key: str, source: str = "") -> list:
    """``a.b[1].c`` → ``["a", "b", 1, "c"]``; a malformed key raises :class:`ScenarioError`."""
    path: list = []
    for part in key.split("."):
        m = _KEY_PART.match(part)
        if not m:
            where = f"{source}: " if source else ""
            raise ScenarioError(f"{where}'{key}' is not a dotted key (e.g. robot.name)")
        path.append(m.group(1))
        path += [int(i) for i in re.findall(r"\[([0-9]+)\]", m.group(2))]
    return path


def _override_doc(item: str, source: str, scenario: Scenario) -> tuple[str, dict]:
    """``dotted.key=value`` → (key, raw nested mapping) checked against the schema.

    A key through a list item (``perturbations.supply[1].voltage``) rewrites
    that item in a copy of the current list, since a list value replaces the
    whole list.
    """
    if "=" not in item:
        raise ScenarioError(f"{source}: expected dotted.key=value, got {item!r}")
    key, value = item.split("=", 1)
    key = key.strip()
    path = split_dotted_key(key, source)
    parsed = _parse_yaml(value, source, what="the value is not valid YAML")
    if any(isinstance(p, int) for p in path):
        first_index = next(i for i, p in enumerate(path) if isinstance(p, int))
        current = yaml.load(yaml_dump_typed(scenario, schema=Scenario), Loader=_Loader)
        node, where = current, ""
        for p in path[:-1]:
            if isinstance(p, int):
                if not isinstance(node, list):
                    raise ScenarioError(f"{source}: '{where}' is not a list")
                if p >= len(node):
                    raise ScenarioError(
                        f"{source}: '{where}[{p}]' does not exist; the list has "
                        f"{len(node)} item(s)"
                    )
            where += f"[{p}]" if isinstance(p, int) else (f".{p}" if where else p)
            if not isinstance(p, int) and (not isinstance(node, dict) or p not in node):
                break  # the walker below names the unknown key
            node = node[p]
        else:
            last = path[-1]
            if isinstance(last, int) and not isinstance(node, list):
                raise ScenarioError(f"{source}: '{where}' is not a list")
            if isinstance(last, int) and last >= len(node):
                raise ScenarioError(
                    f"{source}: '{key}' does not exist; the list has {len(node)} item(s)"
                )
            if isinstance(node, dict | list):
                node[last] = parsed
        # The override is the subtree down to the list, with the item rewritten.
        parsed = current
        for p in path[:first_index]:
            parsed = parsed[p] if isinstance(parsed, dict) and p in parsed else None
        path = path[:first_index]
    doc: dict = {}
    node = doc
    for part in path[:-1]:
        node[part] = {}
        node = node[part]
    node[path[-1]] = parsed
    doc = _check_keys(doc, Scenario, "", source, scenario)
    return key, doc


def _tagged_paths(raw, path: tuple = ()) -> list[tuple[tuple, str]]:
    """Attribute paths of the mappings that carry a tag the user wrote, with the tag."""
    out = []
    if isinstance(raw, dict):
        if "_tag" in raw:
            out.append((path, raw["_tag"]))
        for k, v in raw.items():
            if k != "_tag":
                out += _tagged_paths(v, (*path, k))
    return out


def _apply_override(item: str, label: str, scenario: Scenario) -> tuple[str, Scenario]:
    """One ``dotted.key=value`` loaded on top of ``scenario``: (key, new scenario).

    A tagged value (``controller.adaptation=!DualLearner {bias: 0.01}``)
    replaces the whole sub-config: the fields it gives, the tag's defaults
    for the rest, also when the tag is the current mechanism's. An untagged
    mapping or a dotted key (``controller.adaptation.bias=0.01``) edits the
    current one.
    """
    key, doc = _override_doc(item, label, scenario)
    tagged = _tagged_paths(_parse_yaml(item.split("=", 1)[1], label)) if "=" in item else []
    base = scenario
    path = split_dotted_key(key, label)
    if tagged and all(isinstance(p, str) for p in path):
        prefix = tuple(path)
        base = copy.deepcopy(scenario)
        by_name = {f"!{t.__name__}": t for t in ADAPTATIONS}
        for sub, tag in tagged:
            names = (*prefix, *sub)
            owner = base
            for name in names[:-1]:
                owner = getattr(owner, name, None)
            if owner is not None and tag in by_name and hasattr(owner, names[-1]):
                setattr(owner, names[-1], by_name[tag]())
    return key, _typed(doc, label, defaults=base)


def apply_overrides(scenario: Scenario, overrides: list[str], source: str = "--set") -> Scenario:
    """``dotted.key=value`` overrides loaded with ``yaml_load_typed`` on top of ``scenario``.

    Values are YAML; a list replaces the whole list; a dotted key or an
    untagged mapping under a tagged union (``controller.adaptation.bias=0.05``,
    ``controller.adaptation={bias: 0.05}``) edits the current mechanism; a
    tagged value (``controller.adaptation=!DualLearner {bias: 0.05}``)
    replaces it whole: the fields given plus the tag's defaults, whether or
    not the tag is the current mechanism's.
    """
    for item in overrides:
        _key, scenario = _apply_override(item, f"{source} {item}", scenario)
    return scenario


def _source_of(field_name: str | None, path: str, overrides: list[tuple[str, str]]) -> str:
    """Which input set ``field_name``: the last override whose key covers it, else the file."""
    if field_name:
        for label, key in reversed(overrides):
            if field_name == key or field_name.startswith((key + ".", key + "[")):
                return f"{path}: {label}"
    return path


def load_scenario(
    path: str | Path,
    overrides: list[str] | None = None,
    *,
    duration: float | None = None,
) -> Scenario:
    """Read a scenario file (or a bundled scenario's name), apply overrides, check it.

    ``overrides``: ``dotted.key=value`` strings (``--set``); ``duration``: a
    run length that replaces the file's (``--duration``). Errors name the
    dotted field, the file, and the override that set the field.
    """
    path = resolve_scenario_path(path)
    source = str(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{source}: cannot read the scenario file: {e}") from None
    scenario = _from_text(text, source)
    applied: list[tuple[str, str]] = []
    for item in overrides or []:
        label = f"--set {item}"
        key, scenario = _apply_override(item, f"{source}: {label}", scenario)
        applied.append((label, key))
    if duration is not None:
        scenario.duration = duration
        applied.append((f"--duration {duration}", "duration"))
    scenario.base_dir = str(path.resolve().parent)
    scenario.source = source
    try:
        validate_scenario(scenario)
    except ScenarioError as e:
        where = _source_of(e.field, source, applied)
        raise ScenarioError(f"{where}: {e}", field=e.field) from None
    return scenario


def scenario_from_yaml(text: str, base_dir: str = "") -> Scenario:
    """Parse and check scenario YAML text (for tests and notebooks)."""
    scenario = _from_text(text, "<string>")
    scenario.base_dir = base_dir
    try:
        validate_scenario(scenario)
    except ScenarioError as e:
        raise ScenarioError(f"<string>: {e}", field=e.field) from None
    return scenario


def dump_scenario(scenario: Scenario, filename: str | Path | None = None) -> str:
    """Write the resolved scenario: every field, every default as the value used.

    Reading the text back gives :func:`resolve_defaults` of ``scenario``
    exactly, so the file reruns the same run.
    """
    data = resolve_defaults(scenario)
    data.base_dir = data.source = ""
    text = yaml_dump_typed(data, schema=Scenario)
    raw = yaml.load(text, Loader=_Loader)
    for name in _RUNTIME_FIELDS:
        raw.pop(name, None)
    adaptation = raw["controller"]["adaptation"]
    adaptation.setdefault("_tag", mechanism_tag(data.controller.adaptation))
    policy_file = scenario.controller.policy.file
    if policy_file and scenario.base_dir and not policy_file.startswith("reference:"):
        raw["controller"]["policy"]["file"] = str(resolve_policy_path(scenario))
    for i, sw in enumerate(scenario.perturbations.policy_swaps):
        if sw.file and scenario.base_dir and not sw.file.startswith("reference:"):
            path = resolve_policy_path(scenario, sw.file)
            raw["perturbations"]["policy_swaps"][i]["file"] = str(path)
    text = _dump_raw(raw)
    if filename is not None:
        Path(filename).write_text(text)
    return text


def resolve_policy_path(scenario: Scenario, text: str | None = None) -> Path:
    """The policy file path (``controller.policy.file``, or ``text``: another policy entry).

    ``reference:REL`` names a file inside the reference material folder
    (:func:`morf_drake.paths.reference_dir`); other relative paths are taken
    from the scenario file's folder.
    """
    if text is None:
        text = scenario.controller.policy.file
    if text.startswith("reference:"):
        from morf_drake.paths import reference_dir

        ref = reference_dir()
        rel = text[len("reference:") :]
        return (ref / rel) if ref is not None else Path("<reference folder absent>") / rel
    p = Path(text).expanduser()
    if not p.is_absolute() and scenario.base_dir:
        p = Path(scenario.base_dir) / p
    return p
