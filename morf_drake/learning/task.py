"""Learning task files: what to learn, on which roll-out, with which reward and PIBB settings.

A task file is YAML read into the typed dataclasses below with
``pydrake.common.yaml.yaml_load_typed`` after the typed-YAML layer's key
walker (``morf_drake.typed_yaml``) has checked every key and type (an unknown
key or a wrong type is an error naming the dotted key and the file); values are then range-checked
(:func:`validate_task`). Example (the bundled ``base_walking``)::

    description: MORF base walking from the reference's no-prior weights
    seed: 1
    encoding: indirect            # indirect | semi_indirect | direct | cpg_only
    rollout: {robot: morf, duration: 6.0, hold_time: 1.0, warmup_steps: 300}
    pibb: {iterations: 100, rollouts: 8, sigma: 0.02}
    reward: {name: base_walking}
    initial:
      weights: [[0, ...], [0.504, ...], [-0.04, ...]]   # (3, H): BC, CF, FT rows

``rollout.set`` takes scenario overrides (``robot.time_step=0.008``) applied
to the roll-out scenario (``morf_drake.scenario``) the task builds.
``initial.policy`` starts from a policy file (the project's or the
reference JSON); ``initial.random_sigma`` adds Gaussian noise of that SD to
the initial weights (Paper III started from random weights), seeded by the
task seed; ``initial.cpg_only`` gives the six CPG-only parameters.
"""

import math
from dataclasses import dataclass, field, fields
from pathlib import Path

from morf_drake import typed_yaml
from morf_drake.learning import module_rewards  # noqa: F401 - registers the module rewards
from morf_drake.learning.encodings import LEARNED_ENCODINGS, motor_encoding
from morf_drake.learning.module_checks import ModuleTaskError, validate_module
from morf_drake.learning.rewards import REWARDS, RewardSettings
from morf_drake.paths import bundled_yaml, display_name, tasks_dir
from morf_drake.policy.names import canonical_policy_name, resolve_policy_name
from morf_drake.scenario import (
    ControllerConfig,
    NoAdaptation,
    PolicyConfig,
    RobotConfig,
    Scenario,
    ScenarioError,
    apply_overrides,
    validate_scenario,
)


class LearningTaskError(ValueError):
    """A task file or value a user can fix; the message names the dotted key and the file."""


@dataclass
class RolloutConfig:
    """The roll-out protocol (mechanisms §2.9): 6 s with the body held for the first 1 s.

    ``robot``: robot name; ``middle_legs_lifted``: MORF-D; ``phi``: the CPG's
    φ (rad/step; reference 0.015π); ``warmup_steps``: CPG steps before t = 0
    (the reference warmed up 301–600); ``set``: further scenario overrides;
    ``lean``: roll-out Diagrams log only what the reward reads (the same
    rewards as the full scenario Diagram, faster; ``false``: log everything).
    """

    robot: str = "morf"
    middle_legs_lifted: bool = False
    duration: float = 6.0
    hold_time: float = 1.0
    warmup_steps: int = 300
    phi: float = 0.015 * math.pi
    set: list[str] = field(default_factory=list)
    lean: bool = True


@dataclass
class PibbConfig:
    """PIBB settings (mechanisms §2.9); ``iterations`` after the baseline iteration 0."""

    iterations: int = 100
    rollouts: int = 8
    h: float = 10.0
    sigma: float = 0.02
    decay: float = 0.995
    first_boost: float = 2.0
    baseline: bool = True


@dataclass
class RewardConfig:
    """The reward by name (``morf_drake.learning.rewards.REWARDS``) and its settings.

    Every ``None`` keeps :class:`~morf_drake.learning.rewards.RewardSettings`'
    default; ``collision: true`` adds Paper III's leg-collision term.
    """

    name: str = "base_walking"
    start: float | None = None
    distance_weight: float | None = None
    instability_weight: float | None = None
    height_weight: float | None = None
    slip_weight: float | None = None
    instability_cap: float | None = None
    collision: bool = False
    collision_weight: float = 1.0
    collision_distance: float | None = None

    def settings(self) -> RewardSettings:
        kw = {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if f.name not in ("name", "collision", "collision_weight")
            and getattr(self, f.name) is not None
        }
        kw["collision_weight"] = self.collision_weight if self.collision else 0.0
        return RewardSettings(**kw)


@dataclass
class InitialConfig:
    """Initial parameters: ``weights`` (3, H) or a ``policy`` file; ``cpg_only`` (6)."""

    weights: list[list[float]] = field(default_factory=list)
    policy: str = ""
    cpg_only: list[float] = field(default_factory=list)
    random_sigma: float = 0.0


@dataclass
class ModuleEnvironmentConfig:
    """The environment a module is learned in (``morf_drake.robots.scenes``).

    ``preset``: a name of ``ENVIRONMENTS`` ("" = the module's own: plate,
    platform, target_right); ``height``: the plate's / platform's height (m;
    None: the preset's); ``random_heights``: draw each roll-out's height
    uniformly in ``height_range`` (m) from the roll-out's seed (E11).
    """

    preset: str = ""
    height: float | None = None
    random_heights: bool = False
    height_range: list[float] = field(default_factory=lambda: [0.035, 0.075])


