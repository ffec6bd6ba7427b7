"""One learning roll-out in a worker: cached Diagram, weights set in the Context, reward.

A roll-out task is a plain dict (picklable, for local processes and Dask),
made by :func:`rollout_task`; :func:`run_rollout` runs it and returns a
result dict (reward, every sub-reward, speed, CoT, status, wall time).

**Diagram reuse.** Each worker process builds the roll-out Diagram of a
scenario text once (``morf_drake.build.build_scenario``) and keeps it; every
roll-out creates a fresh default Context of it (so no state survives from
the previous roll-out), writes θ's weights into the motor layer's Context
parameters (:meth:`~morf_drake.systems.motor.MotorLayer.set_base_weights`)
and simulates. Nothing of a roll-out depends on which worker ran it or what
ran before, so a learning run gives the same numbers for any worker count.
"""

from __future__ import annotations

import dataclasses
import time
from collections import OrderedDict

import numpy as np

from morf_drake.learning.encodings import Encoding
from morf_drake.learning.rewards import RewardSettings, gait_metrics, get_reward

_CACHE_SIZE = 2
_built: OrderedDict = OrderedDict()
_encodings: dict = {}
#: Builds and reuses in this process (tests, benchmarks).
stats = {"builds": 0, "reuses": 0, "build_time": 0.0}


def rollout_seed(task_seed: int, iteration: int, index: int) -> int:
    """The roll-out's scenario seed, from the task seed, the iteration and the index."""
    return int(np.random.SeedSequence([task_seed, iteration, index]).generate_state(1)[0])


def rollout_task(
    scenario_yaml: str,
    encoding: Encoding,
    theta,
    reward: str,
    settings: RewardSettings,
    *,
    task_seed: int,
    iteration: int,
    index: int,
) -> dict:
    return {
        "scenario": scenario_yaml,
        "encoding": dataclasses.asdict(encoding),
        "theta": np.asarray(theta, dtype=float).tolist(),
        "reward": reward,
        "settings": dataclasses.asdict(settings),
        "seed": rollout_seed(task_seed, iteration, index),
        "iteration": iteration,
        "index": index,
    }


def built_rollout(scenario_yaml: str):
    """The BuiltScenario of ``scenario_yaml`` in this process (built on first use)."""
    from morf_drake.build import build_scenario
    from morf_drake.scenario import scenario_from_yaml
    from morf_drake.sweeps.worker import cached_build

    def build():
        t0 = time.perf_counter()
        built = build_scenario(scenario_from_yaml(scenario_yaml))
        stats["build_time"] += time.perf_counter() - t0
        return built

    return cached_build(_built, scenario_yaml, build, _CACHE_SIZE, stats)[0]


def _encoding(spec: dict) -> Encoding:
    key = tuple(sorted(spec.items()))
    if key not in _encodings:
        _encodings[key] = Encoding(**spec)
    return _encodings[key]


def simulate_rollout(built, weights, seed: int = 0):
    """Simulate one roll-out with base ``weights`` in a fresh Context; (table, status, message)."""
    from morf_drake.monitor import RunAborted
    from morf_drake.run import simulate
    from morf_drake.sweeps.worker import set_context_values

    context = built.diagram.CreateDefaultContext()
    scenario = dataclasses.replace(built.scenario, seed=seed)
    set_context_values(dataclasses.replace(built, scenario=scenario), scenario, context)
    motor = built.systems["motor"]
    motor.set_base_weights(motor.GetMyMutableContextFromRoot(context), weights)
    try:
        return simulate(built, context=context), "ok", ""
    except RunAborted as e:
        return e.table, e.status.value, str(e)


def worst_reward(settings: RewardSettings) -> float:
    """The reward of a roll-out whose reward cannot be computed: no distance, full penalties."""
    s = settings
    return -(s.instability_weight * s.instability_cap + s.height_weight + s.slip_weight)


def run_rollout(task: dict) -> dict:
    """Run one roll-out task; returns iteration, index, reward, sub-rewards, status, wall time."""
    t0 = time.perf_counter()
    settings = RewardSettings(
        **{k: tuple(v) if isinstance(v, list) else v for k, v in task["settings"].items()}
    )
    out = {"iteration": task["iteration"], "index": task["index"]}
    try:
        built = built_rollout(task["scenario"])
        weights = _encoding(task["encoding"]).weights(task["theta"])
        table, status, message = simulate_rollout(built, weights, task["seed"])
        values = get_reward(task["reward"])(table, settings)
        values.update(gait_metrics(table, settings.start, built.robot.total_mass))
        if not np.isfinite(values["reward"]):
            raise FloatingPointError("the reward is not finite")
        out.update(values)
        out["status"], out["error"] = status, message
    except KeyboardInterrupt:
        raise
    except Exception as e:  # noqa: BLE001 - a failed roll-out is a row, not a crash
        out["reward"] = worst_reward(settings)
        out["status"], out["error"] = "failed", " ".join(str(e).split()) or type(e).__name__
    out["wall_time"] = time.perf_counter() - t0
    return out
