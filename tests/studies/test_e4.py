"""E4: NA, DL, AFDC and DIL under a power cut with joint-sensor noise (SPEC 4; Paper I).

Runs the study file's short variant (the light sled leg only, two trials, 4 s
with the current cut at 1.5–3 s) the way CI does: ``morf-drake study
studies/e4_mechanism_comparison.yaml --set ...``, and checks the protocol
reached the runs and the report computes its tables from the results.
"""

import csv
import gzip
import re
from pathlib import Path

import numpy as np

from morf_drake.cli import main
from morf_drake.study import statistics as analysis
from morf_drake.study.store import read_results

STUDY = Path(__file__).resolve().parents[2] / "studies" / "e4_mechanism_comparison.yaml"
PHI0 = 0.28
CUT = (1.5, 3.0)


SETS = [
    "seeds=2",
    "base.duration=4",
    "axes[0].values=[sled_light]",
    "axes[1].values=[1.0]",
    "axes[2].values=[0.08]",
    "axes[3].values=[12.0]",
    "axes[4].values=[[BC]]",
    f"axes[5].values=[{PHI0}]",
    f"axes[6].values=[[{{time: {CUT[0]}, reduction: 1.5}}, {{time: {CUT[1]}, reduction: 0}}]]",
    "axes[7].values=[MX-106]",
    "axes[8].values=[0.05]",
    "axes[9].values=[0.05]",
    "record.window=4",
]
GROUP = "sled_light, MX-106, 0.05"


def _timeseries(path: Path) -> dict:
    with gzip.open(path, "rt") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


def test_e4_short_variant_runs_the_protocol_and_reports_orderings(tmp_path, study_argv):
    assert main(study_argv(STUDY.name, tmp_path, SETS)) == 0
    for name in ("results.csv", "report.md", "study.yaml", "figures/phi_light_sled.png"):
        assert (tmp_path / name).is_file(), name
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert all(r["status"] == "ok" for r in rows), [r["error"] for r in rows]
    by = {}
    for r in rows:
        by.setdefault(r["condition"], []).append(r)
    assert sorted(by) == ["AFDC", "DIL", "DIL_rms", "DL", "NA"]
    assert all(len(v) == 2 for v in by.values())
    # Trials differ by their noise seed only.
    seeds = {r["seed"] for r in rows}
    assert len(seeds) == 2
    # NA never reads the (noisy) sensor for its motion: both trials move the
    # same, so their true-angle error and CoT agree; the noisy error it logs differs.
    na = by["NA"]
    assert float(na[0]["final_phi"]) == PHI0 == float(na[1]["final_phi"])
    assert na[0]["cost_of_transport"] == na[1]["cost_of_transport"]
    assert na[0]["amplitude_error"] == na[1]["amplitude_error"]
    assert na[0]["mean_tracking_error"] != na[1]["mean_tracking_error"]
    # The adapting mechanisms do read the noise: their two trials differ.
    for name in ("DIL", "DIL_rms", "AFDC"):
        assert by[name][0]["final_phi"] != by[name][1]["final_phi"], name
    # Both CoTs are recorded; the electrical one counts the servo's losses on top
    # of the work, so it is the larger here (standby alone: 0.1 A · 12 V = 1.2 W).
    for r in rows:
        assert float(r["electrical_cost_of_transport"]) > float(r["cost_of_transport"]) > 0, r
    # The stopped flag: on every adapting mechanism, absent for NA.
    for r in rows:
        assert r["phi_stopped"] == ("" if r["condition"] == "NA" else "0.0"), r
    # Every mechanism keeps φ in its declared range (0.03–0.6 here).
    for r in rows:
        assert 0.03 <= float(r["final_phi"]) <= 0.6, r
    # Beyond the clamp: NA's φ never leaves φ0; each adapting mechanism's φ
    # moves, away from both bounds, and the power cut (a slower leg, a larger
    # error) leaves it below φ0 at the end of the cut.
    for r in rows:
        series = _timeseries(tmp_path / "timeseries" / f"{r['point_id']}.csv.gz")
        t, phi = series["time"], series["phi"]
        end_of_cut = phi[(t > CUT[1] - 0.5) & (t < CUT[1])]
        if r["condition"] == "NA":
            assert np.all(phi == PHI0), r["point_id"]
            continue
        assert np.ptp(phi) > 0.003, (r["condition"], np.ptp(phi))
        assert 0.1 < phi.min() and phi.max() < 0.5, r["condition"]
        if r["condition"] == "DIL_rms":
            # The √2·RMS reading is not the papers' extremum reading: under this
            # noise it reads the amplitude high, so its φ may rise (docs/studies.md, E4).
            continue
        assert end_of_cut.mean() < PHI0 - 0.0005, (r["condition"], end_of_cut.mean())
    for r in by["DIL"]:
        assert float(r["final_phi"]) < PHI0 - 0.005, r  # the DIL settles lower
    # The power cut reached the runs: the kept time series (only the chosen
    # columns) show the current limit lowered by 1.5 A between the cut times.
    ts = _timeseries(tmp_path / "timeseries" / f"{rows[0]['point_id']}.csv.gz")
    assert set(ts) == {"time", "phi", "current_limit", "tracking_error_filtered"}
    t, i_lim = ts["time"], ts["current_limit"]
    during = i_lim[(t > CUT[0] + 0.1) & (t < CUT[1] - 0.1)]
    outside = i_lim[(t < CUT[0] - 0.1) | (t > CUT[1] + 0.1)]
    assert np.allclose(outside - during.mean(), 1.5)

    report = (tmp_path / "report.md").read_text()
    assert "## Published vs ours" in report
    # The summary table has a row per robot × mechanism with n = 2.
    for name in by:
        bias = "0.05" if name.startswith("DIL") else "—"
        assert re.search(
            rf"\| sled_light \| MX-106 \| 0.05 \| {bias} \| {name} \| .* \| 2 \|", report
        ), name
    # The "published vs ours" orderings, per robot, are computed from results.csv.
    cols = read_results(tmp_path)
    table = report[report.index("## Published vs ours") :]
    # The orderings are of Paper I's four mechanisms (DIL_rms has rows of its own).
    keep = np.isin(cols["condition"], ["NA", "DL", "AFDC", "DIL"])
    cols4 = {k: v[keep] for k, v in cols.items()}
    assert keep.sum() == 8
    for metric, label in (
        ("amplitude_error", "amplitude error"),
        ("forward_model_error", "sample-wise BC error"),
        ("cost_of_transport", "mechanical CoT"),
        ("electrical_cost_of_transport", "electrical CoT"),
    ):
        (cmp,) = analysis.compare(cols4, metric, "condition", ["robot.name"])
        ours = list(reversed(cmp.ordering))
        agrees = ours == ["NA", "DL", "AFDC", "DIL"]
        line = next(
            ln
            for ln in table.splitlines()
            if ln.startswith(f"| ordering of the {label}, {GROUP} |")
        )
        cells = [c.strip() for c in line.split("|")]
        assert cells[2].startswith("NA > DL > AFDC > DIL"), line
        assert cells[3].startswith(ours[0]) and cells[3].endswith(ours[-1]), line
        assert cells[4] == f"same order: **{'yes' if agrees else 'no'}**", line
        assert cells[5] == "8", line
    # The DIL's φ and speed sit beside the orderings (a DIL that stops walking is no win).
    for name in by:
        bias = "0.05" if name.startswith("DIL") else "—"
        assert f"| final φ (rad/step), {GROUP}, {name}, {bias} |" in table, name
        assert f"| mean speed, {GROUP}, {name}, {bias} |" in table, name
    # The bias threshold against AFDC, per reading, is computed from the same rows.
    afdc = np.mean(cols["amplitude_error"][cols["condition"] == "AFDC"])
    for cond, label in (("DIL", ""), ("DIL_rms", ", RMS reading")):
        dil = np.mean(cols["amplitude_error"][cols["condition"] == cond])
        line = next(
            ln
            for ln in table.splitlines()
            if ln.startswith(f"| largest β with the DIL's amplitude error below AFDC's{label}, ")
        )
        ours = line.split("|")[3].strip()
        assert ours.startswith("0.05 (") if dil < afdc else ours.startswith("none"), line


