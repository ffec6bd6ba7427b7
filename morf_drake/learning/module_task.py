"""Learning a sub-behaviour module on top of a fixed base policy (SPEC 2.7–2.10, E10, E11).

A learning task with a ``module`` section learns only that module's weights
(θ = the module's weight pattern, the motor layer's base-weight shape:
60 numbers for the indirect encoding; SPEC 2.9: starting at 0) while the
base pattern stays the ``module.base_policy``'s::

    module:
      name: obstacle                       # obstacle | tilt | direction
      base_policy: base_walking_s1         # a file, a bundled policy, reference:REL
      environment: {preset: plate, height: 0.04}
      warmup: [301, 600]                   # CPG warm-up drawn per iteration
    reward: {name: obstacle}               # Paper IV eq. 7 (module_rewards)

Roll-outs run in :func:`morf_drake.build.build_scenario` with module sensing
Diagrams (the environment, the module's sensor and pre-processing, the
motor layer with the module), built once per worker; each roll-out sets the
base and module weights (and the height) in a fresh Context. Every roll-out
of one iteration shares its CPG warm-up and (E11, ``random_heights``) its
platform height, drawn from the task seed and the iteration: PIBB compares
the K samples under the same conditions, while the conditions change from
one iteration to the next (common random numbers; the reference drew them
per roll-out). The table is the same for any worker count.

Each ``learning.csv`` row holds the module reward and every sub-reward
(:func:`~morf_drake.learning.module_rewards.module_reward`), the trial
outcome the module is judged by (:func:`~morf_drake.learning.module_eval.trial_outcome`:
``all_on``/``front_middle_on`` for the obstacle, ``mean_abs_roll_deg`` for
tilt, ``final_abs_heading_error_deg`` for direction), the roll-out's
``warmup`` and ``height``, speed, power and CoT. ``policy.json`` holds the
base weights and the learned module (``policy export --module NAME``
writes the reference job with it as ``SensorParameterSet``).
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

import numpy as np

from morf_drake.learning.encodings import Encoding
from morf_drake.learning.module_rewards import MODULE_REWARD_WEIGHTS
from morf_drake.learning.rewards import RewardSettings, gait_metrics, get_reward
from morf_drake.robots.scenes import ENVIRONMENTS, MAX_OBSTACLE_HEIGHT, environment
from morf_drake.runner import RunnerCache

#: Modules a task can learn (those with a sensor and an environment).
LEARNABLE_MODULES: tuple[str, ...] = ("obstacle", "tilt", "direction")
_CACHE_SIZE = 2
#: Builds and reuses in this process (tests).
stats = {"builds": 0, "reuses": 0, "build_time": 0.0}
_runners = RunnerCache(_CACHE_SIZE, stats)


class ModuleTaskError(ValueError):
    """A module section value a user can fix (the message names the dotted key)."""


# --------------------------------------------------------------------------- base policies


def policies_dir() -> Path:
    """The folder of the bundled policy files (``morf_drake/learning/policies``)."""
    from importlib import resources

    return Path(str(resources.files("morf_drake.learning.policies")))


def bundled_policies() -> list[str]:
    return sorted(p.stem for p in policies_dir().glob("*.json"))


def resolve_policy_name(text: str, base_dir: str = "") -> Path:
    """A policy file from a path, a bundled policy's name or ``reference:REL``."""
    if text.startswith("reference:"):
        from morf_drake.paths import reference_dir

        ref = reference_dir()
        rel = text[len("reference:") :]
        return (ref / rel) if ref is not None else Path("<reference folder absent>") / rel
    if "/" not in text and not text.endswith(".json"):
        bundled = policies_dir() / f"{text}.json"
        if bundled.is_file():
            return bundled
    p = Path(text).expanduser()
    if not p.is_absolute() and base_dir:
        p = Path(base_dir) / p
    return p


def canonical_policy_name(text: str, base_dir: str = "") -> str:
    """``text`` as a dumped task keeps it: ``reference:REL``, bundled names; files absolute."""
    path = resolve_policy_name(text, base_dir)
    if text.startswith("reference:") or path.parent == policies_dir():
        return text
    return str(path.resolve())


def read_base_weights(path: Path, num_kernels: int) -> tuple[np.ndarray, str]:
    """(base weights, motor encoding) of a project policy or a reference job file."""
    from morf_drake.policy.files import read_policy, read_reference_job

    try:
        pol = read_policy(path)
        return np.asarray(pol.base_weights, dtype=float), pol.encoding
    except (ValueError, KeyError):
        job = read_reference_job(path, num_kernels=num_kernels)
        return np.asarray(job.base_weights, dtype=float), job.encoding


