"""Learning trials: one PIBB learning run per condition × seed of a learning study, evaluated.

A learning-study file (``studies/e8_encodings.yaml``; the schema is
:class:`morf_drake.study.spec.LearningStudy`)::

    id: E8
    description: ...
    task: base_walking            # a task file or a bundled task
    set: [pibb.iterations=100]    # overrides for every condition
    seeds: [1, 2, 3]              # the task seed of each repetition
    conditions:
      - {name: indirect, set: [encoding=indirect]}
      - {name: cpg_only, set: [encoding=cpg_only, "initial.cpg_only=[0, 0, 0, 0, 2.06, -0.04]"]}
    evaluate_time_step: 0.004     # plant step of the evaluation roll-outs (s)
    reach_condition: ""           # E9: iterations each condition needs to reach
                                  # this condition's final reward
    final_window: 10              # "final" = mean over the last 10 iterations
    reference_policy: "reference:cpg_rbfn_framework/RL_job_base.json"
                                  # evaluated beside the runs (same reward and step)
    reference_logs: true          # draw the original learning logs' curves
    published: "..."              # the published outcome, quoted in the report

A learning trial is parallel inside (its roll-outs run on the executors of
``learn``), so the trials of a study run one after the other.
``run_learning_study`` runs every (condition, seed) into
``OUT/<condition>/seed_<s>`` (resuming a run that has a checkpoint; a finished
run with the same resolved task runs no iteration), then evaluates each run's
best policy (``policy.json``) in one roll-out at ``evaluate_time_step`` and
writes (:func:`write_study_report`) ``OUT/summary.csv`` (one row per run),
``OUT/curves.csv`` (per condition, quantity and iteration: the mean and sample
SD over the seeds of the iteration's mean roll-out value),
``OUT/learning_curves.png`` (every condition's mean ± SD curves),
``OUT/<condition>/learning_curve.png`` / ``sub_rewards.png`` and
``OUT/report.md`` (:func:`morf_drake.study.report.write_learning_report`).
"""

import argparse
import json
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from morf_drake.build import build_scenario
from morf_drake.learning.figures import per_iteration
from morf_drake.learning.rewards import gait_metrics, get_reward
from morf_drake.learning.rollout import simulate_rollout
from morf_drake.learning.table import LEARNING_CSV, read_learning_csv
from morf_drake.learning.task import (
    apply_task_overrides,
    dump_task,
    load_task,
    resolve_initial_policy,
    rollout_scenario,
)
from morf_drake.learning.train import CHECKPOINT, learn
from morf_drake.paths import reference_dir
from morf_drake.policy.files import policy_from_reference, read_policy, write_policy
from morf_drake.study.report import write_learning_report
from morf_drake.study.spec import (
    LearningCondition,
    LearningStudy,
    LearningStudyError,
    load_learning_study,
    select_conditions,
)
from morf_drake.study.statistics import nanmean, pooled_cot
from morf_drake.study.store import write_curves_csv, write_summary_csv


def condition_task(study: LearningStudy, condition: LearningCondition, seed: int, extra=()):
    """The learning task of one trial: the study's task with its ``set``, the condition's
    ``set``, ``extra`` overrides and ``seed``; paths relative to the study file."""
    task_ref = study.task
    if study.base_dir and not Path(task_ref).is_absolute() and "/" in task_ref:
        task_ref = str(Path(study.base_dir) / task_ref)
    overrides = [*study.set, *condition.set, *extra, f"seed={seed}"]
    task = load_task(task_ref, overrides)
    if task.initial.policy and not Path(task.initial.policy).is_absolute():
        if not task.initial.policy.startswith("reference:"):
            task.initial.policy = str(Path(study.base_dir) / task.initial.policy)
    return task


def evaluate_policy(task, policy_path, time_step: float) -> dict:
    """One roll-out of ``policy_path`` at ``time_step``: reward, distances, speed, CoT."""
    sets = [*task.rollout.set, f"robot.time_step={time_step!r}"]
    t = apply_task_overrides(task, [f"rollout.set={sets!r}"])
    built = build_scenario(rollout_scenario(t))
    table, status, _ = simulate_rollout(built, read_policy(policy_path).base_weights, t.seed)
    settings = t.reward.settings()
    out = dict(get_reward(t.reward.name)(table, settings))
    out.update(gait_metrics(table, settings.start, built.robot.total_mass))
    after_release = get_reward(t.reward.name)(table, replace(settings, start=t.rollout.hold_time))
    out["distance_after_release"] = after_release["distance"]
    out["status"] = status
    return out


