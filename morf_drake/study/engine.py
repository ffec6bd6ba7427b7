"""Run a simulation study into an output folder: points → executor → result store → report.

Each point is a simulation trial: a scenario (:func:`morf_drake.study.worker.run_task`)
or, for a study whose base is a ``setpoint_loop``, the learner alone
(:func:`morf_drake.study.setpoint.run_setpoint_task`); the points run on
the executors (serial, local processes, Dask). A learning study's trials
are parallel inside and run one after the other (:mod:`morf_drake.study.learning`).
"""

from __future__ import annotations

import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import yaml

from morf_drake import executors
from morf_drake.scenario import ScenarioWarning
from morf_drake.study.report import write_report
from morf_drake.study.setpoint import is_setpoint_base, run_setpoint_task
from morf_drake.study.spec import (
    Point,
    Study,
    StudyError,
    axis_keys,
    dump_study,
    study_points,
)
from morf_drake.study.store import (
    LOST_WORKER,
    ResultStore,
    record_provenance,
    write_text_atomic,
    write_timeseries,
)
from morf_drake.study.worker import run_task
from morf_drake.typed_yaml import TaggedLoader


@dataclass
class StudyOutcome:
    """What a study run did: points in the study, run now, and the table's counts."""

    out_dir: Path
    total: int
    ran: int
    ok: int
    failed: int
    wall_time: float

    @property
    def all_ok(self) -> bool:
        return self.failed == 0 and self.ok == self.total


