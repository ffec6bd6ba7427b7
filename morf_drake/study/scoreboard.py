"""The reproduction scoreboard: one row per thesis experiment E1–E14, from result folders.

``morf-drake scoreboard RESULTS_ROOT --out docs/reproduction.md`` writes a
Markdown page with, per experiment: the published outcome, ours, a verdict
(:data:`~morf_drake.study.spec.VERDICTS`), the one-line reason, the command
that writes the results and the study file it cites.

Where each part comes from:

* the verdict, reason, published line, which report rows to show and the
  command: the study file's ``scoreboard`` section (``report.scoreboard`` in a
  simulation study, ``scoreboard`` in a learning study; a
  :class:`~morf_drake.study.spec.ScoreboardEntry`), so whoever changes a
  study sets its verdict there; experiments without a study file (a script,
  or not built yet) are entries of ``studies/_scoreboard.yaml``; an id that no
  file names is "not yet built";
* ours: the results folder ``RESULTS_ROOT/<results>`` of the study: the rows
  of its ``report.md`` "Published vs ours" table (the study's own report,
  computed from its ``results.csv`` or ``summary.csv`` by the study engine),
  or, for a script, the fields of its JSON summary; an ordering row is
  counted over its groups ("published order in k of n"). A missing folder
  says so; no number is typed by hand.
"""

import re
from dataclasses import dataclass, field
from pathlib import Path

from morf_drake import typed_yaml
from morf_drake.paths import studies_dir
from morf_drake.study.spec import (
    EXPERIMENTS,
    VERDICTS,
    ScoreboardEntry,
    StudyError,
    check_scoreboard_entry,
    typed_from_raw,
)

#: The registry of experiments without a study file of their own.
REGISTRY = "_scoreboard.yaml"
#: Most report rows (or groups of ordering rows) shown in one "ours" cell.
MAX_ITEMS = 4


@dataclass
class RegistryEntry(ScoreboardEntry):
    """An experiment without a study YAML file: its scoreboard row, and where it lives.

    ``study``: the file it cites relative to ``studies/``; empty for one not
    built. Ours is read from its results folder's ``report.md``, as for a
    study file's own entry.
    """

    study: str = ""


@dataclass
class Registry:
    """``studies/_scoreboard.yaml``: the entries of experiments without a study file."""

    experiments: list[RegistryEntry] = field(default_factory=list)


@dataclass
class Row:
    """One scoreboard row, resolved."""

    id: str
    entry: RegistryEntry
    study: str  # the cited file, relative to studies/ ("" when none)


def _entry_of(raw: dict) -> dict | None:
    """The raw ``scoreboard`` section of a study file's data (either kind), if any."""
    if not isinstance(raw, dict):
        return None
    report = raw.get("report")
    if isinstance(report, dict) and isinstance(report.get("scoreboard"), dict):
        return report["scoreboard"]
    sb = raw.get("scoreboard")
    return sb if isinstance(sb, dict) else None


def check_entry(entry: ScoreboardEntry, source: str) -> None:
    """:func:`~morf_drake.study.spec.check_scoreboard_entry`, an id required."""
    if not entry.id:
        raise StudyError(f"{source}: scoreboard.id must be one of E1 … E14, got ''")
    check_scoreboard_entry(entry, source)


def scoreboard_rows(folder: Path | None = None) -> list[Row]:
    """The rows E1–E14 from the study files in ``folder`` (default: the bundled studies).

    A study file's entry wins over the registry's entry of the same id; two
    study files with one id are an error.
    """
    folder = Path(folder) if folder is not None else studies_dir()
    found: dict[str, Row] = {}
    for path in sorted(folder.glob("*.yaml")):
        if path.name == REGISTRY:
            continue
        raw = typed_yaml.parse_yaml(path.read_text("utf-8"), path.name, error=StudyError)
        sb = _entry_of(raw)
        if not sb or not sb.get("id"):
            continue
        entry = typed_from_raw(sb, RegistryEntry, f"{path.name}: scoreboard")
        check_entry(entry, path.name)
        if entry.id in found:
            raise StudyError(
                f"{path.name}: scoreboard.id {entry.id} is also {found[entry.id].study}'s"
            )
        found[entry.id] = Row(entry.id, entry, path.name)
    reg_path = folder / REGISTRY
    if reg_path.is_file():
        raw = typed_yaml.parse_yaml(reg_path.read_text("utf-8"), REGISTRY, error=StudyError)
        registry = typed_from_raw(raw or {}, Registry, REGISTRY)
        for entry in registry.experiments:
            check_entry(entry, REGISTRY)
            found.setdefault(entry.id, Row(entry.id, entry, entry.study))
    rows = []
    for eid in EXPERIMENTS:
        rows.append(
            found.get(eid)
            or Row(
                eid,
                RegistryEntry(id=eid, verdict="not yet built", reason="no study file names it"),
                "",
            )
        )
    return rows


# --------------------------------------------------------------------------- ours


