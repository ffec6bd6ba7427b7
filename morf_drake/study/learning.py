"""Learning studies: one learning task under several conditions × seeds, evaluated and reported.

A learning-study file (``studies/e8_encodings.yaml``)::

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

``run_learning_study`` runs every (condition, seed) into
``OUT/<condition>/seed_<s>`` (resuming a run that has a checkpoint; a finished
run with the same resolved task runs no iteration), then evaluates each run's
best policy (``policy.json``) in one roll-out at ``evaluate_time_step`` and
writes (:func:`write_study_report`) ``OUT/summary.csv`` (one row per run),
``OUT/curves.csv`` (per condition, quantity and iteration: the mean and sample
SD over the seeds of the iteration's mean roll-out value),
``OUT/learning_curves.png`` (every condition's mean ± SD curves),
``OUT/<condition>/learning_curve.png`` / ``sub_rewards.png`` and
``OUT/report.md``: the tables of final reward, distance, speed and CoT per
condition (mean ± SD over seeds), the best policies' evaluation and, with
``reach_condition``, the iterations and simulated minutes each condition needs
to reach that condition's final reward.
"""

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


class LearningStudyError(ValueError):
    """A learning-study file or value a user can fix (names the key and the file)."""


@dataclass
class LearningCondition:
    name: str = ""
    set: list[str] = field(default_factory=list)


@dataclass
class LearningStudy:
    id: str = ""
    description: str = ""
    task: str = "base_walking"
    set: list[str] = field(default_factory=list)
    seeds: list[int] = field(default_factory=lambda: [1])
    conditions: list[LearningCondition] = field(default_factory=list)
    evaluate_time_step: float = 0.004
    reach_condition: str = ""
    reference_policy: str = ""
    reference_logs: bool = False
    final_window: int = 10
    published: str = ""
    base_dir: str = ""
    source: str = field(default="", compare=False)


def is_learning_study(path) -> bool:
    """Whether ``path`` is a YAML file whose top level has ``conditions`` (not a task file)."""
    p = Path(path)
    if not p.is_file():
        return False
    import yaml

    try:
        raw = yaml.safe_load(p.read_text())
    except yaml.YAMLError:
        return False
    return isinstance(raw, dict) and "conditions" in raw


def load_learning_study(path) -> LearningStudy:
    from pydrake.common.yaml import yaml_load_typed

    from morf_drake.scenario import ScenarioError, _check_keys, _dump_raw, _parse_yaml

    path = Path(path)
    source = str(path)
    try:
        raw = _parse_yaml(path.read_text(), source)
        raw = _check_keys(raw, LearningStudy, "", source, LearningStudy())
    except ScenarioError as e:
        raise LearningStudyError(str(e)) from None
    study = yaml_load_typed(schema=LearningStudy, data=_dump_raw(raw), defaults=LearningStudy())
    study.base_dir, study.source = str(path.resolve().parent), source
    names = [c.name for c in study.conditions]
    if not names or any(not n for n in names) or len(set(names)) != len(names):
        raise LearningStudyError(f"{source}: conditions must have unique, non-empty names")
    if not study.seeds:
        raise LearningStudyError(f"{source}: seeds must list at least one seed")
    if study.reach_condition and study.reach_condition not in names:
        raise LearningStudyError(
            f"{source}: reach_condition must be one of {names}, got {study.reach_condition!r}"
        )
    if not 1 <= study.final_window <= 10000:
        raise LearningStudyError(
            f"{source}: final_window must be in [1, 10000] iterations, got {study.final_window!r}"
        )
    if not 1e-5 <= study.evaluate_time_step <= 1 / 60:
        raise LearningStudyError(
            f"{source}: evaluate_time_step must be in [1e-05, 1/60] s, "
            f"got {study.evaluate_time_step!r}"
        )
    return study


