"""The report's "published vs ours" rows are computed from the results table."""

import numpy as np
import pytest

from morf_drake.sweeps.report import _published_table, published_value
from morf_drake.sweeps.study import PublishedRow, StudyError, study_from_raw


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
    md = _published_table(t, rows, {"final_phi": "rad/step"})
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
