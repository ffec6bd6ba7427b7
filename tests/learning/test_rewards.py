"""Rewards (SPEC 2.10) on synthetic roll-out tables with known answers."""

import math

import numpy as np
import pytest

from morf_drake.learning.rewards import (
    REWARDS,
    RewardSettings,
    base_walking_reward,
    gait_metrics,
    get_reward,
    register_reward,
)

DT = 1 / 60


def walking_table(duration=6.0, speed=0.08, heading=0.0, z=0.08, legs=6, **extra):
    """A body moving at ``speed`` along ``heading``; feet in contact and still."""
    t = np.arange(0.0, duration + 1e-9, DT)
    table = {
        "time": t,
        "body_x": speed * t * math.cos(heading),
        "body_y": speed * t * math.sin(heading),
        "body_z": np.full_like(t, z),
        "body_roll": np.zeros_like(t),
        "body_pitch": np.zeros_like(t),
        "body_yaw": np.full_like(t, heading),
    }
    for leg in range(legs):
        side = 1 if leg < legs // 2 else -1
        table[f"foot{leg}_x"] = np.full_like(t, 0.15 - 0.14 * (leg % (legs // 2)))
        table[f"foot{leg}_y"] = np.full_like(t, 0.2 * side)
        table[f"foot{leg}_z"] = np.full_like(t, 0.009)
        table[f"foot_contact_{leg}"] = np.ones_like(t)
    table.update(extra)
    return table


def test_straight_walk_reward_is_three_times_the_distance_after_1_3_s():
    table = walking_table(speed=0.08)
    r = base_walking_reward(table, RewardSettings())
    t = table["time"]
    d = 0.08 * (t[-1] - t[t >= 1.3][0])
    assert r["distance"] == pytest.approx(d)
    assert r["instability"] == pytest.approx(0.0)
    assert r["height_error"] == 0.0
    assert r["slippage"] == 0.0
    assert r["reward"] == pytest.approx(3.0 * d)
    assert r["w_distance"] == pytest.approx(3.0 * d)


def test_distance_is_along_the_initial_heading():
    along = base_walking_reward(walking_table(heading=0.7), RewardSettings())["distance"]
    straight = base_walking_reward(walking_table(heading=0.0), RewardSettings())["distance"]
    assert along == pytest.approx(straight)
    # Sideways motion (heading 0, body moving along y) earns no distance.
    table = walking_table(heading=0.0)
    table["body_x"], table["body_y"] = np.zeros_like(table["time"]), 0.08 * table["time"]
    assert base_walking_reward(table, RewardSettings())["distance"] == pytest.approx(0.0)


def test_instability_terms_and_cap():
    table = walking_table()
    t = table["time"]
    table["body_roll"] = np.full_like(t, 0.05)  # 4·0.05 = 0.2
    table["body_pitch"] = np.full_like(t, -0.025)  # 4·0.025 = 0.1
    yaw = np.where(t >= 1.3, 0.1 * (t - 1.3), 0.0)  # mean |Δψ| = 0.1·mean(t − 1.3)
    table["body_yaw"] = yaw
    z = 0.08 + 0.01 * np.sign(np.sin(2 * np.pi * t))  # std ≈ 0.01 → 120·0.01 = 1.2
    table["body_z"] = z
    keep = t >= 1.3
    expected = 120 * np.std(z[keep]) + 3 * np.mean(np.abs(yaw[keep])) + 4 * 0.025 + 4 * 0.05
    r = base_walking_reward(table, RewardSettings())
    assert r["instability"] == pytest.approx(expected)
    capped = base_walking_reward(table, RewardSettings(instability_cap=0.5))
    assert capped["instability"] == 0.5
    assert capped["instability_raw"] == pytest.approx(expected)


def test_instability_of_a_yaw_trace_crossing_plus_minus_pi_is_small():
    """A robot heading π that wobbles ±0.02 rad: its logged yaw wraps between ±π.

    The yaw change is at most 0.04 rad, so the yaw term stays below 3 · 0.04;
    the wrapped trace (jumps of 2π) would give 3 · ~π.
    """
    table = walking_table(heading=math.pi)
    t = table["time"]
    wobble = 0.02 * np.sin(2 * np.pi * 1.5 * t)
    table["body_yaw"] = (math.pi + wobble + math.pi) % (2 * math.pi) - math.pi
    assert table["body_yaw"].max() > 3.1 and table["body_yaw"].min() < -3.1
    r = base_walking_reward(table, RewardSettings())
    assert r["instability_raw"] < 3 * 0.04
    assert r["distance"] == pytest.approx(
        base_walking_reward(walking_table(heading=math.pi), RewardSettings())["distance"], abs=1e-3
    )


def test_height_error_counts_only_below_the_reference_clearance():
    s = RewardSettings()
    high = base_walking_reward(walking_table(z=s.body_rest_height + 0.03), s)
    assert high["height_error"] == 0.0
    low = base_walking_reward(walking_table(z=s.body_rest_height + 0.01), s)
    assert low["height_error"] == pytest.approx(1 - 0.01 / 0.025)
    assert low["w_height_error"] == pytest.approx(3 * (1 - 0.01 / 0.025))
    flat = base_walking_reward(walking_table(z=s.body_rest_height), s)
    assert flat["height_error"] == pytest.approx(1.0)


def test_slippage_is_the_worst_legs_fraction_of_contact_samples():
    table = walking_table()
    t = table["time"]
    # Leg 2 slides at 0.05 m/s whenever t ∈ [2, 3) (contact all the time);
    # leg 4 is in contact only half the time and slides during all of it.
    table["foot2_x"] = table["foot2_x"] + 0.05 * np.clip(t - 2.0, 0.0, 1.0)
    table["foot_contact_4"] = (np.sin(2 * np.pi * t) > 0).astype(float)
    table["foot4_x"] = table["foot4_x"] + 0.05 * t
    keep = t >= 1.3
    r = base_walking_reward(table, RewardSettings())
    assert r["slippage"] == pytest.approx(1.0, abs=0.02)
    del table["foot4_x"], table["foot4_y"], table["foot4_z"], table["foot_contact_4"]
    del table["foot5_x"], table["foot5_y"], table["foot5_z"], table["foot_contact_5"]
    r = base_walking_reward(table, RewardSettings())
    frac = np.sum((t >= 2.0) & (t < 3.0) & keep) / keep.sum()
    assert r["slippage"] == pytest.approx(frac, abs=2 / keep.sum())


def test_collision_term_is_optional_and_grows_as_feet_approach():
    s = RewardSettings(collision_weight=1.0, collision_distance=0.05)
    far = base_walking_reward(walking_table(), s)
    assert far["collision"] == 0.0
    assert "collision" not in base_walking_reward(walking_table(), RewardSettings())
    table = walking_table()
    table["foot1_x"] = table["foot0_x"] - 0.01  # 1 cm from the front foot
    near = base_walking_reward(table, s)
    assert near["collision"] == pytest.approx((1 - 0.01 / 0.05) ** 20)
    assert near["reward"] == pytest.approx(far["reward"] - near["collision"])


def test_gait_metrics_speed_and_cost_of_transport():
    table = walking_table(speed=0.1)
    t = table["time"]
    table["torque_BC0"] = np.full_like(t, 2.0)
    table["velocity_BC0"] = np.full_like(t, -0.5)
    m = gait_metrics(table, 1.3, total_mass=4.2)
    assert m["speed"] == pytest.approx(0.1)
    assert m["power"] == pytest.approx(1.0)
    assert m["cot"] == pytest.approx(1.0 / (4.2 * 9.82 * 0.1))


def test_registry_and_short_log_error():
    assert get_reward("base_walking") is base_walking_reward
    with pytest.raises(ValueError, match="reward.name must be one of"):
        get_reward("nope")

    @register_reward("test_only_constant")
    def _const(table, settings):
        return {"reward": 1.0}

    try:
        assert get_reward("test_only_constant")({}, RewardSettings()) == {"reward": 1.0}
    finally:
        REWARDS.pop("test_only_constant")
    with pytest.raises(ValueError, match="fewer than 2 samples after t = 1.3"):
        base_walking_reward(walking_table(duration=1.0), RewardSettings())
