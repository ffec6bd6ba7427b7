"""What a learning run starts from and hands its workers: θ0, the optimiser, the plan.

:func:`initial_theta` turns a task's ``initial`` section (weights, a policy
file, or the six CPG-only numbers; a module task: the module's weights or
zeros) into θ0; :func:`make_optimiser` wraps it in :class:`Pibb` with the
task's settings. A plan (:func:`plan_for`) is what the training loop
(:func:`morf_drake.learning.train.learn`) needs of a task: the roll-out tasks
of an iteration's samples, the function that runs one (module level, so
local processes and Dask can pickle it) and the policy of a θ.
:class:`BasePlan` learns a base pattern, :class:`ModulePlan` a module on top
of a fixed base policy.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from morf_drake import __version__
from morf_drake.learning.encodings import Encoding
from morf_drake.learning.module_checks import base_weights_of, environment_preset
from morf_drake.learning.module_task import iteration_conditions, run_module_rollout
from morf_drake.learning.pibb import Pibb, PibbSettings
from morf_drake.learning.rewards import RewardSettings
from morf_drake.learning.rollout import rollout_seed, rollout_task, run_rollout
from morf_drake.learning.task import LearningTask, resolve_initial_policy, rollout_scenario
from morf_drake.policy.files import Policy
from morf_drake.policy.names import read_base_weights
from morf_drake.scenario import Scenario, scenario_from_yaml


class LearningRunError(ValueError):
    """A run that cannot start as asked (names the option or file)."""


# --------------------------------------------------------------------------- θ0


def make_encoding(task: LearningTask) -> Encoding:
    """The encoding θ is learned in (the task's encoding, kernels, φ and σ²)."""
    return Encoding(task.encoding, task.kernels, phi=task.rollout.phi, sigma2=task.sigma2)


def initial_module_theta(task: LearningTask, encoding: Encoding) -> np.ndarray:
    """θ0 of a module task: ``initial.weights`` (copied to every leg set) or zeros (§2.9)."""
    ini = task.initial
    if ini.weights:
        theta = encoding.theta_from_weights(ini.weights)
    else:
        theta = np.zeros(encoding.dimension)
    if ini.random_sigma > 0:
        rng = np.random.default_rng([task.seed, 0x1217])
        theta = theta + rng.normal(0.0, ini.random_sigma, theta.shape)
    return theta


def initial_theta(task: LearningTask, encoding: Encoding) -> np.ndarray:
    """θ0 from the task's initial weights / policy (+ seeded random noise if asked)."""
    ini = task.initial
    if task.module.name:
        return initial_module_theta(task, encoding)
    if task.encoding == "cpg_only":
        theta = np.asarray(ini.cpg_only, dtype=float)
    elif ini.weights:
        theta = encoding.theta_from_weights(ini.weights)
    else:
        path = resolve_initial_policy(task)
        if not path.is_file():
            raise LearningRunError(f"initial.policy: policy file not found: {path}")
        w, enc = read_base_weights(path, task.kernels)
        if enc == encoding.motor:
            theta = np.asarray(w, dtype=float).ravel()
        elif enc == "indirect":
            theta = encoding.theta_from_weights(w)
        else:
            raise LearningRunError(
                f"initial.policy: a {enc} policy cannot start a {task.encoding} run"
            )
    if ini.random_sigma > 0:
        rng = np.random.default_rng([task.seed, 0x1217])
        theta = theta + rng.normal(0.0, ini.random_sigma, theta.shape)
    return theta


def pibb_settings(task: LearningTask) -> PibbSettings:
    """The :class:`PibbSettings` of ``task`` (K, h, σ0, decay, first boost, baseline)."""
    p = task.pibb
    return PibbSettings(p.rollouts, p.h, p.sigma, p.decay, p.first_boost, p.baseline)


def make_optimiser(task: LearningTask, encoding: Encoding) -> Pibb:
    """A fresh :class:`Pibb` at θ0 with the task's settings and seed."""
    return Pibb(initial_theta(task, encoding), pibb_settings(task), seed=task.seed)


# --------------------------------------------------------------------------- policies


def settings_used(
    task: LearningTask, scenario: Scenario, settings: RewardSettings | None = None
) -> dict:
    """The settings a learning run used, for a policy's metadata.

    ``scenario``: the roll-out scenario the run simulated (``rollout.set``
    applied); ``settings``: the reward settings the roll-outs were scored
    with (default: the task's). PIBB as the optimiser ran it; the roll-out
    as simulated (duration, hold, warm-up, φ, plant step, σ², kernels).
    """
    c = scenario.controller
    return {
        "pibb": {"iterations": task.pibb.iterations, **dataclasses.asdict(pibb_settings(task))},
        "reward": {
            "name": task.reward.name,
            **dataclasses.asdict(settings or task.reward.settings()),
        },
        "rollout": {
            "duration": scenario.duration,
            "hold_time": c.hold_time,
            "warmup_steps": c.warmup_steps,
            "phi": c.phi0,
            "time_step": scenario.robot.time_step,
            "kernels": c.policy.kernels,
            "sigma2": c.policy.sigma2,
            "set": list(task.rollout.set),
            "lean": task.rollout.lean,
        },
    }


def policy_of(
    task: LearningTask,
    encoding: Encoding,
    theta,
    *,
    kind: str,
    iteration: int,
    reward,
    scenario: Scenario | None = None,
    settings: RewardSettings | None = None,
) -> Policy:
    """A project policy of θ with the run's provenance and settings in its metadata.

    ``scenario``/``settings``: the roll-out scenario and reward settings the
    run used (default: the task's own, :func:`rollout_scenario`); φ and σ²
    of the policy are the roll-outs' (a ``rollout.set`` may change them).
    """
    sc = scenario if scenario is not None else rollout_scenario(task)
    meta = {
        "kind": kind,
        "learned_encoding": task.encoding,
        "robot": sc.robot.name,
        "middle_legs_lifted": sc.robot.middle_legs_lifted,
        "reward": task.reward.name,
        "reward_value": None if reward is None or not math.isfinite(reward) else float(reward),
        "iteration": int(iteration),
        "task": task.description,
        "task_seed": task.seed,
        "rollouts": task.pibb.rollouts,
        "settings": settings_used(task, sc, settings),
        "provenance": f"morf-drake {__version__} PIBB",
    }
    if task.encoding == "cpg_only":
        meta["cpg_only_parameters"] = np.asarray(theta, dtype=float).tolist()
    return Policy(
        base_weights=encoding.weights(theta),
        encoding=encoding.motor,
        num_kernels=task.kernels,
        sigma2=sc.controller.policy.sigma2,
        phi=sc.controller.phi0,
        metadata=meta,
    )


# --------------------------------------------------------------------------- plans


class BasePlan:
    """Roll-out tasks, their function and policies of a base-pattern task."""

    function = staticmethod(run_rollout)

    def __init__(
        self, task: LearningTask, encoding: Encoding, scenario_yaml: str, settings: RewardSettings
    ):
        self.task, self.encoding = task, encoding
        self.scenario_yaml, self.settings = scenario_yaml, settings
        #: The roll-out scenario as simulated (for the policies' metadata).
        self.scenario = scenario_from_yaml(scenario_yaml)

    def rollout_tasks(self, samples, iteration: int) -> list[dict]:
        return [
            rollout_task(
                self.scenario_yaml,
                self.encoding,
                samples[k],
                self.task.reward.name,
                self.settings,
                task_seed=self.task.seed,
                iteration=iteration,
                index=k,
                lean=self.task.rollout.lean,
            )
            for k in range(len(samples))
        ]

    def policy(self, theta, *, kind: str, iteration: int, reward) -> Policy:
        return policy_of(
            self.task,
            self.encoding,
            theta,
            kind=kind,
            iteration=iteration,
            reward=reward,
            scenario=self.scenario,
            settings=self.settings,
        )


class ModulePlan:
    """What a learning run needs for a module task: roll-out tasks, their function, policies."""

    def __init__(
        self, task: LearningTask, encoding: Encoding, scenario_yaml: str, settings: RewardSettings
    ):
        self.task, self.encoding = task, encoding
        self.settings = settings
        #: The roll-out scenario as simulated before each roll-out's conditions.
        self.scenario = scenario_from_yaml(scenario_yaml)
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

    def policy(self, theta, *, kind: str, iteration: int, reward) -> Policy:
        pol = policy_of(
            self.task,
            self.encoding,
            theta,
            kind=kind,
            iteration=iteration,
            reward=reward,
            scenario=self.scenario,
            settings=self.settings,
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


def plan_for(
    task: LearningTask, encoding: Encoding, scenario_yaml: str, settings: RewardSettings
) -> BasePlan | ModulePlan:
    """The plan of ``task``: a :class:`ModulePlan` for a module task, else a :class:`BasePlan`."""
    if task.module.name:
        return ModulePlan(task, encoding, scenario_yaml, settings)
    return BasePlan(task, encoding, scenario_yaml, settings)


__all__ = [
    "BasePlan",
    "LearningRunError",
    "ModulePlan",
    "initial_module_theta",
    "initial_theta",
    "make_encoding",
    "make_optimiser",
    "pibb_settings",
    "plan_for",
    "policy_of",
    "settings_used",
]
