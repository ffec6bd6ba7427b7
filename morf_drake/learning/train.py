"""A learning run: PIBB iterations of parallel roll-outs, checkpoints, tables, policies, figures.

``learn(task, out_dir, ...)`` writes into ``out_dir``:

* ``task.yaml``: the resolved task (rerunnable as is);
* ``learning.csv``: one row per roll-out (iteration, index, σ, reward, every
  sub-reward, speed, power, CoT, status, wall time), rows of an iteration in
  index order, written when the iteration is complete;
* ``checkpoint.json``: after every iteration, the optimiser's whole state
  (θ, iteration, best roll-out, the exploration generator's state), so that
  ``resume=True`` continues exactly where the run stopped;
* ``policy.json`` (the best roll-out's parameters) and ``policy_final.json``
  (the final mean θ) in the project's policy format;
* ``learning_curve.png`` (mean, min–max band and best reward per iteration)
  and ``sub_rewards.png`` (mean of each weighted sub-reward per iteration);
* ``provenance.json`` (executor, workers, wall and simulated time).

Roll-outs run on the study engine's executors
(:mod:`morf_drake.executors`): serially, in local worker processes
(one pool for the whole run, so each worker builds its Diagram once), or on
Dask. The exploration noise is drawn in this process; each roll-out's
scenario seed derives from the task seed, the iteration and the index
(:func:`~morf_drake.learning.rollout.rollout_seed`): the table is the same
for any executor and worker count.
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
import time
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from morf_drake.learning.encodings import Encoding
from morf_drake.learning.pibb import Pibb, PibbSettings
from morf_drake.learning.rollout import rollout_task, run_rollout
from morf_drake.learning.task import (
    LearningTask,
    dump_task,
    resolve_initial_policy,
    rollout_scenario,
)
from morf_drake.policy.files import Policy, read_policy, read_reference_job, write_policy

CHECKPOINT = "checkpoint.json"
LEARNING_CSV = "learning.csv"
#: Columns first in learning.csv; the reward's own columns follow, then these last.
LEAD_COLUMNS = ("iteration", "index", "sigma", "reward")
TAIL_COLUMNS = ("speed", "power", "cot", "status", "error", "wall_time")


class LearningRunError(ValueError):
    """A run that cannot start as asked (names the option or file)."""


@dataclass
class LearnOutcome:
    out_dir: Path
    iterations_done: int
    best_reward: float
    best_iteration: int
    final_mean_reward: float
    wall_time: float
    rollouts_run: int
    interrupted: bool = False


# --------------------------------------------------------------------------- set-up


def initial_theta(task: LearningTask, encoding: Encoding) -> np.ndarray:
    """θ0 from the task's initial weights / policy (+ seeded random noise if asked)."""
    ini = task.initial
    if task.module.name:
        from morf_drake.learning.module_task import initial_module_theta

        return initial_module_theta(task, encoding)
    if task.encoding == "cpg_only":
        theta = np.asarray(ini.cpg_only, dtype=float)
    elif ini.weights:
        theta = encoding.theta_from_weights(ini.weights)
    else:
        path = resolve_initial_policy(task)
        if not path.is_file():
            raise LearningRunError(f"initial.policy: policy file not found: {path}")
        try:
            pol = read_policy(path)
            w, enc = pol.base_weights, pol.encoding
        except (ValueError, KeyError):
            job = read_reference_job(path, num_kernels=task.kernels)
            w, enc = job.base_weights, job.encoding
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


def make_encoding(task: LearningTask) -> Encoding:
    return Encoding(task.encoding, task.kernels, phi=task.rollout.phi, sigma2=task.sigma2)


def make_optimiser(task: LearningTask, encoding: Encoding) -> Pibb:
    p = task.pibb
    settings = PibbSettings(p.rollouts, p.h, p.sigma, p.decay, p.first_boost, p.baseline)
    return Pibb(initial_theta(task, encoding), settings, seed=task.seed)


def policy_of(
    task: LearningTask, encoding: Encoding, theta, *, kind: str, iteration: int, reward
) -> Policy:
    """A project policy of θ with the run's provenance in its metadata."""
    from morf_drake import __version__

    meta = {
        "kind": kind,
        "learned_encoding": task.encoding,
        "robot": task.rollout.robot,
        "middle_legs_lifted": task.rollout.middle_legs_lifted,
        "reward": task.reward.name,
        "reward_value": None if reward is None or not math.isfinite(reward) else float(reward),
        "iteration": int(iteration),
        "task": task.description,
        "task_seed": task.seed,
        "rollouts": task.pibb.rollouts,
        "provenance": f"morf-drake {__version__} PIBB",
    }
    if task.encoding == "cpg_only":
        meta["cpg_only_parameters"] = np.asarray(theta, dtype=float).tolist()
    return Policy(
        base_weights=encoding.weights(theta),
        encoding=encoding.motor,
        num_kernels=task.kernels,
        sigma2=task.sigma2,
        phi=task.rollout.phi,
        metadata=meta,
    )


