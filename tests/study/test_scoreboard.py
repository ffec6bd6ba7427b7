"""The reproduction scoreboard is regenerated from result folders, one row per E1–E14."""

import re
import textwrap

import pytest

from morf_drake.cli import main
from morf_drake.study.scoreboard import (
    published_table_rows,
    scoreboard_markdown,
    scoreboard_rows,
)
from morf_drake.study.spec import EXPERIMENTS, VERDICTS, StudyError

ORDER = "NA > DL > AFDC > DIL"
REPORT = "\n".join(
    [
        "# E4",
        "",
        "## Published vs ours",
        "",
        "Ours is computed from this run's `results.csv`.",
        "",
        "| quantity | published | ours | ours − published | rows | from |",
        "|---|---|---|---|---|---|",
        f"| ordering of the amplitude error, sled_light | {ORDER} | AFDC > NA > DL > DIL "
        "| same order: **no** | 8 | order |",
        f"| ordering of the amplitude error, morf | {ORDER} | {ORDER} | same order: **yes** "
        "| 8 | order |",
        "| DIL runs ended at a φ clamp (fraction), DIL, morf | none | 0.5 (range 0–1) |  | 2 "
        "| mean |",
        "",
        "**Notes** that follow the table.",
    ]
)


def _results_root(tmp_path):
    root = tmp_path / "results"
    (root / "e4_45s").mkdir(parents=True)
    (root / "e4_45s" / "report.md").write_text(REPORT)
    (root / "e1").mkdir()
    (root / "e1" / "report.md").write_text(
        "# E1\n\n## Published vs ours\n\n"
        "| quantity | published | ours | ours − published | rows | from |\n"
        "|---|---|---|---|---|---|\n"
        "| steady-state error, DIL | removed | 1.5e-05 | +1.5e-05 | 1 | mean |\n"
    )
    return root


def _rows_of(page: str) -> dict[str, list[str]]:
    out = {}
    for line in page.splitlines():
        m = re.match(r"^\| (E\d+)\b", line)
        if m:
            out[m.group(1)] = [c.strip() for c in line.strip().strip("|").split("|")]
    return out


def test_the_command_regenerates_the_page_with_every_experiment(tmp_path):
    root = _results_root(tmp_path)
    out = tmp_path / "docs" / "reproduction.md"
    assert main(["scoreboard", str(root), "--out", str(out)]) == 0
    page = out.read_text()
    rows = _rows_of(page)
    assert list(rows) == list(EXPERIMENTS)  # E1 … E14, in order, once each
    for eid, cells in rows.items():
        assert len(cells) == 7, eid
        verdict = cells[3].split("**")[1]
        assert verdict in VERDICTS, (eid, cells[3])
        if verdict != "not yet built":  # every verdict cites its study file
            assert cells[6].startswith("`studies/"), (eid, cells[6])
    # Ours comes from the results folder: E4's orderings counted over their groups,
    # its stopped fraction quoted; E1's row; E2 has no folder here.
    assert "ordering of the amplitude error: published order in 1 of 2" in rows["E4"][2]
    assert "φ clamp (fraction), DIL, morf: 0.5 (range 0–1)" in rows["E4"][2]
    assert rows["E1"][2] == "steady-state error, DIL: 1.5e-05"
    assert rows["E2"][2].startswith("no results") and "(results missing)" in rows["E2"][3]
    assert "`e1`, `e4_45s`" in page
    # The page is the function's output, byte for byte: the command adds nothing by hand.
    assert page == scoreboard_markdown(root)


def test_verdicts_come_from_the_study_files(tmp_path):
    studies = tmp_path / "studies"
    studies.mkdir()
    (studies / "e2_x.yaml").write_text(
        textwrap.dedent(
            """
            base: {scenario: sled_light_none}
            report:
              scoreboard: {id: E2, verdict: calibration, reason: "fitted knee"}
            """
        )
    )
    (studies / "_scoreboard.yaml").write_text(
        "experiments:\n  - {id: E2, verdict: not yet built}\n  - {id: E13, verdict: reproduced}\n"
    )
    rows = {r.id: r for r in scoreboard_rows(studies)}
    assert rows["E2"].entry.verdict == "calibration" and rows["E2"].study == "e2_x.yaml"
    assert rows["E13"].entry.verdict == "reproduced"  # from the registry
    assert rows["E5"].entry.verdict == "not yet built"  # named by no file
    (studies / "e5_x.yaml").write_text(
        "base: {scenario: sled_light_none}\nreport:\n  scoreboard: {id: E5, verdict: great}\n"
    )
    with pytest.raises(StudyError, match="scoreboard.verdict must be one of"):
        scoreboard_rows(studies)


def test_published_table_rows_stop_at_the_table():
    rows = published_table_rows(REPORT)
    assert [r["quantity"] for r in rows][-1] == "DIL runs ended at a φ clamp (fraction), DIL, morf"
    assert len(rows) == 3 and rows[0]["diff"] == "same order: **no**"
    assert published_table_rows("# no table\n") == []
