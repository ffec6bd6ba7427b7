"""Module trials: how a learning study judges a learned sub-behaviour module (E10, E11).

A learning trial whose task learns a module (``module.name``: obstacle, tilt
or direction) is evaluated by the protocol of
:mod:`morf_drake.learning.module_eval`, the one that judges the reference's
modules (``benchmarks/reference_modules.py``): N trials (seeds 0..N−1, the
CPG warm-up of :func:`~morf_drake.learning.module_eval.warmup_steps`) of the
base alone and of base + the learned module, in the task's environment at
the study's plant step; with random heights each trial's platform (or
plate) height is drawn from its seed
(:func:`morf_drake.robots.scenes.random_heights`, E11). The outcome
measures are :func:`~morf_drake.learning.module_eval.summarise`'s.

Base-alone trials are run once for the runs that share the module, the
base policy, the roll-out scenario, the environment and the heights (e.g.
two tilt modules on E11's platforms, or the seeds of one condition). The
trials run serially or in ``workers`` processes; each process builds a
run's Diagram once (:class:`~morf_drake.learning.module_eval.ModuleTrials`).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from morf_drake import executors
from morf_drake.learning.module_checks import environment_preset
from morf_drake.learning.module_eval import (
    BEHAVIOUR_MEASURES,
    ModuleTrials,
    roll_reduction,
    summarise,
    trial_outcome,
    warmup_steps,
)
from morf_drake.learning.task import rollout_scenario
from morf_drake.policy.files import read_policy
from morf_drake.robots.scenes import ENVIRONMENTS, random_heights
from morf_drake.scenario import dump_scenario, scenario_from_yaml

#: The two arms of a module evaluation: the base alone, and base + the learned module.
LABELS = ("base", "module")


def module_setup(
    task,
    policy_path,
    *,
    time_step: float | None = None,
    height: float | None = None,
    duration: float | None = None,
) -> dict:
    """What the trials of one learned module run need (picklable).

    ``task``: the run's learning task (a module task); ``policy_path``: its
    learned policy file; ``time_step``: the plant step (s; None: the task's);
    ``height``: the environment's height at build (m; None: the task's);
    ``duration``: each trial's length (s; None: the task's roll-out).
    """
    module = task.module.name
    policy = read_policy(policy_path)
    scenario = rollout_scenario(task)
    scenario.description = "module evaluation"  # runs differing only in their task share trials
    if time_step is not None:
        scenario.robot.time_step = float(time_step)
    if duration is not None:
        scenario.duration = float(duration)
    return {
        "module": module,
        "base_weights": policy.base_weights.tolist(),
        "module_weights": policy.modules[module].tolist(),
        "environment": environment_preset(task),
        "height": build_height(task) if height is None else float(height),
        "signs": [task.module.roll_sign, task.module.heading_sign],
        "encoding": policy.encoding,
        "scenario": dump_scenario(scenario),
        "time_step": scenario.robot.time_step,
        "base_policy": task.module.base_policy,
        "policy_iteration": policy.metadata.get("iteration"),
    }


def build_height(task) -> float | None:
    """The height (m) the task's environment is built with: the task's, else its preset's.

    Resolved, so that runs whose environments differ only in saying the
    preset's height or not share their base-alone trials (E11's two tilt runs).
    None: the environment has no height (the target).
    """
    if task.module.environment.height is not None:
        return float(task.module.environment.height)
    envs = ENVIRONMENTS[environment_preset(task)]
    return float(envs[0].height) if len(envs) == 1 and hasattr(envs[0], "height") else None


def trial_heights(trials: int, random: bool, height: float | None = None) -> list[float | None]:
    """Each trial's platform height: E11's from the trial seed, else ``height`` (None: as
    built)."""
    if random:
        return [float(random_heights(s, 1)[0]) for s in range(trials)]
    return [None if height is None else float(height)] * trials


#: A process's built trials, by what their Diagram is built from.
_BUILT: dict = {}


def run_module_trial(job: dict) -> dict:
    """One trial of a job (``setup``, ``label``, ``seed``, ``trial_height``): its outcome row.

    The row: ``seed``, ``status``, ``wall`` (s), ``height`` and
    :func:`~morf_drake.learning.module_eval.trial_outcome`'s measures.
    """
    st = job["setup"]
    key = (
        st["module"],
        st["scenario"],
        st["environment"],
        st["height"],
        tuple(st["signs"]),
        st["encoding"],
    )
    if key not in _BUILT:
        _BUILT[key] = ModuleTrials(
            st["module"],
            np.asarray(st["base_weights"]),
            environment_name=st["environment"],
            height=st["height"],
            roll_sign=st["signs"][0],
            heading_sign=st["signs"][1],
            encoding=st["encoding"],
            scenario=scenario_from_yaml(st["scenario"]),
        )
    trials = _BUILT[key]
    w = np.asarray(st["module_weights"])
    weights = np.zeros_like(w) if job["label"] == "base" else w
    t0 = time.perf_counter()
    table, status, _ = trials.simulate(
        weights,
        warmup=warmup_steps(job["seed"]),
        seed=job["seed"],
        height=job["trial_height"],
        base_weights=np.asarray(st["base_weights"]),
    )
    row = {"seed": job["seed"], "status": status, "wall": time.perf_counter() - t0}
    row["height"] = job["trial_height"]
    row.update(trial_outcome(st["module"], table, trials.scenes))
    return {"job": job["id"], "row": row}


def trial_jobs(setups: Sequence[dict], heights: Sequence[float | None]) -> list[dict]:
    """The trials of every setup; a base-alone trial shared by setups with the same base.

    Each job: ``id``, ``setup``, ``label``, ``seed``, ``trial_height`` and
    ``users`` (the (setup index, label) pairs its row belongs to).
    """
    jobs: list[dict] = []
    owner: dict = {}
    for i, st in enumerate(setups):
        base_key = (
            st["module"],
            st["scenario"],
            st["environment"],
            st["height"],
            json.dumps(st["base_weights"]),
        )
        for seed, h in enumerate(heights):
            for label in LABELS:
                key = (base_key, seed) if label == "base" else (i, seed)
                if key in owner:
                    owner[key]["users"].append((i, label))
                    continue
                job = {
                    "id": len(jobs),
                    "setup": st,
                    "label": label,
                    "seed": seed,
                    "trial_height": h,
                    "users": [(i, label)],
                }
                owner[key] = job
                jobs.append(job)
    return jobs


def evaluate_modules(
    setups: Sequence[dict],
    trials: int,
    *,
    random: bool = False,
    workers: int | None = 1,
    on_trial: Callable[[int, str, dict], None] | None = None,
    height: float | None = None,
) -> list[dict[str, list[dict]]]:
    """Every setup's trials: per setup ``{"base": rows, "module": rows}`` (seeds 0..trials−1).

    ``random``: E11's random heights; ``height``: every trial's plate or platform
    height, set in the Context (m; None: as built); ``workers``: processes (1 or None:
    serially in this process); ``on_trial(setup index, label, row)`` after
    each trial.
    """
    jobs = trial_jobs(setups, trial_heights(trials, random, height))
    rows: dict = {(i, lab): {} for i in range(len(setups)) for lab in LABELS}
    by_id = {j["id"]: j for j in jobs}

    def on_result(task: dict, result: dict) -> None:
        r = result["row"]
        for i, label in by_id[task["id"]]["users"]:
            rows[(i, label)][r["seed"]] = r
            if on_trial is not None:
                on_trial(i, label, r)

    pickled = [{k: v for k, v in j.items() if k != "users"} for j in jobs]
    n = int(workers or 1)
    if n > 1:
        pool = executors.process_pool(n)
        try:
            executors.run_processes(pickled, n, on_result, fn=run_module_trial, pool=pool)
        finally:
            pool.shutdown(wait=True)
    else:
        executors.run_serial(pickled, on_result, fn=run_module_trial)
    return [
        {lab: [rows[(i, lab)][s] for s in range(trials)] for lab in LABELS}
        for i in range(len(setups))
    ]


def summary_columns(module: str, trial_rows: dict[str, list[dict]]) -> dict:
    """A run's ``summary.csv`` columns of its module evaluation.

    ``eval_trials``; per arm (``eval_base_*``, ``eval_module_*``) every figure
    of :func:`~morf_drake.learning.module_eval.summarise` (``all_on``,
    ``front_middle_on``, ``roll_mean``, ``heading_mean``, ``final_x_mean``,
    …); for tilt ``eval_roll_reduction_percent``; for an advanced behaviour
    ``eval_behaviour`` (its name; its measure's ``measure_mean``, ``_sd``, ``_sum``).
    """
    sums = {lab: summarise(module, trial_rows[lab]) for lab in LABELS}
    out: dict = {"eval_trials": sums["module"]["n"]}
    for lab in LABELS:
        out.update({f"eval_{lab}_{k}": v for k, v in sums[lab].items() if k != "n"})
    if module == "tilt":
        out["eval_roll_reduction_percent"] = roll_reduction(sums["base"], sums["module"])
    if module in BEHAVIOUR_MEASURES:
        out["eval_behaviour"] = module
    return out


#: Columns of ``trials.csv`` before the module's outcome measures.
TRIAL_LEAD = ("condition", "seed", "label", "trial", "status", "height")


def trial_table_rows(
    condition: str, seed: int, trial_rows: dict[str, list[dict]], height: float | None = None
) -> list[dict]:
    """The ``trials.csv`` rows of one run: one per arm and trial (wall times left out).

    ``height``: the environment's height as built (m), for trials that set none
    (NaN when neither: the environment has no height).
    """
    out = []
    for lab in LABELS:
        for r in trial_rows[lab]:
            h = r.get("height")
            h = height if h is None else h
            row = {
                "condition": condition,
                "seed": seed,
                "label": lab,
                "trial": r["seed"],
                "status": r["status"],
                "height": math.nan if h is None else float(h),
            }
            row.update({k: v for k, v in r.items() if k not in (*TRIAL_LEAD, "wall")})
            out.append(row)
    return out


def is_module_task(task) -> bool:
    """Whether the learning task learns a sub-behaviour module."""
    return bool(task.module.name)


__all__ = [
    "LABELS",
    "TRIAL_LEAD",
    "build_height",
    "evaluate_modules",
    "is_module_task",
    "module_setup",
    "run_module_trial",
    "summary_columns",
    "trial_heights",
    "trial_jobs",
    "trial_table_rows",
]
