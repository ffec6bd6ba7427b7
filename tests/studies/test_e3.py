"""E3: the DIL from several φ0 on the stand converges to one φ (SPEC 4; Paper II Fig. 8).

Runs the study file's short variant (two φ0, short runs) the way CI does:
``morf-drake study studies/e3_dil_convergence.yaml --set ...``.
"""

import csv
from pathlib import Path

from study_helpers import study_argv

from morf_drake.cli import main

STUDY = "e3_dil_convergence.yaml"
NA_SHORT = '[duration=4, "controller.adaptation=!NoAdaptation {}"]'
PHI0 = (0.05, 0.5)


def short_variant(out: Path) -> list[str]:
    return study_argv(
        STUDY,
        out,
        [
            "axes[0].values=" + ",".join(str(p) for p in PHI0),
            "base.duration=12",
            f"conditions[1].set={NA_SHORT}",
            f"conditions[2].set={NA_SHORT[:-1]}, robot.supply_voltage=15.5]",
            "conditions[3].set=[duration=2, robot.supply_voltage=15.5, "
            "robot.servo_speed_scale=1.0]",
            "conditions[4].set=[duration=2, robot.supply_voltage=15.5, robot.time_step=0.004]",
            "record.window=4",
        ],
    )


def test_e3_short_variant_writes_its_report_and_the_dil_runs_converge(tmp_path):
    assert main(short_variant(tmp_path)) == 0
    for name in ("results.csv", "report.md", "study.yaml", "figures/phi_against_time.png"):
        assert (tmp_path / name).is_file(), name
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert {r["condition"] for r in rows} == {
        "DIL",
        "NA",
        "NA_15.5V",
        "DIL_uncalibrated",
        "DIL_4ms_plant",
    }
    assert all(r["status"] == "ok" for r in rows), [r["error"] for r in rows]
    dil = {float(r["controller.phi0"]): r for r in rows if r["condition"] == "DIL"}
    assert sorted(dil) == list(PHI0)
    finals = [float(dil[p]["final_phi"]) for p in PHI0]
    # Started 0.45 apart, the two runs end much closer to each other.
    assert abs(finals[1] - finals[0]) < 0.5 * (PHI0[1] - PHI0[0]), finals
    # NA holds φ where it started; the DIL moved both runs off their φ0.
    na_rows = [r for r in rows if r["condition"] == "NA"]
    na = {float(r["controller.phi0"]): float(r["final_phi"]) for r in na_rows}
    assert na == {p: p for p in PHI0}
    assert all(abs(f - p) > 0.1 for f, p in zip(finals, PHI0, strict=True))
    for r in dil.values():
        assert float(r["phi_ripple"]) >= 0.0 and float(r["phi_converge_time"]) >= 0.0
    report = (tmp_path / "report.md").read_text()
    assert "## Published vs ours" in report and "φ*(amplitude_error = 0.008)" in report
    # The published-vs-ours figures are this run's (here: two φ0), not typed in.
    line = next(x for x in report.splitlines() if "final φ over the six φ0: range" in x)
    spread = 100 * abs(finals[1] - finals[0]) / (0.5 * (finals[0] + finals[1]))
    assert f"| {spread:.2g} % |" in line, line
    assert "| 2 | range_pct of `final_phi`" in line
