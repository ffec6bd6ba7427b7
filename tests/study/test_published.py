"""The report's "published vs ours" rows are computed from the results table."""

import numpy as np
import pytest

from morf_drake.study.report import published_table, published_value
from morf_drake.study.spec import PublishedRow, StudyError, study_from_raw


def _table():
    phi = np.round(np.arange(0.05, 0.51, 0.05), 2)
    n = phi.size
    return {
        "status": np.array(["ok"] * (2 * n) + ["failed"], dtype=object),
        "condition": np.array(["NA"] * n + ["DIL"] * n + ["DIL"], dtype=object),
        "controller.phi0": np.concatenate([phi, phi, [0.05]]),
        # NA: the error grows linearly, 0.1·φ; it reaches 0.02 at φ = 0.2.
        "amplitude_error": np.concatenate([0.1 * phi, np.zeros(n), [9.0]]),
        # DIL: final φ 0.29 ± 0.01 alternating; the failed row's 5.0 must not count.
        "final_phi": np.concatenate([phi, 0.29 + 0.01 * (-1) ** np.arange(n), [5.0]]),
    }


def test_statistics_over_the_filtered_ok_rows():
    t = _table()
    row = PublishedRow(quantity="q", metric="final_phi", where=["condition=DIL"], stat="mean")
    v, text, n = published_value(t, row)
    assert n == 10 and v == pytest.approx(0.29)
    assert "range 0.28–0.3" in text
    row.stat = "range_pct"
    assert published_value(t, row)[0] == pytest.approx(100 * 0.02 / 0.29)
    row.where = ["condition=DIL", "controller.phi0=0.1,0.3"]  # one of two values
    row.stat = "count"
    assert published_value(t, row)[0] == 2
    row.stat = "sd"
    assert published_value(t, row)[0] == pytest.approx(0.0)  # both have k odd: 0.28
    sp = PublishedRow(
        quantity="φ*",
        metric="amplitude_error",
        where=["condition=NA"],
        stat="set_point",
        x="controller.phi0",
        bias=0.02,
    )
    assert published_value(t, sp)[0] == pytest.approx(0.2, abs=1e-9)


def test_table_gives_ours_minus_published_and_marks_missing_columns():
    t = _table()
    rows = [
        PublishedRow(
            quantity="mean",
            published="≈ 0.27",
            value=0.27,
            metric="final_phi",
            where=["condition=DIL"],
        ),
        PublishedRow(quantity="absent", metric="no_such_column"),
    ]
    md = published_table(t, rows, {"final_phi": "rad/step"})
    mean_line = next(x for x in md.splitlines() if x.startswith("| mean |"))
    assert "0.29 (range 0.28–0.3) rad/step" in mean_line and "+0.02 (+7 %)" in mean_line
    assert "| absent |  | n/a (" in md


def test_bad_published_rows_are_refused_naming_the_key():
    base = {"base": {"duration": 1.0}}
    bad = {"report": {"published": [{"quantity": "q", "metric": "m", "stat": "mode"}]}}
    with pytest.raises(StudyError, match=r"report.published\[0\].stat' must be one of"):
        study_from_raw({**base, **bad}, "s.yaml")
    bad = {
        "report": {
            "published": [
                {"quantity": "q", "metric": "m", "stat": "set_point", "x": "controller.phi0"}
            ]
        }
    }
    with pytest.raises(StudyError, match=r"report.published\[0\].bias' must be a number"):
        study_from_raw({**base, **bad}, "s.yaml")
    bad = {"report": {"published": [{"quantity": "q", "metric": "m", "where": ["x"]}]}}
    with pytest.raises(StudyError, match=r"report.published\[0\].where': expected"):
        study_from_raw({**base, **bad}, "s.yaml")


def _mechanisms():
    """Two robots × three mechanisms × three trials of a metric with a known order."""
    means = {("A", "NA"): 3.0, ("A", "DL"): 2.0, ("A", "DIL"): 1.0}
    means |= {("B", "NA"): 2.0, ("B", "DL"): 2.0, ("B", "DIL"): 5.0}
    cond, robot, err = [], [], []
    for (r, c), m in means.items():
        for k in range(3):
            cond.append(c)
            robot.append(r)
            err.append(m + 0.01 * (k - 1))
    n = len(err)
    return {
        "status": np.array(["ok"] * n, dtype=object),
        "condition": np.array(cond, dtype=object),
        "robot.name": np.array(robot, dtype=object),
        "amplitude_error": np.array(err),
    }


def test_an_order_row_per_group_tests_neighbours_and_says_whether_it_agrees():
    row = PublishedRow(
        quantity="ordering",
        metric="amplitude_error",
        stat="order",
        order=["NA", "DL", "DIL"],
        group_by=["robot.name"],
    )
    md = published_table(_mechanisms(), [row], {})
    a = next(x for x in md.splitlines() if x.startswith("| ordering, A |"))
    b = next(x for x in md.splitlines() if x.startswith("| ordering, B |"))
    assert "| NA > DL > DIL |" in a and "same order: **yes**" in a and "| 9 |" in a
    # B: DIL highest; NA and DL have equal means, so Welch's test cannot separate them.
    assert "| DIL > " in b and " ≈ " in b and "same order: **no**" in b
    # Without group_by the row pools both robots (18 rows).
    row.group_by = []
    v, _text, n = published_value(_mechanisms(), row)
    assert n == 18 and v == 0.0  # pooled means: DIL 3.0 > NA 2.5 > DL 2.0
    # Only one of the published names present: no verdict.
    row.where = ["condition=DIL"]
    line = published_table(_mechanisms(), [row], {}).splitlines()[-1]
    assert "missing: NA, DL" in line and "n/a (fewer than two" in line


def test_values_split_by_group_and_bad_order_rows_are_refused():
    row = PublishedRow(
        quantity="DIL error",
        published="0.5",
        value=0.5,
        metric="amplitude_error",
        where=["condition=DIL"],
        stat="mean_sd",
        group_by=["robot.name"],
    )
    md = published_table(_mechanisms(), [row], {"amplitude_error": "rad"})
    assert "| DIL error, A | 0.5 | 1 ± 0.01 rad | +0.5 (+100 %) | 3 |" in md
    assert "| DIL error, B | 0.5 | 5 ± 0.01 rad | +4.5 (+900 %) | 3 |" in md
    base = {"base": {"duration": 1.0}}
    bad = {"report": {"published": [{"quantity": "q", "metric": "m", "stat": "order"}]}}
    with pytest.raises(StudyError, match=r"report.published\[0\].order' must list"):
        study_from_raw({**base, **bad}, "s.yaml")
    bad = {"report": {"published": [{"quantity": "q", "metric": "m", "order": ["A", "B"]}]}}
    with pytest.raises(StudyError, match=r"report.published\[0\].order' needs stat order"):
        study_from_raw({**base, **bad}, "s.yaml")


def test_the_old_published_table_form_is_refused_naming_the_key():
    # Published values and orderings are rows of report.published; a table of
    # kind "published" is no table kind.
    raw = {"base": {"duration": 1.0}, "report": {"tables": [{"kind": "published", "metric": "x"}]}}
    with pytest.raises(StudyError, match=r"'report.tables\[0\].kind' must be one of"):
        study_from_raw(raw, "s.yaml")
    old = {"kind": "comparison", "metric": "x", "order": ["NA", "DL"]}
    raw = {"base": {"duration": 1.0}, "report": {"tables": [old]}}
    with pytest.raises(StudyError, match=r"unknown key 'report.tables\[0\].order'"):
        study_from_raw(raw, "s.yaml")
