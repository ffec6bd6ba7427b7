"""E9: bundle the converged semi-indirect healthy-MORF policy as E9's prior, with provenance.

Paper III's prior for MORF-D is "the converged locomotion control policy from
learning on the fully functional version of MORF", learned with semi-indirect
encoding. Ours is E8's ``semi_indirect`` condition, seed 1 (healthy MORF, the
``base_walking`` task); "converged" is the search's final mean θ
(``policy_final.json``: where PIBB's distribution ended), not the best single
noisy roll-out. This copies it to
``morf_drake/learning/policies/base_walking_semi_indirect_s1.json`` with
``metadata.provenance`` (the command, the commit, the run's length and wall
time) and the run's final reward (mean over its last 10 iterations)::

    python studies/e9_bundle_prior.py results/e8/semi_indirect/seed_1 --commit 5d7d78d \\
        --command "morf-drake learn studies/e8_encodings.yaml --out results/e8 \\
        --workers 1 --conditions semi_indirect --seeds 1"
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from morf_drake.learning.figures import per_iteration
from morf_drake.learning.table import read_learning_csv
from morf_drake.learning.task import load_task
from morf_drake.paths import policies_dir

NAME = "base_walking_semi_indirect_s1"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="the learning run folder (E8 semi_indirect, seed 1)")
    p.add_argument("--commit", required=True, help="the commit the run was learned at")
    p.add_argument("--command", required=True, help="the command that learned it")
    p.add_argument("--out", default=str(policies_dir() / f"{NAME}.json"))
    args = p.parse_args()
    run = Path(args.run)
    task = load_task(run / "task.yaml")
    if task.encoding != "semi_indirect" or task.rollout.middle_legs_lifted:
        raise SystemExit(f"{run}: not a semi-indirect run on the healthy MORF")
    table = read_learning_csv(run / "learning.csv")
    its, mean = per_iteration(table, "reward")
    ck = json.loads((run / "checkpoint.json").read_text())
    pol = json.loads((run / "policy_final.json").read_text())
    final10 = float(np.mean(mean[-10:]))
    pol["metadata"].update(
        {
            "task_name": "base_walking",
            "time_step": 0.008,
            "final_reward_last10": final10,
            "provenance": (
                f"morf-drake PIBB: `{args.command}` (E8 semi_indirect, seed {task.seed}; "
                f"{int(its[-1]) + 1} iterations x {task.pibb.rollouts} roll-outs of "
                f"{task.rollout.duration:g} s, {ck.get('wall_time', float('nan')):.0f} s wall "
                f"on a shared machine); the search's final mean (policy_final.json), whose run "
                f"averaged reward {final10:.4f} over its last 10 iterations; learned at commit "
                f"{args.commit}"
            ),
        }
    )
    Path(args.out).write_text(json.dumps(pol, indent=1) + "\n")
    print(f"wrote {args.out}: {pol['metadata']['provenance']}")


if __name__ == "__main__":
    main()