def select_conditions(study: LearningStudy, names, label: str = "conditions") -> LearningStudy:
    """Keep only the conditions called ``names`` (in the study's order); returns ``study``.

    An empty ``names`` or a name the study does not have is a
    :class:`LearningStudyError` naming ``label`` (e.g. the option ``--conditions``)
    and the study's condition names.
    """
    allowed = [c.name for c in study.conditions]
    names = list(names)
    unknown = [n for n in names if n not in allowed]
    if unknown or not names:
        what = f" (unknown: {', '.join(map(repr, unknown))})" if unknown else ""
        raise LearningStudyError(f"{label}: choose from {allowed}, got {names!r}{what}")
    study.conditions = [c for c in study.conditions if c.name in names]
    return study


def add_conditions_option(parser, help_text: str) -> None:
    """``--conditions NAME [NAME ...]`` on ``parser`` (check it with :func:`select_conditions`)."""
    parser.add_argument("--conditions", nargs="+", metavar="NAME", help=help_text)


def condition_task(study: LearningStudy, condition: LearningCondition, seed: int, extra=()):
    from morf_drake.learning.task import load_task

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
    from morf_drake.build import build_scenario
    from morf_drake.learning.rewards import gait_metrics, get_reward
    from morf_drake.learning.rollout import simulate_rollout
    from morf_drake.learning.task import apply_task_overrides, rollout_scenario
    from morf_drake.policy.files import read_policy

    sets = [*task.rollout.set, f"robot.time_step={time_step!r}"]
    t = apply_task_overrides(task, [f"rollout.set={sets!r}"])
    built = build_scenario(rollout_scenario(t))
    table, status, _ = simulate_rollout(built, read_policy(policy_path).base_weights, t.seed)
    settings = t.reward.settings()
    out = dict(get_reward(t.reward.name)(table, settings))
    out.update(gait_metrics(table, settings.start, built.robot.total_mass))
    from dataclasses import replace

    after_release = get_reward(t.reward.name)(table, replace(settings, start=t.rollout.hold_time))
    out["distance_after_release"] = after_release["distance"]
    out["status"] = status
    return out


def reference_log_curves() -> list[tuple[np.ndarray, np.ndarray]]:
    """(iterations, mean reward) of the original learning logs, when the reference is present."""
    from morf_drake.paths import reference_dir

    ref = reference_dir()
    folder = ref / "cpg_rbfn_framework" / "learning_logs" if ref else None
    curves = []
    for p in sorted(folder.glob("locomotion_run*.tsv")) if folder and folder.is_dir() else []:
        data = np.genfromtxt(p, names=True, delimiter="\t")
        curves.append((data["iteration"], data["fitness_arr_avg"]))
    return curves


def _nanmean(values) -> float:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return float(v.mean()) if v.size else float("nan")


def pooled_cot(power, speed, cot) -> float:
    """The CoT of a set of roll-outs: their mean power over m·g times their mean speed.

    Energy per distance, not the mean of their CoTs (which one near-standing
    roll-out's tiny speed dominates). m·g is recovered from the roll-outs'
    own CoT = P / (m g v) (the same robot in every row); NaN when no roll-out
    has a CoT or the mean speed is not forward (≤ 1e-6 m/s, as ``gait_metrics``).
    """
    power, speed, cot = (np.asarray(x, dtype=float) for x in (power, speed, cot))
    ok = np.isfinite(cot) & np.isfinite(power) & np.isfinite(speed) & (cot != 0)
    v = _nanmean(speed)
    if not ok.any() or not v > 1e-6:
        return float("nan")
    mg = float(np.median(power[ok] / (cot[ok] * speed[ok])))
    return _nanmean(power) / (mg * v)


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
    from morf_drake.learning.figures import per_iteration
    from morf_drake.learning.table import LEARNING_CSV, read_learning_csv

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
            row[f"final_{name}"] = _nanmean(table[name][in_window])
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
    import json

    import yaml

    from morf_drake.learning.figures import per_iteration
    from morf_drake.learning.table import LEARNING_CSV, read_learning_csv
    from morf_drake.learning.train import CHECKPOINT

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