def base_weights_of(task) -> np.ndarray:
    """The task's fixed base pattern (checked: file present, encoding and shape the run's)."""
    m = task.module
    path = resolve_policy_name(m.base_policy, task.base_dir)
    if not path.is_file():
        raise ModuleTaskError(
            f"module.base_policy: policy file not found: {path} (a file, reference:REL or a "
            f"bundled policy: {', '.join(bundled_policies())})"
        )
    try:
        w, enc = read_base_weights(path, task.kernels)
    except (ValueError, KeyError, OSError) as e:
        raise ModuleTaskError(f"module.base_policy: cannot read {path}: {e}") from None
    encoding = _module_encoding(task)
    if enc != encoding.motor or w.size != encoding.dimension:
        raise ModuleTaskError(
            f"module.base_policy: {path} is a {enc} policy of {w.size} weights; the task "
            f"learns {encoding.motor} weights of {encoding.dimension} (encoding, kernels)"
        )
    return w.reshape(encoding.shape)


def _module_encoding(task) -> Encoding:
    return Encoding(task.encoding, task.kernels, phi=task.rollout.phi, sigma2=task.sigma2)


# --------------------------------------------------------------------------- checks


def environment_preset(task) -> str:
    """The environment preset of the task (``module.environment.preset`` or the module's)."""
    from morf_drake.learning.module_eval import MODULE_SETUP

    return task.module.environment.preset or MODULE_SETUP[task.module.name].environment


def environments_of(task) -> tuple:
    """The environments of a module task (preset with ``height`` applied)."""
    env = task.module.environment
    preset = environment_preset(task)
    if env.height is not None:
        return environment(preset, height=env.height)
    return environment(preset)


def validate_module(task) -> None:
    """Range-check the ``module`` section (and what it implies for the rest of the task)."""
    m = task.module
    if m.name not in LEARNABLE_MODULES:
        raise ModuleTaskError(
            f"module.name must be one of {list(LEARNABLE_MODULES)}, got {m.name!r}"
        )
    if task.encoding == "cpg_only":
        raise ModuleTaskError("encoding: a module is learned as motor weights, not cpg_only")
    if task.rollout.robot != "morf" or task.rollout.middle_legs_lifted:
        raise ModuleTaskError("rollout.robot: module environments need MORF (six legs walking)")
    if not m.base_policy:
        raise ModuleTaskError("module.base_policy: give the fixed base policy (file or name)")
    if task.initial.policy or task.initial.cpg_only:
        raise ModuleTaskError(
            "initial: a module task starts from initial.weights (the module's; default 0)"
        )
    env = m.environment
    preset = environment_preset(task)
    if preset not in ENVIRONMENTS:
        raise ModuleTaskError(
            f"module.environment.preset must be one of {sorted(ENVIRONMENTS)}, got {preset!r}"
        )
    trains = {getattr(e, "module", None) for e in ENVIRONMENTS[preset]}
    if m.name not in trains:
        raise ModuleTaskError(f"module.environment.preset: {preset!r} has no {m.name} environment")
    has_height = preset in ("plate", "plate_high", "platform")
    for key, value in (("height", env.height),):
        if value is not None and not has_height:
            raise ModuleTaskError(f"module.environment.{key}: the {preset!r} preset has no height")
        if value is not None and not (
            isinstance(value, int | float) and 0.0 < value <= MAX_OBSTACLE_HEIGHT
        ):
            raise ModuleTaskError(
                f"module.environment.{key} must be in (0, {MAX_OBSTACLE_HEIGHT:g}] m, "
                f"got {value!r}"
            )
    if env.random_heights:
        if not has_height:
            raise ModuleTaskError(
                f"module.environment.random_heights: the {preset!r} preset has no height"
            )
        r = env.height_range
        if len(r) != 2 or not (0.0 < r[0] <= r[1] <= MAX_OBSTACLE_HEIGHT):
            raise ModuleTaskError(
                "module.environment.height_range must be [low, high] with 0 < low <= high <= "
                f"{MAX_OBSTACLE_HEIGHT:g} m, got {list(r)}"
            )
    if m.warmup:
        w = m.warmup
        if len(w) != 2 or not (0 <= w[0] <= w[1] <= 100_000):
            raise ModuleTaskError(
                f"module.warmup must be [low, high] steps with 0 <= low <= high <= 100000, got {w}"
            )
    for key in ("roll_sign", "heading_sign"):
        if getattr(m, key) not in (1, -1):
            raise ModuleTaskError(f"module.{key} must be one of [-1, 1], got {getattr(m, key)!r}")
    base_weights_of(task)


