"""E8 acceptance check: base walking learned from the no-prior weights vs the reference policy.

For each learning run folder (``morf-drake learn base_walking --out RUN``):

* the first iteration whose mean roll-out reward reaches 80 % of the reward
  the reference base policy (``RL_job_base.json``) earns in our simulator
  under the same reward and roll-out (the run's own task and plant step);
* the final iteration's mean reward and the best roll-out's reward;
* the best policy (``policy.json``) evaluated in one roll-out at 4 ms (the
  robot's default plant step): reward, distance in the 5 s after release,
  speed, CoT.

Writes ``OUT/acceptance.json`` and ``OUT/learning_curves.png`` (each run's
mean reward per iteration, their mean, the original learning logs and the
reference policy's reward).

    python studies/e8_base_acceptance.py results/learn/base8_s1 results/learn/base8_s2 \
        results/learn/base8_s3 --out results/e8_acceptance
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

from morf_drake.learning.figures import per_iteration
from morf_drake.learning.table import read_learning_csv
from morf_drake.learning.task import load_task, rollout_scenario
from morf_drake.paths import reference_dir
from morf_drake.policy.files import policy_from_reference, write_policy
from morf_drake.scenario import resolve_defaults
from morf_drake.study.learning import evaluate_policy, reference_log_curves


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", help="learning run folders")
    p.add_argument("--out", required=True)
    p.add_argument("--eval-step", type=float, default=0.004)
    args = p.parse_args()
    ref = reference_dir()
    ref_job = ref / "cpg_rbfn_framework" / "RL_job_base.json" if ref else None
    if ref_job is None or not ref_job.is_file():
        raise SystemExit("the reference base policy (shared/reference) is needed for this check")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = {"runs": []}
    curves = []
    with tempfile.TemporaryDirectory() as d:
        ref_policy = write_policy(Path(d) / "ref.json", policy_from_reference(ref_job))
        first_task = load_task(Path(args.runs[0]) / "task.yaml")
        step = resolve_defaults(rollout_scenario(first_task)).robot.time_step
        ref_same = evaluate_policy(first_task, ref_policy, step)
        ref_eval = evaluate_policy(first_task, ref_policy, args.eval_step)
    result["reference_policy_same_step"] = ref_same
    result["reference_policy_eval_step"] = ref_eval
    target = 0.8 * ref_same["reward"]
    for run in args.runs:
        run = Path(run)
        task = load_task(run / "task.yaml")
        table = read_learning_csv(run / "learning.csv")
        its, mean = per_iteration(table, "reward")
        curves.append((its, mean))
        hit = np.flatnonzero(mean >= target)
        ev = evaluate_policy(task, run / "policy.json", args.eval_step)
        result["runs"].append(
            {
                "run": str(run),
                "seed": task.seed,
                "iterations_done": int(its[-1]) + 1,
                "first_iteration_at_80pct": int(hit[0]) if hit.size else None,
                "final_mean_reward": float(mean[-1]),
                "best_rollout_reward": float(np.max(table["reward"])),
                "best_policy_eval": ev,
            }
        )
        print(json.dumps(result["runs"][-1], indent=1, default=float), flush=True)
    n = min(len(c[1]) for c in curves)
    mean_curve = np.mean([c[1][:n] for c in curves], axis=0)
    hit = np.flatnonzero(mean_curve >= target)
    result["target_80pct"] = target
    result["seed_mean_first_iteration_at_80pct"] = int(hit[0]) if hit.size else None
    result["seed_mean_final"] = float(mean_curve[-1])
    (out / "acceptance.json").write_text(json.dumps(result, indent=1, default=float))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for k, (it, m) in enumerate(reference_log_curves()):
        ax.plot(
            it, m, color="0.7", lw=0.8, label="original learning logs (5 runs)" if not k else None
        )
    for it, m in curves:
        ax.plot(it, m, lw=0.8, alpha=0.7)
    ax.plot(np.arange(n), mean_curve, color="k", lw=2, label=f"ours, mean of {len(curves)} seeds")
    ax.axhline(ref_same["reward"], color="C3", ls="--", lw=1, label="reference policy in our sim")
    ax.axhline(target, color="C3", ls=":", lw=1, label="80 % of it")
    ax.set_xlabel("iteration")
    ax.set_ylabel("mean roll-out reward")
    ax.set_title("E8 base walking, indirect (machine loaded; rewards: ours vs theirs)", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "learning_curves.png", dpi=120)
    print(
        f"reference policy: {ref_same['reward']:.4f} (80 %: {target:.4f}); seed-mean curve "
        f"first reaches it at iteration {result['seed_mean_first_iteration_at_80pct']}, "
        f"final {result['seed_mean_final']:.4f}"
    )


if __name__ == "__main__":
    main()
