"""E8: where the cost of transport of a learned base gait goes (indirect vs semi-indirect).

Paper III reports the lowest CoT for MORF with semi-indirect encoding; its
reward (eq. 5: distance, instability, collision, slippage) has no energy term,
and neither has ours (Paper IV eq. 6), so "the reward has no energy term"
cannot tell the two apart. This measures what the CoT of each policy is made
of, in one base-walking roll-out (the task's protocol, ``--time-step``):

* speed v over the reward window (from 1.3 s) and the mean mechanical power
  P = Σ|τ ω| (the CoT's numerator, :func:`morf_drake.metrics.mechanical_power`),
  CoT = P / (m g v);
* P split by joint group (BC, CF, FT) and by leg pair (front, middle, hind);
* the joints' mean |ω| per group (how fast the legs move) and the mean |τ|
  (how hard they push).

Writes ``OUT/cot.json`` and ``OUT/cot.md``::

    python studies/e8_cot.py --into studies/e8_encodings.md --out results/e8_cot \\
        indirect=base_walking_s1 semi_indirect=base_walking_semi_indirect_s1
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from morf_drake.build import build_scenario
from morf_drake.learning.rewards import gait_metrics
from morf_drake.learning.rollout import simulate_rollout
from morf_drake.learning.task import load_task, rollout_scenario
from morf_drake.policy.files import read_policy
from morf_drake.policy.names import resolve_policy_name
from morf_drake.study.report import splice_generated

GROUPS = ("BC", "CF", "FT")
PAIRS = {"front": (0, 3), "middle": (1, 4), "hind": (2, 5)}


def breakdown(policy_path: Path, time_step: float) -> dict:
    """One roll-out of the policy: speed, power, CoT and the power's split (see above)."""
    pol = read_policy(policy_path)
    task = load_task(
        "base_walking",
        [f"encoding={pol.encoding}", f"rollout.set=[robot.time_step={time_step!r}]"]
        + ["rollout.lean=false"],
    )
    built = build_scenario(rollout_scenario(task))
    table, status, _ = simulate_rollout(built, pol.base_weights, task.seed)
    start = task.reward.settings().start
    keep = np.asarray(table["time"]) >= start
    out = {"status": status, **gait_metrics(table, start, built.robot.total_mass)}

    def joint(kind, g, i):
        return np.asarray(table[f"{kind}_{g}{i}"])[keep]

    for g in GROUPS:
        p = [np.mean(np.abs(joint("torque", g, i) * joint("velocity", g, i))) for i in range(6)]
        out[f"power_{g}"] = float(np.sum(p))
        out[f"mean_abs_velocity_{g}"] = float(
            np.mean([np.mean(np.abs(joint("velocity", g, i))) for i in range(6)])
        )
        out[f"mean_abs_torque_{g}"] = float(
            np.mean([np.mean(np.abs(joint("torque", g, i))) for i in range(6)])
        )
    for name, legs in PAIRS.items():
        out[f"power_{name}"] = float(
            sum(
                np.mean(np.abs(joint("torque", g, i) * joint("velocity", g, i)))
                for g in GROUPS
                for i in legs
            )
        )
    out["total_mass"] = built.robot.total_mass
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("policies", nargs="+", help="LABEL=POLICY (a file or a bundled name)")
    p.add_argument("--out", required=True)
    p.add_argument(
        "--into",
        metavar="FILE",
        help="also splice the table into FILE (its <!-- generated:e8_cot --> block)",
    )
    p.add_argument("--time-step", type=float, default=0.004)
    args = p.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    res = {}
    for spec in args.policies:
        label, _, name = spec.partition("=")
        res[label] = {"policy": name, **breakdown(resolve_policy_name(name), args.time_step)}
        print(label, json.dumps(res[label], default=float), flush=True)
    (out / "cot.json").write_text(json.dumps(res, indent=1, default=float))
    cols = [
        ("speed (m/s)", "speed", ".4f"),
        ("P (W)", "power", ".3f"),
        ("CoT", "cot", ".3f"),
        *((f"P {g} (W)", f"power_{g}", ".3f") for g in GROUPS),
        *((f"P {n} legs (W)", f"power_{n}", ".3f") for n in PAIRS),
        *((f"mean \\|ω\\| {g} (rad/s)", f"mean_abs_velocity_{g}", ".3f") for g in GROUPS),
        *((f"mean \\|τ\\| {g} (N·m)", f"mean_abs_torque_{g}", ".3f") for g in GROUPS),
    ]
    lines = [
        f"One base-walking roll-out per policy at {args.time_step * 1e3:g} ms, from 1.3 s "
        "(`python studies/e8_cot.py`); P = Σ\\|τ ω\\| over the joints:",
        "",
        "| quantity | " + " | ".join(f"{k} (`{v['policy']}`)" for k, v in res.items()) + " |",
        "|---|" + "---|" * len(res),
    ]
    for title, key, fmt in cols:
        lines.append(f"| {title} | " + " | ".join(f"{v[key]:{fmt}}" for v in res.values()) + " |")
    (out / "cot.md").write_text("\n".join(lines) + "\n")
    if args.into:
        splice_generated(args.into, "e8_cot", (out / "cot.md").read_text())
    print("\n".join(lines))


if __name__ == "__main__":
    main()
