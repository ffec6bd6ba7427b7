"""Module learning tasks: the module section's checks, and each bundled task in a short variant.

A short variant runs the baseline iteration and one exploring iteration of
two 2 s roll-outs (3 s for the directional module) at the 8 ms plant step,
serially, and checks its outputs: learning.csv with the module reward's
every sub-reward and the outcome columns, the policy file with the fixed
base and the learned module, and the export to the reference format read
back.
"""

import dataclasses
import json
import re

import numpy as np
import pytest

from morf_drake.learning import module_task
from morf_drake.learning.module_checks import base_weights_of
from morf_drake.learning.module_eval import MODULE_SETUP, trial_outcome, warmup_steps
from morf_drake.learning.module_rewards import MODULE_REWARD_WEIGHTS
from morf_drake.learning.table import read_learning_csv
from morf_drake.learning.task import LearningTaskError, dump_task, load_task, task_from_yaml
from morf_drake.learning.train import learn
from morf_drake.paths import reference_dir
from morf_drake.policy.files import read_policy, read_reference_job
from morf_drake.policy.names import resolve_policy_name

SHORT = ["pibb.iterations=1", "pibb.rollouts=2"]
BASE = resolve_policy_name("base_walking_s1")
TASKS = ["obstacle_module", "tilt_module", "tilt_module_uneven", "direction_module"]
OUTCOME = {
    "obstacle": ["all_on", "front_middle_on", "final_x"],
    "tilt": ["mean_abs_roll_deg", "final_x"],
    "direction": ["final_abs_heading_error_deg", "final_x"],
}


def _sub_rewards(module):
    """distance and every term the module's reward weighs (Paper IV eqs. 7-9)."""
    w = MODULE_REWARD_WEIGHTS[module]
    skip = ("distance", "instability_cap")
    names = [f.name for f in dataclasses.fields(w) if f.name not in skip and getattr(w, f.name)]
    return ["distance", *names]


# --------------------------------------------------------------------------- task checks


def test_bundled_module_tasks_load_with_the_reference_protocol():
    for name in TASKS:
        task = load_task(name)
        m = task.module.name
        assert task.rollout.duration == MODULE_SETUP[m].duration
        assert task.reward.name == m
        assert task.module.warmup == [301, 600]
        assert task.pibb.sigma == {"obstacle": 0.02, "tilt": 0.1, "direction": 0.02}[m]
        assert resolve_policy_name(task.module.base_policy) == BASE
    assert load_task("tilt_module_uneven").module.environment.random_heights


def test_the_bundled_base_policy_records_its_provenance():
    meta = read_policy(BASE).metadata
    assert meta["reward"] == "base_walking" and meta["task_seed"] == 1
    assert meta["iteration"] == 90 and "commit" in meta["provenance"]


@pytest.mark.parametrize(
    ("task", "override", "message"),
    [
        ("obstacle_module", "module.name=walls", "module.name must be one of"),
        ("obstacle_module", "module.base_policy=nope.json", "module.base_policy: policy file not"),
        ("obstacle_module", "module.environment.preset=target_right", "has no obstacle environ"),
        ("obstacle_module", "module.environment.height=0.2", "module.environment.height must be"),
        ("direction_module", "module.environment.height=0.05", "'target_right' preset has no h"),
        ("direction_module", "module.environment.random_heights=true", "random_heights: the"),
        ("tilt_module_uneven", "module.environment.height_range=[0.05]", "height_range must be"),
        ("obstacle_module", "module.warmup=[600, 301]", "module.warmup must be"),
        ("obstacle_module", "module.roll_sign=2", "module.roll_sign must be one of"),
        ("obstacle_module", "encoding=cpg_only", "encoding: a module is learned as motor"),
        ("obstacle_module", "initial.weights=[[1, 2]]", "initial.weights must be 3 rows"),
        ("obstacle_module", "module.environment.colour=red", "unknown key 'module.environment.co"),
    ],
)
def test_module_section_errors_name_the_key(task, override, message):
    with pytest.raises(LearningTaskError, match=re.escape(message)):
        load_task(task, [override])
    # The same section without the override loads; height_range alone is harmless.
    load_task(task)
    load_task("obstacle_module", ["module.environment.height_range=[0.05]"])


def test_a_module_task_dumps_and_reads_back(tmp_path):
    task = load_task("tilt_module_uneven")
    again = task_from_yaml(dump_task(task))
    assert again.module == task.module and again.rollout == task.rollout
    # A base task's dump has no module section (its runs resume as before).
    assert "module" not in dump_task(load_task("base_walking"))
    # A relative base policy file is written absolute.
    (tmp_path / "b.json").write_text(BASE.read_text())
    text = dump_task(task).replace("base_policy: base_walking_s1", "base_policy: b.json")
    t2 = task_from_yaml(text, base_dir=str(tmp_path))
    assert str(tmp_path / "b.json") in dump_task(t2)


def test_trial_outcome_on_a_synthetic_table():
    class Plate:
        module = "obstacle"

        class environment:  # noqa: N801
            x_start = 0.5

    t = np.linspace(0, 3, 31)
    table = {"time": t, "body_x": np.linspace(0, 0.8, 31)}
    for k in range(6):
        table[f"foot{k}_x"] = np.full(31, 0.6 if k != 2 else 0.4)
    out = trial_outcome("obstacle", table, [Plate()])
    assert out["front_middle_on"] and not out["all_on"] and out["final_x"] == pytest.approx(0.8)
    table["imu_roll"] = np.where(t >= 1.3, np.radians(2.0), np.radians(30.0))
    assert trial_outcome("tilt", table, [])["mean_abs_roll_deg"] == pytest.approx(2.0)
    table["heading_error"] = np.full(31, np.radians(-10.0))
    assert trial_outcome("direction", table, [])["final_abs_heading_error_deg"] == pytest.approx(
        10
    )
    assert all(301 <= warmup_steps(s) <= 600 for s in range(20))


