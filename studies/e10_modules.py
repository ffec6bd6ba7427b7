"""E10/E11: modules learned on top of a base gait, judged over trials beside the base alone.

For each learning run folder of a module task (``morf-drake learn
obstacle_module --out RUN`` …) this reads the run's task (module,
environment, base policy, roll-out protocol and plant step) and its learned
policy (``policy.json``: the best roll-out; ``--policy policy_final.json``
for the final mean), and runs ``--trials`` trials (seeds 0..N−1: CPG
warm-up 301–600 steps from the seed) of the base alone and of base + module
with :mod:`morf_drake.learning.module_eval`, the protocol that judges the
reference's modules (``benchmarks/reference_modules.py``):

* obstacle: trials with all feet on the plate / front and middle feet on it;
* tilt: mean |roll| after 1.3 s and its reduction (E11 with
  ``--random-heights``: each trial's platform height from its seed in
  [0.035, 0.075] m);
* direction: final |heading error|.

It also plots the run's learning curve beside the per-iteration outcome
(``OUT/<run>_curve.png``) and writes ``OUT/summary.json``.

    python studies/e10_modules.py RUN [RUN ...] --out OUT [--trials 10]
        [--random-heights] [--height H] [--time-step S] [--policy policy.json]
        [--workers N]

Base-alone trials are run once for runs that share the base policy, the
environment and the heights (e.g. two tilt modules on E11's platforms).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from morf_drake import executors
from morf_drake.learning.module_checks import environment_preset
from morf_drake.learning.module_eval import (
    ModuleTrials,
    roll_reduction,
    summarise,
    summary_line,
    trial_outcome,
    warmup_steps,
)
from morf_drake.learning.table import read_learning_csv
from morf_drake.learning.task import load_task, rollout_scenario
from morf_drake.policy.files import read_policy
from morf_drake.robots.scenes import random_heights
from morf_drake.scenario import dump_scenario, scenario_from_yaml

#: The learning.csv column that tracks each module's outcome, and its label.
OUTCOME_COLUMN = {
    "obstacle": ("all_on", "roll-outs with all feet on the plate (fraction)"),
    "tilt": ("mean_abs_roll_deg", "mean |roll| (deg)"),
    "direction": ("final_abs_heading_error_deg", "final |heading error| (deg)"),
}


def curve_figure(run: Path, module: str, out: Path) -> dict:
    """Mean reward and mean outcome per iteration of a run; saves ``out``; returns the curve."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = read_learning_csv(run / "learning.csv")
    its = np.unique(t["iteration"]).astype(int)
    col, label = OUTCOME_COLUMN[module]
    mean_r = [float(np.mean(t["reward"][t["iteration"] == i])) for i in its]
    best_r = [float(np.max(t["reward"][t["iteration"] == i])) for i in its]
    outcome = [float(np.nanmean(t[col][t["iteration"] == i])) for i in its]
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    a.plot(its, mean_r, label="mean reward")
    a.plot(its, best_r, ":", label="best roll-out")
    a.set_ylabel(f"{module} reward")
    a.legend()
    a.set_title(f"{run.name}: {module} module learning (loaded shared machine)")
    b.plot(its, outcome, color="C2")
    b.set_ylabel(label)
    b.set_xlabel("iteration")
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return {"iteration": its.tolist(), "mean_reward": mean_r, "best": best_r, col: outcome}


def _setup(run: Path, args) -> dict:
    """What the trials of one run need (picklable): task, policy, scenario, environment."""
    task = load_task(run / "task.yaml")
    module = task.module.name
    if not module:
        raise SystemExit(f"{run}: not a module task (no module.name in task.yaml)")
    policy = read_policy(run / args.policy)
    scenario = rollout_scenario(task)
    scenario.description = "module evaluation"  # runs differing only in their task share trials
    if args.time_step is not None:
        scenario.robot.time_step = args.time_step
    height = args.height if args.height is not None else task.module.environment.height
    return {
        "run": str(run),
        "module": module,
        "base_weights": policy.base_weights.tolist(),
        "module_weights": policy.modules[module].tolist(),
        "environment": environment_preset(task),
        "height": height,
        "signs": [task.module.roll_sign, task.module.heading_sign],
        "encoding": policy.encoding,
        "scenario": dump_scenario(scenario),
        "time_step": scenario.robot.time_step,
        "base_policy": task.module.base_policy,
        "policy_iteration": policy.metadata.get("iteration"),
    }


