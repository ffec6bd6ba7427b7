"""The scenario's range checks: every value against physical limits, before anything is built.

:func:`validate_scenario` checks a typed :class:`~morf_drake.scenario.Scenario`
(every error a :class:`~morf_drake.scenario.ScenarioError` naming the dotted
field and the allowed range; values that have no effect give a
:class:`~morf_drake.scenario.ScenarioWarning`). What a check needs to know
about a robot comes from its declared facts (``morf_drake.robots.registry``),
so no robot is built. :func:`resolve_defaults` states the values a ``None``
stands for.
"""

import copy
import math
import warnings

from morf_drake.robots.course import ServoSlowdown
from morf_drake.robots.registry import (
    MORF_BC_AMPLITUDE_MAX,
    MORF_ONLY_FIELDS,
    ROBOTS,
    SERVO_CHOICES,
    block_names,
    forward_model_delay,
    nominal_current,
    own_plant_config,
    robot_facts,
)
from morf_drake.robots.scenes import ENVIRONMENTS, environment
from morf_drake.scenario.schema import (
    ADAPTATIONS,
    AMPLITUDE_READING_CHOICES,
    ERROR_FORMS,
    MAX_DURATION,
    MIN_TIME_STEP,
    PATTERNS,
    SO2_ADAPTATIONS,
    TERRAINS,
    Afdc,
    LearnerConfig,
    RobotConfig,
    Scenario,
    ScenarioError,
    ScenarioWarning,
    adaptation_tags,
    mechanism_tag,
)
from morf_drake.systems.learners import LEARNER_PARAMETER_SETS
from morf_drake.systems.motor import ENCODINGS
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_choice, check_int, check_range

# --------------------------------------------------------------------------- resolution


def resolve_defaults(scenario: Scenario) -> Scenario:
    """A copy of ``scenario`` with every ``None`` replaced by the value actually used.

    ``robot.plant`` becomes the complete plant configuration the build uses
    (the robot's own when it was ``None``), its ``time_step`` the step used
    (``robot.time_step`` when set, which takes precedence), so that a written
    scenario shows every plant setting of its run.
    """
    sc = copy.deepcopy(scenario)
    facts = robot_facts(sc.robot.name)
    if sc.robot.time_step is None and sc.robot.plant is not None:
        sc.robot.time_step = float(sc.robot.plant.time_step)
    for name, value in facts.defaults.items():
        if getattr(sc.robot, name) is None:
            setattr(sc.robot, name, value)
    if sc.robot.plant is None:
        sc.robot.plant = own_plant_config(sc.robot.name, sc.robot.time_step)
    sc.robot.plant.time_step = float(sc.robot.time_step)
    te = sc.controller.tracking_error
    if te.forward_model_delay is None:
        te.forward_model_delay = int(forward_model_delay(sc.robot))
    adapt = sc.controller.adaptation
    if isinstance(adapt, LearnerConfig) and adapt.bias is None:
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
    if isinstance(adapt, LearnerConfig) and adapt.start_delay_steps * CONTROL_PERIOD >= s.duration:
        notes.append(
            f"controller.adaptation.start_delay_steps = {adapt.start_delay_steps} starts the "
            f"learner at {_fmt(adapt.start_delay_steps * CONTROL_PERIOD)} s, at or after the "
            f"end of the run (duration {_fmt(s.duration)} s): φ stays at phi0"
        )
    facts = robot_facts(s.robot.name)
    used = resolve_defaults(s)
    _validate_perturbations(c, s, used, facts, notes)
    _validate_environments(c, s)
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
    special, links = block_names(robot)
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
    if r.servo is not None:
        if r.name not in ("morf", "sled_light", "sled_heavy"):
            c.fail("robot.servo", f"is not an option of robot {r.name!r} (its servos are fixed)")
        c.choice("robot.servo", r.servo, SERVO_CHOICES)
        facts = robot_facts(r.name, r.servo)
    for name in ("time_step", "total_mass", "friction", "supply_voltage", *MORF_ONLY_FIELDS):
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
    if r.bc_amplitude is not None:
        c.range(
            "robot.bc_amplitude",
            r.bc_amplitude,
            0.0,
            round(MORF_BC_AMPLITUDE_MAX, 3),  # 22° to 1 mrad (the gait clips to the limit)
            low_open=True,
            note="rad; up to the reference's ±22° BC target limit",
        )
    if r.servo_speed_scale is not None:
        c.range(
            "robot.servo_speed_scale",
            r.servo_speed_scale,
            0.0,
            1.0,
            low_open=True,
            note="factor on the datasheet no-load speeds",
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
    c.choice(
        "controller.tracking_error.amplitude_reading",
        te.amplitude_reading,
        AMPLITUDE_READING_CHOICES,
    )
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
        c.fail(
            "controller.adaptation", f"must be one of {adaptation_tags()}, got {type(a).__name__}"
        )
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
    if isinstance(a, LearnerConfig):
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
        c.range("controller.adaptation.learning_rate", a.learning_rate, 0.0, 100.0)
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
        i_nom = nominal_current(s.robot.name, used.robot.supply_voltage, s.robot.servo)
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


def scenario_environments(s: Scenario) -> tuple:
    """The environments the scenario's ``environments`` list names (presets, overrides applied)."""
    envs: list = []
    for i, e in enumerate(s.environments):
        key = f"environments[{i}]"
        if e.preset not in ENVIRONMENTS:
            raise ScenarioError(
                f"{key}.preset must be one of {sorted(ENVIRONMENTS)}, got {e.preset!r}",
                field=f"{key}.preset",
            )
        try:
            envs += environment(e.preset, **dict(e.overrides))
        except ValueError as err:
            raise ScenarioError(f"{key}.overrides: {err}", field=f"{key}.overrides") from None
    return tuple(envs)


def scenario_slowdowns(s: Scenario) -> tuple[ServoSlowdown, ...]:
    """``perturbations.servo_slowdowns`` as the robot-side :class:`ServoSlowdown` values."""
    out = []
    for i, z in enumerate(s.perturbations.servo_slowdowns):
        key = f"perturbations.servo_slowdowns[{i}]"
        try:
            out.append(ServoSlowdown(z.start, z.end, z.factor))
        except ValueError as err:
            name = str(err).split(" ", 1)[0]
            raise ScenarioError(f"{key}.{err}", field=f"{key}.{name}") from None
    return tuple(out)


def _validate_environments(c: _Checker, s: Scenario) -> None:
    """Environments and servo slowdowns: known presets, valid overrides, MORF walking."""
    walking = s.robot.name == "morf" and not s.robot.on_stand
    if s.environments and not walking:
        c.fail("environments", "need MORF walking (robot.name morf, not on_stand)")
    scenario_environments(s)
    if s.perturbations.servo_slowdowns and not walking:
        c.fail(
            "perturbations.servo_slowdowns",
            "need MORF walking (robot.name morf, not on_stand)",
        )
    scenario_slowdowns(s)
    if s.module_sensing and not walking:
        c.fail("module_sensing", "needs MORF walking (robot.name morf, not on_stand)")
    if s.module_sensing and s.controller.pattern != "cpg_rbf":
        c.fail(
            "module_sensing",
            f"wires motor-layer modules: it needs controller.pattern cpg_rbf, "
            f"got {s.controller.pattern!r}",
        )
