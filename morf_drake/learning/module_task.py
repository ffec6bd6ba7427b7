"""Module tasks' roll-outs: a sub-behaviour learned on a fixed base (mechanisms §2.7–2.10).

A learning task with a ``module`` section learns only that module's weights
(θ = the module's weight pattern, the motor layer's base-weight shape:
60 numbers for the indirect encoding; mechanisms §2.9: starting at 0) while the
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

The ``module`` section's checks are :mod:`morf_drake.learning.module_checks`;
θ0 and the plan a learning run follows are :mod:`morf_drake.learning.plans`.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from pydrake.geometry import MeshcatParams

from morf_drake.build import build_scenario
from morf_drake.build_modules import ModuleSensing
from morf_drake.learning.encodings import Encoding
from morf_drake.learning.module_checks import environment_preset
from morf_drake.learning.module_eval import ModuleTrials, trial_outcome
from morf_drake.learning.module_rewards import MODULE_REWARD_WEIGHTS
from morf_drake.learning.rewards import RewardSettings, gait_metrics, get_reward
from morf_drake.learning.rollout import worst_reward
from morf_drake.learning.task import LearningTask, rollout_scenario
from morf_drake.policy.files import read_policy
from morf_drake.robots.scenes import environment
from morf_drake.runner import RunnerCache
from morf_drake.scenario import scenario_from_yaml
from morf_drake.viz.meshcat import start_meshcat, write_html_replay

_CACHE_SIZE = 2
#: Builds and reuses in this process (tests).
stats = {"builds": 0, "reuses": 0, "build_time": 0.0}
_runners = RunnerCache(_CACHE_SIZE, stats)


def environments_of(task: LearningTask) -> tuple:
    """The environments of a module task (preset with ``height`` applied)."""
    env = task.module.environment
    preset = environment_preset(task)
    if env.height is not None:
        return environment(preset, height=env.height)
    return environment(preset)


# --------------------------------------------------------------------------- roll-outs


def iteration_conditions(task: LearningTask, iteration: int) -> tuple[int, float | None]:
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


def built_module_rollout(task: dict):
    """The module roll-out Diagram of ``task`` in this process (built on first use)."""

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


def replay_module_policy(task: LearningTask, policy_path, html_path) -> Path:
    """A Meshcat HTML replay of one roll-out (iteration 0's conditions) of a module policy."""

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
    "built_module_rollout",
    "environments_of",
    "iteration_conditions",
    "module_worst_reward",
    "replay_module_policy",
    "run_module_rollout",
    "terrain_height_under_body",
]
