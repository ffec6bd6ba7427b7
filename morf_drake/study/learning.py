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
    published_rows: [...]         # "published vs ours" rows over summary.csv

A condition may learn its own task (``{name: tilt_module, task: tilt_module}``,
E10, E11); a task that learns a sub-behaviour module is judged by the module
protocol instead (:mod:`morf_drake.study.module_trials`; the study's
``evaluate_trials``, ``evaluate_policy_file``, ``evaluate_random_heights``,
``evaluate_height``).

A learning trial is parallel inside (its roll-outs run on the executors of
``learn``), so the trials of a study run one after the other.
``run_learning_study`` runs every (condition, seed) into
``OUT/<condition>/seed_<s>`` (resuming a run that has a checkpoint; a finished
run with the same resolved task runs no iteration), then evaluates each run's
policy (``evaluate_policy_file``, default the best roll-out's ``policy.json``)
in one roll-out at ``evaluate_time_step`` (module runs: over trials of the base
alone and of base + module, every trial in ``OUT/trials.csv``) and
writes (:func:`write_study_report`) ``OUT/summary.csv`` (one row per run),
``OUT/curves.csv`` (per condition, quantity and iteration: the mean and sample
SD over the seeds of the iteration's mean roll-out value),
``OUT/learning_curves.png`` (every condition's mean ± SD curves),
``OUT/<condition>/learning_curve.png`` / ``sub_rewards.png`` and
``OUT/report.md`` (:func:`morf_drake.study.report.write_learning_report`).
"""

import argparse
import json
import math
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from morf_drake import executors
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
from morf_drake.policy.names import bundled_policies
from morf_drake.study.module_trials import (
    evaluate_modules,
    is_module_task,
    module_setup,
    summary_columns,
    trial_table_rows,
)
from morf_drake.study.report import splice_generated, write_learning_report
from morf_drake.study.spec import (
    LearningCondition,
    LearningStudy,
    LearningStudyError,
    load_learning_study,
    select_conditions,
)
from morf_drake.study.statistics import nanmean, pooled_cot
from morf_drake.study.store import write_curves_csv, write_summary_csv, write_trials_csv


def condition_task(study: LearningStudy, condition: LearningCondition, seed: int, extra=()):
    """The learning task of one trial: the condition's task (default the study's) with the
    study's ``set``, the condition's ``set``, ``extra`` overrides and ``seed``; paths
    relative to the study file (a bundled policy's name, e.g. ``initial.policy=
    base_walking_semi_indirect_s1``, stays a name), and so is a ``module.base_policy``
    file the study's or the condition's ``set`` gives (E14's modules on a learned base)."""
    task_ref = condition.task or study.task
    if study.base_dir and not Path(task_ref).is_absolute() and "/" in task_ref:
        task_ref = str(Path(study.base_dir) / task_ref)
    own = [_study_relative_base_policy(study, item) for item in [*study.set, *condition.set]]
    overrides = [*own, *extra, f"seed={seed}"]
    task = load_task(task_ref, overrides)
    name = task.initial.policy
    if name and not Path(name).is_absolute() and name not in bundled_policies():
        if not name.startswith("reference:"):
            task.initial.policy = str(Path(study.base_dir) / name)
    return task


def _study_relative_base_policy(study: LearningStudy, item: str) -> str:
    """``item`` with a relative ``module.base_policy`` file made relative to the study file."""
    key, sep, value = item.partition("=")
    if key.strip() != "module.base_policy" or not sep or not study.base_dir:
        return item
    value = value.strip()
    if "/" not in value or Path(value).is_absolute() or value.startswith("reference:"):
        return item
    return f"module.base_policy={Path(study.base_dir) / value}"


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
#: The modules' outcome columns of learning.csv, tabled like them when every run has them
#: (``all_on``: the fraction of the iteration's roll-outs with all feet on the plate).
OUTCOME_QUANTITIES = ("all_on", "mean_abs_roll_deg", "final_abs_heading_error_deg")
#: The advanced behaviours' success measures in learning.csv (E13), tabled the same way.
OUTCOME_QUANTITIES += ("distance_on_pipe", "gap_cleared", "passed")


def study_curves(run_dirs: list[Path]) -> dict[str, list[np.ndarray]]:
    """Per quantity (``CURVE_QUANTITIES``, ``OUTCOME_QUANTITIES`` and every ``w_``
    sub-reward): one curve per run.

    Each curve holds the iteration's mean roll-out value; for CoT the
    iteration's :func:`pooled_cot`.
    """
    tables = [read_learning_csv(Path(d) / LEARNING_CSV) for d in run_dirs]
    names = [q for q in CURVE_QUANTITIES + OUTCOME_QUANTITIES if all(q in t for t in tables)]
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
    (when asked) and, with ``evaluate``, the policy's evaluation (``eval_*``,
    :func:`evaluate_policy`) unless the task learns a module (those runs are
    evaluated together: :func:`evaluate_module_runs`).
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
    if evaluate and not is_module_task(task):
        ev = evaluate_policy(task, run_dir / study.evaluate_policy_file, study.evaluate_time_step)
        row.update({f"eval_{k}": v for k, v in ev.items() if k != "status"})
        row["eval_status"] = ev["status"]
    return row


def evaluate_module_runs(
    study: LearningStudy,
    runs: list[tuple[dict, object, Path]],
    *,
    workers=None,
    progress: bool = True,
) -> list[dict]:
    """Judge every module run of ``runs`` by the module protocol; returns the trial rows.

    ``runs``: (summary row, task, run folder) per learning trial; the rows of
    module tasks get :func:`~morf_drake.study.module_trials.summary_columns`
    (``eval_*``). All module runs are judged together, so that base-alone
    trials are shared between runs with the same base, environment and
    heights. Returns the ``trials.csv`` rows (one per run, arm and trial).
    """
    module_runs = [(row, task, d) for row, task, d in runs if is_module_task(task)]
    if not module_runs:
        return []
    height = None if math.isnan(study.evaluate_height) else study.evaluate_height
    duration = None if math.isnan(study.evaluate_duration) else study.evaluate_duration
    sweep = list(study.evaluate_heights) or [None]
    trials = []
    for k, trial_height in enumerate(sweep):
        trials += _evaluate_module_runs_at(
            study, module_runs, height, duration, trial_height, k == 0, workers, progress
        )
    return trials


def _evaluate_module_runs_at(
    study, module_runs, height, duration, trial_height, summarise_rows, workers, progress
) -> list[dict]:
    """The module trials of ``module_runs`` with every trial at ``trial_height`` (None: the
    environment as built at ``height``); ``duration``: each trial's length (None: the
    task's); ``summarise_rows``: write the runs' ``eval_*``."""
    setups = [
        module_setup(
            task,
            d / study.evaluate_policy_file,
            time_step=study.evaluate_time_step,
            height=height,
            duration=duration,
        )
        for _, task, d in module_runs
    ]

    def on_trial(i: int, label: str, r: dict) -> None:
        if progress:
            row = module_runs[i][0]
            fields = {k: v for k, v in r.items() if k not in ("wall", "seed")}
            print(
                f"{study.id or 'study'}: {row['condition']}, seed {row['seed']}: trial "
                f"{r['seed']} {label:6s} wall {r['wall']:5.1f} s {fields}",
                flush=True,
            )

    results = evaluate_modules(
        setups,
        study.evaluate_trials,
        random=study.evaluate_random_heights,
        workers=workers,
        on_trial=on_trial,
        height=trial_height,
    )
    trials = []
    for (row, task, _), st, res in zip(module_runs, setups, results, strict=True):
        if summarise_rows:
            row["eval_policy"] = study.evaluate_policy_file
            row["eval_policy_iteration"] = st["policy_iteration"]
            row["eval_time_step"] = st["time_step"]
            row.update(summary_columns(task.module.name, res))
            if trial_height is not None:
                row["eval_height"] = trial_height
        trials += trial_table_rows(row["condition"], row["seed"], res, st["height"])
    return trials


def _evaluate_and_report(study, out_dir: Path, runs, overrides, evaluate, workers, progress):
    """The module trials of ``runs`` (rows, tasks, folders), the reference, ``report.md``."""
    trials = []
    if evaluate:
        trials = evaluate_module_runs(study, runs, workers=workers, progress=progress)
    reference = None
    if evaluate and study.reference_policy:
        reference = evaluate_reference(study, overrides)
    write_study_report(study, out_dir, [r for r, _, _ in runs], reference, trials)
    return out_dir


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
    evaluate_trials: int | None = None,
) -> Path:
    """Run (or resume) every condition × seed of the study file ``path`` into ``out_dir``.

    A run folder that holds a checkpoint is resumed (``learn`` refuses it when
    its task differs: the folder of an earlier run is reused only with the
    same resolved task); a finished one runs no iteration. ``conditions``:
    only these condition names (default all); ``evaluate_trials``: trials of each
    module evaluation instead of the study's. Returns ``out_dir``.
    """
    study = load_learning_study(path)
    if seeds is not None:
        study.seeds = list(seeds)
    if evaluate_trials is not None:
        study.evaluate_trials = int(evaluate_trials)
    if conditions is not None:
        select_conditions(study, conditions)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    runs = []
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
            if outcome.interrupted:
                # Ctrl-C or SIGTERM stop the study, not only this run (whose
                # checkpoint keeps its finished iterations).
                if outcome.stopped_by == "SIGTERM":
                    raise executors.Terminated(f"{run_dir}: terminated")
                raise KeyboardInterrupt(str(run_dir))
            ran = outcome.rollouts_run // task.pibb.rollouts
            row = trial_row(study, cond.name, seed, run_dir, task, ran, evaluate)
            runs.append((row, task, run_dir))
    return _evaluate_and_report(study, out_dir, runs, overrides, evaluate, workers, progress)


def report_learning_study(
    path,
    out_dir,
    *,
    overrides=(),
    conditions=None,
    evaluate: bool = True,
    progress: bool = True,
    workers=None,
) -> Path:
    """Evaluate and report the runs already in ``out_dir``; runs no learning iteration.

    Every ``OUT/<condition>/seed_<s>/learning.csv`` of the study's conditions is
    taken, whatever its seeds and however many iterations it holds (a partial
    run is reported as such: its iteration count is in the tables and the
    seed-mean curves stop at the shortest run). Each run is evaluated with its
    own ``task.yaml``; ``task_matches_study`` in ``summary.csv`` says whether
    that is the task the study file gives its condition and seed.
    ``conditions``: only these condition names (default all); ``workers``: processes for
    the module trials (default serial).
    """
    study = load_learning_study(path)
    if conditions is not None:
        select_conditions(study, conditions)
    out_dir = Path(out_dir)
    runs = []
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
            runs.append((row, task, run_dir))
    rows = [r for r, _, _ in runs]
    if not rows:
        raise LearningStudyError(f"{out_dir}: no <condition>/seed_<s>/learning.csv of {study.id}")
    seeds = sorted({r["seed"] for r in rows})
    study.seeds = seeds
    return _evaluate_and_report(study, out_dir, runs, overrides, evaluate, workers, progress)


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
    study: LearningStudy,
    out_dir,
    rows: list[dict],
    reference: dict | None = None,
    trials: list[dict] | None = None,
) -> None:
    """``summary.csv``, ``curves.csv``, ``report.md`` and the figures from the runs' rows.

    ``rows``: one dict per run (``condition``, ``seed``, the keys of
    :func:`run_summary`, optionally ``eval_*``); the learning curves are read
    from ``OUT/<condition>/seed_<s>/learning.csv``; ``trials``: the module
    trials' rows, written to ``trials.csv`` (none: no file).
    """
    out_dir = Path(out_dir)
    write_summary_csv(out_dir / "summary.csv", rows)
    if trials:
        write_trials_csv(out_dir / "trials.csv", trials)
    conds = [c.name for c in study.conditions if any(r["condition"] == c.name for r in rows)]
    run_dirs = {
        c: [out_dir / c / f"seed_{r['seed']}" for r in rows if r["condition"] == c] for c in conds
    }
    curves = {c: study_curves(d) for c, d in run_dirs.items()}
    write_curves_csv(out_dir / "curves.csv", curves)
    logs = reference_log_curves() if study.reference_logs else []
    write_learning_report(study, out_dir, rows, curves, reference, logs, trials)