def reference_log_curves() -> list[tuple[np.ndarray, np.ndarray]]:
    """(iterations, mean reward) of the original learning logs, when the reference is present."""
    ref = reference_dir()
    folder = ref / "cpg_rbfn_framework" / "learning_logs" if ref else None
    curves = []
    for p in sorted(folder.glob("locomotion_run*.tsv")) if folder and folder.is_dir() else []:
        data = np.genfromtxt(p, names=True, delimiter="\t")
        curves.append((data["iteration"], data["fitness_arr_avg"]))
    return curves


def run_summary(run_dir, final_window: int = 10) -> dict:
    """The numbers of one learning run, from its ``learning.csv`` alone.

    ``final_reward``: the mean over the last ``final_window`` iterations (or all,
    when fewer ran) of the iteration's mean roll-out reward; ``final_speed``,
    ``final_distance``: the mean over the roll-outs of those iterations;
    ``final_cot``: their :func:`pooled_cot`;
    ``last_mean_reward``: the last iteration's mean reward; ``best_reward`` and
    ``best_iteration``: the best roll-out (the one ``policy.json`` holds);
    ``failed_rollouts``: roll-outs whose status is ``failed``.
    """
    table = read_learning_csv(Path(run_dir) / LEARNING_CSV)
    if "reward" not in table:
        raise LearningStudyError(f"{Path(run_dir) / LEARNING_CSV}: no roll-outs")
    its, mean = per_iteration(table, "reward")
    w = max(1, min(int(final_window), len(its)))
    in_window = np.isin(table["iteration"].astype(int), its[-w:])
    best = int(np.argmax(table["reward"]))
    row = {
        "iterations": len(its),
        "final_window": w,
        "final_reward": float(np.mean(mean[-w:])),
        "last_mean_reward": float(mean[-1]),
        "best_reward": float(table["reward"][best]),
        "best_iteration": int(table["iteration"][best]),
    }
    for name in ("speed", "distance"):
        if name in table:
            row[f"final_{name}"] = nanmean(table[name][in_window])
    if all(c in table for c in ("power", "speed", "cot")):
        row["final_cot"] = pooled_cot(*(table[c][in_window] for c in ("power", "speed", "cot")))
    if "status" in table:
        row["failed_rollouts"] = int(np.sum(table["status"] == "failed"))
    return row


def run_timing(run_dir) -> dict:
    """The learning and timing figures of one run folder (``learning.csv``, ``task.yaml``).

    ``iterations`` (iterations in ``learning.csv``) of ``planned`` (the task's,
    the baseline included), ``rollouts``, ``rollout_duration`` (s),
    ``simulated_min`` (roll-outs × duration), ``rollout_wall_min`` (the sum of
    the roll-outs' own wall times: each worker's Diagram build, its first
    roll-out, included), ``ratio`` (simulated over that sum: the simulation
    speed of one worker process) and, when the run's ``checkpoint.json`` holds
    it, ``elapsed_min`` (the run's wall time, resumes summed) and
    ``elapsed_ratio``; ``workers`` from ``provenance.json`` when present
    (a finished run). ``module`` is the task's ("" for the base pattern).
    """
    run_dir = Path(run_dir)
    table = read_learning_csv(run_dir / LEARNING_CSV)
    if "wall_time" not in table or not len(table["wall_time"]):
        raise LearningStudyError(f"{run_dir / LEARNING_CSV}: no roll-outs with a wall_time")
    task = yaml.safe_load((run_dir / "task.yaml").read_text())
    pibb = task.get("pibb", {})
    duration = float(task["rollout"]["duration"])
    n = len(table["wall_time"])
    wall = float(np.sum(table["wall_time"]))
    out = {
        "run": run_dir.name,
        "module": (task.get("module") or {}).get("name", ""),
        "iterations": len(per_iteration(table, "wall_time")[0]),
        "planned": int(pibb.get("iterations", 0)) + (1 if pibb.get("baseline", True) else 0),
        "rollouts": n,
        "rollout_duration": duration,
        "simulated_min": n * duration / 60.0,
        "rollout_wall_min": wall / 60.0,
        "ratio": n * duration / wall if wall > 0 else float("nan"),
    }
    if (run_dir / CHECKPOINT).is_file():
        elapsed = json.loads((run_dir / CHECKPOINT).read_text()).get("wall_time")
        if elapsed:
            out["elapsed_min"] = float(elapsed) / 60.0
            out["elapsed_ratio"] = n * duration / float(elapsed)
    if (run_dir / "provenance.json").is_file():
        out["workers"] = json.loads((run_dir / "provenance.json").read_text()).get("workers")
    return out