def first_reach(curve, target: float, window: int = 1) -> int | None:
    """The first index i from which ``curve`` averages at least ``target`` (None: never).

    ``window`` 1: the first value ≥ ``target``. A longer window asks the mean of
    ``curve[i : i + window]`` to reach it (only full windows count), so neither
    one noisy iteration nor a start above a falling curve counts as reaching a
    level the learning holds (a ``1e-12`` tolerance lets a curve reach the mean
    of its own last window).
    """
    c = np.asarray(curve, dtype=float)
    w = max(1, int(window))
    if len(c) < w:
        return None
    means = np.convolve(c, np.ones(w) / w, mode="valid") if w > 1 else c
    hit = np.flatnonzero(means >= target - 1e-12 * max(1.0, abs(target)))
    return int(hit[0]) if hit.size else None


def mean_sd(values) -> tuple[float, float, int]:
    """Mean, sample SD (ddof 1; NaN for a single value) and count of the finite values."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size:
        return float("nan"), float("nan"), 0
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else float("nan"), int(v.size)


def _fmt_mean_sd(values, digits: int = 3) -> str:
    m, sd, n = mean_sd(values)
    if n == 0:
        return "n/a"
    return f"{m:.{digits}f} ± {sd:.{digits}f}" if n > 1 else f"{m:.{digits}f}"


def _code_version() -> str:
    """The package version, and the git commit of its checkout when it is one."""
    import subprocess

    from morf_drake import __version__

    root = Path(__file__).resolve().parents[2]
    text = f"morf-drake {__version__}"

    def git(*args) -> str:
        return subprocess.run(
            ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()

    try:
        commit = git("rev-parse", "--short=12", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return text
    return f"{text}, commit {commit}{' (with uncommitted changes)' if dirty else ''}"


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
    from morf_drake.learning.train import CHECKPOINT, learn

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
            row = {
                "condition": cond.name,
                "seed": seed,
                **run_summary(run_dir, study.final_window),
                "iterations_run_now": outcome.rollouts_run // task.pibb.rollouts,
                "rollouts_per_iteration": task.pibb.rollouts,
                "rollout_duration": task.rollout.duration,
            }
            if evaluate:
                ev = evaluate_policy(task, run_dir / "policy.json", study.evaluate_time_step)
                row.update({f"eval_{k}": v for k, v in ev.items() if k != "status"})
                row["eval_status"] = ev["status"]
            rows.append(row)
    reference = None
    if evaluate and study.reference_policy:
        reference = _evaluate_reference(study, overrides)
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
    from morf_drake.learning.table import LEARNING_CSV
    from morf_drake.learning.task import dump_task, load_task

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
            row = {
                "condition": cond.name,
                "seed": seed,
                **run_summary(run_dir, study.final_window),
                "iterations_run_now": 0,
                "rollouts_per_iteration": task.pibb.rollouts,
                "rollout_duration": task.rollout.duration,
                "task_matches_study": dump_task(task) == dump_task(expected),
            }
            if evaluate:
                ev = evaluate_policy(task, run_dir / "policy.json", study.evaluate_time_step)
                row.update({f"eval_{k}": v for k, v in ev.items() if k != "status"})
                row["eval_status"] = ev["status"]
            rows.append(row)
    if not rows:
        raise LearningStudyError(f"{out_dir}: no <condition>/seed_<s>/learning.csv of {study.id}")
    seeds = sorted({r["seed"] for r in rows})
    study.seeds = seeds
    reference = None
    if evaluate and study.reference_policy:
        reference = _evaluate_reference(study, overrides)
    write_study_report(study, out_dir, rows, reference)
    return out_dir


def _evaluate_reference(study: LearningStudy, overrides) -> dict | None:
    """The study's reference policy evaluated like the runs; None when its file is absent."""
    from morf_drake.learning.task import resolve_initial_policy

    task = condition_task(study, study.conditions[0], study.seeds[0], overrides)
    task.initial.policy = study.reference_policy
    path = resolve_initial_policy(task)
    if not path.is_file():
        return None
    import tempfile

    from morf_drake.policy.files import policy_from_reference, write_policy

    with tempfile.TemporaryDirectory() as d:
        pol = write_policy(Path(d) / "reference.json", policy_from_reference(path))
        if task.encoding != "indirect":
            from morf_drake.learning.task import apply_task_overrides

            task = apply_task_overrides(task, ["encoding=indirect"])
        ev = evaluate_policy(task, pol, study.evaluate_time_step)
    ev["path"] = path.name
    return ev


