"""One learning roll-out in a worker: cached Diagram, weights set in the Context, reward.

A roll-out task is a plain dict (picklable, for local processes and Dask),
made by :func:`rollout_task`; :func:`run_rollout` runs it and returns a
result dict (reward, every sub-reward, speed, CoT, status, wall time).

**Diagram reuse.** Each worker process builds the roll-out Diagram of a
scenario text once and keeps it in a :class:`~morf_drake.runner.Runner`
(one Simulator; :data:`runners`); before every roll-out the Runner's
Context is restored exactly (:meth:`~morf_drake.runner.Runner.restore`:
time, state and parameters from a pristine default Context of the Diagram,
log sinks emptied), the scenario's Context values are written
(:func:`~morf_drake.context_values.set_context_values`), θ's weights
are written into the motor layer's Context parameters
(:meth:`~morf_drake.systems.motor.MotorLayer.set_base_weights`) and the
roll-out simulates. Nothing of a roll-out depends on which worker ran it or
what ran before, so a learning run gives the same numbers for any worker
count.

**Lean Diagram.** For a reward whose columns are known
(:data:`REWARD_COLUMNS`: base walking reads the body pose, the feet, and,
for the gait metrics, the joint velocities and torques) the roll-out
Diagram logs only those and leaves out what nothing reads (the tracking
error and its forward model without frequency adaptation, the logs of the
targets, φ, the CPG and the supply;
:func:`morf_drake.build.build_rollout_scenario`). The motion, and so every
reward value, is bit-identical to the full scenario Diagram's; the task
option ``rollout.lean: false`` builds the full one.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from morf_drake.build import build_scenario
from morf_drake.context_values import set_context_values
from morf_drake.learning.encodings import Encoding
from morf_drake.learning.rewards import RewardSettings, gait_metrics, get_reward
from morf_drake.monitor import RunAborted
from morf_drake.runner import Runner, RunnerCache
from morf_drake.scenario import scenario_from_yaml
from morf_drake.simulation import simulate

_encodings: dict = {}
#: Builds and reuses in this process (tests, benchmarks).
stats = {"builds": 0, "reuses": 0, "build_time": 0.0}
#: This process's roll-out Runners, by scenario text and lean reward.
runners = RunnerCache(2, stats)

#: Column prefixes each reward (with the gait metrics: speed, power, CoT) reads
#: from a roll-out's table; a reward not named here gets the full Diagram.
REWARD_COLUMNS: dict[str, tuple[str, ...]] = {
    "base_walking": ("body_", "foot", "velocity_", "torque_"),
}


def lean_columns(reward: str):
    """``keep(column) -> bool`` of the columns ``reward`` reads, or None (log everything)."""
    prefixes = REWARD_COLUMNS.get(reward)
    if prefixes is None:
        return None
    return lambda name: name.startswith(prefixes)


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
    lean: bool = True,
) -> dict:
    """A roll-out task (a picklable dict); ``lean``: the reward's lean Diagram (see above)."""
    return {
        "scenario": scenario_yaml,
        "encoding": dataclasses.asdict(encoding),
        "theta": np.asarray(theta, dtype=float).tolist(),
        "reward": reward,
        "settings": dataclasses.asdict(settings),
        "seed": rollout_seed(task_seed, iteration, index),
        "iteration": iteration,
        "index": index,
        "lean": bool(lean),
    }


def built_rollout(scenario_yaml: str, reward: str | None = None) -> Runner:
    """The :class:`~morf_drake.runner.Runner` of ``scenario_yaml`` in this process.

    Built on first use and kept (:data:`runners`). ``reward``: the lean
    Diagram logging only that reward's columns (:func:`lean_columns`); None:
    the full scenario Diagram.
    """
    keep = None if reward is None else lean_columns(reward)

    def build():
        t0 = time.perf_counter()
        sc = scenario_from_yaml(scenario_yaml)
        built = build_scenario(sc, keep=keep)  # keep None: the full Diagram
        stats["build_time"] += time.perf_counter() - t0
        return built

    key = (scenario_yaml, None if keep is None else reward)
    return runners.get(key, build)[0]


def _encoding(spec: dict) -> Encoding:
    key = tuple(sorted(spec.items()))
    if key not in _encodings:
        _encodings[key] = Encoding(**spec)
    return _encodings[key]


def simulate_rollout(built, weights, seed: int = 0):
    """Simulate one roll-out with base ``weights``; (table, status, message).

    ``built``: a :class:`~morf_drake.runner.Runner` (its Context restored and
    reused) or a BuiltScenario (a fresh Context).
    """
    if isinstance(built, Runner):
        runner, built = built, built.built
        context = runner.restore()
    else:
        runner, context = None, built.diagram.CreateDefaultContext()
    scenario = dataclasses.replace(built.scenario, seed=seed)
    set_context_values(dataclasses.replace(built, scenario=scenario), scenario, context)
    motor = built.motor
    motor.set_base_weights(motor.GetMyMutableContextFromRoot(context), weights)
    try:
        table = runner.simulate() if runner is not None else simulate(built, context=context)
        return table, "ok", ""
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
        rd = built_rollout(task["scenario"], task["reward"] if task.get("lean", True) else None)
        weights = _encoding(task["encoding"]).weights(task["theta"])
        table, status, message = simulate_rollout(rd, weights, task["seed"])
        values = get_reward(task["reward"])(table, settings)
        values.update(gait_metrics(table, settings.start, rd.built.robot.total_mass))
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
