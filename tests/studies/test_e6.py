"""E6: the DIL reacts to a held leg and to a supply drop (SPEC 4; Paper II Figs. 11-12).

Runs the study file's short variant (the same events compressed into 12 s on
the stand and 24 s walking) the way CI does: ``morf-drake study
studies/e6_dil_perturbations.yaml --set ...``.
"""

import csv
import math
from pathlib import Path

from study_helpers import study_argv

from morf_drake.cli import main

STUDY = "e6_dil_perturbations.yaml"
STAND = (
    '[duration=12, robot.supply_voltage=15.5, "perturbations.blocks[0].start=7", '
    '"perturbations.blocks[0].end=9"]'
)
WALK = (
    '[duration=24, "controller.tracking_error={joints: [BC0], form: amplitude}", '
    "controller.adaptation.bias=0.008, controller.adaptation.start_delay_steps=60, "
    '"perturbations.supply=[{time: 8.0, voltage: 12.8}, {time: 13.0, voltage: 15.5}]", '
    '"perturbations.blocks[0].start=18", "perturbations.blocks[0].end=21"]'
)


def short_variant(out: Path) -> list[str]:
    """The header's short variant: the two Paper II conditions only, compressed."""
    conditions = (
        f"conditions=[{{name: stand, set: {STAND}}}, "
        f"{{name: walking, scenario: morf_walk_dil_events, set: {WALK}}}]"
    )
    return study_argv(STUDY, out, [conditions])


def test_e6_short_variant_adapts_to_each_event_and_reports_them(tmp_path):
    assert main(short_variant(tmp_path)) == 0
    for name in ("results.csv", "report.md", "figures/phi_stand.png", "figures/phi_walking.svg"):
        assert (tmp_path / name).is_file(), name
    rows = {r["condition"]: r for r in csv.DictReader((tmp_path / "results.csv").open())}
    assert set(rows) == {"stand", "walking"}
    assert all(r["status"] == "ok" for r in rows.values()), [r["error"] for r in rows.values()]
    stand, walk = ({k: float(v) for k, v in rows[c].items() if _num(v)} for c in rows)
    # The events are where the short variant put them.
    assert [stand["event_time_1"], stand["event_time_2"]] == [7.0, 9.0]
    assert [walk[f"event_time_{i}"] for i in (1, 2, 3, 4)] == [8.0, 13.0, 18.0, 21.0]
    # Held: φ falls to a small fraction of its adapted value (on the stand within seconds).
    for r, k in ((stand, 1), (walk, 3)):
        assert r[f"phi_drop_{k}"] < 0.25, r[f"phi_drop_{k}"]
    assert stand["time_to_adapt_1"] < 2.0
    # Walking with Paper II's amplitude error: φ moves down from φ0 = 0.35 before
    # the drop and is lower at 12.8 V. (The Paper II DIL swings about its set point
    # on walking MORF -- E5 -- so φ need not stay within the ±5 % band that times
    # an adaptation; those times may be n/a here.)
    assert walk["phi_end_0"] < 0.35
    assert walk["phi_end_1"] < walk["phi_end_0"]
    report = (tmp_path / "report.md").read_text()
    assert "## Published vs ours" in report
    line = next(x for x in report.splitlines() if x.startswith("| walking: φ adapted at 15.5 V"))
    assert f"| {walk['phi_end_0']:.3g} rad/step |" in line  # computed from this run


def _num(v: str) -> bool:
    try:
        return math.isfinite(float(v))
    except ValueError:
        return False