#: Per-iteration quantities of learning.csv drawn and tabled over repetitions
#: (mean over an iteration's roll-outs, then mean ± SD over the seeds).
CURVE_QUANTITIES = ("reward", "distance", "speed", "cot")


def study_curves(run_dirs: list[Path]) -> dict[str, list[np.ndarray]]:
    """Per quantity (``CURVE_QUANTITIES`` and every ``w_`` sub-reward): one curve per run.

    Each curve holds the iteration's mean roll-out value; for CoT the
    iteration's :func:`pooled_cot`.
    """
    from morf_drake.learning.figures import per_iteration
    from morf_drake.learning.table import LEARNING_CSV, read_learning_csv

    tables = [read_learning_csv(Path(d) / LEARNING_CSV) for d in run_dirs]
    names = [q for q in CURVE_QUANTITIES if all(q in t for t in tables)]
    names += [c for c in tables[0] if c.startswith("w_") and all(c in t for t in tables)]
    out = {q: [per_iteration(t, q, _nanmean)[1] for t in tables] for q in names}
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


def reach(
    curves: dict[str, list[np.ndarray]],
    target: float,
    minutes_per_iteration: dict[str, float],
    window: int = 1,
) -> dict[str, dict]:
    """Per condition: when its seed-mean reward curve (and each seed's) first reaches ``target``.

    Reaching is :func:`first_reach` with ``window``.

    ``curves``: condition → one per-iteration mean-reward curve per seed (the
    seed-mean is over the iterations every seed ran). Returns condition →
    ``{"iteration", "minutes", "per_seed", "iterations_compared"}``, where
    ``minutes`` is the simulated time of the roll-outs of iterations 0..iteration
    (None when not reached).
    """
    from morf_drake.learning.figures import stack_curves

    out = {}
    for name, cs in curves.items():
        _, mean, _, _ = stack_curves(cs)
        it = first_reach(mean, target, window)
        per_it = minutes_per_iteration[name]
        out[name] = {
            "iteration": it,
            "minutes": None if it is None else (it + 1) * per_it,
            "per_seed": [first_reach(c, target, window) for c in cs],
            "iterations_compared": len(mean),
            "minutes_compared": len(mean) * per_it,
        }
    return out


def _write_curves_csv(path: Path, curves: dict[str, dict[str, list[np.ndarray]]]) -> None:
    from morf_drake.learning.figures import stack_curves

    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["condition", "quantity", "iteration", "runs", "mean", "sd"])
        for cond, per_q in curves.items():
            for q, cs in per_q.items():
                its, mean, sd, n = stack_curves(cs)
                for i, m, s in zip(its, mean, sd, strict=True):
                    w.writerow([cond, q, int(i), n, repr(float(m)), repr(float(s))])