_TRIALS: dict = {}


def run_trial(job: dict) -> dict:
    """One trial (a worker builds each run's Diagram once)."""
    st = job["setup"]
    key = (st["module"], st["scenario"], st["environment"], st["height"], tuple(st["signs"]))
    if key not in _TRIALS:
        _TRIALS[key] = ModuleTrials(
            st["module"],
            np.asarray(st["base_weights"]),
            environment_name=st["environment"],
            height=st["height"],
            roll_sign=st["signs"][0],
            heading_sign=st["signs"][1],
            encoding=st["encoding"],
            scenario=scenario_from_yaml(st["scenario"]),
        )
    trials = _TRIALS[key]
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


def evaluate_runs(runs: list[Path], args) -> list[dict]:
    """All trials of all runs (base-alone trials shared by runs with the same base and terrain)."""
    setups = [_setup(run, args) for run in runs]
    seeds = list(range(args.trials))
    heights = (
        [float(random_heights(s, 1)[0]) for s in seeds]
        if args.random_heights
        else [None] * len(seeds)
    )
    jobs, owner = [], {}
    for i, st in enumerate(setups):
        base_key = (
            st["module"],
            st["scenario"],
            st["environment"],
            st["height"],
            json.dumps(st["base_weights"]),
        )
        for seed, h in zip(seeds, heights, strict=True):
            for label in ("base", "module"):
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
    rows = {(i, lab): {} for i in range(len(setups)) for lab in ("base", "module")}

    def on_result(job, result):
        r = result["row"]
        for i, label in job["users"]:
            rows[(i, label)][r["seed"]] = r
            name = Path(setups[i]["run"]).name
            fields = {k: v for k, v in r.items() if k not in ("wall", "seed")}
            print(
                f"{name} seed {r['seed']} {label:6s} wall {r['wall']:5.1f} s {fields}", flush=True
            )

    pickled = [{k: v for k, v in j.items() if k != "users"} for j in jobs]
    by_id = {j["id"]: j for j in jobs}
    if args.workers > 1:
        pool = executors.process_pool(args.workers)
        try:
            executors.run_processes(
                pickled,
                args.workers,
                lambda t, r: on_result(by_id[t["id"]], r),
                fn=run_trial,
                pool=pool,
            )
        finally:
            pool.shutdown(wait=True)
    else:
        executors.run_serial(pickled, lambda t, r: on_result(by_id[t["id"]], r), fn=run_trial)
    results = []
    for i, st in enumerate(setups):
        module, name = st["module"], Path(st["run"]).name
        trial_rows = {lab: [rows[(i, lab)][s] for s in seeds] for lab in ("base", "module")}
        sums = {k: summarise(module, v) for k, v in trial_rows.items()}
        result = {
            **{
                k: st[k]
                for k in (
                    "run",
                    "module",
                    "base_policy",
                    "policy_iteration",
                    "time_step",
                    "height",
                )
            },
            "policy": args.policy,
            "random_heights": bool(args.random_heights),
            "summary": sums,
            "trials": trial_rows,
        }
        for label, text in (("base", "base alone"), ("module", f"learned {module} module")):
            print(f"SUMMARY {name}: " + summary_line(module, text, sums[label]))
        if module == "tilt":
            result["roll_reduction_percent"] = roll_reduction(sums["base"], sums["module"])
            print(
                f"SUMMARY {name}: mean |roll| lowered by {result['roll_reduction_percent']:.1f} %"
            )
        results.append(result)
    return results


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=Path, help="learning run folders of module tasks")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--policy", default="policy.json", help="policy file in the run folder")
    p.add_argument("--random-heights", action="store_true", help="E11 platform heights")
    p.add_argument("--height", type=float, default=None, help="plate/platform height (m)")
    p.add_argument("--time-step", type=float, default=None, help="plant step (default: the run's)")
    p.add_argument("--workers", type=int, default=1, help="trials in this many processes")
    args = p.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    results = evaluate_runs(args.runs, args)
    for run, r in zip(args.runs, results, strict=True):
        r["curve"] = curve_figure(run, r["module"], args.out / f"{run.name}_curve.png")
    (args.out / "summary.json").write_text(json.dumps(results, indent=1))
    print(f"wrote {args.out / 'summary.json'}")


if __name__ == "__main__":
    main()
