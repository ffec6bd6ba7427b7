"""A learned policy's metadata records the settings the run actually used."""

import json

import pytest

from morf_drake.learning.plans import initial_theta, make_encoding, plan_for
from morf_drake.learning.task import load_task, rollout_scenario
from morf_drake.policy.files import read_policy, write_policy
from morf_drake.scenario import dump_scenario


@pytest.fixture(scope="module")
def policy():
    task = load_task(
        "base_walking",
        [
            "rollout.set=[controller.phi0=0.06, controller.policy.sigma2=0.05]",
            "pibb.h=2",
            "pibb.iterations=7",
            "reward.slip_weight=0.5",
            "rollout.duration=4",
        ],
    )
    encoding = make_encoding(task)
    settings = task.reward.settings()
    plan = plan_for(task, encoding, dump_scenario(rollout_scenario(task)), settings)
    theta = initial_theta(task, encoding)
    return task, plan.policy(theta, kind="best roll-out", iteration=3, reward=1.5)


def test_the_policy_carries_the_rollouts_phi_and_sigma2_not_the_tasks(policy):
    task, pol = policy
    assert task.rollout.phi != 0.06 and task.sigma2 != 0.05  # rollout.set changed them
    assert pol.phi == 0.06 and pol.sigma2 == 0.05


def test_the_metadata_records_pibb_reward_and_rollout_settings(policy, tmp_path):
    _, pol = policy
    used = pol.metadata["settings"]
    assert used["pibb"]["h"] == 2.0 and used["pibb"]["iterations"] == 7
    assert used["pibb"]["rollouts"] == pol.metadata["rollouts"]
    assert used["reward"]["name"] == "base_walking" and used["reward"]["slip_weight"] == 0.5
    assert used["rollout"]["duration"] == 4.0 and used["rollout"]["phi"] == 0.06
    assert used["rollout"]["sigma2"] == 0.05
    # It survives the policy file (JSON).
    again = read_policy(write_policy(tmp_path / "p.json", pol))
    assert again.metadata["settings"] == json.loads(json.dumps(used))