def published_table_rows(report_md: str) -> list[dict]:
    """The rows of a report's "Published vs ours" table: quantity, published, ours, diff."""
    lines = report_md.splitlines()
    try:
        start = next(i for i, ln in enumerate(lines) if ln.strip() == "## Published vs ours")
    except StopIteration:
        return []
    out = []
    header_seen = False
    for ln in lines[start + 1 :]:
        if ln.startswith("## "):
            break
        if not ln.startswith("|"):
            if header_seen and out:
                break
            continue
        cells = [c.strip() for c in ln.strip().strip("|").split("|")]
        if cells and cells[0] == "quantity":
            header_seen = True
            continue
        if set("".join(cells)) <= set("-: ") or len(cells) < 4:
            continue
        out.append(
            {"quantity": cells[0], "published": cells[1], "ours": cells[2], "diff": cells[3]}
        )
    return out


def _ours_from_report(rows: list[dict], prefixes: list[str]) -> str:
    """The "ours" cell: the chosen rows, orderings counted over their groups."""
    chosen = [
        r for r in rows if not prefixes or any(r["quantity"].startswith(p) for p in prefixes)
    ]
    if not chosen:
        return "no matching row in report.md"
    items: list[str] = []
    groups: dict[str, list[dict]] = {}
    for r in chosen:
        key = next((p for p in prefixes if r["quantity"].startswith(p)), r["quantity"])
        groups.setdefault(key, []).append(r)
    for key, rs in groups.items():
        orders = [r for r in rs if r["diff"].startswith("same order:")]
        if orders:
            yes = sum("**yes**" in r["diff"] for r in orders)
            items.append(f"{key}: published order in {yes} of {len(orders)}")
        elif len(rs) == 1 or not prefixes:
            items.extend(f"{r['quantity']}: {_short(r['ours'])}" for r in rs)
        else:
            shown = "; ".join(
                f"{r['quantity'][len(key) :].lstrip(', ')}: {_short(r['ours'])}"
                for r in rs[:MAX_ITEMS]
            )
            more = f" (+{len(rs) - MAX_ITEMS} more)" if len(rs) > MAX_ITEMS else ""
            items.append(f"{key}: {shown}{more}")
    more = f"; +{len(items) - MAX_ITEMS} more rows in report.md" if len(items) > MAX_ITEMS else ""
    return "; ".join(items[:MAX_ITEMS]) + more


def _short(text: str, limit: int = 90) -> str:
    text = re.sub(r"\s+", " ", text)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def ours(row: Row, root: Path) -> tuple[str, bool]:
    """(the "ours" cell, whether the results were found) of ``row`` under ``root``."""
    entry = row.entry
    if entry.verdict == "not yet built":
        return "—", False
    folder = root / (entry.results or entry.id.lower())
    report = folder / "report.md"
    if not report.is_file():
        return f"no results (`RESULTS_ROOT/{folder.name}/report.md` missing)", False
    return _ours_from_report(published_table_rows(report.read_text("utf-8")), entry.rows), True


# --------------------------------------------------------------------------- the page


def _cell(text: str) -> str:
    return re.sub(r"\s+", " ", text).replace("|", "\\|").strip()


def scoreboard_markdown(root: Path, studies: Path | None = None) -> str:
    """The scoreboard page for the result folders under ``root``."""
    root = Path(root)
    rows = scoreboard_rows(studies)
    present = sorted(p.name for p in root.iterdir() if p.is_dir()) if root.is_dir() else []
    lines = [
        "# Reproduction scoreboard",
        "",
        "<!-- Generated by `morf-drake scoreboard RESULTS_ROOT --out docs/reproduction.md`; do "
        "not edit: change a study file's `scoreboard` section or `studies/_scoreboard.yaml`. -->",
        "",
        "One row per experiment of the thesis (SPEC §4). *Published* is the thesis's "
        "outcome; *ours* is read from the study's results folder `RESULTS_ROOT/<folder>` "
        '(its report\'s "published vs ours" rows, computed from its results by the study '
        "engine; an ordering row is counted over its groups, e.g. robot × noise); the "
        "*verdict* and its *reason* are the study file's `scoreboard` section. Verdicts: "
        + ", ".join(f"*{v}*" for v in VERDICTS)
        + " (*calibration*: the study fits one robot number to one published measurement, "
        "so it reproduces nothing by construction).",
        "",
        f"Results root of this page: {len(present)} folder(s)"
        + (f" ({', '.join(f'`{p}`' for p in present)})" if present else "")
        + ". A row whose results are missing says so; regenerate the page after running "
        "the studies.",
        "",
        "| experiment | published | ours | verdict | reason | command | study file |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        e = row.entry
        text, found = ours(row, root)
        verdict = f"**{e.verdict}**" + (
            "" if found or e.verdict == "not yet built" else " (results missing)"
        )
        title = f"{row.id}" + (f" — {e.title}" if e.title else "")
        study = f"`studies/{row.study}`" if row.study else "—"
        command = f"`{e.command}`" if e.command else "—"
        lines.append(
            "| "
            + " | ".join(
                _cell(c)
                for c in (
                    title,
                    e.published or "—",
                    text,
                    verdict,
                    e.reason or "—",
                    command,
                    study,
                )
            )
            + " |"
        )
    return "\n".join(lines) + "\n"


def write_scoreboard(root: Path, out: Path, studies: Path | None = None) -> Path:
    """Write :func:`scoreboard_markdown` of ``root`` to ``out``; returns ``out``."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(scoreboard_markdown(root, studies), "utf-8")
    return out
