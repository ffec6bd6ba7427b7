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
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from morf_drake.learning.environments import random_heights
from morf_drake.learning.module_eval import (
    ModuleTrials,
    roll_reduction,
    summarise,
    summary_line,
)
from morf_drake.learning.module_task import environment_preset
from morf_drake.learning.policy_files import read_policy
from morf_drake.learning.runner import read_learning_csv
from morf_drake.learning.task import load_task, rollout_scenario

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


def evaluate_run(run: Path, args) -> dict:
    task = load_task(run / "task.yaml")
    module = task.module.name
    if not module:
        raise SystemExit(f"{run}: not a module task (no module.name in task.yaml)")
    policy = read_policy(run / args.policy)
    scenario = rollout_scenario(task)
    if args.time_step is not None:
        scenario.robot.time_step = args.time_step
    height = args.height if args.height is not None else task.module.environment.height
    trials = ModuleTrials(
        module,
        policy.base_weights,
        environment_name=environment_preset(task),
        height=height,
        roll_sign=task.module.roll_sign,
        heading_sign=task.module.heading_sign,
        encoding=policy.encoding,
        scenario=scenario,
    )
    seeds = list(range(args.trials))
    heights = (
        [random_heights(s, 1)[0] for s in seeds] if args.random_heights else [None] * len(seeds)
    )
    w = policy.modules[module]
    rows: dict[str, list[dict]] = {"base": [], "module": []}
    for seed, h in zip(seeds, heights, strict=True):
        for label, weights in (("base", np.zeros_like(w)), ("module", w)):
            r = trials.run(weights, seed, h)
            rows[label].append(r)
            fields = {k: v for k, v in r.items() if k not in ("wall", "seed")}
            print(
                f"{run.name} seed {seed} {label:6s} wall {r['wall']:5.1f} s {fields}", flush=True
            )
    sums = {k: summarise(module, v) for k, v in rows.items()}
    result = {
        "run": str(run),
        "module": module,
        "policy": args.policy,
        "policy_iteration": policy.metadata.get("iteration"),
        "base_policy": task.module.base_policy,
        "time_step": scenario.robot.time_step,
        "random_heights": bool(args.random_heights),
        "height": height,
        "summary": sums,
        "trials": rows,
    }
    for label, name in (("base", "base alone"), ("module", f"learned {module} module")):
        print(f"SUMMARY {run.name}: " + summary_line(module, name, sums[label]))
    if module == "tilt":
        result["roll_reduction_percent"] = roll_reduction(sums["base"], sums["module"])
        print(
            f"SUMMARY {run.name}: mean |roll| lowered by {result['roll_reduction_percent']:.1f} %"
        )
    return result


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=Path, help="learning run folders of module tasks")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--policy", default="policy.json", help="policy file in the run folder")
    p.add_argument("--random-heights", action="store_true", help="E11 platform heights")
    p.add_argument("--height", type=float, default=None, help="plate/platform height (m)")
    p.add_argument("--time-step", type=float, default=None, help="plant step (default: the run's)")
    args = p.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    results = []
    for run in args.runs:
        r = evaluate_run(run, args)
        r["curve"] = curve_figure(run, r["module"], args.out / f"{run.name}_curve.png")
        results.append(r)
    (args.out / "summary.json").write_text(json.dumps(results, indent=1))
    print(f"wrote {args.out / 'summary.json'}")


if __name__ == "__main__":
    main()
