"""The five advanced behaviours' bundled learning tasks (E13), each in a short variant.

A short variant runs the baseline iteration and one exploring iteration of
two 1.4 s roll-outs (the 1 s hold, then a few steps) at the 8 ms plant
step, serially, in the behaviour's environment, and checks its outputs:
the reward's every sub-reward and the behaviour's outcome in
learning.csv, and the policy with the fixed base and the learned module.
"""

import dataclasses

import numpy as np
import pytest

from morf_drake.learning.module_eval import BEHAVIOUR_MEASURES, MODULE_SETUP
from morf_drake.learning.module_rewards import MODULE_REWARD_WEIGHTS
from morf_drake.learning.table import read_learning_csv
from morf_drake.learning.task import LearningTaskError, load_task
from morf_drake.learning.train import learn
from morf_drake.policy.files import read_policy
from morf_drake.policy.names import resolve_policy_name

BEHAVIOURS = ("high", "low", "narrow", "pipe", "wall")
#: Roll-out times of Paper IV's supplement (s).
PUBLISHED_DURATION = {"high": 6.0, "low": 6.0, "narrow": 6.0, "pipe": 14.0, "wall": 12.0}
SHORT = ["pibb.iterations=1", "pibb.rollouts=2", "rollout.duration=1.4"]


def test_bundled_behaviour_tasks_follow_paper_iv():
    for m in BEHAVIOURS:
        task = load_task(f"{m}_module")
        assert task.module.name == m and task.reward.name == m
        assert task.pibb.sigma == 0.06 and task.pibb.iterations == 100
        assert task.rollout.duration == PUBLISHED_DURATION[m] == MODULE_SETUP[m].duration
        assert resolve_policy_name(task.module.base_policy) == resolve_policy_name(
            "base_walking_s1"
        )


def test_a_behaviour_needs_its_own_environment():
    with pytest.raises(LearningTaskError, match="has no pipe environment"):
        load_task("pipe_module", ["module.environment.preset=walls"])
    with pytest.raises(LearningTaskError, match="'pipe' preset has no height"):
        load_task("pipe_module", ["module.environment.height=0.05"])


@pytest.mark.slow  # five Diagrams built and eight roll-outs each: ~10 s of CPU
@pytest.mark.parametrize("module", BEHAVIOURS)
def test_short_behaviour_run(module, tmp_path):
    task = load_task(f"{module}_module", SHORT)
    outcome = learn(task, tmp_path, workers=1, progress=False)
    assert outcome.iterations_done == 2
    table = read_learning_csv(tmp_path / "learning.csv")
    assert set(table["status"]) == {"ok"}, table["error"]
    w = MODULE_REWARD_WEIGHTS[module]
    skip = ("distance", "instability_cap")
    subs = [f.name for f in dataclasses.fields(w) if f.name not in skip and getattr(w, f.name)]
    for col in ("reward", "distance", *subs, *[f"w_{s}" for s in subs]):
        assert col in table, col
    np.testing.assert_allclose(
        table["reward"],
        table["w_distance"] - sum(table[f"w_{s}"] for s in subs),
        rtol=1e-12,
        atol=1e-12,
    )
    assert BEHAVIOUR_MEASURES[module] in table
    # The module acts on the motor output: the exploring samples differ.
    assert table["reward"][0] == table["reward"][1] and table["reward"][2] != table["reward"][3]
    policy = read_policy(tmp_path / "policy_final.json")
    assert set(policy.modules) == {module} and policy.modules[module].shape == (3, 20)
    meta = policy.metadata
    assert meta["module"] == module and meta["reward"] == module and meta["task_seed"] == 1
    assert meta["base_policy"] == "base_walking_s1" and "PIBB" in meta["provenance"]


def test_the_bars_height_is_a_task_value():
    task = load_task("high_module", ["module.environment.height=0.06"])
    assert task.module.environment.height == 0.06
    with pytest.raises(LearningTaskError, match="module.environment.height must be"):
        load_task("high_module", ["module.environment.height=0.15"])
