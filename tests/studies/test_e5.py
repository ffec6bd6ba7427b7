"""E5: DIL against AFDC on walking MORF through a supply drop (SPEC 4; Paper II Fig. 10).

Runs the study file's short variant (the two Paper II conditions, two trials,
5 s with the drop at 2.5–4 s) the way CI does and checks that the drop reached
the runs and that the report's "published vs ours" numbers are computed from
``results.csv``.
"""

import csv
import gzip
import re
from pathlib import Path

import numpy as np

from morf_drake.cli import main
from morf_drake.robots.servo import MORF_SERVO_SPEED_SCALE

STUDY = Path(__file__).resolve().parents[2] / "studies" / "e5_supply_drop.yaml"
DROP = (2.5, 4.0)
DIL = (
    '"controller.adaptation=!DualIntegralLearner {parameter_set: paper2_morf, '
    'bias: 0.008, start_delay_steps: 150, phi_max: 0.6}", controller.phi0=0.33'
)
AFDC = (
    '"controller.adaptation=!Afdc {phase_shift: 0.6283185307179586, phi_min: 0.03, '
    'phi_max: 0.6, learning_rate: 8}", controller.phi0=0.33'
)


SUPPLY = f"[{{time: {DROP[0]}, voltage: 12.8}}, {{time: {DROP[1]}, voltage: 15.5}}]"
SETS = [
    "seeds=2",
    "base.duration=5",
    "base.set=[perturbations.sensor_noise_variance=2.4e-6, "
    '"controller.tracking_error={joints: [BC0], form: amplitude}", '
    f'"perturbations.supply={SUPPLY}"]',
    f"conditions=[{{name: DIL, set: [{DIL}]}}, {{name: AFDC, set: [{AFDC}]}}]",
    "record.window=5",
]


def test_e5_short_variant_runs_the_drop_and_computes_published_vs_ours(tmp_path, study_argv):
    assert main(study_argv(STUDY.name, tmp_path, SETS)) == 0
    for name in ("results.csv", "report.md", "figures/phi_against_time.png", "figures/cot.png"):
        assert (tmp_path / name).is_file(), name
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert all(r["status"] == "ok" for r in rows), [r["error"] for r in rows]
    by: dict[str, list] = {}
    for r in rows:
        by.setdefault(r["condition"], []).append(r)
    assert sorted(by) == ["AFDC", "DIL"] and all(len(v) == 2 for v in by.values())
    for r in rows:
        assert 0.03 <= float(r["final_phi"]) <= 0.6, r
        assert float(r["mean_speed"]) > 0.1, r  # MORF walks under both mechanisms
    # Beyond the clamp: the DIL holds φ0 = 0.33 for its 150-step delayed start
    # (2.5 s), then adapts; AFDC's φ is lower at the end of the drop than
    # before it (the joints lag at the lower voltage).
    for r in rows:
        with gzip.open(tmp_path / "timeseries" / f"{r['point_id']}.csv.gz", "rt") as f:
            names = f.readline().strip().split(",")
            data = np.loadtxt(f, delimiter=",", ndmin=2)
        t, phi = data[:, names.index("time")], data[:, names.index("phi")]
        if r["condition"] == "DIL":
            assert np.all(phi[t < 2.5 - 1e-6] == 0.33), r["point_id"]
            assert np.ptp(phi[t > 2.5]) > 0.05, r["point_id"]
        else:
            before = phi[(t > DROP[0] - 0.5) & (t < DROP[0])].mean()
            late = phi[(t > DROP[1] - 0.5) & (t < DROP[1])].mean()
            assert late < before - 0.002, (before, late)
    # The supply schedule reached the runs.
    with gzip.open(tmp_path / "timeseries" / f"{rows[0]['point_id']}.csv.gz", "rt") as f:
        header = f.readline().strip().split(",")
        ts = np.loadtxt(f, delimiter=",", ndmin=2)
    t, v = ts[:, header.index("time")], ts[:, header.index("supply_voltage")]
    assert np.allclose(v[(t > DROP[0] + 0.1) & (t < DROP[1] - 0.1)], 12.8)
    assert np.allclose(v[(t < DROP[0] - 0.1) | (t > DROP[1] + 0.1)], 15.5)

    report = (tmp_path / "report.md").read_text()
    assert "## Published vs ours" in report
    # Each "published vs ours" row holds the paper's value and our mean of results.csv.
    table = report[report.index("## Published vs ours") :]
    # Paper II's CoT is electrical (V·I): ours from the servo model beside it.
    for metric, label, published in (
        ("amplitude_error", "amplitude error", 0.008),
        ("electrical_cost_of_transport", "electrical CoT", 2.75),
    ):
        row = next(ln for ln in table.splitlines() if ln.startswith(f"| {label}, DIL |"))
        ours = np.mean([float(r[metric]) for r in by["DIL"]])
        m = re.match(rf"\| {label}, DIL \| ([0-9.]+) \(Paper II[^|]*\| ([-0-9.e]+) ± ", row)
        assert m, row
        assert float(m.group(1)) == published
        assert float(m.group(2)) == float(f"{ours:.3g}")
        # The ordering row: ours from the means, and whether it is the published one.
        order = next(
            ln for ln in table.splitlines() if ln.startswith(f"| ordering of the {label} |")
        )
        afdc = np.mean([float(r[metric]) for r in by["AFDC"]])
        agrees = afdc > ours
        assert "| AFDC > DIL |" in order
        # The mechanical CoT stays beside it, labelled as not Paper II's kind.
        assert any(ln.startswith("| mechanical CoT, DIL |") for ln in table.splitlines())
        assert order.split("|")[3].strip().startswith("AFDC" if agrees else "DIL"), order
        assert f"same order: **{'yes' if agrees else 'no'}**" in order, order


def test_e5_full_study_points_follow_the_paper2_protocol():
    from morf_drake.context_values import learner_bias, mechanism
    from morf_drake.study.spec import load_study, study_points
    from morf_drake.study.worker import make_scenario

    study = load_study(STUDY)
    assert study.seeds == 5
    points = [p for p in study_points(study) if p.seed_index == 0]
    got = {}
    for p in points:
        sc = make_scenario(study.condition_yaml(p.condition), p.overrides(study))
        assert sc.robot.name == "morf" and sc.robot.supply_voltage == 15.5
        assert [(s.time, s.voltage) for s in sc.perturbations.supply] == [
            (10.0, 12.8),
            (30.0, 15.5),
        ]
        assert sc.perturbations.sensor_noise_variance == 2.4e-6
        got[p.condition] = (mechanism(sc), sc.controller.tracking_error.form)
        if mechanism(sc) == "dil":
            assert sc.controller.adaptation.parameter_set == "paper2_morf"
            assert learner_bias(sc) == (0.03 if p.condition == "DIL_fm" else 0.008)
        if mechanism(sc) == "afdc":
            assert sc.controller.adaptation.learning_rate == 8.0  # Paper II's
        calibrated = not p.condition.endswith("_uncalibrated")
        # The calibrated robot's servo speed, or the datasheet's (factor 1).
        assert sc.robot.servo_speed_scale == (MORF_SERVO_SPEED_SCALE if calibrated else 1.0)
    assert got == {
        "DIL": ("dil", "amplitude"),
        "AFDC": ("afdc", "amplitude"),
        "DIL_fm": ("dil", "forward_model"),
        "DIL_uncalibrated": ("dil", "amplitude"),
        "AFDC_uncalibrated": ("afdc", "amplitude"),
    }
