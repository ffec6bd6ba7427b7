"""E13 module combinations: which pairs of Paper IV's eight modules can run in parallel.

Paper IV (supplement S2) runs the base with its three primitive modules
(obstacle reflex, body posture = tilt, directional) and five advanced ones
(high, low, narrow, pipe, wall) and says which combinations work. Here each
pair is enabled on the base, in the environment of the pair's *judged*
module (the advanced one; for two advanced modules the first in
``pipe, wall, high, low, narrow`` order; for two primitives the first in
``obstacle, tilt, direction`` order), and the judged module's own measure
with the pair is compared with the judged module alone, over N trials
(seeds 0..N−1, CPG warm-up from the seed, as ``morf_drake.learning.module_eval``):

* measures: the advanced behaviours' (``BEHAVIOUR_MEASURES``: distance on
  the pipe, gap cleared, bars / ceiling / passage passed; higher is
  better), obstacle ``all_on`` (fraction of trials), tilt mean |roll| and
  direction final |heading error| (lower is better, so negated);
* a pair **works** when the judged module's mean measure with the pair is
  at least the one alone minus 10 % of its magnitude (and minus 0.02 in the
  measure's unit, for measures near 0), and no more trials fall or abort;
  it is **undecided** when both means are within 0.02 of 0 (the judged
  module achieves nothing in either arm, e.g. no passage in a short trial).

Where the directional module is paired with a module whose environment has
no target, a target is added straight ahead 3 m away, visible from the
start (keeping the heading: the combination, not steering, is tested).
Paper IV's verdicts (S2; pairs it does not report are "not reported"):

    python studies/e13_combinations.py run --policy pipe=P.json --policy wall=W.json ... \
        --out results/e13_combinations [--trials 10] [--pairs pipe+tilt low+obstacle]
    python studies/e13_combinations.py run --reference --out DIR   # the reference's weight sets
    python studies/e13_combinations.py report DIR                  # report.md from DIR

``run`` writes ``DIR/combinations.csv`` (one row per trial and arm) and the
report ``DIR/combinations.md`` (one line per pair: both means, the
verdict, Paper IV's verdict and its reason); ``--short``: 1 trial of 2 s;
``--duration``: trial length (s) instead of the judged module's roll-out.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import itertools
from pathlib import Path

import numpy as np

from morf_drake.build import build_scenario
from morf_drake.build_modules import ModuleSensing, module_scenario
from morf_drake.learning.module_eval import (
    BEHAVIOUR_MEASURES,
    MODULE_SETUP,
    trial_outcome,
    warmup_steps,
)
from morf_drake.monitor import RunAborted
from morf_drake.paths import reference_dir
from morf_drake.policy.files import read_policy, read_reference_job
from morf_drake.robots.scenes import TargetMarker, environment
from morf_drake.runner import Runner
from morf_drake.sample_stats import format_mean_sd, mean_sd
from morf_drake.study.store import best_seed, seed_choice

PRIMITIVE = ("obstacle", "tilt", "direction")
ADVANCED = ("pipe", "wall", "high", "low", "narrow")
MODULES = PRIMITIVE + ADVANCED
#: Paper IV S2's verdict and reason per pair (frozenset of two module names).
PUBLISHED: dict[frozenset, tuple[str, str]] = {
    frozenset(p): v
    for p, v in {
        ("obstacle", "tilt"): ("works", "Fig. 4: used in parallel on the course"),
        ("obstacle", "direction"): ("works", "Fig. 4: used in parallel on the course"),
        ("tilt", "direction"): ("works", "Fig. 4: used in parallel on the course"),
        ("high", "tilt"): ("works", "tilt 64 % lower on a 0.04 m height difference"),
        ("high", "direction"): ("works", "steers in any direction, turning slower"),
        ("high", "obstacle"): ("works", "obstacles up to 0.095 m (0.07 m without the reflex)"),
        ("low", "tilt"): ("fails", "no leg in ground contact in parts of the cycle"),
        ("low", "direction"): ("works", "steers in any direction, turning slower"),
        ("low", "obstacle"): ("fails", "the head sensor sees the ground (cutoff 0.115 m)"),
        ("narrow", "direction"): ("works", "steers with the base's turning speed"),
        ("narrow", "tilt"): ("fails", "leg configuration too different from the base's"),
        ("narrow", "obstacle"): ("fails", "leg configuration too different from the base's"),
        ("pipe", "tilt"): ("works", "pipe friction down to 0.01 with it"),
        ("pipe", "direction"): ("fails", "too unstable: falls off the pipe"),
        ("pipe", "obstacle"): ("fails", "too unstable: falls off the pipe"),
        ("wall", "tilt"): ("works", "77.9 % / 42 % longer gap with less friction"),
        ("wall", "direction"): ("fails", "could not be used together"),
        ("wall", "obstacle"): ("fails", "could not be used together"),
    }.items()
}
COLUMNS = ("pair", "judged", "other", "arm", "trial", "status", "score", "final_x")
#: Tolerance of "works": 10 % of the alone arm's magnitude, at least this (measure units).
ABS_TOLERANCE = 0.02


def judged_of(a: str, b: str) -> tuple[str, str]:
    """(judged module, the other) of a pair (see the module docstring)."""
    for group in (ADVANCED, PRIMITIVE):
        for m in group:
            if m in (a, b):
                return m, b if m == a else a
    raise ValueError(f"modules must be among {list(MODULES)}, got {a!r}, {b!r}")


def score(module: str, outcome: dict) -> float:
    """The judged module's measure, higher is better (see the module docstring)."""
    if module in BEHAVIOUR_MEASURES:
        return float(outcome[BEHAVIOUR_MEASURES[module]])
    if module == "obstacle":
        return float(outcome["all_on"])
    if module == "tilt":
        return -float(outcome["mean_abs_roll_deg"])
    return -float(outcome["final_abs_heading_error_deg"])


