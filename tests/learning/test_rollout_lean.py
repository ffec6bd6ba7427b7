"""The lean roll-out Diagram and the reused Context give the full, fresh roll-out's numbers."""

import math
from importlib import resources

import numpy as np
import pytest

from morf_drake.build import build_scenario
from morf_drake.learning import rollout
from morf_drake.learning.encodings import Encoding
from morf_drake.learning.rewards import REWARDS
from morf_drake.learning.task import load_task, rollout_scenario
from morf_drake.policy.files import read_policy
from morf_drake.scenario import dump_scenario

#: 2.5 s roll-outs at 8 ms: the body held for 0.5 s, statistics after 0.8 s.
SHORT = [
    "rollout.duration=2.5",
    "rollout.hold_time=0.5",
    "reward.start=0.8",
    "rollout.set=[robot.time_step=0.008]",
]


@pytest.fixture(scope="module")
def setup():
    task = load_task("base_walking", SHORT)
    path = resources.files("morf_drake.learning.policies") / "base_walking_s1.json"
    learned = read_policy(path).base_weights.ravel()
    rng = np.random.default_rng(3)
    thetas = [learned, learned + rng.normal(0.0, 0.05, learned.shape)]
    return task, dump_scenario(rollout_scenario(task)), thetas


def _task(setup, k: int, lean: bool, reward: str = "base_walking"):
    task, yaml, thetas = setup
    return rollout.rollout_task(
        yaml,
        Encoding("indirect"),
        thetas[k],
        reward,
        task.reward.settings(),
        task_seed=task.seed,
        iteration=1,
        index=k,
        lean=lean,
    )


def _same(a: dict, b: dict) -> list[str]:
    """Keys whose values differ (NaN equals NaN), wall time aside."""
    out = []
    for key in a.keys() | b.keys():
        if key == "wall_time":
            continue
        x, y = a.get(key), b.get(key)
        nan = all(isinstance(v, float) and math.isnan(v) for v in (x, y))
        if x != y and not nan:
            out.append(key)
    return out


def test_lean_rollout_gives_the_full_rollouts_reward_and_metrics(setup):
    for k in (0, 1):
        full = rollout.run_rollout(_task(setup, k, lean=False))
        lean = rollout.run_rollout(_task(setup, k, lean=True))
        assert full["status"] == lean["status"] == "ok", (full["error"], lean["error"])
        # Every sub-reward, the speed, the power (joint velocities and
        # torques) and the CoT: a column the reward or the metrics read that
        # the lean Diagram dropped would fail the roll-out or change a value.
        assert _same(full, lean) == []
        assert math.isfinite(lean["power"]) and lean["power"] > 0
        assert lean["slippage"] > 0 and lean["distance"] > 0.05


def test_the_lean_diagram_logs_only_what_the_reward_reads(setup):
    rd = rollout.built_rollout(setup[1], "base_walking")
    names = {s.get_name() for s in rd.built.diagram.GetSystems()}
    assert "tracking_error" not in names and "forward_model" not in names
    table, status, _ = rollout.simulate_rollout(rd, read_weights(setup), 7)
    assert status == "ok"
    assert not any(c.startswith(("target_", "phi", "cpg_", "tracking_", "supply")) for c in table)
    full = build_scenario(rollout_scenario(setup[0]))
    reference, _, _ = rollout.simulate_rollout(full, read_weights(setup), 7)
    assert set(table) < set(reference)
    for column in table:
        np.testing.assert_array_equal(table[column], reference[column], err_msg=column)


def read_weights(setup):
    return Encoding("indirect").weights(setup[2][0])


def test_a_reused_context_gives_a_fresh_contexts_table(setup):
    """Roll-outs in one reset Context equal roll-outs in fresh Contexts, in any order."""
    rd = rollout.built_rollout(setup[1], "base_walking")
    enc = Encoding("indirect")
    w0, w1 = (enc.weights(t) for t in setup[2])
    first, _, _ = rollout.simulate_rollout(rd, w0, 11)
    other, _, _ = rollout.simulate_rollout(rd, w1, 12)
    again, _, _ = rollout.simulate_rollout(rd, w0, 11)
    fresh, _, _ = rollout.simulate_rollout(rd.built, w0, 11)
    assert not np.array_equal(first["body_x"], other["body_x"])
    for table in (again, fresh):
        assert table.keys() == first.keys()
        for column in first:
            np.testing.assert_array_equal(table[column], first[column], err_msg=column)


def test_a_reward_without_known_columns_gets_the_full_diagram(setup):
    assert rollout.lean_columns("no_such_reward") is None
    REWARDS["test_only_full_table"] = lambda table, settings: {
        "reward": float("tracking_error" in table)
    }
    try:
        out = rollout.run_rollout(_task(setup, 0, lean=True, reward="test_only_full_table"))
    finally:
        del REWARDS["test_only_full_table"]
    assert out["status"] == "ok" and out["reward"] == 1.0


def test_the_task_option_turns_the_lean_diagram_off():
    assert load_task("base_walking").rollout.lean is True
    task = load_task("base_walking", ["rollout.lean=false"])
    assert task.rollout.lean is False