def test_e4_full_study_loads_every_robot_and_mechanism_with_the_paper1_protocol():
    """Every point of the full study (4 robots × 2 noises × 11 arms, trial 0) is a valid
    scenario; the bias varies on the DIL arms only, both noise readings and MX-106 MORF run."""
    from morf_drake.study.spec import load_study, study_points
    from morf_drake.study.worker import make_scenario, mechanism

    study = load_study(STUDY)
    assert study.seeds == 10
    points = [p for p in study_points(study) if p.seed_index == 0]
    assert len(points) == 4 * 2 * (4 + 4 + 3)
    bias_key, noise_key = "controller.adaptation.bias", "perturbations.sensor_noise_variance"
    for p in points:  # the bias varies on the DIL arms only; both noise readings everywhere
        values = dict(p.values)
        assert values[noise_key] in (0.05, 0.0025)  # σ² = 0.05 rad², σ = 0.05 rad
        assert (bias_key in values) == p.condition.startswith("DIL"), p.label()
    # Every arm and robot at one noise reading and the published bias, loaded (20 points).
    seen = set()
    for p in points:
        values = dict(p.values)
        if values[noise_key] != 0.05 or values.get(bias_key, 0.05) != 0.05:
            continue
        sc = make_scenario(study.condition_yaml(p.condition), p.overrides(study))
        assert sc.duration == 600.0
        assert [c.time for c in sc.perturbations.current] == [200.0, 400.0]
        assert sc.controller.tracking_error.form == "amplitude"
        reading = sc.controller.tracking_error.amplitude_reading
        assert reading == ("rms" if p.condition == "DIL_rms" else "extremum")
        adapt = sc.controller.adaptation
        if mechanism(sc) in ("dl", "dil"):
            assert adapt.parameter_set == "paper1" and adapt.bias == 0.05
        seen.add((sc.robot.name, sc.robot.servo, p.condition))
        if sc.robot.name == "morf":
            assert sc.controller.tracking_error.joints == ["BC1"]
            assert sc.robot.total_mass == 4.2
            # Paper I's MX-106 MORF at the sled legs' 12 V and 1.5 A cut; ours at 14.8 V, 1.05 A.
            cut = sc.perturbations.current[0].reduction
            assert (sc.robot.servo, sc.robot.supply_voltage, cut) in (
                ("XM430-W350", 14.8, 1.05),
                ("MX-106", 12.0, 1.5),
            )
    assert len(seen) == 4 * 5