class Progress:
    """One status line on a terminal: done, failed, running, ETA. Silent otherwise."""

    def __init__(self, total: int, enabled: bool):
        self.total, self.enabled = total, enabled
        self.done = self.failed = self.running = 0
        self.t0 = time.monotonic()

    def start(self, _task) -> None:
        self.running += 1
        self.show()

    def finish(self, failed: bool) -> None:
        self.running = max(0, self.running - 1)
        self.done += 1
        self.failed += int(failed)
        self.show()

    def show(self) -> None:
        if not self.enabled:
            return
        width = 24
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * int(round(frac * width))
        el = time.monotonic() - self.t0
        eta = f"{el / self.done * (self.total - self.done):6.0f} s" if self.done else "     ?"
        sys.stderr.write(
            f"\r[{bar:<{width}}] {self.done}/{self.total} done, {self.failed} failed, "
            f"{self.running} running, ETA {eta} "
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _without_report(text: str) -> str:
    """The resolved study's text without its ``report`` section (which changes no result)."""
    raw = yaml.safe_load(text) or {}
    raw.pop("report", None)
    return yaml.safe_dump(raw, sort_keys=True)


def first_difference(old, new, path: str = "") -> str | None:
    """The dotted key of the first difference between two raw data trees (None: equal).

    A multi-line string holding YAML (a resolved scenario) is compared key by key.
    """
    if isinstance(old, str) and isinstance(new, str) and old != new and "\n" in old + new:
        try:
            old = yaml.load(old, Loader=TaggedLoader)  # noqa: S506 - a safe loader with tags
            new = yaml.load(new, Loader=TaggedLoader)  # noqa: S506
        except yaml.YAMLError:
            return path or "."
    if isinstance(old, dict) and isinstance(new, dict):
        for k in [*old, *(k for k in new if k not in old)]:
            sub = f"{path}.{k}" if path else str(k)
            if k not in old or k not in new:
                return sub
            found = first_difference(old[k], new[k], sub)
            if found:
                return found
        return None
    if isinstance(old, list) and isinstance(new, list):
        for i, (a, b) in enumerate(zip(old, new, strict=False)):
            found = first_difference(a, b, f"{path}[{i}]")
            if found:
                return found
        return None if len(old) == len(new) else f"{path}[{min(len(old), len(new))}]"
    return None if old == new else (path or ".")


def _extension_refusal(old: dict, new: dict, held: set[str], study: Study) -> str | None:
    """Why the folder's study cannot be extended into ``study`` (None: it can).

    A study is extended in place when it differs from the folder's only by
    more axis values or more seeds: every point the table holds is still a
    point of the new study. Any other difference names its key.
    """
    old = {k: v for k, v in old.items() if k != "report"}
    new = {k: v for k, v in new.items() if k != "report"}
    old_axes, new_axes = old.pop("axes", []) or [], new.pop("axes", []) or []
    old.pop("seeds", None)
    new.pop("seeds", None)
    key = first_difference(old, new)
    if key:
        return key
    if [a.get("key") for a in old_axes] != [a.get("key") for a in new_axes]:
        return first_difference(old_axes, new_axes, "axes") or "axes"
    for i, (a, b) in enumerate(zip(old_axes, new_axes, strict=True)):
        if a.get("zip") != b.get("zip"):
            return f"axes[{i}].zip"
    ids = {p.point_id for p in study_points(study)}
    if not held <= ids:
        return "axes[].values or seeds (the new study drops points results.csv holds)"
    return None


def _check_folder(out_dir: Path, text: str, resume: bool, study: Study) -> None:
    """Refuse a folder holding another study's results.

    Studies that differ only in their ``report`` section (titles, tables,
    figures, notes, published values) share their results: the folder is
    taken, its ``study.yaml`` replaced and the report rewritten. A study
    with more axis values or seeds than the folder's extends it in place
    (only the new points run); any other difference is refused, naming
    the key that differs.
    """
    existing = out_dir / "study.yaml"
    if existing.is_file():
        old = existing.read_text()
        if old != text and _without_report(old) != _without_report(text):
            held = ResultStore(out_dir, axis_keys(study)).done_ids()
            why = _extension_refusal(
                yaml.safe_load(old) or {}, yaml.safe_load(text) or {}, held, study
            )
            if why:
                # As a study file writes it: base.duration, not base.yaml.duration.
                why = why.replace("base.yaml.", "base.").replace(".scenario_yaml.", ".scenario: ")
                raise StudyError(
                    f"{out_dir} holds the results of a different study (its study.yaml "
                    f"differs at '{why}'; only axis values and seeds can be added in place); "
                    "choose another --out or remove the folder"
                )
    elif resume:
        raise StudyError(f"--resume: {out_dir} holds no study (no study.yaml)")


def point_task(study: Study, point: Point) -> dict:
    """The task (a plain, picklable dict) that runs ``point`` of ``study`` in a worker."""
    rec = study.record
    return {
        "point_id": point.point_id,
        "label": point.label(),
        "base": study.condition_yaml(point.condition),
        "overrides": point.overrides(study),
        "metrics": list(rec.metrics),
        "derived": list(rec.derived),
        "joint": rec.joint,
        "window": rec.window,
        "timeseries": rec.timeseries,
        "columns": list(rec.columns),
    }


def run_study(
    study: Study,
    out_dir: str | Path,
    *,
    workers: int | None = 1,
    dask_local: int = 0,
    scheduler: str = "",
    resume: bool = False,
    progress: bool | None = None,
    report: bool = True,
    limit: int | None = None,
    run_info: dict | None = None,
    executor: str | None = None,
) -> StudyOutcome:
    """Run the points of ``study`` that ``out_dir`` does not hold yet.

    ``workers``: 1 runs serially in this process, N > 1 in N worker processes,
    ``None`` one per core; ``dask_local``/``scheduler`` use Dask instead.
    ``limit``: run at most this many of the missing points (the rest stay
    missing, as after an interruption). ``progress``: a status line on stderr
    (default: when stderr is a terminal). ``executor``: force ``serial`` or
    ``processes`` (e.g. one worker process, for benchmarks); default: serial
    for one worker, processes for more.
    """
    out_dir = Path(out_dir)
    # Every check before the folder is touched: nothing is written for a refusal.
    if dask_local and scheduler:
        raise StudyError("--dask-local and --scheduler exclude each other")
    if (dask_local or scheduler) and not executors.dask_available():
        raise executors.ExecutorError(
            '--dask-local/--scheduler need Dask: pip install "morf-drake[dask]"'
        )
    if workers is not None and workers < 1:
        raise StudyError(f"--workers must be >= 1, got {workers}")
    points = study_points(study)
    text = dump_study(study)
    _check_folder(out_dir, text, resume, study)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out_dir / "study.yaml", text)

    store = ResultStore(out_dir, axis_keys(study))
    store.reindex({p.point_id: p.index for p in points})
    done = store.done_ids()
    missing = [p for p in points if p.point_id not in done]
    if limit is not None:
        missing = missing[:limit]
    by_id = {p.point_id: p for p in missing}

    def tasks():
        for p in missing:
            yield point_task(study, p)

    bar = Progress(len(missing), sys.stderr.isatty() if progress is None else progress)

    shown: set = set()

    def on_result(task, result):
        p = by_id[task["point_id"]]
        for note in result.get("warnings") or ():
            # Once per condition and message, however many points share it.
            if (p.condition, note) not in shown:
                shown.add((p.condition, note))
                warnings.warn(f"condition {p.condition}: {note}", ScenarioWarning, stacklevel=2)
        if result.get("timeseries"):
            write_timeseries(out_dir, p.point_id, result["timeseries"])
        store.add(p, result["row"], result["units"])
        bar.finish(result["row"]["status"] != "ok")

    def on_lost(task, reason):
        # The worker died with the point (killed, out of memory, a crash in
        # C++): the point fails with the reason; a re-run retries it.
        row = {"status": "failed", "error": f"{LOST_WORKER} {reason} while running this point"}
        on_result(task, {"row": row, "units": {}})

    # A setpoint-loop study's trials simulate the learner alone; every other, a scenario.
    trial = run_setpoint_task if is_setpoint_base(study.base_yaml) else run_task
    t0 = time.monotonic()
    if dask_local or scheduler:
        kind, n = "dask", dask_local or 0
    else:
        n = workers if workers is not None else executors.default_workers()
        kind = "serial" if n <= 1 or len(missing) <= 1 else "processes"
        if executor in ("serial", "processes"):
            kind = executor
    try:
        if kind == "dask":
            executors.run_dask(
                tasks(),
                on_result,
                bar.start,
                dask_local=dask_local,
                scheduler=scheduler,
                fn=trial,
                on_lost=on_lost,
            )
        elif kind == "processes":
            executors.run_processes(
                tasks(),
                max(1, min(n, len(missing))),
                on_result,
                bar.start,
                fn=trial,
                on_lost=on_lost,
            )
        else:
            executors.run_serial(tasks(), on_result, bar.start, fn=trial)
    finally:
        # A second Ctrl-C or SIGTERM waits until the table and provenance are whole.
        with executors.deferred_signals():
            bar.close()
            store.finalize()
            store.close()
            counts = store.counts()
            info = {
                "executor": kind,
                "workers": n if kind != "dask" else (dask_local or scheduler),
                "points_in_study": len(points),
                "points_run": bar.done,
                "ok": counts.get("ok", 0),
                "failed": counts.get("failed", 0),
                "wall_time_s": round(time.monotonic() - t0, 3),
                **(run_info or {}),
            }
            record_provenance(out_dir, info)
    outcome = StudyOutcome(
        out_dir,
        len(points),
        bar.done,
        counts.get("ok", 0),
        counts.get("failed", 0),
        time.monotonic() - t0,
    )
    if report:
        write_report(study, out_dir)
    return outcome