def write_study_report(
    study: LearningStudy, out_dir, rows: list[dict], reference: dict | None = None
) -> None:
    """``summary.csv``, ``curves.csv``, ``report.md`` and the figures from the runs' rows.

    ``rows``: one dict per run (``condition``, ``seed``, the keys of
    :func:`run_summary`, optionally ``eval_*``); the learning curves are read
    from ``OUT/<condition>/seed_<s>/learning.csv``.
    """
    from morf_drake.learning.figures import learning_figures, study_figure

    out_dir = Path(out_dir)
    cols = list(dict.fromkeys(k for r in rows for k in r))
    with (out_dir / "summary.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({k: repr(v) if isinstance(v, float) else v for k, v in r.items()})
    conds = [c.name for c in study.conditions if any(r["condition"] == c.name for r in rows)]
    by_cond = {c: [r for r in rows if r["condition"] == c] for c in conds}
    run_dirs = {c: [out_dir / c / f"seed_{r['seed']}" for r in rs] for c, rs in by_cond.items()}
    curves = {c: study_curves(d) for c, d in run_dirs.items()}
    _write_curves_csv(out_dir / "curves.csv", curves)
    logs = reference_log_curves() if study.reference_logs else []
    study_figure(curves, out_dir / "learning_curves.png", title=study.id, reference=logs)
    for c in conds:
        learning_figures(
            [d / "learning.csv" for d in run_dirs[c]],
            _fig_dir(out_dir, c),
            title=f"{study.id} {c}",
            reference=logs or None,
        )

    def col(rs, key):
        return [r.get(key, np.nan) for r in rs]

    lines = [f"# {study.id}: {study.description.strip()}", ""]
    if study.published:
        lines += [f"Published: {study.published.strip()}", ""]
    reused = [
        f"{r['condition']}/seed_{r['seed']}" for r in rows if r.get("iterations_run_now") == 0
    ]
    lines += [
        f"Code: {_code_version()}. Seeds: "
        + ", ".join(f"{c} {[r['seed'] for r in rs]}" for c, rs in by_cond.items())
        + ". Mean ± SD (sample SD) over the runs of a condition; a single run has no SD."
        + (
            f" Runs finished before this command (none of their iterations ran now): "
            f"{', '.join(reused)}."
            if reused
            else ""
        ),
    ]
    differ = [
        f"{r['condition']}/seed_{r['seed']}" for r in rows if r.get("task_matches_study") is False
    ]
    if differ:
        lines.append(
            "Runs whose task.yaml is not the task the study file gives them (compare "
            f"task.yaml): {', '.join(differ)}."
        )
    lines += [
        "",
        "Learning (from `learning.csv`; final = mean over the last "
        f"{study.final_window} iterations of the iteration's mean roll-out value):",
        "",
        "| condition | runs | iterations | final reward | last-iteration mean reward | "
        "best roll-out | final distance (m) | final speed (m/s) | final CoT |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c, rs in by_cond.items():
        its = sorted({int(r["iterations"]) for r in rs})
        cells = [c, str(len(rs)), "/".join(map(str, its))]
        cells += [
            _fmt_mean_sd(col(rs, key), digits)
            for key, digits in (
                ("final_reward", 3),
                ("last_mean_reward", 3),
                ("best_reward", 3),
                ("final_distance", 3),
                ("final_speed", 4),
                ("final_cot", 3),
            )
        ]
        lines.append("| " + " | ".join(cells) + " |")
    lengths = {c: min(len(x) for x in curves[c]["reward"]) for c in conds}
    n_common = min(lengths.values())
    if len(set(lengths.values())) > 1:
        w = min(study.final_window, n_common)
        lines += [
            "",
            f"At equal learning time (the runs differ in length): the mean over iterations "
            f"{n_common - w}..{n_common - 1} (the last {w} that every run has) of the "
            "iteration's mean roll-out value:",
            "",
            "| condition | runs | reward | distance (m) | speed (m/s) | CoT |",
            "|---|---|---|---|---|---|",
        ]
        for c in conds:
            cells = [c, str(len(by_cond[c]))]
            for q, digits in (("reward", 3), ("distance", 3), ("speed", 4), ("cot", 3)):
                per_run = [_nanmean(x[n_common - w : n_common]) for x in curves[c].get(q, [])]
                cells.append(_fmt_mean_sd(per_run, digits))
            lines.append("| " + " | ".join(cells) + " |")
    if any("eval_reward" in r for r in rows):
        lines += [
            "",
            f"Best policy (`policy.json`) evaluated in one roll-out at a plant step of "
            f"{study.evaluate_time_step * 1e3:g} ms (distance after release: from the end of the "
            "body hold to the end of the roll-out; speed and CoT over the reward window):",
            "",
            "| condition | runs | reward | distance after release (m) | speed (m/s) | CoT |",
            "|---|---|---|---|---|---|",
        ]
        for c, rs in by_cond.items():
            lines.append(
                f"| {c} | {len(rs)} | {_fmt_mean_sd(col(rs, 'eval_reward'))} | "
                f"{_fmt_mean_sd(col(rs, 'eval_distance_after_release'))} | "
                f"{_fmt_mean_sd(col(rs, 'eval_speed'), 4)} | {_fmt_mean_sd(col(rs, 'eval_cot'))} |"
            )
    if reference is not None:
        lines += [
            "",
            f"Reference policy `{reference['path']}` under the same reward and step: reward "
            f"{reference['reward']:.3f} (80 %: {0.8 * reference['reward']:.3f}), distance after "
            f"release {reference['distance_after_release']:.3f} m, speed "
            f"{reference['speed']:.4f} m/s, CoT {reference['cot']:.3f}.",
        ]
    if logs:
        n_log = min(len(c[1]) for c in logs)
        mean_log = np.mean([c[1][:n_log] for c in logs], axis=0)
        at_09 = first_reach(mean_log, 0.9)
        lines += [
            "",
            f"Original learning logs ({len(logs)} runs, CoppeliaSim/Vortex, their own reward "
            f"code): mean reward {mean_log[0]:.3f} at iteration 0, {mean_log[-1]:.3f} at "
            f"iteration {n_log - 1}, {np.mean(mean_log[-study.final_window :]):.3f} over the "
            f"last {study.final_window}; the mean first passes 0.9 at iteration "
            f"{at_09 if at_09 is not None else 'never'}.",
        ]
    if study.reach_condition and study.reach_condition in by_cond:
        rs0 = by_cond[study.reach_condition]
        target, _, n_target = mean_sd(col(rs0, "final_reward"))
        minutes = {
            c: rs[0]["rollouts_per_iteration"] * rs[0]["rollout_duration"] / 60.0
            for c, rs in by_cond.items()
        }
        result = reach(
            {c: curves[c]["reward"] for c in conds}, target, minutes, study.final_window
        )
        lines += [
            "",
            f"Iterations (and simulated minutes: {minutes[study.reach_condition]:.2f} min per "
            f"iteration, iteration 0 included) until the seed-mean of the iteration's mean "
            f"reward first reaches the final reward of `{study.reach_condition}` "
            f"({target:.3f}: the mean over its {n_target} run(s) of the mean over the last "
            f"{study.final_window} iterations); reaching: the mean over that iteration and "
            f"the next {study.final_window - 1} is at least it (one noisy iteration, or a start "
            "above a falling curve, does not count); each seed's own first iteration last:",
            "",
            "| condition | iterations | simulated minutes | per seed (iterations) |",
            "|---|---|---|---|",
        ]
        for c, res in result.items():
            per_seed = ", ".join("—" if i is None else str(i) for i in res["per_seed"])
            if res["iteration"] is None:
                lines.append(
                    f"| {c} | not reached in {res['iterations_compared']} | "
                    f"> {res['minutes_compared']:.1f} | {per_seed} |"
                )
            else:
                lines.append(f"| {c} | {res['iteration']} | {res['minutes']:.1f} | {per_seed} |")
    lines += [
        "",
        "Figures: `learning_curves.png` (every condition's mean ± SD over seeds of the reward, "
        "distance, speed and CoT per iteration), `<condition>/learning_curve.png` and "
        "`<condition>/sub_rewards.png`; the curves as numbers in `curves.csv`.",
    ]
    (out_dir / "report.md").write_text("\n".join(lines) + "\n")


def _fig_dir(out_dir: Path, name: str) -> Path:
    d = out_dir / name
    d.mkdir(parents=True, exist_ok=True)
    return d


__all__ = [
    "LearningStudy",
    "LearningStudyError",
    "is_learning_study",
    "load_learning_study",
    "run_learning_study",
    "report_learning_study",
    "run_summary",
    "run_timing",
    "select_conditions",
    "pooled_cot",
    "first_reach",
    "mean_sd",
    "reach",
    "study_curves",
    "write_study_report",
    "evaluate_policy",
    "reference_log_curves",
]


def main(argv=None) -> int:
    """``python -m morf_drake.study.learning report STUDY --out DIR [--conditions NAME ...]``.

    Reports the runs already in ``DIR`` (no learning); exit status 2 on a bad
    study file or option (one line on stderr).
    """
    import argparse
    import sys

    p = argparse.ArgumentParser(prog="python -m morf_drake.study.learning")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("report", help="evaluate and report the runs in --out (no learning)")
    r.add_argument("study", help="a learning-study file")
    r.add_argument("--out", required=True, help="the study's output folder")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    r.add_argument("--no-evaluate", action="store_true", help="skip the evaluation roll-outs")
    add_conditions_option(r, "report only these conditions (default: every condition)")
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
