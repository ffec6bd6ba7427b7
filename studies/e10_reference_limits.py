"""E10 limits with the reference's learned modules: the obstacle reflex at 0.04 and 0.07 m,
the body posture module over platforms of 0.04-0.10 m (Paper IV supplement S2).

The reference's obstacle and tilt weight sets (``RL_job_obstacle.json``,
``RL_job_tilt.json``) on the reference base gait (``RL_job_base.json``), each
judged by the module protocol (:func:`morf_drake.learning.module_eval.evaluate`:
N trials, seeds 0..N-1, CPG warm-up from the seed) of the base alone and of
base + module, at each height, at the plant step ``--time-step``. The same
protocol judges the modules learned here (``studies/e10_obstacle_generalisation.yaml``,
``studies/e10_posture_limit.yaml``); these runs need no learning, so they show the
plant's limits at a cost of minutes. Writes ``OUT/trials.csv`` (every trial) and
``OUT/limits.md`` (the table the E10 report includes)::

    python studies/e10_reference_limits.py --into studies/e10_modules.md \
        --out results/e10_reference_limits --trials 10
"""

from __future__ import annotations

import argparse
import ast
import csv
from pathlib import Path

import numpy as np

from morf_drake.learning.module_eval import evaluate
from morf_drake.paths import reference_dir
from morf_drake.policy.files import read_reference_job
from morf_drake.sample_stats import format_mean_sd, mean_sd
from morf_drake.study.report import splice_generated

#: Heights (m) per module: the reflex's published generalisation, the posture limit sweep.
HEIGHTS = {"obstacle": (0.04, 0.07), "tilt": (0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10)}
JOBS = {"obstacle": "RL_job_obstacle.json", "tilt": "RL_job_tilt.json"}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    p.add_argument(
        "--into",
        metavar="FILE",
        help="also splice the table into FILE (its <!-- generated:NAME --> block)",
    )
    p.add_argument("--name", default="e10_reference_limits", help="the block's NAME")
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--time-step", type=float, default=0.008)
    p.add_argument("--modules", nargs="+", default=list(HEIGHTS), choices=list(HEIGHTS))
    p.add_argument(
        "--from-log",
        metavar="LOG",
        help="no trials: rebuild the table from the trial lines an earlier run printed "
        "(a run stopped before its last height; the heights it reached)",
    )
    args = p.parse_args()
    if args.from_log:
        rows = trials_from_log(Path(args.from_log))
        write_outputs(args, rows, Path(args.out))
        return
    if reference_dir() is None:
        raise SystemExit("reference material not found (set MORF_DRAKE_REFERENCE)")
    ref = reference_dir() / "cpg_rbfn_framework"
    base = read_reference_job(ref / "RL_job_base.json").base_weights
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    seeds = list(range(args.trials))
    rows = []
    for module in args.modules:
        weights = read_reference_job(ref / JOBS[module]).sensor_weights
        for h in HEIGHTS[module]:
            res = evaluate(module, base, weights, seeds, height=h, time_step=args.time_step)
            for label, trials in res.items():
                for r in trials:
                    rows.append({**r, "module": module, "height": h, "label": label})
                    print(
                        module, h, label, {k: v for k, v in r.items() if k != "wall"}, flush=True
                    )
    write_outputs(args, rows, out)
    print(f"mean wall per trial: {np.mean([r['wall'] for r in rows]):.1f} s")


def trials_from_log(path: Path) -> list[dict]:
    """The trial rows of the lines ``MODULE HEIGHT LABEL {row}`` a run printed."""
    rows = []
    for line in path.read_text().splitlines():
        parts = line.split(" ", 3)
        if len(parts) == 4 and parts[0] in HEIGHTS and parts[3].startswith("{"):
            row = ast.literal_eval(parts[3])
            rows.append({**row, "module": parts[0], "height": float(parts[1]), "label": parts[2]})
    return rows


def write_outputs(args, rows: list[dict], out: Path) -> None:
    """``trials.csv`` and ``limits.md`` (the heights with trials), spliced ``--into``."""
    out.mkdir(parents=True, exist_ok=True)
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with (out / "trials.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(rows)
    n = {len([r for r in rows if r["label"] == "base" and r["height"] == h]) for h in
         {r["height"] for r in rows}}  # fmt: skip
    missing = [
        f"{m} {h:.2f} m" for m in args.modules for h in HEIGHTS[m]
        if not any(r["module"] == m and r["height"] == h for r in rows)
    ]  # fmt: skip
    lines = [
        f"The reference's modules on the reference base, {'/'.join(map(str, sorted(n)))} "
        f"trials per arm and height, {args.time_step * 1e3:g} ms "
        f"(`python studies/e10_reference_limits.py`"
        + (f" --from-log: the run stopped before {', '.join(missing)}" if missing else "")
        + "):",
        "",
        "| module | height (m) | measure | base alone | with the reference module | "
        "final body x (m): base / module |",
        "|---|---|---|---|---|---|",
    ]
    for module in args.modules:
        for h in HEIGHTS[module]:
            if not any(r["module"] == module and r["height"] == h for r in rows):
                continue
            sel = {
                lab: [r for r in rows if r["module"] == module and r["height"] == h
                      and r["label"] == lab]
                for lab in ("base", "module")
            }  # fmt: skip
            if module == "obstacle":
                measure = "all feet on the plate (front and middle feet)"
                cell = {
                    lab: f"{sum(r['all_on'] for r in v)}/{len(v)} "
                    f"({sum(r['front_middle_on'] for r in v)}/{len(v)})"
                    for lab, v in sel.items()
                }
            else:
                measure = "mean \\|roll\\| (deg)"
                cell = {
                    lab: format_mean_sd(*mean_sd([r["mean_abs_roll_deg"] for r in v]), fmt=".2f")
                    for lab, v in sel.items()
                }
            x = {
                lab: format_mean_sd(*mean_sd([r["final_x"] for r in v]), fmt=".2f")
                for lab, v in sel.items()
            }
            failed = sum(r["status"] != "ok" for v in sel.values() for r in v)
            lines.append(
                f"| {module} | {h:.2f} | {measure} | {cell['base']} | {cell['module']} | "
                f"{x['base']} / {x['module']} |" + (f" ({failed} failed)" if failed else "")
            )
    (out / "limits.md").write_text("\n".join(lines) + "\n")
    if args.into:
        splice_generated(args.into, args.name, (out / "limits.md").read_text())
    print("\n".join(lines))


if __name__ == "__main__":
    main()
