"""E8 and E9 learning studies in a short variant: every condition runs, is evaluated, reported."""

import csv
from pathlib import Path

from morf_drake.learning.table import read_learning_csv
from morf_drake.learning.task import resolve_initial_policy
from morf_drake.paths import reference_dir
from morf_drake.policy.files import read_policy
from morf_drake.study.learning import condition_task, run_learning_study
from morf_drake.study.spec import load_learning_study

STUDIES = Path(__file__).resolve().parents[2] / "studies"
SHORT = [
    "pibb.iterations=1",
    "pibb.rollouts=2",
    "rollout.hold_time=0.5",
    "reward.start=0.8",
]


def _run_short(name, tmp_path, duration):
    """``duration``: of each roll-out (s); E9's prior needs 1.6 s to walk clearly (> 1 cm)."""
    overrides = [*SHORT, f"rollout.duration={duration}"]
    return run_learning_study(
        STUDIES / name, tmp_path, workers=1, overrides=overrides, seeds=[1], progress=False
    )


def _summary(out):
    with (out / "summary.csv").open(newline="") as f:
        return list(csv.DictReader(f))


def test_e8_short_variant(tmp_path):
    study = load_learning_study(STUDIES / "e8_encodings.yaml")
    assert [c.name for c in study.conditions] == [
        "indirect",
        "semi_indirect",
        "direct",
        "cpg_only",
    ]
    out = _run_short("e8_encodings.yaml", tmp_path, 1.2)
    rows = _summary(out)
    assert [r["condition"] for r in rows] == ["indirect", "semi_indirect", "direct", "cpg_only"]
    for r in rows:
        assert int(r["iterations"]) == 2
        assert r["eval_status"] == "ok"
        assert float(r["eval_reward"]) == float(r["eval_reward"])  # finite, not NaN
    report = (out / "report.md").read_text()
    assert "| cpg_only | 1 | 2 |" in report and "Published:" in report
    assert "final CoT" in report and "distance after release (m)" in report
    with (out / "curves.csv").open(newline="") as f:
        curves = list(csv.DictReader(f))
    assert {r["condition"] for r in curves if r["quantity"] == "reward"} == {
        "indirect",
        "semi_indirect",
        "direct",
        "cpg_only",
    }
    assert (out / "learning_curves.png").is_file()
    if reference_dir() is not None:
        assert "Reference policy `RL_job_base.json` under the same reward" in report
        assert "Original learning logs (5 runs" in report
    for c in ("indirect", "cpg_only"):
        assert (out / c / "learning_curve.png").is_file()
        assert (out / c / "seed_1" / "policy.json").is_file()
    # Paper III: the CPG-RBF encodings start from a static posture, the CPG alone from its
    # standard oscillating output, which walks at iteration 0 (σ = 0: the start itself).
    d0 = {
        c: read_learning_csv(out / c / "seed_1" / "learning.csv")["distance"][0]
        for c in ("indirect", "cpg_only")
    }
    assert abs(d0["indirect"]) < 0.003
    assert d0["cpg_only"] > 0.008
    assert study.seeds == [1, 2, 3, 4, 5]  # Paper III: 5 runs per encoding


def test_e9_short_variant(tmp_path):
    study = load_learning_study(STUDIES / "e9_morf_d_prior.yaml")
    tasks = {c.name: condition_task(study, c, 1) for c in study.conditions}
    # Paper III: scratch ~200 iterations of 8 x 5 s; the prior is the converged
    # semi-indirect policy of the healthy MORF (learned here, bundled).
    assert tasks["scratch"].pibb.iterations >= 200
    assert {t.rollout.duration for t in tasks.values()} == {5.0}
    assert tasks["prior"].initial.policy == "base_walking_semi_indirect_s1"
    prior = read_policy(resolve_initial_policy(tasks["prior"]))
    assert prior.encoding == "semi_indirect"
    assert prior.metadata["learned_encoding"] == "semi_indirect"
    assert prior.metadata["middle_legs_lifted"] is False
    assert "morf-drake learn studies/e8_encodings.yaml" in prior.metadata["provenance"]
    out = _run_short("e9_morf_d_prior.yaml", tmp_path, 1.6)
    rows = _summary(out)
    assert [r["condition"] for r in rows] == ["scratch", "prior"]
    report = (out / "report.md").read_text()
    assert "until the seed-mean of the iteration's mean reward first reaches" in report
    assert "| prior |" in report and "| scratch |" in report
    # Iteration 0 (σ = 0): the healthy prior walks on MORF-D, scratch stands.
    d = {
        c: read_learning_csv(out / c / "seed_1" / "learning.csv")["distance"][0]
        for c in ("scratch", "prior")
    }
    assert abs(d["scratch"]) < 0.005
    assert d["prior"] > 0.01