# --------------------------------------------------------------------------- files


def _write_json_atomic(path: Path, data) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    os.replace(tmp, path)


def _fmt(v) -> str:
    if isinstance(v, float):
        return repr(v)
    return str(v)


class _Table:
    """learning.csv: header fixed by the first iteration's rows; appended per iteration."""

    def __init__(self, path: Path):
        self.path = path
        self.columns: list[str] | None = None
        if path.is_file():
            with path.open(newline="") as f:
                reader = csv.reader(f)
                self.columns = next(reader, None)

    def truncate_to(self, iterations: int) -> None:
        """Drop rows of iterations ≥ ``iterations`` (written after the last checkpoint)."""
        if not self.path.is_file():
            return
        with self.path.open(newline="") as f:
            rows = list(csv.reader(f))
        if not rows:
            return
        keep = [rows[0]] + [r for r in rows[1:] if int(r[0]) < iterations]
        tmp = self.path.with_suffix(".csv.tmp")
        with tmp.open("w", newline="") as f:
            csv.writer(f).writerows(keep)
        os.replace(tmp, self.path)

    def append(self, rows: list[dict]) -> None:
        if self.columns is None:
            extra = [k for k in rows[0] if k not in LEAD_COLUMNS + TAIL_COLUMNS]
            self.columns = list(LEAD_COLUMNS) + extra + list(TAIL_COLUMNS)
            with self.path.open("w", newline="") as f:
                csv.writer(f).writerow(self.columns)
        with self.path.open("a", newline="") as f:
            w = csv.writer(f)
            for r in rows:
                w.writerow([_fmt(r.get(c, "")) for c in self.columns])


