"""Learning speed: a base-walking PIBB run (101 × 8 roll-outs × 6 s) with 1 and 2 workers.

Prints, per worker count, the wall and CPU time of the run, its
simulated-to-wall ratio (80.8 simulated minutes for the full run; target ≥ 40
on the 2-core machine), and, for one fresh roll-out, the time spent building
the Diagram against simulating it. ``--iterations N`` runs N + 1 iterations
(the baseline and N) and extrapolates the wall time of the full run from
them: the run's start-up (worker processes, imports, policy files) up to the
first iteration, the first iteration (each worker's Diagram build), 100
iterations at the median time of the later ones (with the optimiser's step
and the files written between two iterations) and the finish (figures, pool
shut-down), each measured; the linear extrapolation of the whole measured
run (which counts the start-up and finish 101/(N+1) times) is printed beside
it. Say that a figure is extrapolated when quoting it; on a loaded machine
use few iterations.

``--step-check`` first runs ``benchmarks/time_step.py``'s roll-out check:
the reference base policy (when the reference folder is present, else the
task's initial weights; ``--policy``: that policy instead) for one roll-out at
each plant step of ``time_step.STEPS`` (1 to 16.7 ms), printing distance and
reward against the 1 ms run (the step used for learning must keep both
within 5 %).

Usage::

    python benchmarks/learning.py [--iterations 100] [--workers 1,2] [--step 0.00833]
        [--step-check | --step-check-only] [--policy POLICY.json] [--out results/bench]
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import time_step

from morf_drake.learning.task import load_task, rollout_scenario
from morf_drake.learning.train import learn

#: Plant step of the timed runs, the bundled task's: 1/120 s, the largest step
#: dividing the controller period that ``benchmarks/time_step.py --rollouts``
#: keeps within 2 % of 1 ms on learning roll-outs (distance and reward of the
#: reference and a learned policy); 720 plant steps per 6 s roll-out, and the
#: controller's ticks fall on plant steps (docs/performance.md).
LEARNING_STEP = 1 / 120


def _reference_theta(task) -> tuple[np.ndarray, str]:
    return time_step.reference_theta(task)


def step_check(policy_theta=None) -> list[dict]:
    """benchmarks/time_step.py's roll-out check: distance and reward per plant step vs 1 ms."""
    base = load_task("base_walking")
    theta, what = (
        time_step.reference_theta(base) if policy_theta is None else (policy_theta, "policy")
    )
    return time_step.rollout_step_check(theta, what)


def fresh_rollout(step: float) -> dict:
    """Build vs simulate time of one fresh roll-out (this process, Diagram not cached).

    The roll-out's own path: the lean Diagram with its Simulator and pristine
    Context (:class:`~morf_drake.runner.Runner`), then one
    roll-out with the reward.
    """
    from morf_drake.build import build_rollout_scenario
    from morf_drake.learning.rewards import gait_metrics, get_reward
    from morf_drake.learning.rollout import lean_columns, simulate_rollout
    from morf_drake.runner import Runner

    task = load_task("base_walking", [f"rollout.set=[robot.time_step={step!r}]"])
    sc = rollout_scenario(task)
    w0, c0 = time.perf_counter(), time.process_time()
    rd = Runner(build_rollout_scenario(sc, lean_columns("base_walking")))
    build_wall, build_cpu = time.perf_counter() - w0, time.process_time() - c0
    theta, _ = _reference_theta(task)
    settings = task.reward.settings()
    w0, c0 = time.perf_counter(), time.process_time()
    table, _, _ = simulate_rollout(rd, theta.reshape(3, -1))
    get_reward("base_walking")(table, settings)
    gait_metrics(table, settings.start, rd.built.robot.total_mass)
    sim_wall, sim_cpu = time.perf_counter() - w0, time.process_time() - c0
    return {
        "build_wall_s": build_wall,
        "build_cpu_s": build_cpu,
        "simulate_wall_s": sim_wall,
        "simulate_cpu_s": sim_cpu,
    }


