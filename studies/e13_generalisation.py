"""E13 generalisation sweeps: learned advanced modules in environments they were not learned in.

Paper IV supplement S2 reports, per advanced behaviour, how far its module
generalises; each is a sweep here, the base alone beside base + the learned
module, each point over N trials (seeds 0..N−1, CPG warm-up 301–600 steps
from the seed: the protocol of ``morf_drake.learning.module_eval``, the
one the E13 learning study judges its runs with):

==========  ===============================  ==========================================
behaviour   sweep                            published
==========  ===============================  ==========================================
pipe        diameter 0.5–1.0 m               generalises to any diameter above 0.6 m
pipe        friction 1.0 → 0.5               tolerates a 5 % reduction (0.95)
wall        walls' distance 0.39–0.46 m      up to 0.435 m
wall        friction of both walls / right   −20 % on both: 0.82 m gap, one: 0.5 m
high        bar height 0.035–0.095 m         0.08 m (the base 0.035 m)
low         ceiling clearance 0.12–0.20 m    0.146 m
narrow      passage width 0.35–0.55 m        0.40 m (the base 0.485 m, 17.5 % wider)
==========  ===============================  ==========================================

Each sweep value is an environment field (``robots.behaviour_scenes``)
overridden in the behaviour's preset; each point builds its own Diagram
(the pipe's diameter and the frictions are build-time fields; the others
are Context parameters, but one build per point keeps the protocol one
code path). The learned module is a run's ``policy_final.json`` (the E13
study's ``<behaviour>_module/seed_<k>/``) or a policy file given per
behaviour.

    python studies/e13_generalisation.py run --study-results results/e13 \
        --out results/e13_generalisation [--trials 10] [--behaviours pipe wall]
    python studies/e13_generalisation.py run --policy pipe=POLICY.json --out DIR
    python studies/e13_generalisation.py run --reference --behaviours pipe --fields diameter \
        --trials 2 --out DIR   # the reference's learned module: a cross-check
    python studies/e13_generalisation.py report DIR     # report.md and figures from DIR

``run`` writes ``DIR/generalisation.csv`` (one row per trial) and then the
report; ``--duration``: trial length instead of the roll-out's (the wall's gap
cleared grows with the trial length while MORF does not fall: 12 s bound
it by its speed). ``report`` rebuilds ``DIR/generalisation.md`` (mean ± SD per point,
the published figure beside) and ``DIR/generalisation_<behaviour>.png``
from the CSV alone. ``--short``: two values per sweep, one trial, 2 s
roll-outs (a check that the pipeline runs, not a measurement).
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from morf_drake.learning.module_eval import (
    BEHAVIOUR_MEASURES,
    MODULE_SETUP,
    ModuleTrials,
    warmup_steps,
)
from morf_drake.learning.module_eval import trial_outcome as outcome_of
from morf_drake.paths import reference_dir
from morf_drake.policy.files import read_policy, read_reference_job
from morf_drake.policy.names import resolve_policy_name
from morf_drake.robots.scenes import environment
from morf_drake.sample_stats import format_mean_sd, mean_sd
from morf_drake.study.store import best_seed, seed_choice
from morf_drake.viz.plotting import new_figure, save, tight

#: (behaviour, environment field, values, published) of each sweep.
SWEEPS: list[tuple[str, str, tuple[float, ...], str]] = [
    ("pipe", "diameter", (0.5, 0.55, 0.6, 0.65, 0.7, 0.8, 1.0), "works for diameters above 0.6 m"),
    ("pipe", "friction", (1.0, 0.95, 0.9, 0.8, 0.5), "tolerates 5 % less friction (0.95)"),
    ("wall", "distance", (0.39, 0.41, 0.435, 0.46), "works up to 0.435 m"),
    ("wall", "friction_left", (1.0, 0.8), "both walls 20 % less friction: gap 0.82 m (1.2 m)"),
    ("wall", "friction_right", (1.0, 0.8), "one wall 20 % less friction: gap 0.5 m (1.2 m)"),
    ("high", "height", (0.035, 0.05, 0.065, 0.08, 0.095), "clears 0.08 m (the base 0.035 m)"),
    ("low", "clearance", (0.12, 0.146, 0.17, 0.2), "passes under 0.146 m"),
    ("narrow", "width", (0.35, 0.40, 0.45, 0.485, 0.55), "0.40 m (the base needs 0.485 m)"),
]
#: The wall sweep "friction_left" lowers both walls together (Paper IV's "both walls").
BOTH_WALLS = "friction_left"
COLUMNS = ("behaviour", "field", "value", "label", "trial", "status", "measure", "final_x")


def _environment(behaviour: str, field: str, value: float) -> tuple:
    preset = MODULE_SETUP[behaviour].environment
    if behaviour == "wall" and field == BOTH_WALLS:
        return environment(preset, friction_left=value, friction_right=value)
    return environment(preset, **{field: value})


def run_point(behaviour, field, value, base, module, trials, duration=None) -> list[dict]:
    """The trials of one sweep point, base alone and base + module: one row per trial."""
    envs = _environment(behaviour, field, value)
    runner = ModuleTrials(
        behaviour, base, environment_name=envs, duration=duration, time_step=0.008
    )
    rows = []
    for seed in range(trials):
        for label, weights in (("base", np.zeros_like(module)), ("module", module)):
            table, status, _ = runner.simulate(
                weights, warmup=warmup_steps(seed), seed=seed, base_weights=base
            )
            out = outcome_of(behaviour, table, runner.scenes)
            rows.append(
                {
                    "behaviour": behaviour,
                    "field": field,
                    "value": value,
                    "label": label,
                    "trial": seed,
                    "status": status,
                    "measure": out[BEHAVIOUR_MEASURES[behaviour]],
                    "final_x": out["final_x"],
                }
            )
    return rows


def _reference_weights(behaviour: str) -> tuple[np.ndarray, np.ndarray]:
    """(the reference's base weights, its learned module of ``behaviour``): a cross-check."""
    ref = reference_dir()
    if ref is None:
        raise SystemExit("reference material not found (set MORF_DRAKE_REFERENCE)")
    ref = ref / "cpg_rbfn_framework"
    base = read_reference_job(ref / "RL_job_base.json").base_weights
    module = read_reference_job(ref / MODULE_SETUP[behaviour].reference_job).sensor_weights
    return base, np.asarray(module, dtype=float)


def _policies(args) -> dict[str, Path]:
    found: dict[str, Path] = {}
    if args.study_results:
        root = Path(args.study_results)
        for b in BEHAVIOUR_MEASURES:
            seed = best_seed(root, f"{b}_module") if args.seed == "best" else args.seed
            if seed is None:
                continue
            p = root / f"{b}_module" / f"seed_{seed}" / "policy_final.json"
            if p.is_file():
                found[b] = p
    for item in args.policy or []:
        b, _, path = item.partition("=")
        if b not in BEHAVIOUR_MEASURES or not path:
            raise SystemExit(
                f"--policy must be BEHAVIOUR=FILE with BEHAVIOUR in "
                f"{sorted(BEHAVIOUR_MEASURES)}, got {item!r}"
            )
        found[b] = resolve_policy_name(path)
    return found


def run(args) -> Path:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    policies = {} if args.reference else _policies(args)
    wanted = args.behaviours or list(BEHAVIOUR_MEASURES)
    missing = [] if args.reference else [b for b in wanted if b not in policies]
    if missing:
        raise SystemExit(f"no learned policy for {missing} (give --study-results or --policy)")
    trials = 1 if args.short else args.trials
    duration = 2.0 if args.short else args.duration
    # Each point's rows are written as soon as they are done (a stopped run keeps them).
    with (out / "generalisation.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for behaviour, field, values, _ in SWEEPS:
            if behaviour not in wanted or (args.fields and field not in args.fields):
                continue
            if args.reference:
                base, module = _reference_weights(behaviour)
            else:
                policy = read_policy(policies[behaviour])
                base, module = policy.base_weights, policy.modules[behaviour]
            for value in values[:2] if args.short else values:
                w.writerows(run_point(behaviour, field, value, base, module, trials, duration))
                f.flush()
                print(f"{behaviour} {field}={value:g}: done", flush=True)
    return report(out)


def _read(out: Path) -> list[dict]:
    with (out / "generalisation.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("value", "measure", "final_x"):
            r[k] = float(r[k])
    return rows


def report(out: Path) -> Path:
    """``generalisation.md`` and one figure per behaviour, from ``generalisation.csv``."""
    rows = _read(Path(out))
    lines = [
        "# E13 generalisation sweeps (Paper IV supplement S2)",
        "",
        "From `generalisation.csv` (one row per trial) by "
        "`python studies/e13_generalisation.py report DIR`. Mean ± SD over the trials "
        "of each point; the measure is the behaviour's own (pipe: distance along the pipe "
        "before falling off, m; wall: gap cleared, m; high: bars passed of 3; low / narrow: "
        "passed, 1 or 0).",
    ]
    for behaviour, field, _, published in SWEEPS:
        mine = [r for r in rows if r["behaviour"] == behaviour and r["field"] == field]
        if not mine:
            continue
        values = sorted({r["value"] for r in mine})
        lines += [
            "",
            f"## {behaviour}: {field} ({BEHAVIOUR_MEASURES[behaviour]})",
            "",
            f"Published: {published}.",
            "",
            "| value | base alone | base + module | failed runs (base, module) |",
            "|---|---|---|---|",
        ]
        for v in values:
            cells, failed = [], []
            for label in ("base", "module"):
                pts = [r for r in mine if r["value"] == v and r["label"] == label]
                m, sd, n = mean_sd([r["measure"] for r in pts])
                cells.append(format_mean_sd(m, sd, n, fmt=".3f"))
                failed.append(str(sum(r["status"] not in ("ok",) for r in pts)))
            lines.append(f"| {v:g} | {cells[0]} | {cells[1]} | {', '.join(failed)} |")
    for behaviour in BEHAVIOUR_MEASURES:
        _figure(rows, behaviour, Path(out))
    path = Path(out) / "generalisation.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def _figure(rows: list[dict], behaviour: str, out: Path) -> None:
    sweeps = [s for s in SWEEPS if s[0] == behaviour]
    sweeps = [
        s for s in sweeps if any(r["field"] == s[1] and r["behaviour"] == behaviour for r in rows)
    ]
    if not sweeps:
        return
    fig, axes = new_figure((6.0, 2.6 * len(sweeps)), len(sweeps))
    for ax, (_, field, _, published) in zip(axes, sweeps, strict=True):
        mine = [r for r in rows if r["behaviour"] == behaviour and r["field"] == field]
        values = sorted({r["value"] for r in mine})
        for label, colour in (("base", "0.5"), ("module", "C0")):
            stats = [
                mean_sd([r["measure"] for r in mine if r["value"] == v and r["label"] == label])
                for v in values
            ]
            m = np.array([s[0] for s in stats])
            sd = np.array([0.0 if math.isnan(s[1]) else s[1] for s in stats])
            ax.errorbar(
                values,
                m,
                yerr=sd,
                marker="o",
                color=colour,
                capsize=3,
                label="base alone" if label == "base" else "base + module",
            )
        ax.set_xlabel(field)
        ax.set_ylabel(BEHAVIOUR_MEASURES[behaviour])
        ax.set_title(f"{behaviour}: published {published}", fontsize=8)
        ax.legend(fontsize=7)
    save(tight(fig), out / f"generalisation_{behaviour}.png")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run the sweeps, then write the report")
    r.add_argument("--out", required=True)
    r.add_argument("--study-results", default="", help="an E13 study's results folder")
    r.add_argument(
        "--seed",
        type=seed_choice,
        default=1,
        help="the study run whose policy is swept (a seed, or 'best': per behaviour the run "
        "whose module scored highest in the study's evaluation, summary.csv)",
    )
    r.add_argument("--policy", action="append", help="BEHAVIOUR=policy file (repeatable)")
    r.add_argument("--behaviours", nargs="+", choices=sorted(BEHAVIOUR_MEASURES))
    r.add_argument("--fields", nargs="+", help="only these sweeps (environment fields)")
    r.add_argument(
        "--reference",
        action="store_true",
        help="the reference's learned modules and base (a cross-check of the environments)",
    )
    r.add_argument("--trials", type=int, default=10)
    r.add_argument("--short", action="store_true", help="2 values, 1 trial, 2 s roll-outs")
    r.add_argument(
        "--duration",
        type=float,
        default=None,
        help="trial length (s; default the behaviour's roll-out: 6, 6, 6, 14, 12 s)",
    )
    rep = sub.add_parser("report", help="the report and figures from a results folder")
    rep.add_argument("out")
    args = p.parse_args()
    path = run(args) if args.command == "run" else report(Path(args.out))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
