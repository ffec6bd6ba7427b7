"""Paper V's rewards (eqs. 7–9) and the bundled tasks of its three motor patterns (E14)."""

import math

import numpy as np
import pytest

from morf_drake.learning.module_rewards import module_reward
from morf_drake.learning.rewards import (
    PAPER5_WEIGHTS,
    RewardSettings,
    get_reward,
    paper5_reward,
)
from morf_drake.learning.task import bundled_tasks, load_task, rollout_scenario

RATE = 60
T = np.arange(0, 6 * RATE + 1) / RATE


def _table():
    """A wavy walk: moving, rolling, heading error and a slipping foot (every term non-zero)."""
    rng = np.random.default_rng(5)
    tab = {
        "time": T,
        "body_x": 0.05 * T,
        "body_y": 0.01 * np.sin(T),
        "body_z": 0.05 + 0.003 * np.sin(3 * T),
        "body_roll": 0.05 * np.sin(2 * T),
        "body_pitch": 0.02 * np.cos(2 * T),
        "body_yaw": 0.1 * np.sin(0.5 * T),
        "heading_error": 0.3 * np.cos(0.7 * T),
        "target_visible": (T >= 2.0).astype(float),
    }
    for leg in range(6):
        tab[f"foot{leg}_x"] = 0.1 * leg + 0.01 * rng.standard_normal(T.size).cumsum() * (leg == 2)
        tab[f"foot{leg}_y"] = (0.19 if leg < 3 else -0.19) + 0 * T
        tab[f"foot{leg}_z"] = 0.009 + 0 * T
        tab[f"foot_in_contact_{leg}"] = np.ones_like(T)
    return tab


def test_paper5_weights_are_the_papers():
    """Eqs. 7–9 as printed: (w_d, w_γ, w_ξ, w_ς[, w_δ])."""
    w = PAPER5_WEIGHTS
    assert (w["paper5_base"].distance, w["paper5_base"].height_error) == (3, 3)
    assert w["paper5_base"].slippage == 0.75 and w["paper5_base"].heading_error == 0
    assert (w["paper5_steering"].distance, w["paper5_steering"].heading_error) == (0.1, 6)
    assert w["paper5_steering"].slippage == 1 and w["paper5_steering"].height_error == 3
    assert (w["paper5_step"].distance, w["paper5_step"].height_error) == (0.5, 0)
    assert w["paper5_step"].slippage == 0.5


@pytest.mark.parametrize(
    "name, same_as",
    [("paper5_steering", "direction"), ("paper5_step", "obstacle")],
)
def test_paper5_module_rewards_equal_paper4s_with_the_same_weights(name, same_as):
    """Paper V says its modules' rewards are Paper IV's: the two implementations agree."""
    table = _table()
    ours = get_reward(name)(table, RewardSettings())
    theirs = module_reward(table, same_as)
    assert ours["reward"] == pytest.approx(theirs["reward"], rel=1e-12)
    for key in ("distance", "slippage"):
        assert ours[key] == pytest.approx(theirs[key], rel=1e-12)
    assert ours["slippage"] > 0 and ours["distance"] > 0


def test_paper5_base_equals_the_base_walking_reward():
    table = _table()
    ours = get_reward("paper5_base")(table, RewardSettings())
    base = get_reward("base_walking")(table, RewardSettings())
    assert ours["reward"] == pytest.approx(base["reward"], rel=1e-12)
    assert ours["height_error"] > 0


def test_heading_term_by_hand():
    """δ: the mean |heading error| over t ≥ 1.3 s while the target is there, times 6."""
    table = _table()
    out = paper5_reward(table, RewardSettings(), PAPER5_WEIGHTS["paper5_steering"])
    mask = (T >= 2.0) & (T >= 1.3)
    assert out["heading_error"] == pytest.approx(np.mean(np.abs(table["heading_error"][mask])))
    assert out["w_heading_error"] == pytest.approx(6 * out["heading_error"])


@pytest.mark.parametrize(
    "task, duration, module",
    [
        ("paper5_base", 6.0, ""),
        ("paper5_steering", 10.0, "direction"),
        ("paper5_step", 14.0, "obstacle"),
    ],
)
def test_bundled_paper5_tasks_are_paper5s_protocol(task, duration, module):
    """Fixed 0.30 Hz (φ = 0.01π), exploration 0.02, roll-outs 6 / 10 / 14 s, 100 iterations."""
    assert task in bundled_tasks()
    t = load_task(task)
    assert t.rollout.phi == pytest.approx(0.01 * math.pi)
    assert t.rollout.phi * 60 / (2 * math.pi) == pytest.approx(0.30)
    assert t.pibb.sigma == 0.02 and t.pibb.iterations == 100
    assert t.rollout.duration == duration
    assert t.reward.name == task
    assert t.module.name == module
    sc = rollout_scenario(t)
    assert sc.controller.phi0 == pytest.approx(0.01 * math.pi)