def main(argv=None) -> int:
    """``python -m morf_drake.study.learning report STUDY --out DIR [--conditions NAME ...]
    [--into FILE NAME]``.

    Reports the runs already in ``DIR`` (no learning; ``--into``: the report, less its
    title, also replaces FILE's ``generated:NAME`` block, :func:`splice_generated`);
    exit status 2 on a bad study file or option (one line on stderr).
    """
    p = argparse.ArgumentParser(prog="python -m morf_drake.study.learning")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("report", help="evaluate and report the runs in --out (no learning)")
    r.add_argument("study", help="a learning-study file")
    r.add_argument("--out", required=True, help="the study's output folder")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    r.add_argument("--no-evaluate", action="store_true", help="skip the evaluation roll-outs")
    r.add_argument("--workers", type=int, default=1, help="module trials in this many processes")
    r.add_argument(
        "--conditions",
        nargs="+",
        metavar="NAME",
        help="report only these conditions (default: every condition)",
    )
    r.add_argument(
        "--into",
        nargs=2,
        metavar=("FILE", "NAME"),
        help="also splice report.md into FILE between <!-- generated:NAME --> markers",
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
            workers=args.workers,
        )
        if args.into:
            text = (Path(out) / "report.md").read_text().split("\n", 1)[1]  # no title
            splice_generated(args.into[0], args.into[1], text)
    except (LearningStudyError, FileNotFoundError, ValueError) as e:
        print(f"{p.prog}: error: {e}", file=sys.stderr, flush=True)
        return 2
    print(f"wrote {out}/summary.csv, curves.csv, report.md and the figures")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