def pair_trials(judged, other, base, weights, trials, duration=None) -> list[dict]:
    """Trials of ``judged`` alone and with ``other`` (one Diagram, the other's weights 0 alone)."""
    envs = environment(MODULE_SETUP[judged].environment)
    if "direction" in (judged, other) and judged != "direction":
        envs = (*envs, TargetMarker(distance=3.0, angle=0.0, appear_time=0.0))
    mods = [judged, other]
    sc = module_scenario(duration or MODULE_SETUP[judged].duration, time_step=0.008)
    built = build_scenario(
        sc,
        scenes=envs,
        sensing=ModuleSensing(),
        modules=mods,
        base_weights=base,
        module_weights={m: np.asarray(weights[m], dtype=float) for m in mods},
    )
    runner = Runner(built)
    rows = []
    for seed in range(trials):
        ctrl = dataclasses.replace(sc.controller, warmup_steps=warmup_steps(seed))
        trial_sc = dataclasses.replace(sc, controller=ctrl, seed=seed)
        for arm in ("alone", "pair"):
            ctx = runner.restore()
            mctx = built.motor.GetMyMutableContextFromRoot(ctx)
            built.motor.set_base_weights(mctx, base)
            built.motor.set_module_weights(mctx, judged, weights[judged])
            other_w = weights[other] if arm == "pair" else np.zeros_like(weights[other])
            built.motor.set_module_weights(mctx, other, other_w)
            try:
                table, status = runner.simulate(trial_sc), "ok"
            except RunAborted as e:
                table, status = e.table, e.status.value
            out = trial_outcome(judged, table, built.scenes)
            rows.append(
                {
                    "pair": f"{judged}+{other}",
                    "judged": judged,
                    "other": other,
                    "arm": arm,
                    "trial": seed,
                    "status": status,
                    "score": score(judged, out),
                    "final_x": out["final_x"],
                }
            )
    return rows


def verdict(alone: list[float], pair: list[float], fails: tuple[int, int]) -> str:
    """``works``, ``fails`` or ``undecided`` (see the module docstring).

    ``undecided``: the judged module achieves nothing alone and nothing with
    the pair (both means within the absolute tolerance of 0, e.g. no passage
    completed in either arm): the measure cannot tell.
    """
    a, p = float(np.mean(alone)), float(np.mean(pair))
    if abs(a) < ABS_TOLERANCE and abs(p) < ABS_TOLERANCE and fails[1] <= fails[0]:
        return "undecided"
    tol = max(0.1 * abs(a), ABS_TOLERANCE)
    return "works" if p >= a - tol and fails[1] <= fails[0] else "fails"