#: Per-iteration quantities of learning.csv drawn and tabled over repetitions
#: (mean over an iteration's roll-outs, then mean ± SD over the seeds).
CURVE_QUANTITIES = ("reward", "distance", "speed", "cot")


def study_curves(run_dirs: list[Path]) -> dict[str, list[np.ndarray]]:
    """Per quantity (``CURVE_QUANTITIES`` and every ``w_`` sub-reward): one curve per run.

    Each curve holds the iteration's mean roll-out value; for CoT the
    iteration's :func:`pooled_cot`.
    """
    tables = [read_learning_csv(Path(d) / LEARNING_CSV) for d in run_dirs]
    names = [q for q in CURVE_QUANTITIES if all(q in t for t in tables)]
    names += [c for c in tables[0] if c.startswith("w_") and all(c in t for t in tables)]
    out = {q: [per_iteration(t, q, nanmean)[1] for t in tables] for q in names}
    if "cot" in out and all("power" in t for t in tables):
        out["cot"] = [_pooled_cot_curve(t) for t in tables]
    return out


def _pooled_cot_curve(table) -> np.ndarray:
    it = table["iteration"].astype(int)
    return np.array(
        [
            pooled_cot(table["power"][it == i], table["speed"][it == i], table["cot"][it == i])
            for i in np.unique(it)
        ]
    )


def trial_row(
    study: LearningStudy,
    condition: str,
    seed: int,
    run_dir: Path,
    task,
    iterations_run_now: int,
    evaluate: bool,
    task_matches_study: bool | None = None,
) -> dict:
    """The ``summary.csv`` row of one learning trial (the run in ``run_dir`` of ``task``).

    :func:`run_summary`, the iterations this command ran, the roll-outs per
    iteration and their duration, whether the run's task is the study's
    (when asked) and, with ``evaluate``, the best policy's evaluation
    (``eval_*``, :func:`evaluate_policy`).
    """
    row = {
        "condition": condition,
        "seed": seed,
        **run_summary(run_dir, study.final_window),
        "iterations_run_now": iterations_run_now,
        "rollouts_per_iteration": task.pibb.rollouts,
        "rollout_duration": task.rollout.duration,
    }
    if task_matches_study is not None:
        row["task_matches_study"] = task_matches_study
    if evaluate:
        ev = evaluate_policy(task, run_dir / "policy.json", study.evaluate_time_step)
        row.update({f"eval_{k}": v for k, v in ev.items() if k != "status"})
        row["eval_status"] = ev["status"]
    return row


def run_learning_study(
    path,
    out_dir,
    *,
    workers=None,
    dask_local: int = 0,
    scheduler: str = "",
    overrides=(),
    seeds=None,
    conditions=None,
    progress: bool = True,
    evaluate: bool = True,
) -> Path:
    """Run (or resume) every condition × seed of the study file ``path`` into ``out_dir``.

    A run folder that holds a checkpoint is resumed (``learn`` refuses it when
    its task differs: the folder of an earlier run is reused only with the
    same resolved task); a finished one runs no iteration. ``conditions``:
    only these condition names (default all). Returns ``out_dir``.
    """
    study = load_learning_study(path)
    if seeds is not None:
        study.seeds = list(seeds)
    if conditions is not None:
        select_conditions(study, conditions)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for cond in study.conditions:
        for seed in study.seeds:
            task = condition_task(study, cond, seed, overrides)
            run_dir = out_dir / cond.name / f"seed_{seed}"
            if progress:
                print(f"{study.id or 'study'}: {cond.name}, seed {seed} → {run_dir}", flush=True)
            outcome = learn(
                task,
                run_dir,
                workers=workers,
                dask_local=dask_local,
                scheduler=scheduler,
                resume=(run_dir / CHECKPOINT).is_file(),
                progress=progress,
            )
            ran = outcome.rollouts_run // task.pibb.rollouts
            rows.append(trial_row(study, cond.name, seed, run_dir, task, ran, evaluate))
    reference = None
    if evaluate and study.reference_policy:
        reference = evaluate_reference(study, overrides)
    write_study_report(study, out_dir, rows, reference)
    return out_dir


