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
                                  # this condition's final mean reward
    reference_policy: "reference:cpg_rbfn_framework/RL_job_base.json"
                                  # evaluated beside the runs (same reward and step)
    reference_logs: true          # draw the original learning logs' curves
    published: "..."              # the published outcome, quoted in the report

``run_learning_study`` runs every (condition, seed) into
``OUT/<condition>/seed_<s>`` (resuming a run that has a checkpoint), then
evaluates each run's best policy (``policy.json``) in one roll-out at
``evaluate_time_step`` and writes ``OUT/summary.csv`` (one row per run),
``OUT/learning_curve.png`` / ``sub_rewards.png`` (mean ± SD over seeds per
condition) and ``OUT/report.md``.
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
    if not 1e-5 <= study.evaluate_time_step <= 1 / 60:
        raise LearningStudyError(
            f"{source}: evaluate_time_step must be in [1e-05, 1/60] s, "
            f"got {study.evaluate_time_step!r}"
        )
    return study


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
    from morf_drake.learning.policy_files import read_policy
    from morf_drake.learning.rewards import gait_metrics, get_reward
    from morf_drake.learning.rollout import simulate_rollout
    from morf_drake.learning.task import apply_task_overrides, rollout_scenario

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


def _curve(csv_path):
    from morf_drake.learning.figures import per_iteration
    from morf_drake.learning.runner import read_learning_csv

    return per_iteration(read_learning_csv(csv_path), "reward")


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


def run_learning_study(
    path,
    out_dir,
    *,
    workers=None,
    dask_local: int = 0,
    scheduler: str = "",
    overrides=(),
    seeds=None,
    progress: bool = True,
    evaluate: bool = True,
) -> Path:
    from morf_drake.learning.runner import CHECKPOINT, learn

    study = load_learning_study(path)
    if seeds is not None:
        study.seeds = list(seeds)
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
                "iterations": outcome.iterations_done,
                "final_mean_reward": _curve(run_dir / "learning.csv")[1][-1],
                "best_reward": outcome.best_reward,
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
    _write_summary(study, out_dir, rows, reference)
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

    from morf_drake.learning.policy_files import policy_from_reference, write_policy

    with tempfile.TemporaryDirectory() as d:
        pol = write_policy(Path(d) / "reference.json", policy_from_reference(path))
        if task.encoding != "indirect":
            from morf_drake.learning.task import apply_task_overrides

            task = apply_task_overrides(task, ["encoding=indirect"])
        ev = evaluate_policy(task, pol, study.evaluate_time_step)
    ev["path"] = path.name
    return ev


def _write_summary(
    study: LearningStudy, out_dir: Path, rows: list[dict], reference: dict | None = None
) -> None:
    from morf_drake.learning.figures import learning_figures

    cols = list(dict.fromkeys(k for r in rows for k in r))
    with (out_dir / "summary.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({k: repr(v) if isinstance(v, float) else v for k, v in r.items()})
    lines = [f"# {study.id}: {study.description.strip()}", ""]
    if study.published:
        lines += [f"Published: {study.published.strip()}", ""]
    lines += [
        "| condition | seeds | final mean reward | best reward | eval reward | "
        "distance after release (m) | speed (m/s) | CoT |",
        "|---|---|---|---|---|---|---|---|",
    ]
    reach = {}
    curves = {}
    for cond in study.conditions:
        rs = [r for r in rows if r["condition"] == cond.name]
        paths = [out_dir / cond.name / f"seed_{r['seed']}" / "learning.csv" for r in rs]
        curves[cond.name] = [_curve(p)[1] for p in paths]

        def ms(key, rs=rs):
            v = np.array([r.get(key, np.nan) for r in rs], dtype=float)
            v = v[np.isfinite(v)]
            return f"{v.mean():.3f} ± {v.std():.3f}" if v.size else "n/a"

        lines.append(
            f"| {cond.name} | {len(rs)} | {ms('final_mean_reward')} | {ms('best_reward')} | "
            f"{ms('eval_reward')} | {ms('eval_distance_after_release')} | {ms('eval_speed')} | "
            f"{ms('eval_cot')} |"
        )
        learning_figures(
            paths,
            _fig_dir(out_dir, cond.name),
            title=f"{study.id} {cond.name}",
            reference=reference_log_curves() if study.reference_logs else None,
        )
    if reference is not None:
        lines += [
            "",
            f"Reference policy `{reference['path']}` under the same reward and step: reward "
            f"{reference['reward']:.3f} (80 %: {0.8 * reference['reward']:.3f}), distance after "
            f"release {reference['distance_after_release']:.3f} m, speed "
            f"{reference['speed']:.4f} m/s, CoT {reference['cot']:.3f}.",
        ]
    logs = reference_log_curves() if study.reference_logs else []
    if logs:
        n_log = min(len(c[1]) for c in logs)
        mean_log = np.mean([c[1][:n_log] for c in logs], axis=0)
        above = np.flatnonzero(mean_log >= 0.9)
        lines += [
            "",
            f"Original learning logs ({len(logs)} runs, CoppeliaSim/Vortex, their own reward "
            f"code): mean reward {mean_log[0]:.3f} at iteration 0, {mean_log[-1]:.3f} at "
            f"iteration {n_log - 1}; the mean first passes 0.9 at iteration "
            f"{int(above[0]) if above.size else 'never'}.",
        ]
    if study.reach_condition:
        n = min(len(c) for cs in curves.values() for c in cs)
        target_curve = np.mean([c[:n] for c in curves[study.reach_condition]], axis=0)
        target = float(target_curve[-1])
        rs0 = [r for r in rows if r["condition"] == study.reach_condition][0]
        per_it = rs0["rollouts_per_iteration"] * rs0["rollout_duration"] / 60.0
        lines += [
            "",
            f"Iterations (and simulated minutes, {per_it:.2f} min per iteration) until the "
            f"seed-mean of the iteration's mean reward first reaches the final mean reward of "
            f"`{study.reach_condition}` ({target:.3f}):",
            "",
            "| condition | iterations | simulated minutes |",
            "|---|---|---|",
        ]
        for name, cs in curves.items():
            mean = np.mean([c[:n] for c in cs], axis=0)
            hit = np.flatnonzero(mean >= target)
            it = int(hit[0]) if hit.size else None
            reach[name] = it
            lines.append(
                f"| {name} | {it if it is not None else 'not reached'} | {(it + 1) * per_it:.1f} |"
                if it is not None
                else f"| {name} | not reached | > {n * per_it:.1f} |"
            )
    lines += [
        "",
        "Evaluation: one roll-out of each run's best policy (`policy.json`) at a plant step of "
        f"{study.evaluate_time_step * 1e3:g} ms; distance after release is from the end of the "
        "body hold to the end of the roll-out; speed and CoT over the reward window.",
        "",
        "Per-condition figures: `<condition>/learning_curve.png`, `<condition>/sub_rewards.png`.",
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
    "evaluate_policy",
    "reference_log_curves",
]
