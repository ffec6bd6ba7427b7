"""``learning.csv``: the table of a learning run, one row per roll-out.

The columns are :data:`LEAD_COLUMNS`, then the reward's own columns (every
sub-reward, in the order the reward returns them), then :data:`TAIL_COLUMNS`.
The header is fixed by the first iteration's rows; the rows of an iteration
are appended in index order when the iteration is complete.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

import numpy as np

from morf_drake.executors import deferred_signals

#: File name of the table in a run folder.
LEARNING_CSV = "learning.csv"
#: Columns first in learning.csv; the reward's own columns follow, then these last.
LEAD_COLUMNS = ("iteration", "index", "sigma", "reward")
TAIL_COLUMNS = ("speed", "power", "cot", "status", "error", "wall_time")


def _fmt(v) -> str:
    if isinstance(v, float):
        return repr(v)
    return str(v)


class LearningTable:
    """learning.csv: header fixed by the first iteration's rows; appended per iteration."""

    def __init__(self, path: Path):
        self.path = path
        self.columns: list[str] | None = None
        if path.is_file():
            with path.open(newline="") as f:
                reader = csv.reader(f)
                self.columns = next(reader, None)

    def truncate_to(self, iterations: int) -> None:
        """Drop rows of iterations ≥ ``iterations`` (written after the last checkpoint)."""
        if not self.path.is_file():
            return
        with self.path.open(newline="") as f:
            rows = list(csv.reader(f))
        if not rows:
            return
        # A row cut short (a process killed outright mid-write) goes too.
        keep = [rows[0]] + [
            r
            for r in rows[1:]
            if len(r) == len(rows[0]) and r[0].isdigit() and int(r[0]) < iterations
        ]
        tmp = self.path.with_suffix(".csv.tmp")
        with deferred_signals():
            try:
                with tmp.open("w", newline="") as f:
                    csv.writer(f).writerows(keep)
                os.replace(tmp, self.path)
            finally:
                tmp.unlink(missing_ok=True)

    def append(self, rows: list[dict]) -> None:
        """Append one iteration's rows (the first call writes the header).

        The rows go in one write, which SIGINT and SIGTERM wait for.
        """
        buf = io.StringIO()
        w = csv.writer(buf)
        header = self.columns is None
        if header:
            extra = [k for k in rows[0] if k not in LEAD_COLUMNS + TAIL_COLUMNS]
            self.columns = list(LEAD_COLUMNS) + extra + list(TAIL_COLUMNS)
            w.writerow(self.columns)
        for r in rows:
            w.writerow([_fmt(r.get(c, "")) for c in self.columns])
        with deferred_signals():
            with self.path.open("w" if header else "a", newline="") as f:
                f.write(buf.getvalue())


def read_learning_csv(path) -> dict[str, np.ndarray]:
    """learning.csv as columns (numbers as float arrays; status/error as str arrays)."""
    with Path(path).open(newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for c in rows[0] if rows else []:
        vals = [r[c] for r in rows]
        try:
            out[c] = np.array([float(v) if v != "" else np.nan for v in vals])
        except ValueError:
            out[c] = np.array(vals)
    return out


__all__ = ["LEAD_COLUMNS", "LEARNING_CSV", "TAIL_COLUMNS", "LearningTable", "read_learning_csv"]