def read_learning_csv(path) -> dict[str, np.ndarray]:
    """learning.csv as columns (numbers as float arrays; status/error as str arrays)."""
    with Path(path).open(newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for c in rows[0] if rows else []:
        vals = [r[c] for r in rows]
        try:
            out[c] = np.array([float(v) if v != "" else np.nan for v in vals])
        except ValueError:
            out[c] = np.array(vals)
    return out


# --------------------------------------------------------------------------- progress


class _Progress:
    """One status line on a terminal: iteration, best and mean reward, σ, roll-outs/s, ETA."""

    def __init__(self, total: int, enabled: bool):
        self.total, self.enabled = total, enabled and sys.stderr.isatty()
        self.t0 = time.monotonic()
        self.done_rollouts = 0

    def update(self, it: int, info: dict, best: float, rollouts: int) -> None:
        self.done_rollouts += rollouts
        if not self.enabled:
            return
        wall = time.monotonic() - self.t0
        rate = self.done_rollouts / wall if wall > 0 else 0.0
        left = self.total - (it + 1)
        eta = left * rollouts / rate if rate > 0 else float("nan")
        sys.stderr.write(
            f"\riteration {it + 1}/{self.total}  best {best:+.4f}  mean "
            f"{info['mean_reward']:+.4f}  sigma {info['sigma']:.4f}  "
            f"{rate:.2f} roll-outs/s  ETA {eta / 60:5.1f} min "
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")


# --------------------------------------------------------------------------- run


class _BasePlan:
    """Roll-out tasks, their function and policies of a base-pattern task."""

    function = staticmethod(run_rollout)

    def __init__(self, task, encoding, scenario_yaml, settings):
        self.task, self.encoding = task, encoding
        self.scenario_yaml, self.settings = scenario_yaml, settings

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
            self.task, self.encoding, theta, kind=kind, iteration=iteration, reward=reward
        )


def _plan(task, encoding, scenario_yaml, settings):
    if task.module.name:
        from morf_drake.learning.module_task import ModulePlan

        return ModulePlan(task, encoding, scenario_yaml, settings)
    return _BasePlan(task, encoding, scenario_yaml, settings)


def _executor(
    stack: ExitStack, workers, dask_local: int, scheduler: str, rollouts: int, fn=run_rollout
):
    """A function running a batch of roll-out tasks, and the executor's description."""
    from morf_drake import executors

    if dask_local or scheduler:
        client = stack.enter_context(executors.dask_client(dask_local, scheduler))

        def run(tasks, on_result):
            executors.run_dask(tasks, on_result, fn=fn, client=client, dask_local=dask_local)

        return run, {"executor": "dask", "workers": dask_local or scheduler}
    n = workers if workers is not None else executors.default_workers()
    if n < 1:
        raise LearningRunError(f"--workers must be at least 1, got {n}")
    if n == 1:
        return (
            lambda tasks, on_result: executors.run_serial(tasks, on_result, fn=fn),
            {"executor": "serial", "workers": 1},
        )
    n = min(n, rollouts)
    pool = executors.process_pool(n)
    stack.callback(pool.shutdown, wait=True, cancel_futures=True)

    def run(tasks, on_result):
        executors.run_processes(tasks, n, on_result, fn=fn, pool=pool)

    return run, {"executor": "processes", "workers": n}


def learn(
    task: LearningTask,
    out_dir,
    *,
    workers: int | None = 1,
    dask_local: int = 0,
    scheduler: str = "",
    resume: bool = False,
    progress: bool = True,
    stop_after: int | None = None,
    command: str = "",
    batch_times: list | None = None,
) -> LearnOutcome:
    """Run (or resume) the task's learning into ``out_dir`` (see the module docstring).

    ``stop_after``: stop after this many iterations of this call (as if
    interrupted; the checkpoint lets ``resume`` continue). ``batch_times``
    (a list, optional) receives the (start, end) ``time.perf_counter()`` of
    each iteration's batch of roll-outs (``benchmarks/learning.py`` times a
    run's parts with it).
    """
    from morf_drake.scenario import dump_scenario

    out_dir = Path(out_dir)
    ckpt_path = out_dir / CHECKPOINT
    if ckpt_path.is_file() and not resume:
        raise LearningRunError(
            f"--out {out_dir}: holds a learning run already (checkpoint.json); "
            "add --resume to continue it, or choose another folder"
        )
    if resume and not ckpt_path.is_file():
        raise LearningRunError(f"--resume: no checkpoint.json in {out_dir} to resume from")
    out_dir.mkdir(parents=True, exist_ok=True)
    encoding = make_encoding(task)
    task_text = dump_task(task)
    if resume:
        state = json.loads(ckpt_path.read_text())
        if state.get("task") != task_text:
            raise LearningRunError(
                f"--resume: the task differs from the one the run in {out_dir} started with "
                "(compare task.yaml); resume with the same task and --set options"
            )
        opt = Pibb.from_state(state["optimiser"])
        wall_before = float(state.get("wall_time", 0.0))
    else:
        opt = make_optimiser(task, encoding)
        wall_before = 0.0
        (out_dir / "task.yaml").write_text(task_text)
    table = _Table(out_dir / LEARNING_CSV)
    table.truncate_to(opt.iteration)
    scenario_yaml = dump_scenario(rollout_scenario(task))
    settings = task.reward.settings()
    plan = _plan(task, encoding, scenario_yaml, settings)
    total = task.pibb.iterations + 1
    bar = _Progress(total, progress)
    t0 = time.monotonic()
    ran = 0
    info: dict = {}
    interrupted = False
    with ExitStack() as stack:
        run_batch, exec_info = _executor(
            stack, workers, dask_local, scheduler, opt.settings.rollouts, plan.function
        )
        try:
            while opt.iteration < total:
                if stop_after is not None and ran >= stop_after:
                    interrupted = True
                    break
                it = opt.iteration
                sigma = opt.sigma()
                samples = opt.ask()
                tasks = plan.rollout_tasks(samples, it)
                results: dict[int, dict] = {}
                started = time.perf_counter()
                run_batch(tasks, lambda t, r, out=results: out.__setitem__(t["index"], r))
                if batch_times is not None:
                    batch_times.append((started, time.perf_counter()))
                rows = [{"sigma": sigma, **results[k]} for k in range(len(samples))]
                info = opt.tell([r["reward"] for r in rows])
                table.append(rows)
                wall = wall_before + time.monotonic() - t0
                _write_json_atomic(
                    ckpt_path,
                    {"task": task_text, "optimiser": opt.state_dict(), "wall_time": wall},
                )
                _write_policies(out_dir, plan, opt)
                ran += 1
                bar.update(it, info, opt.best_reward, len(rows))
        except KeyboardInterrupt:
            interrupted = True
        finally:
            bar.close()
    wall = wall_before + time.monotonic() - t0
    if opt.iteration > 0:
        from morf_drake.learning.figures import learning_figures

        learning_figures(out_dir / LEARNING_CSV, out_dir, title=task.description)
    sim_per_rollout = task.rollout.duration
    _write_json_atomic(
        out_dir / "provenance.json",
        {
            **exec_info,
            "command": command,
            "iterations_done": opt.iteration,
            "rollouts_done": opt.iteration * opt.settings.rollouts,
            "simulated_time_s": opt.iteration * opt.settings.rollouts * sim_per_rollout,
            "wall_time_s": round(wall, 3),
            "interrupted": interrupted,
        },
    )
    return LearnOutcome(
        out_dir,
        opt.iteration,
        opt.best_reward,
        opt.best_iteration,
        info.get("mean_reward", float("nan")),
        wall,
        ran * opt.settings.rollouts,
        interrupted,
    )


def _write_policies(out_dir: Path, plan, opt: Pibb) -> None:
    best = plan.policy(
        opt.best_theta, kind="best roll-out", iteration=opt.best_iteration, reward=opt.best_reward
    )
    write_policy(out_dir / "policy.json", best)
    final = plan.policy(opt.theta, kind="final mean", iteration=opt.iteration, reward=None)
    write_policy(out_dir / "policy_final.json", final)
