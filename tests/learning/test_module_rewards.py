"""Module rewards (Paper IV eqs. 7–14) on synthetic roll-out signals with hand-computed values."""

import math

import numpy as np
import pytest

from morf_drake.learning.module_rewards import (
    MODULE_REWARD_WEIGHTS,
    ModuleRewardWeights,
    module_reward,
    reward_function,
)

RATE = 60
T = np.arange(0, 6 * RATE + 1) / RATE  # 0 … 6 s, 361 samples
K = np.arange(T.size)
WIN = K >= 78  # t ≥ 1.3 s: samples 78 … 360, 283 of them
N = 283


def _table(**cols):
    """A straight 0.05 m/s walk at 0.08 m, level, feet still and in contact; ``cols`` override."""
    tab = {
        "time": T,
        "body_x": 0.05 * T,
        "body_y": 0 * T,
        "body_z": 0.08 + 0 * T,
        "body_roll": 0 * T,
        "body_pitch": 0 * T,
        "body_yaw": 0 * T,
    }
    for leg in range(6):
        y = 0.19 if leg < 3 else -0.19
        tab[f"foot{leg}_x"] = (0.15 - 0.14 * (leg % 3)) + 0 * T
        tab[f"foot{leg}_y"] = y + 0 * T
        tab[f"foot{leg}_z"] = 0.009 + 0 * T
        tab[f"foot_in_contact_{leg}"] = np.ones_like(T)
    tab.update(cols)
    return tab


D = 0.05 * (6.0 - 1.3)  # displacement after 1.3 s


def test_obstacle_reward_distance_instability_and_slippage():
    # Foot 0 slides at 0.06 m/s until sample 219 (t = 3.65 s), then stands:
    # samples 78 … 219 slip, 142 of 283 (at 219 the central difference is
    # 0.03 m/s, at 220 it is 0).
    foot0 = 0.15 + 0.06 * T[np.minimum(K, 219)]
    r = module_reward(_table(body_roll=0.02 + 0 * T, foot0_x=foot0), "obstacle")
    slip = 142 / N
    gamma = 4 * 0.02
    assert r["distance"] == pytest.approx(D, abs=1e-12)
    assert r["slippage"] == pytest.approx(slip, abs=1e-12)
    assert r["instability"] == pytest.approx(gamma, abs=1e-12)
    assert "height_error" not in r  # w_ξ = 0 for the obstacle reflex
    assert r["reward"] == pytest.approx(0.5 * D - (gamma + 0.5 * slip), abs=1e-12)


def test_slippage_uses_plant_contacts_when_logged():
    moving = 0.15 + 0.05 * T  # always faster than 0.025 m/s
    tab = _table(foot0_x=moving, foot_contact_0=np.zeros_like(T))
    assert module_reward(tab, "obstacle")["slippage"] == pytest.approx(1.0)
    del tab["foot_in_contact_0"]  # the height-based flag says: never in contact
    assert module_reward(tab, "obstacle")["slippage"] == 0.0


def test_tilt_reward_mean_and_variance_of_roll():
    roll = np.where(K % 2 == 0, 0.03, 0.01)  # in the window: 142 samples 0.03, 141 0.01
    mean = (142 * 0.03 + 141 * 0.01) / N
    var = (142 * (0.03 - mean) ** 2 + 141 * (0.01 - mean) ** 2) / N
    r = module_reward(_table(body_roll=roll), "tilt")
    assert r["tilt_mean"] == pytest.approx(mean, abs=1e-12)
    assert r["tilt_variance"] == pytest.approx(var, abs=1e-12)
    gamma = 4 * mean
    expected = 2 * D - (gamma + 0.5 * 0 + 40 * mean + 10 * var)
    assert r["reward"] == pytest.approx(expected, abs=1e-12)


def test_direction_reward_heading_error_while_the_target_is_there():
    error = np.where(T < 3.0, -0.5, 0.1)
    visible = (T >= 2.0).astype(float)
    # t ≥ 2 s: samples 120 … 360; 60 of them (t < 3) at |e| = 0.5, 181 at 0.1.
    delta = (60 * 0.5 + 181 * 0.1) / 241
    z = 0.05 + 0 * T  # clearance 0.0155 m: ξ = 1 − 0.0155 / 0.025
    xi = 1 - (0.05 - 0.0345) / 0.025
    r = module_reward(_table(heading_error=error, target_visible=visible, body_z=z), "direction")
    assert r["heading_error"] == pytest.approx(delta, abs=1e-12)
    assert r["height_error"] == pytest.approx(xi, abs=1e-12)
    assert r["reward"] == pytest.approx(0.1 * D - (0 + 3 * xi + 0 + 6 * delta), abs=1e-12)


