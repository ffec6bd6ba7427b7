"""A Meshcat HTML replay of one roll-out of a policy (``morf-drake learn --html``)."""

from __future__ import annotations

from pathlib import Path

from pydrake.geometry import MeshcatParams

from morf_drake.build import build_scenario
from morf_drake.learning.module_task import replay_module_policy
from morf_drake.learning.rollout import simulate_rollout
from morf_drake.learning.task import LearningTask, rollout_scenario
from morf_drake.policy.files import read_policy
from morf_drake.viz.meshcat import start_meshcat, write_html_replay


def replay_policy(task: LearningTask, policy_path, html_path) -> Path:
    """Simulate the task's roll-out with ``policy_path``'s weights and write a replay."""
    if task.module.name:  # a module task replays in its environment, with its module
        return replay_module_policy(task, policy_path, html_path)
    policy = read_policy(policy_path)
    meshcat = start_meshcat(MeshcatParams(host="localhost", port=0), quiet=True)
    built = build_scenario(rollout_scenario(task), meshcat=meshcat)
    simulate_rollout(built, policy.base_weights, task.seed)
    return write_html_replay(meshcat, html_path)
