"""Per-run timing (``run_timing``, ``benchmarks/learning_run_timing.py``) on a synthetic run."""

import json
import runpy
from pathlib import Path

import pytest
from test_learning_study_report import write_run

from morf_drake.study.learning import run_timing
from morf_drake.study.spec import LearningStudyError

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "learning_run_timing.py"
TASK = """\
rollout: {duration: 14.0}
pibb: {iterations: 30, rollouts: 2}
module: {name: obstacle}
"""


def _run(tmp_path, elapsed=None):
    d = write_run(tmp_path / "run", [[0.0, 0.2], [0.4, 0.6], [0.8, 1.0]])  # wall 1 s per row
    (d / "task.yaml").write_text(TASK)
    if elapsed is not None:
        (d / "checkpoint.json").write_text(json.dumps({"wall_time": elapsed}))
    return d


def test_run_timing_sums_rollouts_and_wall_time(tmp_path):
    t = run_timing(_run(tmp_path, elapsed=3.5))
    assert (t["module"], t["iterations"], t["planned"], t["rollouts"]) == ("obstacle", 3, 31, 6)
    assert t["simulated_min"] == pytest.approx(6 * 14.0 / 60)
    assert t["rollout_wall_min"] == pytest.approx(6.0 / 60)
    assert t["ratio"] == pytest.approx(6 * 14.0 / 6.0)
    assert t["elapsed_min"] == pytest.approx(3.5 / 60)
    assert t["elapsed_ratio"] == pytest.approx(6 * 14.0 / 3.5)
    assert "workers" not in t  # no provenance.json: the run did not finish


def test_benchmark_prints_one_row_per_run(tmp_path, capsys):
    d = _run(tmp_path)
    main = runpy.run_path(str(BENCH))["main"]
    assert main([str(d)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 3
    assert lines[2] == (
        f"| {d.parent.name}/run | obstacle | 3 (31) | 6 | 14 | 1.4 | 0.1 | 14.00 | — | — | — |"
    )  # no checkpoint (elapsed), no provenance (workers)
    assert main([str(tmp_path / "absent")]) == 2


def test_run_timing_without_rollouts_is_an_error(tmp_path):
    d = tmp_path / "empty"
    d.mkdir()
    (d / "learning.csv").write_text("iteration,index,reward,wall_time\n")
    (d / "task.yaml").write_text(TASK)
    with pytest.raises(LearningStudyError, match="no roll-outs"):
        run_timing(d)