def test_displacement_is_along_the_heading_at_the_window_start():
    # Facing +y (yaw π/2) and walking along y at 0.05 m/s, drifting in x.
    tab = _table(body_yaw=math.pi / 2 + 0 * T, body_x=0.02 * T, body_y=0.05 * T)
    assert module_reward(tab, "pipe")["distance"] == pytest.approx(D, abs=1e-12)


def test_instability_terms_and_cap():
    yaw = np.where(WIN, 0.1 * (T - 1.3), 0.0)  # mean |ψ − ψ₀| over the window = 0.1 · 4.7 / 2
    pitch = -0.05 + 0 * T
    r = module_reward(_table(body_yaw=yaw, body_pitch=pitch), "obstacle")
    assert r["instability"] == pytest.approx(3 * 0.1 * 4.7 / 2 + 4 * 0.05, abs=1e-12)
    z = 0.08 + 0.1 * np.where(K % 2 == 0, 1.0, -1.0)  # std ≈ 0.1 → 120·0.1 = 12 > 8
    r = module_reward(_table(body_z=z), "obstacle")
    assert r["instability"] == 8.0 and r["instability_raw"] > 11.9


def test_advanced_module_terms():
    # Body rises linearly from 0.08 m at 1.3 s to 0.28 m at 6 s; feet 0.38 m apart.
    z = 0.08 + np.where(WIN, (T - 1.3) * 0.2 / 4.7, 0.0)
    tab = _table(body_z=z)
    wall = module_reward(tab, "wall")
    assert wall["climb"] == pytest.approx(0.2, abs=1e-12)
    assert wall["reward"] == pytest.approx(0.6 * D - (120 * np.std(z[WIN]) - 6 * 0.2), abs=1e-9)
    high = module_reward(tab, "high")
    assert high["min_width"] == pytest.approx(0.38, abs=1e-12)
    assert high["min_height"] == pytest.approx(0.08 - 0.0345, abs=1e-12)
    gamma = min(8.0, 120 * np.std(z[WIN]))
    expected = 3 * D - (10 * gamma - 2 * 0.38 - 15 * (0.08 - 0.0345))
    assert high["reward"] == pytest.approx(expected, abs=1e-9)
    narrow = module_reward(_table(), "narrow")
    assert narrow["reward"] == pytest.approx(3 * D - 60 * 0.38, abs=1e-12)
    low = module_reward(_table(), "low")
    assert low["reward"] == pytest.approx(3 * D - 60 * (0.08 - 0.0345), abs=1e-12)


def test_reward_function_for_a_task_registry():
    from types import SimpleNamespace

    reward = reward_function("obstacle")
    tab = _table(body_x=np.where(T < 3.0, 0.0, 0.1 * (T - 3.0)))
    assert reward(tab)["distance"] == pytest.approx(0.3, abs=1e-12)
    # A later statistics window: the same walk, 0.1 m/s from 3 s to 6 s.
    assert reward(tab, SimpleNamespace(start=3.5))["distance"] == pytest.approx(0.25, abs=1e-12)
    with pytest.raises(ValueError, match="module must be one of"):
        reward_function("fly")


def test_custom_weights_errors_and_presets():
    w = ModuleRewardWeights(distance=1.0, instability=0.0)
    assert module_reward(_table(), w)["reward"] == pytest.approx(D, abs=1e-12)
    assert set(MODULE_REWARD_WEIGHTS) == {
        "obstacle",
        "tilt",
        "direction",
        "high",
        "low",
        "narrow",
        "pipe",
        "wall",
    }
    with pytest.raises(ValueError, match="module must be one of"):
        module_reward(_table(), "jump")
    with pytest.raises(ValueError, match="fewer than 2 samples after t = 1.3 s"):
        module_reward({k: v[:70] for k, v in _table().items()}, "obstacle")
    with pytest.raises(ValueError, match="no column 'heading_error'"):
        module_reward(_table(), "direction")
