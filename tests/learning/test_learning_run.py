"""Short learning runs: outputs, Diagram reuse, same table for 1 and 2 workers and after resume."""

import csv
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from morf_drake import executors
from morf_drake.cli import main
from morf_drake.learning import rollout
from morf_drake.learning.table import read_learning_csv
from morf_drake.learning.task import load_task
from morf_drake.learning.train import LearningRunError, learn
from morf_drake.policy.files import read_policy

#: A short variant of base_walking: 3 iterations (baseline + 2) of 2 roll-outs of 1.6 s.
SHORT = [
    "pibb.iterations=2",
    "pibb.rollouts=2",
    "rollout.duration=1.6",
    "rollout.hold_time=0.5",
    "reward.start=0.8",
    "rollout.set=[robot.time_step=0.008]",
]


def _rows_without_wall_time(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    i = rows[0].index("wall_time")
    return [r[:i] + r[i + 1 :] for r in rows]


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    before = dict(rollout.stats)
    outcome = learn(load_task("base_walking", SHORT), out, workers=1, progress=False)
    return out, outcome, before, dict(rollout.stats)


def test_short_run_writes_every_output(serial_run):
    out, outcome, _, _ = serial_run
    assert outcome.iterations_done == 3 and not outcome.interrupted
    for name in (
        "learning.csv",
        "checkpoint.json",
        "policy.json",
        "policy_final.json",
        "task.yaml",
        "learning_curve.png",
        "sub_rewards.png",
        "provenance.json",
    ):
        assert (out / name).is_file(), name
    table = read_learning_csv(out / "learning.csv")
    assert table["iteration"].tolist() == [0, 0, 1, 1, 2, 2]
    assert table["index"].tolist() == [0, 1] * 3
    assert {"reward", "distance", "instability", "height_error", "slippage", "cot"} <= set(table)
    assert set(table["status"]) == {"ok"}
    # Iteration 0 is the σ = 0 baseline: both roll-outs identical; then σ = 2σ0.
    assert table["sigma"].tolist()[:4] == [0.0, 0.0, 0.04, 0.04]
    assert table["reward"][0] == table["reward"][1]
    assert table["reward"][2] != table["reward"][3]
    # The reward is the weighted sum of its parts.
    parts = table["w_distance"] - table["w_instability"] - table["w_height_error"]
    np.testing.assert_allclose(table["reward"], parts - table["w_slippage"], rtol=1e-12)
    best = read_policy(out / "policy.json")
    assert best.metadata["reward_value"] == pytest.approx(table["reward"].max())
    assert best.metadata["robot"] == "morf" and best.metadata["reward"] == "base_walking"
    assert best.base_weights.shape == (3, 20) and best.encoding == "indirect"
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["rollouts_done"] == 6 and prov["simulated_time_s"] == pytest.approx(9.6)


def test_each_worker_builds_the_rollout_diagram_once(serial_run):
    _, _, before, after = serial_run
    assert after["builds"] - before["builds"] <= 1
    assert after["reuses"] - before["reuses"] >= 5


def test_two_workers_give_the_same_table(serial_run, tmp_path):
    out, _, _, _ = serial_run
    learn(load_task("base_walking", SHORT), tmp_path, workers=2, progress=False)
    assert _rows_without_wall_time(tmp_path / "learning.csv") == _rows_without_wall_time(
        out / "learning.csv"
    )
    assert json.loads((tmp_path / "provenance.json").read_text())["executor"] == "processes"
    assert read_policy(tmp_path / "policy_final.json").base_weights.tolist() == (
        read_policy(out / "policy_final.json").base_weights.tolist()
    )


@pytest.mark.skipif(
    not executors.dask_available(),
    reason='Dask is not installed (pip install "morf-drake[dask]")',
)
def test_a_dask_local_cluster_gives_the_same_table(serial_run, tmp_path):
    out, _, _, _ = serial_run
    learn(load_task("base_walking", SHORT), tmp_path, dask_local=2, progress=False)
    assert _rows_without_wall_time(tmp_path / "learning.csv") == _rows_without_wall_time(
        out / "learning.csv"
    )
    assert json.loads((tmp_path / "provenance.json").read_text())["executor"] == "dask"


def test_a_finished_run_extended_in_place_gives_the_longer_runs_table(serial_run, tmp_path):
    """A finished 1-iteration run, resumed with pibb.iterations=2, runs only iteration 2."""
    out, _, _, _ = serial_run
    task = load_task("base_walking", SHORT)
    shorter = load_task("base_walking", [*SHORT, "pibb.iterations=1"])
    first = learn(shorter, tmp_path, workers=1, progress=False)
    assert not first.interrupted and first.iterations_done == 2
    with pytest.raises(LearningRunError, match="--resume"):
        learn(task, tmp_path, workers=1, progress=False)
    other = load_task("base_walking", [*SHORT, "seed=5"])
    with pytest.raises(LearningRunError, match="task differs at 'seed'"):
        learn(other, tmp_path, workers=1, progress=False, resume=True)
    more = learn(task, tmp_path, workers=1, progress=False, resume=True)
    assert more.rollouts_run == 2 and more.iterations_done == 3
    assert _rows_without_wall_time(tmp_path / "learning.csv") == _rows_without_wall_time(
        out / "learning.csv"
    )
    assert "iterations: 2" in (tmp_path / "task.yaml").read_text()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc (Linux)")
def test_sigterm_to_a_two_worker_learning_run_keeps_whole_iterations(
    serial_run, tmp_path, capsys, processes
):
    out, _, _, _ = serial_run
    argv = ["learn", "base_walking", "--out", str(tmp_path), "--no-progress"]
    for item in SHORT:
        argv += ["--set", item]
    cmd = [sys.executable, "-m", "morf_drake.cli", *argv, "--workers", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    table = tmp_path / "learning.csv"
    try:
        deadline = time.monotonic() + 120
        while not (table.is_file() and len(table.read_text().splitlines()) >= 3):
            assert time.monotonic() < deadline and proc.poll() is None, "no iteration finished"
            time.sleep(0.02)
        workers = processes.children(proc.pid)
        assert len(workers) == 2, workers
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    ended = time.monotonic()
    assert proc.returncode == 143, err
    while any(processes.alive(p) for p in workers):
        assert time.monotonic() - ended < 5.0, "a worker outlived the run by 5 s"
        time.sleep(0.02)
    assert not list(tmp_path.rglob("*.tmp"))
    done = json.loads((tmp_path / "checkpoint.json").read_text())["optimiser"]["iteration"]
    rows = _rows_without_wall_time(table)[1:]
    assert 1 <= done < 3 and len(rows) == 2 * done  # whole iterations, as checkpointed
    assert f"after {done} finished iteration(s)" in err
    capsys.readouterr()
    assert main([*argv, "--workers", "1", "--resume"]) == 0
    assert _rows_without_wall_time(table) == _rows_without_wall_time(out / "learning.csv")


def test_a_scenario_runs_the_learned_policy_file(serial_run, tmp_path):
    from morf_drake.build import build_scenario
    from morf_drake.scenario import load_scenario

    out, _, _, _ = serial_run
    policy = read_policy(out / "policy.json")
    # Stored as semi-indirect too, to check that the file's own encoding is used.
    from morf_drake.policy.files import Policy, write_policy

    semi = write_policy(
        tmp_path / "semi.json",
        Policy(np.broadcast_to(policy.base_weights, (3, 3, 20)), encoding="semi_indirect"),
    )
    for path, shape in ((out / "policy.json", (3, 20)), (semi, (3, 3, 20))):
        sc = load_scenario(
            "morf_reference_policy",
            [f"controller.policy.file={path}", "controller.policy.skip_if_missing=false"],
        )
        built = build_scenario(sc)
        motor = built.motor
        ctx = motor.GetMyContextFromRoot(built.diagram.CreateDefaultContext())
        w = motor.get_base_weights(ctx)
        assert w.shape == shape
        np.testing.assert_array_equal(np.broadcast_to(policy.base_weights, shape), w)
