"""Learning task files: the bundled base_walking task, overrides, errors naming the key."""

import math

import numpy as np
import pytest

from morf_drake.learning.task import (
    LearningTaskError,
    bundled_tasks,
    dump_task,
    load_task,
    rollout_scenario,
    task_from_yaml,
)


def test_bundled_base_walking_is_the_reference_protocol():
    task = load_task("base_walking")
    assert "base_walking" in bundled_tasks()
    assert task.encoding == "indirect"
    assert task.pibb.iterations == 100 and task.pibb.rollouts == 8
    assert task.pibb.sigma == 0.02 and task.pibb.decay == 0.995 and task.pibb.h == 10
    assert task.rollout.duration == 6.0 and task.rollout.hold_time == 1.0
    assert task.reward.settings().start == 1.3
    w = np.array(task.initial.weights)
    assert w.shape == (3, 20)
    np.testing.assert_array_equal(w[0], 0.0)  # BC 0
    np.testing.assert_array_equal(w[2], -0.04)  # FT −0.04
    assert 0.11 < w[1].min() and w[1].max() < 0.53  # CF: a standing posture (SPEC 2.9)
    sc = rollout_scenario(task)
    assert sc.controller.pattern == "cpg_rbf"
    assert sc.controller.phi0 == pytest.approx(0.015 * math.pi)
    assert sc.controller.hold_time == 1.0 and sc.controller.warmup_steps == 300


def test_overrides_and_dump_round_trip():
    task = load_task(
        "base_walking",
        [
            "pibb.iterations=3",
            "seed=7",
            "rollout.set=[robot.time_step=0.008]",
            "reward.collision=true",
        ],
    )
    assert task.pibb.iterations == 3 and task.seed == 7
    assert rollout_scenario(task).robot.time_step == 0.008
    assert task.reward.settings().collision_weight == 1.0
    again = task_from_yaml(dump_task(task))
    assert dump_task(again) == dump_task(task)


@pytest.mark.parametrize(
    "override, message",
    [
        ("pibb.itr=3", "unknown key 'pibb.itr'"),
        ("pibb.sigma=-1", r"pibb.sigma must be in \[0, 10\]"),
        ("pibb.rollouts=1", r"pibb.rollouts must be in \[2,"),
        ("encoding=sparse", "encoding must be one of"),
        ("reward.name=fast", "reward.name must be one of"),
        ("reward.start=7", r"reward.start must be in \[0, 6\)"),
        ("initial.weights=[[1, 2]]", "initial.weights must be 3 rows"),
        ("rollout.set=[robot.time_step=1]", "robot.time_step must be in"),
        ("pibb.iterations=x", "'pibb.iterations' must be a number"),
        ("encoding=cpg_only", "initial.cpg_only must hold 6 numbers"),
    ],
)
def test_bad_values_name_the_dotted_key(override, message):
    with pytest.raises(LearningTaskError, match=message):
        load_task("base_walking", [override])


def test_missing_task_lists_the_bundled_ones(tmp_path):
    with pytest.raises(LearningTaskError, match="base_walking"):
        load_task(tmp_path / "nope.yaml")
    bad = tmp_path / "t.yaml"
    bad.write_text("pibb: {iterations: 2}\npibb: {rollouts: 4}\n")
    with pytest.raises(LearningTaskError, match="duplicate key 'pibb'"):
        load_task(bad)
