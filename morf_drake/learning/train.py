"""The training loop: PIBB iterations of parallel roll-outs, checkpoints, progress, outputs.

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

θ0, the optimiser and what a roll-out is come from the task's plan
(:mod:`morf_drake.learning.plans`); the table is
:mod:`morf_drake.learning.table`.

Roll-outs run on the study engine's executors
(:mod:`morf_drake.executors`): serially, in local worker processes
(one pool for the whole run, so each worker builds its Diagram once), or on
Dask. The exploration noise is drawn in this process; each roll-out's
scenario seed derives from the task seed, the iteration and the index
(:func:`~morf_drake.learning.rollout.rollout_seed`): the table is the same
for any executor and worker count.
"""

from __future__ import annotations

import json
import os
import sys
import time
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path

import yaml

from morf_drake import executors
from morf_drake.learning.figures import learning_figures
from morf_drake.learning.pibb import Pibb
from morf_drake.learning.plans import LearningRunError, make_encoding, make_optimiser, plan_for
from morf_drake.learning.rollout import run_rollout
from morf_drake.learning.table import LEARNING_CSV, LearningTable
from morf_drake.learning.task import LearningTask, dump_task, rollout_scenario
from morf_drake.policy.files import write_policy
from morf_drake.scenario import dump_scenario

#: File name of the optimiser's checkpoint in a run folder.
CHECKPOINT = "checkpoint.json"


@dataclass
class LearnOutcome:
    """What a learning run did: its folder, iterations, best and last rewards, wall time."""

    out_dir: Path
    iterations_done: int
    best_reward: float
    best_iteration: int
    final_mean_reward: float
    wall_time: float
    rollouts_run: int
    interrupted: bool = False
    #: The signal that stopped the run (``SIGINT``, ``SIGTERM``), "" otherwise.
    stopped_by: str = ""


# --------------------------------------------------------------------------- files


def _write_json_atomic(path: Path, data) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    with executors.deferred_signals():
        try:
            tmp.write_text(json.dumps(data, indent=1))
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)


def _extension_refusal(old_text: str, new_text: str) -> str | None:
    """Why a run of task ``old_text`` cannot continue as ``new_text`` (None: it can).

    A run continues under its own task or, extended in place, with more
    ``pibb.iterations``; any other difference names its dotted key.
    """
    old, new = yaml.safe_load(old_text) or {}, yaml.safe_load(new_text) or {}
    o_it = (old.get("pibb") or {}).pop("iterations", None)
    n_it = (new.get("pibb") or {}).pop("iterations", None)
    if old != new:
        return _first_key(old, new) or "."
    if n_it is not None and o_it is not None and n_it < o_it:
        return f"pibb.iterations (fewer than the run's {o_it})"
    return None


def _first_key(old, new, path: str = "") -> str | None:
    """The dotted key of the first difference of two raw task trees."""
    if isinstance(old, dict) and isinstance(new, dict):
        for k in [*old, *(k for k in new if k not in old)]:
            sub = f"{path}.{k}" if path else str(k)
            if k not in old or k not in new:
                return sub
            found = _first_key(old[k], new[k], sub)
            if found:
                return found
        return None
    return None if old == new else (path or ".")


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


def batch_executor(
    stack: ExitStack, workers, dask_local: int, scheduler: str, rollouts: int, fn=run_rollout
):
    """A function running a batch of roll-out tasks, and the executor's description."""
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
        # A roll-out whose worker process died runs once more (its result
        # depends on its task alone); a second loss ends the run, whose
        # checkpoint holds every finished iteration.
        lost: list[dict] = []
        executors.run_processes(
            tasks, n, on_result, fn=fn, pool=pool, on_lost=lambda t, _why: lost.append(t)
        )
        if lost:
            executors.run_processes(lost, n, on_result, fn=fn, pool=pool)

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
    out_dir = Path(out_dir)
    ckpt_path = out_dir / CHECKPOINT
    if ckpt_path.is_file() and not resume:
        raise LearningRunError(
            f"--out {out_dir}: holds a learning run already (checkpoint.json); "
            "add --resume to continue it (or extend it: --resume --set pibb.iterations=N), "
            "or choose another folder"
        )
    if resume and not ckpt_path.is_file():
        raise LearningRunError(f"--resume: no checkpoint.json in {out_dir} to resume from")
    out_dir.mkdir(parents=True, exist_ok=True)
    encoding = make_encoding(task)
    task_text = dump_task(task)
    if resume:
        state = json.loads(ckpt_path.read_text())
        if state.get("task") != task_text:
            why = _extension_refusal(state.get("task", ""), task_text)
            if why:
                raise LearningRunError(
                    f"--resume: the task differs at '{why}' from the one the run in {out_dir} "
                    "started with (compare task.yaml); only pibb.iterations can be raised "
                    "in place"
                )
            # Extended in place: more iterations of the same run.
            (out_dir / "task.yaml").write_text(task_text)
        opt = Pibb.from_state(state["optimiser"])
        wall_before = float(state.get("wall_time", 0.0))
    else:
        opt = make_optimiser(task, encoding)
        wall_before = 0.0
        (out_dir / "task.yaml").write_text(task_text)
    table = LearningTable(out_dir / LEARNING_CSV)
    table.truncate_to(opt.iteration)
    scenario_yaml = dump_scenario(rollout_scenario(task))
    settings = task.reward.settings()
    plan = plan_for(task, encoding, scenario_yaml, settings)
    total = task.pibb.iterations + 1
    bar = _Progress(total, progress)
    t0 = time.monotonic()
    ran = 0
    info: dict = {}
    interrupted = False
    stopped_by = ""
    with ExitStack() as stack:
        run_batch, exec_info = batch_executor(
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
                # The iteration's table rows, checkpoint and policies are
                # written together: a signal waits until all three are.
                with executors.deferred_signals():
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
        except KeyboardInterrupt as e:
            interrupted = True
            stopped_by = "SIGTERM" if isinstance(e, executors.Terminated) else "SIGINT"
        finally:
            bar.close()
    wall = wall_before + time.monotonic() - t0
    if opt.iteration > 0:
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
        stopped_by,
    )


def _write_policies(out_dir: Path, plan, opt: Pibb) -> None:
    best = plan.policy(
        opt.best_theta, kind="best roll-out", iteration=opt.best_iteration, reward=opt.best_reward
    )
    write_policy(out_dir / "policy.json", best)
    final = plan.policy(opt.theta, kind="final mean", iteration=opt.iteration, reward=None)
    write_policy(out_dir / "policy_final.json", final)


__all__ = ["CHECKPOINT", "LearnOutcome", "LearningRunError", "batch_executor", "learn"]