def _weights(args) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    if args.reference:
        ref = reference_dir()
        if ref is None:
            raise SystemExit("reference material not found (set MORF_DRAKE_REFERENCE)")
        ref = ref / "cpg_rbfn_framework"
        base = read_reference_job(ref / "RL_job_base.json").base_weights
        mods = {
            m: np.asarray(read_reference_job(ref / MODULE_SETUP[m].reference_job).sensor_weights)
            for m in MODULES
        }
        return base, mods
    base, mods = None, {}
    items = list(args.policy or [])
    if args.study_results:
        root = Path(args.study_results)
        for m in MODULES:
            seed = best_seed(root, f"{m}_module") if args.seed == "best" else args.seed
            path = root / f"{m}_module" / f"seed_{seed}" / "policy_final.json"
            if seed is not None and path.is_file():
                items.insert(0, f"{m}={path}")
    for item in items:
        m, _, path = item.partition("=")
        if m not in MODULES or not path:
            raise SystemExit(f"--policy must be MODULE=FILE, MODULE in {list(MODULES)}: {item!r}")
        pol = read_policy(path)
        if base is not None and not np.array_equal(pol.base_weights, base):
            raise SystemExit(f"{path}: its base weights are not the other policies' base")
        base = pol.base_weights if base is None else base
        mods[m] = pol.modules[m]
    if base is None:
        raise SystemExit("give --study-results, --policy MODULE=FILE (repeatable) or --reference")
    return base, mods


def run(args) -> Path:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base, weights = _weights(args)
    pairs = [tuple(p.split("+")) for p in args.pairs] if args.pairs else None
    if pairs is None:
        pairs = [p for p in itertools.combinations(MODULES, 2) if all(m in weights for m in p)]
    trials = 1 if args.short else args.trials
    # Each pair's rows are written as soon as they are done (a stopped run keeps them).
    with (out / "combinations.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for a, b in pairs:
            judged, other = judged_of(a, b)
            duration = 2.0 if args.short else args.duration
            w.writerows(pair_trials(judged, other, base, weights, trials, duration))
            f.flush()
            print(f"{judged}+{other}: done", flush=True)
    return report(out)


def report(out: Path) -> Path:
    """``combinations.md`` from ``combinations.csv``: one line per pair, ours beside Paper IV's."""
    with (Path(out) / "combinations.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    lines = [
        "# E13 module combinations (Paper IV supplement S2)",
        "",
        "From `combinations.csv` by `python studies/e13_combinations.py report DIR`. The judged "
        "module's measure (higher is better; tilt and direction negated) alone and with the "
        "other module enabled, mean ± SD over the trials; *works*: with the pair at least the "
        f"alone mean − max(10 % of it, {ABS_TOLERANCE}), and no more failed trials; "
        f"*undecided*: both means within {ABS_TOLERANCE} of 0 (the measure cannot tell).",
        "",
        "| pair | judged measure | alone | with the pair | failed (alone, pair) | ours | "
        "Paper IV | Paper IV's reason |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for pair in dict.fromkeys(r["pair"] for r in rows):
        mine = [r for r in rows if r["pair"] == pair]
        judged, other = mine[0]["judged"], mine[0]["other"]
        arms = {a: [float(r["score"]) for r in mine if r["arm"] == a] for a in ("alone", "pair")}
        fails = tuple(
            sum(r["status"] != "ok" for r in mine if r["arm"] == a) for a in ("alone", "pair")
        )
        cells = [format_mean_sd(*mean_sd(arms[a]), fmt=".3f") for a in ("alone", "pair")]
        pub, why = PUBLISHED.get(frozenset((judged, other)), ("not reported", ""))
        measure = BEHAVIOUR_MEASURES.get(
            judged, {"obstacle": "all_on", "tilt": "−|roll|°"}.get(judged, "−|heading error|°")
        )
        lines.append(
            f"| {pair} | {measure} | {cells[0]} | {cells[1]} | {fails[0]}, {fails[1]} | "
            f"{verdict(arms['alone'], arms['pair'], fails)} | {pub} | {why} |"
        )
    path = Path(out) / "combinations.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run the pairs, then write the report")
    r.add_argument("--out", required=True)
    r.add_argument("--policy", action="append", help="MODULE=policy file (repeatable)")
    r.add_argument(
        "--study-results",
        help="an E13 study's results folder: its advanced modules' policy_final.json",
    )
    r.add_argument(
        "--seed",
        type=seed_choice,
        default="best",
        help="with --study-results: the run per module (a seed, or 'best': the run whose "
        "module scored highest in the study's evaluation; default best)",
    )
    r.add_argument("--reference", action="store_true", help="the reference's weight sets")
    r.add_argument("--pairs", nargs="+", help="pairs as A+B (default: every pair)")
    r.add_argument("--trials", type=int, default=10)
    r.add_argument("--short", action="store_true", help="1 trial of 2 s per arm")
    r.add_argument("--duration", type=float, default=None, help="trial length (s)")
    rep = sub.add_parser("report", help="the report from a results folder")
    rep.add_argument("out")
    args = p.parse_args()
    path = run(args) if args.command == "run" else report(Path(args.out))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