# --------------------------------------------------------------------------- roll-outs


def iteration_conditions(task, iteration: int) -> tuple[int, float | None]:
    """(CPG warm-up steps, height or None) shared by the roll-outs of ``iteration``."""
    m = task.module
    rng = np.random.default_rng([task.seed, iteration, 0x6D6F64])
    warm = task.rollout.warmup_steps
    if m.warmup:
        warm = int(rng.integers(m.warmup[0], m.warmup[1] + 1))
    height = None
    if m.environment.random_heights:
        lo, hi = m.environment.height_range
        height = float(rng.uniform(lo, hi))
    return warm, height


def initial_module_theta(task, encoding: Encoding) -> np.ndarray:
    """θ0 of a module task: ``initial.weights`` (copied to every leg set) or zeros (SPEC 2.9)."""
    ini = task.initial
    if ini.weights:
        theta = encoding.theta_from_weights(ini.weights)
    else:
        theta = np.zeros(encoding.dimension)
    if ini.random_sigma > 0:
        rng = np.random.default_rng([task.seed, 0x1217])
        theta = theta + rng.normal(0.0, ini.random_sigma, theta.shape)
    return theta


class ModulePlan:
    """What a learning run needs for a module task: roll-out tasks, their function, policies."""

    def __init__(self, task, encoding: Encoding, scenario_yaml: str, settings: RewardSettings):
        self.task, self.encoding = task, encoding
        self.base = base_weights_of(task)
        env = task.module.environment
        self.common = {
            "scenario": scenario_yaml,
            "module": task.module.name,
            "preset": environment_preset(task),
            "height": env.height,
            "signs": [float(task.module.roll_sign), float(task.module.heading_sign)],
            "terrain_height": bool(task.module.terrain_height),
            "base_weights": self.base.tolist(),
            "encoding": dataclasses.asdict(encoding),
            "reward": task.reward.name,
            "settings": dataclasses.asdict(settings),
        }

    @property
    def function(self):
        """The roll-out function (module level, so local processes and Dask can pickle it)."""
        return run_module_rollout

    def rollout_tasks(self, samples, iteration: int) -> list[dict]:
        from morf_drake.learning.rollout import rollout_seed

        warm, height = iteration_conditions(self.task, iteration)
        return [
            {
                **self.common,
                "theta": np.asarray(theta, dtype=float).tolist(),
                "warmup": warm,
                "rollout_height": height,
                "seed": rollout_seed(self.task.seed, iteration, k),
                "iteration": iteration,
                "index": k,
            }
            for k, theta in enumerate(samples)
        ]

    def policy(self, theta, *, kind: str, iteration: int, reward):
        from morf_drake.learning.train import policy_of
        from morf_drake.policy.files import Policy

        pol = policy_of(
            self.task, self.encoding, theta, kind=kind, iteration=iteration, reward=reward
        )
        meta = dict(pol.metadata)
        meta.update(
            module=self.task.module.name,
            base_policy=self.task.module.base_policy,
            environment=environment_preset(self.task),
        )
        return Policy(
            base_weights=self.base,
            encoding=pol.encoding,
            num_kernels=pol.num_kernels,
            sigma2=pol.sigma2,
            phi=pol.phi,
            modules={self.task.module.name: self.encoding.weights(theta)},
            metadata=meta,
        )


def built_module_rollout(task: dict):
    """The module roll-out Diagram of ``task`` in this process (built on first use)."""
    from morf_drake.build import build_scenario
    from morf_drake.build_modules import ModuleSensing
    from morf_drake.scenario import scenario_from_yaml

    key = (task["scenario"], task["module"], task["preset"], task["height"], tuple(task["signs"]))

    def build():
        t0 = time.perf_counter()
        h = task["height"]
        envs = environment(task["preset"]) if h is None else environment(task["preset"], height=h)
        base = np.asarray(task["base_weights"], dtype=float)
        built = build_scenario(
            scenario_from_yaml(task["scenario"]),
            scenes=envs,
            sensing=ModuleSensing(roll_sign=task["signs"][0], heading_sign=task["signs"][1]),
            modules=[task["module"]],
            base_weights=base,
            module_weights={task["module"]: np.zeros_like(base)},
        )
        stats["build_time"] += time.perf_counter() - t0
        return built

    return _runners.get(key, build)[0].built