@dataclass
class ModuleConfig:
    """Learn one sub-behaviour module on top of a fixed base policy (mechanisms §2.7–2.10).

    ``name``: the module (obstacle, tilt, direction; "" = learn the base
    pattern); ``base_policy``: the fixed base (a policy file, the name of a
    bundled policy, or ``reference:REL`` inside the reference folder);
    ``environment``: where it is learned; ``warmup``: [low, high], each
    roll-out's CPG warm-up drawn in it from the roll-out's seed (the
    reference's 301–600; empty: ``rollout.warmup_steps``); ``roll_sign``,
    ``heading_sign``: ±1, the sensor sign conventions (−1: the reference
    implementation's, +1: mechanisms §2.8 as written); ``terrain_height``: the
    reward measures the body height (instability's std, ξ) above the plate's
    top where the body origin is over the plate, instead of above the floor
    (a plate crossed otherwise counts its 0.04 m step as instability).
    """

    name: str = ""
    base_policy: str = ""
    environment: ModuleEnvironmentConfig = field(default_factory=ModuleEnvironmentConfig)
    warmup: list[int] = field(default_factory=list)
    roll_sign: float = -1.0
    heading_sign: float = -1.0
    terrain_height: bool = False


@dataclass
class LearningTask:
    """One learning task (see the module docstring)."""

    description: str = ""
    seed: int = 0
    encoding: str = "indirect"
    kernels: int = 20
    sigma2: float = 0.04
    rollout: RolloutConfig = field(default_factory=RolloutConfig)
    pibb: PibbConfig = field(default_factory=PibbConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    initial: InitialConfig = field(default_factory=InitialConfig)
    module: ModuleConfig = field(default_factory=ModuleConfig)
    #: Folder relative paths are resolved against (not serialised).
    base_dir: str = ""
    source: str = field(default="", compare=False)


# --------------------------------------------------------------------------- checks


def _fail(key: str, message: str):
    raise LearningTaskError(f"{key} {message}")


def validate_task(task: LearningTask) -> LearningTask:
    """Range-check every field; errors name the dotted key and the allowed range."""

    def rng(key, value, lo, hi, lo_open=False):
        ok = (value > lo if lo_open else value >= lo) and value <= hi
        if not (isinstance(value, int | float) and math.isfinite(value) and ok):
            left = "(" if lo_open else "["
            _fail(key, f"must be in {left}{lo:g}, {hi:g}], got {value!r}")

    if task.encoding not in LEARNED_ENCODINGS:
        _fail("encoding", f"must be one of {list(LEARNED_ENCODINGS)}, got {task.encoding!r}")
    rng("kernels", task.kernels, 2, 200)
    rng("sigma2", task.sigma2, 0.0, 1.0, lo_open=True)
    rng("seed", task.seed, 0, 2**32 - 1)
    r = task.rollout
    rng("rollout.duration", r.duration, 0.0, 600.0, lo_open=True)
    rng("rollout.hold_time", r.hold_time, 0.0, r.duration)
    rng("rollout.warmup_steps", r.warmup_steps, 0, 100_000)
    rng("rollout.phi", r.phi, 0.0, math.pi, lo_open=True)
    p = task.pibb
    rng("pibb.iterations", p.iterations, 0, 100_000)
    rng("pibb.rollouts", p.rollouts, 2, 10_000)
    rng("pibb.h", p.h, 0.0, 1000.0, lo_open=True)
    rng("pibb.sigma", p.sigma, 0.0, 10.0)
    rng("pibb.decay", p.decay, 0.0, 1.0, lo_open=True)
    rng("pibb.first_boost", p.first_boost, 0.0, 100.0)
    if task.reward.name not in REWARDS:
        _fail("reward.name", f"must be one of {sorted(REWARDS)}, got {task.reward.name!r}")
    start = task.reward.settings().start
    if not 0.0 <= start < r.duration:
        _fail("reward.start", f"must be in [0, {r.duration:g}) (rollout.duration), got {start!r}")
    ini = task.initial
    rng("initial.random_sigma", ini.random_sigma, 0.0, 10.0)
    if task.module.name:
        try:
            validate_module(task)
        except ModuleTaskError as e:
            raise LearningTaskError(str(e)) from None
        if ini.weights and (
            len(ini.weights) != 3 or any(len(row) != task.kernels for row in ini.weights)
        ):
            _fail("initial.weights", f"must be 3 rows (BC, CF, FT) of {task.kernels} numbers")
    elif task.encoding == "cpg_only":
        if len(ini.cpg_only) != 6:
            _fail(
                "initial.cpg_only",
                "must hold 6 numbers (a_BC, a_CF, a_FT, b_BC, b_CF, b_FT) for "
                f"encoding cpg_only, got {len(ini.cpg_only)}",
            )
    elif ini.weights and ini.policy:
        _fail("initial", "takes weights or policy, not both")
    elif ini.weights:
        if len(ini.weights) != 3 or any(len(row) != task.kernels for row in ini.weights):
            shape = (len(ini.weights), *sorted({len(row) for row in ini.weights}))
            _fail(
                "initial.weights",
                f"must be 3 rows (BC, CF, FT) of {task.kernels} numbers (kernels), "
                f"got rows x lengths {shape}",
            )
    elif not ini.policy:
        _fail("initial", "needs weights (3 rows of kernels numbers) or a policy file")
    try:
        validate_scenario(rollout_scenario(task), warn=False)
    except ScenarioError as e:
        raise LearningTaskError(f"rollout: {e}") from None
    return task


# --------------------------------------------------------------------------- scenario


def rollout_scenario(task: LearningTask) -> Scenario:
    """The roll-out's scenario: CPG-RBF pattern, NA at ``rollout.phi``, body held, overrides."""
    r = task.rollout
    sc = Scenario(
        description=f"learning roll-out: {task.description}"[:200],
        duration=r.duration,
        seed=task.seed,
        robot=RobotConfig(name=r.robot, middle_legs_lifted=r.middle_legs_lifted),
        controller=ControllerConfig(
            pattern="cpg_rbf",
            phi0=r.phi,
            warmup_steps=r.warmup_steps,
            hold_time=r.hold_time,
            policy=PolicyConfig(
                encoding=motor_encoding(task.encoding), kernels=task.kernels, sigma2=task.sigma2
            ),
            adaptation=NoAdaptation(),
        ),
    )
    if r.set:
        sc = apply_overrides(sc, list(r.set), source="rollout.set")
    return sc


# --------------------------------------------------------------------------- reading


def bundled_tasks() -> list[str]:
    return sorted(p.stem for p in tasks_dir().glob("*.yaml"))


def resolve_task_path(name: str | Path) -> Path:
    """A task file path, or the name of a bundled task (``base_walking``)."""
    p = Path(name)
    if p.is_file():
        return p
    bundled = bundled_yaml(name, tasks_dir())
    if bundled is not None:
        return bundled
    raise LearningTaskError(
        f"task file not found: {name} (not a file, nor a bundled task: "
        f"{', '.join(bundled_tasks())})"
    )


def _typed(raw: dict, source: str, defaults: LearningTask) -> LearningTask:
    """Check raw task data against the schema and load it on top of ``defaults``."""
    raw = typed_yaml.check_keys(raw, LearningTask, "", source, defaults, error=LearningTaskError)
    return typed_yaml.load_typed(raw, LearningTask, source, defaults, error=LearningTaskError)


def _parse(text: str, source: str, what: str = "not valid YAML"):
    return typed_yaml.parse_yaml(text, source, what, error=LearningTaskError)


def apply_task_overrides(task: LearningTask, overrides: list[str]) -> LearningTask:
    """``dotted.key=value`` overrides (YAML values; a list replaces the whole list, ``[i]``
    sets one item)."""
    for item in overrides:
        if "=" not in item:
            raise LearningTaskError(f"--set {item}: expected dotted.key=value")
        task = typed_yaml.apply_dotted_overrides(
            task, [item], "--set", schema=LearningTask, error=LearningTaskError
        )
    return task


def load_task(name: str | Path, overrides: list[str] | None = None) -> LearningTask:
    """Read a task file (or a bundled task's name), apply overrides, check every value."""
    path = resolve_task_path(name)
    source = display_name(path)
    raw = _parse(path.read_text(), source)
    if not isinstance(raw, dict):
        raise LearningTaskError(f"{source}: the document root must be a mapping")
    task = _typed(raw, source, LearningTask())
    task.base_dir, task.source = str(path.resolve().parent), source
    task = apply_task_overrides(task, list(overrides or []))
    try:
        return validate_task(task)
    except LearningTaskError as e:
        raise LearningTaskError(f"{source}: {e}") from None


def task_from_yaml(text: str, base_dir: str = "") -> LearningTask:
    raw = _parse(text, "<string>")
    task = _typed(raw or {}, "<string>", LearningTask())
    task.base_dir = base_dir
    return validate_task(task)


def dump_task(task: LearningTask) -> str:
    """The task as YAML (every field; reading it back gives the same task)."""
    raw = typed_yaml.raw_of(task, LearningTask)
    for k in typed_yaml.RUNTIME_FIELDS:
        raw.pop(k, None)
    if task.initial.policy:
        raw["initial"]["policy"] = str(resolve_initial_policy(task))
    if not task.module.name:
        raw.pop("module", None)  # base tasks dump as before modules existed
    else:
        raw["module"]["base_policy"] = canonical_policy_name(
            task.module.base_policy, task.base_dir
        )
    return typed_yaml.dump_raw(raw, allow_unicode=False)


def resolve_initial_policy(task: LearningTask) -> Path:
    """The file of ``initial.policy``: ``reference:REL``, a bundled policy's name (e.g.
    ``base_walking_semi_indirect_s1``) or a path (relative ones from the task's folder)."""
    return resolve_policy_name(task.initial.policy, task.base_dir)
