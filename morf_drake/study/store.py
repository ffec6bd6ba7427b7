"""The result store: the tables of a study folder, provenance, time series.

A simulation study keeps ``results.csv`` (:class:`ResultStore`), written as
points finish; a learning study ``summary.csv`` (one row per learning run,
:func:`write_summary_csv`), ``curves.csv`` (:func:`write_curves_csv`) and, when
it judges learned modules, ``trials.csv`` (:func:`write_trials_csv`).

Layout of an output folder::

    results.csv        one row per point × seed (see RESULT_COLUMNS, then the
                       axis keys, then every metric); rows appended and flushed
                       as points finish, rewritten sorted by ``index`` at the end
    units.json         column → unit
    study.yaml         the resolved study (base scenario inline), re-runnable
    provenance.json    package and Drake versions, commands, dates, executors
    timeseries/        <point_id>.csv.gz per trial, when the study keeps them

A new metric column (a condition whose scenario reports more metrics) makes
the table be rewritten with the wider header: by a temporary file renamed
over the old one, so an interruption at any moment leaves a whole table.
Values are written with Python's shortest round-trip ``repr``; missing values
are empty.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import platform
import sys
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

import numpy as np

from morf_drake.executors import deferred_signals
from morf_drake.learning.figures import stack_curves

#: Columns every row has, in this order (axis keys follow ``condition``).
LEADING = ("index", "point_id", "condition")
TRAILING = ("seed_index", "seed", "status", "error", "wall_time")
RESULTS = "results.csv"
#: How the error of a point whose worker process died begins; such a point is
#: run again by the next run into the folder (the others are kept as they are).
LOST_WORKER = "worker process lost:"


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)
    if isinstance(v, list | dict):
        return json.dumps(v)
    return str(v)


class ResultStore:
    """Rows of one study, on disk as ``results.csv``; keeps rows as text in memory."""

    def __init__(self, out_dir: Path, axis_keys: list[str]):
        self.out_dir = Path(out_dir)
        self.path = self.out_dir / RESULTS
        self.axis_keys = list(axis_keys)
        self.columns = [*LEADING, *self.axis_keys, *TRAILING]
        self.rows: dict[str, dict[str, str]] = {}
        self.units: dict[str, str] = {"wall_time": "s"}
        self._fh = None
        self._load()

    # -- reading ------------------------------------------------------------
    def _load(self) -> None:
        units = self.out_dir / "units.json"
        if units.is_file():
            self.units.update(json.loads(units.read_text()))
        if not self.path.is_file():
            return
        with self.path.open(newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if not header:
                return
            for rec in reader:
                # A row cut short by a killed process is dropped (it reruns).
                if len(rec) != len(header):
                    continue
                row = dict(zip(header, rec, strict=True))
                if row.get("status") in ("ok", "failed") and row.get("point_id"):
                    self.rows[row["point_id"]] = row
        for c in header:
            if c not in self.columns:
                self.columns.append(c)

    def done_ids(self) -> set[str]:
        """Points the table holds, but those whose worker died (a re-run retries them)."""
        return {
            pid
            for pid, r in self.rows.items()
            if not (r.get("status") == "failed" and r.get("error", "").startswith(LOST_WORKER))
        }

    def reindex(self, indices: dict[str, int]) -> None:
        """Give the rows of the points in ``indices`` (point id → index) their new index.

        A study extended in place (axis values or seeds added) numbers its
        points afresh; the rows it keeps follow.
        """
        for pid, row in self.rows.items():
            if pid in indices:
                row["index"] = str(indices[pid])

    def counts(self) -> dict[str, int]:
        out = {"ok": 0, "failed": 0}
        for r in self.rows.values():
            out[r["status"]] = out.get(r["status"], 0) + 1
        return out

    # -- writing ------------------------------------------------------------
    def _line(self, row: dict[str, str]) -> str:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow([row.get(c, "") for c in self.columns])
        return buf.getvalue()

    def _rewrite(self, order: list[str] | None = None) -> None:
        """The whole table through a temporary file renamed over it.

        SIGINT and SIGTERM wait for the rename (:func:`deferred_signals`); a
        failure on the way removes the temporary file: the folder holds the
        old table or the new one, never a ``.tmp``.
        """
        self.close()
        tmp = self.path.with_suffix(".csv.tmp")
        ids = order if order is not None else list(self.rows)
        with deferred_signals():
            try:
                with tmp.open("w", newline="") as f:
                    f.write(self._line({c: c for c in self.columns}))
                    for pid in ids:
                        f.write(self._line(self.rows[pid]))
                    f.flush()
                    os.fsync(f.fileno())
                os.replace(tmp, self.path)
            finally:
                tmp.unlink(missing_ok=True)

    def add(self, point, values: dict, units: dict[str, str]) -> None:
        """Record a finished point (``values``: the worker's row)."""
        row = {"index": str(point.index), "point_id": point.point_id, "condition": point.condition}
        for k, v in point.values:
            row[k] = _fmt(v)
        row["seed_index"], row["seed"] = str(point.seed_index), str(point.seed)
        for k, v in values.items():
            row[k] = _fmt(v)
        self.rows[point.point_id] = row
        self.units.update(units)
        new = [k for k in row if k not in self.columns]
        if new or not self.path.is_file():
            self.columns += new
            self._rewrite()
            return
        with deferred_signals():
            if self._fh is None:
                self._fh = self.path.open("a", newline="")
            self._fh.write(self._line(row))
            self._fh.flush()

    def finalize(self) -> None:
        """Rewrite sorted by point index with the columns in a fixed order; write units."""
        rows = sorted(self.rows.values(), key=lambda r: int(r["index"]))
        fixed = [*LEADING, *self.axis_keys, *TRAILING]
        metrics: list[str] = []
        for r in rows:
            metrics += [k for k in r if k not in fixed and k not in metrics]
        self.columns = fixed + metrics
        self._rewrite([r["point_id"] for r in rows])
        units = {c: self.units.get(c, "") for c in self.columns}
        write_text_atomic(self.out_dir / "units.json", json.dumps(units, indent=2) + "\n")

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def write_bytes_atomic(path: Path, data: bytes) -> Path:
    """``path`` written whole or not at all (a temporary file renamed; signals wait)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with deferred_signals():
        try:
            tmp.write_bytes(data)
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
    return path


def write_text_atomic(path: Path, text: str) -> Path:
    """``path`` written whole or not at all (see :func:`write_bytes_atomic`)."""
    return write_bytes_atomic(path, text.encode())


def write_timeseries(out_dir: Path, point_id: str, data: bytes) -> Path:
    folder = Path(out_dir) / "timeseries"
    folder.mkdir(exist_ok=True)
    return write_bytes_atomic(folder / f"{point_id}.csv.gz", data)


def versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for dist in ("morf-drake", "drake", "numpy", "dask", "distributed", "pandas"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            pass
    return out


def record_provenance(out_dir: Path, run_info: dict) -> None:
    """Append this invocation (command, date, executor, counts) to provenance.json."""
    path = Path(out_dir) / "provenance.json"
    prov = json.loads(path.read_text()) if path.is_file() else {"runs": []}
    entry = {
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": " ".join(sys.argv),
        "versions": versions(),
        "platform": platform.platform(),
        **run_info,
    }
    prov.setdefault("runs", []).append(entry)
    prov["versions"] = entry["versions"]
    write_text_atomic(path, json.dumps(prov, indent=2) + "\n")


def read_results(path: str | Path) -> dict:
    """``results.csv`` as {column: numpy array} (floats where every value parses).

    With pandas installed, ``pandas.read_csv(path)`` reads the same file.
    """
    path = Path(path)
    if path.is_dir():
        path = path / RESULTS
    with path.open(newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        cols: list[list[str]] = [[] for _ in header]
        for rec in reader:
            if len(rec) != len(header):
                continue
            for i, v in enumerate(rec):
                cols[i].append(v)
    out = {}
    for name, vals in zip(header, cols, strict=True):
        try:
            out[name] = np.array([float(v) if v != "" else np.nan for v in vals])
        except ValueError:
            out[name] = np.array(vals, dtype=object)
    return out


def best_seed(
    study_results: str | Path, condition: str, metric: str = "eval_module_measure_mean"
) -> int | None:
    """The seed of ``condition`` whose run scored highest on ``metric`` in a learning
    study's ``summary.csv`` (ties: the lowest seed); None when no run of it has a
    finite value. Raises ``SystemExit`` naming the file when there is no summary."""
    path = Path(study_results) / "summary.csv"
    if not path.is_file():
        raise SystemExit(f"--seed best needs {path} (the learning study's summary)")
    with path.open(newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("condition") == condition]
    scored = []
    for r in rows:
        try:
            v = float(r.get(metric, "nan"))
        except ValueError:
            continue
        if math.isfinite(v):
            scored.append((-v, int(r["seed"])))
    return min(scored)[1] if scored else None


def seed_choice(text: str) -> int | str:
    """A ``--seed`` value: a seed number, or ``best`` (see :func:`best_seed`)."""
    if text == "best":
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a seed number or 'best', got {text!r}") from None


def write_summary_csv(path: Path, rows: list[dict]) -> None:
    """A learning study's ``summary.csv``: one row per run, the columns of every row.

    Floats are written with Python's shortest round-trip ``repr``; a key a row
    lacks is empty.
    """
    cols = list(dict.fromkeys(k for r in rows for k in r))
    with Path(path).open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({k: repr(v) if isinstance(v, float) else v for k, v in r.items()})


def write_trials_csv(path: Path, rows: list[dict]) -> None:
    """A learning study's ``trials.csv``: one row per module trial (run, arm, trial seed).

    The columns of every row, as :func:`write_summary_csv` writes them.
    """
    write_summary_csv(path, rows)


def write_curves_csv(path: Path, curves: dict[str, dict[str, list[np.ndarray]]]) -> None:
    """A learning study's ``curves.csv``: mean and sample SD over runs per iteration.

    ``curves``: condition → quantity → one per-iteration curve per run (over
    the iterations every run has, :func:`morf_drake.learning.figures.stack_curves`).
    """
    with Path(path).open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["condition", "quantity", "iteration", "runs", "mean", "sd"])
        for cond, per_q in curves.items():
            for q, cs in per_q.items():
                its, mean, sd, n = stack_curves(cs)
                for i, m, s in zip(its, mean, sd, strict=True):
                    w.writerow([cond, q, int(i), n, repr(float(m)), repr(float(s))])