def report_learning_study(
    path,
    out_dir,
    *,
    overrides=(),
    conditions=None,
    evaluate: bool = True,
    progress: bool = True,
) -> Path:
    """Evaluate and report the runs already in ``out_dir``; runs no learning iteration.

    Every ``OUT/<condition>/seed_<s>/learning.csv`` of the study's conditions is
    taken, whatever its seeds and however many iterations it holds (a partial
    run is reported as such: its iteration count is in the tables and the
    seed-mean curves stop at the shortest run). Each run is evaluated with its
    own ``task.yaml``; ``task_matches_study`` in ``summary.csv`` says whether
    that is the task the study file gives its condition and seed.
    ``conditions``: only these condition names (default all).
    """
    study = load_learning_study(path)
    if conditions is not None:
        select_conditions(study, conditions)
    out_dir = Path(out_dir)
    rows = []
    for cond in study.conditions:
        folders = sorted(
            (int(d.name.split("_", 1)[1]), d)
            for d in (out_dir / cond.name).glob("seed_*")
            if d.name.split("_", 1)[1].isdigit() and (d / LEARNING_CSV).is_file()
        )
        for seed, run_dir in folders:
            if progress:
                print(f"{study.id or 'study'}: {cond.name}, seed {seed}: {run_dir}", flush=True)
            task = load_task(run_dir / "task.yaml")
            expected = condition_task(study, cond, seed, overrides)
            same = dump_task(task) == dump_task(expected)
            row = trial_row(study, cond.name, seed, run_dir, task, 0, evaluate, same)
            rows.append(row)
    if not rows:
        raise LearningStudyError(f"{out_dir}: no <condition>/seed_<s>/learning.csv of {study.id}")
    seeds = sorted({r["seed"] for r in rows})
    study.seeds = seeds
    reference = None
    if evaluate and study.reference_policy:
        reference = evaluate_reference(study, overrides)
    write_study_report(study, out_dir, rows, reference)
    return out_dir


def evaluate_reference(study: LearningStudy, overrides) -> dict | None:
    """The study's reference policy evaluated like the runs; None when its file is absent."""
    task = condition_task(study, study.conditions[0], study.seeds[0], overrides)
    task.initial.policy = study.reference_policy
    path = resolve_initial_policy(task)
    if not path.is_file():
        return None
    with tempfile.TemporaryDirectory() as d:
        pol = write_policy(Path(d) / "reference.json", policy_from_reference(path))
        if task.encoding != "indirect":
            task = apply_task_overrides(task, ["encoding=indirect"])
        ev = evaluate_policy(task, pol, study.evaluate_time_step)
    ev["path"] = path.name
    return ev


def write_study_report(
    study: LearningStudy, out_dir, rows: list[dict], reference: dict | None = None
) -> None:
    """``summary.csv``, ``curves.csv``, ``report.md`` and the figures from the runs' rows.

    ``rows``: one dict per run (``condition``, ``seed``, the keys of
    :func:`run_summary`, optionally ``eval_*``); the learning curves are read
    from ``OUT/<condition>/seed_<s>/learning.csv``.
    """
    out_dir = Path(out_dir)
    write_summary_csv(out_dir / "summary.csv", rows)
    conds = [c.name for c in study.conditions if any(r["condition"] == c.name for r in rows)]
    run_dirs = {
        c: [out_dir / c / f"seed_{r['seed']}" for r in rows if r["condition"] == c] for c in conds
    }
    curves = {c: study_curves(d) for c, d in run_dirs.items()}
    write_curves_csv(out_dir / "curves.csv", curves)
    logs = reference_log_curves() if study.reference_logs else []
    write_learning_report(study, out_dir, rows, curves, reference, logs)


def main(argv=None) -> int:
    """``python -m morf_drake.study.learning report STUDY --out DIR [--conditions NAME ...]``.

    Reports the runs already in ``DIR`` (no learning); exit status 2 on a bad
    study file or option (one line on stderr).
    """
    p = argparse.ArgumentParser(prog="python -m morf_drake.study.learning")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("report", help="evaluate and report the runs in --out (no learning)")
    r.add_argument("study", help="a learning-study file")
    r.add_argument("--out", required=True, help="the study's output folder")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    r.add_argument("--no-evaluate", action="store_true", help="skip the evaluation roll-outs")
    r.add_argument(
        "--conditions",
        nargs="+",
        metavar="NAME",
        help="report only these conditions (default: every condition)",
    )
    args = p.parse_args(argv)
    try:
        if args.conditions is not None:
            select_conditions(load_learning_study(args.study), args.conditions, "--conditions")
        out = report_learning_study(
            args.study,
            args.out,
            overrides=args.set,
            conditions=args.conditions,
            evaluate=not args.no_evaluate,
        )
    except (LearningStudyError, FileNotFoundError) as e:
        print(f"{p.prog}: error: {e}", file=sys.stderr, flush=True)
        return 2
    print(f"wrote {out}/summary.csv, curves.csv, report.md and the figures")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