def run(iterations: int, workers: int, step: float) -> dict:
    task = load_task(
        "base_walking",
        [f"pibb.iterations={iterations}", f"rollout.set=[robot.time_step={step!r}]"],
    )
    marks: list = []  # (start, end) of each iteration's batch of roll-outs
    with tempfile.TemporaryDirectory() as d:
        w0, c0 = time.perf_counter(), time.process_time()
        c_children0 = os.times().children_user + os.times().children_system
        outcome = learn(task, Path(d) / "run", workers=workers, progress=False, batch_times=marks)
        w1 = time.perf_counter()
        wall = w1 - w0
        cpu = time.process_time() - c0
        cpu += os.times().children_user + os.times().children_system - c_children0
    n_it = iterations + 1
    per_rollout = task.rollout.duration
    sim = n_it * task.pibb.rollouts * per_rollout
    full_sim = 101 * task.pibb.rollouts * per_rollout
    out = {
        "workers": workers,
        "time_step": step,
        "iterations_run": n_it,
        "wall_s": wall,
        "cpu_s": cpu,
        "simulated_s": sim,
        "ratio": sim / wall,
        "cpu_per_simulated_s": cpu / sim,
        "linear_full_run_wall_s": wall * 101 / n_it,
        "full_run_simulated_s": full_sim,
        "extrapolated": n_it != 101,
        "final_mean_reward": outcome.final_mean_reward,
    }
    # Start-up (pool, imports, first build) and finish (figures, shut-down)
    # happen once per run; iterations after the first repeat. The full run is
    # start-up + first iteration + 100 steady iterations + finish.
    batches = [e - s for s, e in marks]
    gaps = [marks[i + 1][0] - marks[i][1] for i in range(len(marks) - 1)]
    out.update(
        start_up_s=marks[0][0] - w0,
        first_iteration_s=batches[0],
        iteration_s=batches,
        between_iterations_s=gaps,
        finish_s=w1 - marks[-1][1],
    )
    if len(batches) >= 2:
        steady = float(np.median(batches[1:])) + float(np.median(gaps))
        full = out["start_up_s"] + batches[0] + 100 * steady + out["finish_s"]
        out.update(
            steady_iteration_s=steady,
            steady_ratio=task.pibb.rollouts * per_rollout / steady,
            full_run_wall_s=full,
            full_run_ratio=full_sim / full,
        )
    else:
        out.update(full_run_wall_s=out["linear_full_run_wall_s"], full_run_ratio=sim / wall)
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--iterations", type=int, default=100, help="PIBB iterations after the baseline"
    )
    p.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    p.add_argument(
        "--step",
        type=float,
        default=LEARNING_STEP,
        help="plant step for the runs (s; default 1/120, the bundled task's)",
    )
    p.add_argument("--step-check", action="store_true", help="first compare plant steps")
    p.add_argument("--policy", default="", help="step-check this (indirect) policy file instead")
    p.add_argument("--step-check-only", action="store_true", help="only the step check")
    p.add_argument("--out", default="results/bench", help="folder for learning.json")
    args = p.parse_args(argv)
    out = {"load_average_start": os.getloadavg()}
    if args.step_check or args.step_check_only:
        theta = None
        if args.policy:
            from morf_drake.policy.files import read_policy

            theta = read_policy(args.policy).base_weights.ravel()
        out["step_check"] = step_check(theta)
    if args.step_check_only:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        (Path(args.out) / "learning_step_check.json").write_text(json.dumps(out, indent=1))
        return
    fr = fresh_rollout(args.step)
    out["fresh_rollout"] = fr
    print(
        f"fresh (lean) roll-out at {args.step * 1e3:.2f} ms: build {fr['build_wall_s']:.2f} s "
        f"wall ({fr['build_cpu_s']:.2f} CPU), simulate 6 s + reward: "
        f"{fr['simulate_wall_s']:.2f} s wall ({fr['simulate_cpu_s']:.2f} CPU)"
    )
    out["runs"] = []
    for n in [int(x) for x in args.workers.split(",")]:
        r = run(args.iterations, n, args.step)
        out["runs"].append(r)
        print(
            f"workers {n}: {r['iterations_run']} iterations at {r['time_step'] * 1e3:.2f} ms in "
            f"{r['wall_s']:.1f} s wall, {r['cpu_s']:.1f} s CPU ({r['cpu_per_simulated_s']:.3f} "
            f"CPU s per simulated s; simulated/wall of this run {r['ratio']:.1f}); "
            f"start-up {r['start_up_s']:.1f} s, first iteration "
            f"{r['first_iteration_s']:.2f} s, then {r.get('steady_iteration_s', np.nan):.2f} "
            f"s per iteration, finish {r['finish_s']:.1f} s",
            flush=True,
        )
        what = "extrapolated: start-up + 101 iterations + finish" if r["extrapolated"] else "run"
        print(
            f"  full run (101 × 8 × 6 s = {r['full_run_simulated_s'] / 60:.1f} min simulated): "
            f"{r['full_run_wall_s'] / 60:.2f} min wall ({what}), simulated/wall "
            f"{r['full_run_ratio']:.1f}; linear extrapolation of this run's wall time: "
            f"{r['linear_full_run_wall_s'] / 60:.2f} min",
            flush=True,
        )
    out["load_average_end"] = os.getloadavg()
    print(f"load average start {out['load_average_start']}, end {out['load_average_end']}")
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "learning.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