def module_worst_reward(module: str, settings: RewardSettings) -> float:
    """The reward of a roll-out whose reward cannot be computed: no distance, full penalties.

    Instability at its cap, ξ and ς at 1, tilt 0.5 rad (mean and variance
    0.25 rad²), heading error π/2.
    """
    w = MODULE_REWARD_WEIGHTS.get(module)
    if w is None:
        from morf_drake.learning.rollout import worst_reward

        return worst_reward(settings)
    return -(
        w.instability * w.instability_cap
        + w.height_error
        + w.slippage
        + 0.5 * w.tilt_mean
        + 0.25 * w.tilt_variance
        + 0.5 * math.pi * w.heading_error
    )


def terrain_height_under_body(table, scenes, height: float) -> np.ndarray:
    """Per sample, the terrain's height (m) under the body origin: a plate's top, else 0."""
    x = np.asarray(table["body_x"], dtype=float)
    y = np.asarray(table["body_y"], dtype=float)
    z = np.zeros_like(x)
    for scene in scenes:
        env = getattr(scene, "environment", None)
        if getattr(env, "module", None) != "obstacle":
            continue
        over = (x >= env.x_start) & (x <= env.x_start + env.length) & (np.abs(y) <= env.width / 2)
        z = np.where(over, height, z)
    return z


def run_module_rollout(task: dict) -> dict:
    """Run one module roll-out task; reward, sub-rewards, outcome, warm-up, height, wall time."""
    from morf_drake.learning.module_eval import ModuleTrials, trial_outcome

    t0 = time.perf_counter()
    settings = RewardSettings(
        **{k: tuple(v) if isinstance(v, list) else v for k, v in task["settings"].items()}
    )
    out = {"iteration": task["iteration"], "index": task["index"]}
    try:
        built = built_module_rollout(task)
        enc = Encoding(**task["encoding"])
        trials = ModuleTrials.of_built(task["module"], built)
        table, status, message = trials.simulate(
            enc.weights(task["theta"]),
            warmup=task["warmup"],
            seed=task["seed"],
            height=task["rollout_height"],
            base_weights=np.asarray(task["base_weights"], dtype=float),
        )
        h = task["rollout_height"] if task["rollout_height"] is not None else task["height"]
        if task.get("terrain_height") and h is not None:
            table = dict(table)
            table["body_z"] = table["body_z"] - terrain_height_under_body(table, trials.scenes, h)
        values = get_reward(task["reward"])(table, settings)
        if not np.isfinite(values["reward"]):
            raise FloatingPointError("the reward is not finite")
        outcome = trial_outcome(task["module"], table, trials.scenes)
        values.update({k: float(v) for k, v in outcome.items()})
        values["warmup"] = float(task["warmup"])
        values["height"] = math.nan if h is None else float(h)
        values.update(gait_metrics(table, settings.start, built.robot.total_mass))
        out.update(values)
        out["status"], out["error"] = status, message
    except KeyboardInterrupt:
        raise
    except Exception as e:  # noqa: BLE001 - a failed roll-out is a row, not a crash
        out["reward"] = module_worst_reward(task["module"], settings)
        out["status"], out["error"] = "failed", " ".join(str(e).split()) or type(e).__name__
    out["wall_time"] = time.perf_counter() - t0
    return out


def replay_module_policy(task, policy_path, html_path) -> Path:
    """A Meshcat HTML replay of one roll-out (iteration 0's conditions) of a module policy."""
    from pydrake.geometry import MeshcatParams

    from morf_drake.build import build_scenario
    from morf_drake.build_modules import ModuleSensing
    from morf_drake.learning.module_eval import ModuleTrials
    from morf_drake.learning.task import rollout_scenario
    from morf_drake.policy.files import read_policy
    from morf_drake.viz.meshcat import start_meshcat, write_html_replay

    m = task.module.name
    policy = read_policy(policy_path)
    meshcat = start_meshcat(MeshcatParams(host="localhost", port=0), quiet=True)
    built = build_scenario(
        rollout_scenario(task),
        meshcat,
        scenes=environments_of(task),
        sensing=ModuleSensing(task.module.roll_sign, task.module.heading_sign),
        modules=[m],
        base_weights=policy.base_weights,
        module_weights={m: policy.modules[m]},
    )
    warm, height = iteration_conditions(task, 0)
    ModuleTrials.of_built(m, built).simulate(policy.modules[m], warmup=warm, height=height)
    return write_html_replay(meshcat, html_path)


__all__ = [
    "LEARNABLE_MODULES",
    "ModulePlan",
    "ModuleTaskError",
    "base_weights_of",
    "bundled_policies",
    "environments_of",
    "initial_module_theta",
    "iteration_conditions",
    "module_worst_reward",
    "replay_module_policy",
    "resolve_policy_name",
    "run_module_rollout",
    "validate_module",
]
