"""Axes for some conditions only, rows left out of "published" rows, the threshold stat."""

import textwrap

import numpy as np
import pytest

from morf_drake.study import statistics as analysis
from morf_drake.study.report import published_table, published_value
from morf_drake.study.spec import PublishedRow, StudyError, load_study, study_points


def _study(text: str, tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text(textwrap.dedent(text))
    return load_study(p)


STUDY = """
    base: {scenario: sled_light_none, duration: 0.5}
    seeds: 2
    axes:
      - {key: robot.supply_voltage, values: [12.0, 11.0]}
      - {key: controller.adaptation.bias, values: [0.01, 0.05], conditions: [DIL]}
    conditions:
      - {name: DIL, scenario: sled_light_dil}
      - {name: AFDC, set: ["controller.adaptation=!Afdc {}"]}
    """


def test_an_axis_for_some_conditions_only(tmp_path):
    s = _study(STUDY, tmp_path)
    pts = study_points(s)
    dil = [p for p in pts if p.condition == "DIL"]
    afdc = [p for p in pts if p.condition == "AFDC"]
    assert len(dil) == 2 * 2 * 2 and len(afdc) == 2 * 2  # AFDC does not repeat per bias
    assert all("controller.adaptation.bias" not in dict(p.values) for p in afdc)
    assert {dict(p.values)["controller.adaptation.bias"] for p in dil} == {0.01, 0.05}
    assert len({p.point_id for p in pts}) == len(pts)


def test_axis_conditions_must_name_conditions(tmp_path):
    with pytest.raises(StudyError, match=r"axes\[1\].conditions.*'DLL'"):
        _study(STUDY.replace("conditions: [DIL]", "conditions: [DLL]"), tmp_path)


def _rows():
    # AFDC: error 0.02 (two trials); DIL at bias 0.01: 0.012 and a stopped run's 0.001;
    # at bias 0.05: 0.05. Empty bias cells for AFDC are NaN, as read_results gives them.
    return {
        "status": np.array(["ok"] * 7, dtype=object),
        "condition": np.array(["AFDC", "AFDC", "DIL", "DIL", "DIL", "DIL", "DIL"], dtype=object),
        "bias": np.array([np.nan, np.nan, 0.01, 0.01, 0.01, 0.05, 0.05]),
        "err": np.array([0.02, 0.02, 0.012, 0.012, 0.001, 0.05, 0.05]),
        "phi_stopped": np.array([0, 0, 0, 0, 1, 0, 0], dtype=float),
    }


def test_threshold_is_the_largest_x_below_the_reference_and_exclusions_are_counted():
    row = PublishedRow(
        quantity="β*",
        metric="err",
        stat="threshold",
        x="bias",
        reference="AFDC",
        exclude=["phi_stopped=1"],
    )
    v, text, n = published_value(_rows(), row)
    assert v == 0.01 and n == 6  # the stopped run is left out
    assert text.startswith("0.01 (AFDC 0.02; by bias: 0.01: 0.012, 0.05: 0.05")
    line = published_table(_rows(), [row], {}).splitlines()[-1]
    assert "left out: 1 with `phi_stopped=1`" in line
    # Nothing below the reference: no threshold.
    rows = _rows()
    rows["condition"][:2] = "X"
    row.reference = "X"
    rows["err"][:2] = 0.0001
    v, text, _ = published_value(rows, row)
    assert np.isnan(v) and text.startswith("none of the swept values")


def test_empty_cells_group_together():
    comparisons = analysis.compare(_rows(), "err", "condition", ["bias"])
    groups = {str(c.group["bias"]): c for c in comparisons}
    assert sorted(groups) == sorted(["0.01", "0.05", analysis.NOT_APPLICABLE])
    # The two AFDC rows (no bias) are one group of two, not two groups of one.
    assert [(st.name, st.n) for st in groups[analysis.NOT_APPLICABLE].stats] == [("AFDC", 2)]
