"""E7: the GummiArm's DIL adapts, then slows the arm when it is held (SPEC 4; Paper II Fig. 13).

Runs the study file's short variant (20 s, the forearm held from 12 s to
15 s) the way CI does: ``morf-drake study studies/e7_gummiarm_block.yaml --set ...``.
"""

import csv

from study_helpers import study_argv

from morf_drake.cli import main

STUDY = "e7_gummiarm_block.yaml"
SHORT = '[duration=20, "perturbations.blocks[0].start=12", "perturbations.blocks[0].end=15"]'
PHI0 = 0.0314  # gummiarm_sawing_dil_block's


def test_e7_short_variant_adapts_then_slows_the_held_arm(tmp_path):
    assert main(study_argv(STUDY, tmp_path, [f"base.set={SHORT}"])) == 0
    for name in ("results.csv", "report.md", "figures/phi_against_time.png"):
        assert (tmp_path / name).is_file(), name
    (row,) = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert row["status"] == "ok", row["error"]
    text = ("condition", "status", "error", "point_id")
    r = {k: float(v) for k, v in row.items() if k not in text and v != ""}
    assert [r["event_time_1"], r["event_time_2"]] == [12.0, 15.0]
    # Adapts initially: φ rises well above φ0 and settles within a few seconds.
    assert r["phi_end_0"] > 2 * PHI0
    assert 0.0 < r["learner_time_to_adapt"] < 8.0
    # Held: φ falls at once to a fraction of its adapted value.
    assert r["phi_drop_1"] < 0.35 and r["time_to_adapt_1"] < 2.0
    # Released: φ climbs back.
    assert r["phi_end_2"] > 2 * r["phi_min_1"]
    report = (tmp_path / "report.md").read_text()
    assert "## Published vs ours" in report
    line = next(x for x in report.splitlines() if x.startswith("| lowest φ held / φ before"))
    assert f"| {r['phi_drop_1']:.3g} |" in line  # computed from this run