# --------------------------------------------------------------------------- short runs


@pytest.fixture(scope="module", params=TASKS)
def short_run(request, tmp_path_factory):
    name = request.param
    out = tmp_path_factory.mktemp(name)
    # The target appears at 2 s: the directional variant runs 3 s.
    duration = "rollout.duration=3.0" if name == "direction_module" else "rollout.duration=2.0"
    task = load_task(name, [*SHORT, duration])
    outcome = learn(task, out, workers=1, progress=False)
    return name, task, out, outcome


def test_short_module_run_logs_every_sub_reward(short_run):
    name, task, out, outcome = short_run
    m = task.module.name
    assert outcome.iterations_done == 2
    table = read_learning_csv(out / "learning.csv")
    assert table["iteration"].tolist() == [0, 0, 1, 1]
    assert set(table["status"]) == {"ok"}, table["error"]
    subs = _sub_rewards(m)
    for col in ["reward", *subs, *[f"w_{s}" for s in subs], *OUTCOME[m], "warmup", "height"]:
        assert col in table, col
    # The reward is the weighted sum of its logged sub-rewards.
    total = table["w_distance"] - sum(table[f"w_{s}"] for s in subs[1:])
    np.testing.assert_allclose(table["reward"], total, rtol=1e-12, atol=1e-12)
    # Baseline iteration: θ = 0 for both roll-outs, same warm-up: same reward.
    assert table["reward"][0] == table["reward"][1]
    # The exploring iteration's samples differ, so the module acts on the motor output.
    assert table["reward"][2] != table["reward"][3]
    # Warm-up (and E11 height) drawn per iteration, shared by its roll-outs.
    for it in (0, 1):
        rows = table["iteration"] == it
        assert len(set(table["warmup"][rows])) == 1
        assert 301 <= table["warmup"][rows][0] <= 600
    if task.module.environment.random_heights:
        assert np.all((table["height"] >= 0.035) & (table["height"] <= 0.075))
        assert table["height"][0] == table["height"][1]
    elif m != "direction":
        assert np.all(table["height"] == task.module.environment.height)


def test_short_module_run_policy_holds_base_and_module(short_run, tmp_path):
    name, task, out, _ = short_run
    m = task.module.name
    base = read_policy(BASE).base_weights
    best, final = read_policy(out / "policy.json"), read_policy(out / "policy_final.json")
    for pol in (best, final):
        np.testing.assert_array_equal(pol.base_weights, base)
        assert set(pol.modules) == {m} and pol.modules[m].shape == (3, 20)
        assert pol.metadata["module"] == m and pol.metadata["base_policy"] == "base_walking_s1"
    ckpt = json.loads((out / "checkpoint.json").read_text())
    theta = np.asarray(ckpt["optimiser"]["theta"])
    np.testing.assert_array_equal(final.modules[m].ravel(), theta)
    assert np.any(theta != 0)
    # Export to the reference job (SensorParameterSet) with the CLI and read back.
    from morf_drake.cli import main

    job = tmp_path / "job.json"
    rc = main(
        [
            "policy",
            "export",
            str(out / "policy_final.json"),
            "--format",
            "reference",
            "--out",
            str(job),
            "--module",
            m,
        ]
    )
    assert rc == 0
    back = read_reference_job(job)
    np.testing.assert_allclose(back.sensor_weights, final.modules[m], rtol=0, atol=1e-15)
    np.testing.assert_allclose(back.base_weights, base, rtol=0, atol=1e-15)
    assert "SensorParameterSet" in json.loads(job.read_text())


def test_reference_base_obstacle_task_loads():
    if reference_dir() is None:
        pytest.skip("reference material absent")
    task = load_task("obstacle_module_reference_base")
    w = base_weights_of(task)
    ref = reference_dir() / "cpg_rbfn_framework" / "RL_job_base.json"
    np.testing.assert_array_equal(w, read_reference_job(ref).base_weights)


def test_terrain_height_under_the_body_is_the_plate_top_over_the_plate():
    from morf_drake.robots.scenes import environment

    plate = environment("plate")[0]  # x from 0.5 to 2.0, |y| <= 0.5

    class Scene:
        environment = plate

    table = {
        "body_x": np.array([0.0, 0.49, 0.51, 1.9, 2.1, 1.0]),
        "body_y": np.array([0.0, 0.0, 0.0, 0.1, 0.0, 0.6]),
    }
    z = module_task.terrain_height_under_body(table, [Scene()], 0.04)
    np.testing.assert_array_equal(z, [0.0, 0.0, 0.04, 0.04, 0.0, 0.0])
    task = load_task("obstacle_module", ["module.terrain_height=false"])
    assert not task.module.terrain_height and load_task("obstacle_module").module.terrain_height


@pytest.mark.parametrize("short_run", ["tilt_module"], indirect=True)
def test_replay_of_a_module_policy(short_run, tmp_path):
    """One module's replay (the replay path is the same for every module)."""
    name, task, out, _ = short_run
    from morf_drake.learning.replay import replay_policy

    short = load_task(name, ["rollout.duration=1.5"])
    html = replay_policy(short, out / "policy.json", tmp_path / "r.html")
    assert html.stat().st_size > 100_000
