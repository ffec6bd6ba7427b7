"""The advanced behaviours' rewards (Paper IV supplement eqs. 10–14) on hand-made trajectories.

Each trajectory is built so that every term of its reward takes a value
computed here by hand from the trajectory's definition (not from the
code): a walk at 0.1 m/s, a body-height square wave of amplitude a
(std a, so γ = 120·a), feet whose lateral spacing or the body's height
dips once, one foot sliding in half of its contact samples.
"""

import numpy as np
import pytest

from morf_drake.learning.module_rewards import BODY_REST_HEIGHT
from morf_drake.learning.rewards import get_reward

RATE = 60
T = np.arange(0, 14 * RATE + 1) / RATE
K = np.arange(T.size)


def _trajectory(duration, *, amp=0.002, z0=0.09, width=0.38, dip=None, climb=0.0, slide=True):
    """A hand-made roll-out of ``duration`` s (see the module docstring)."""
    n = int(duration * RATE) + 1
    t, k = T[:n], K[:n]
    win = t >= 1.3
    z = (
        z0
        + amp * np.where(k % 2 == 0, 1.0, -1.0)
        + climb * np.clip((t - 1.3) / (t[-1] - 1.3), 0, 1)
    )
    tab = {"time": t, "body_x": 0.1 * t, "body_y": 0 * t, "body_z": z}
    for a in ("roll", "pitch", "yaw"):
        tab[f"body_{a}"] = 0 * t
    y = np.full(n, width / 2)
    if dip is not None:  # the feet of every pair come to ``dip`` apart once, at 3 s
        y[np.argmin(np.abs(t - 3.0))] = dip / 2
    for leg in range(6):
        side = 1.0 if leg < 3 else -1.0
        tab[f"foot{leg}_x"] = 0.1 - 0.1 * (leg % 3) + 0 * t
        tab[f"foot{leg}_y"] = side * y
        tab[f"foot{leg}_z"] = 0.009 + 0 * t
        tab[f"foot_in_contact_{leg}"] = np.ones(n)
    if slide:  # leg 0 slides at 0.05 m/s (> 0.025 m/s) in the first half of the window
        v = np.where(t < 1.3 + (t[-1] - 1.3) / 2, 0.05, 0.0)
        tab["foot0_x"] = tab["foot0_x"] + np.concatenate([[0.0], np.cumsum(v[1:]) / RATE])
    return tab, win


def _slip(win, t):
    """Fraction of the window's samples in which leg 0 slides (gradient > 0.025 m/s)."""
    half = 1.3 + (t[-1] - 1.3) / 2
    # np.gradient's central difference sees the speed change one sample late/early.
    return (np.sum(win & (t < half)) + 0.0) / np.sum(win)


def _distance(duration):
    return 0.1 * (duration - 1.3)


@pytest.mark.parametrize(
    ("module", "duration"), [("high", 6), ("low", 6), ("narrow", 6), ("pipe", 14), ("wall", 12)]
)
def test_each_advanced_reward_on_a_hand_made_trajectory(module, duration):
    amp, dip, climb = 0.002, 0.30, 0.1
    tab, win = _trajectory(
        duration,
        amp=amp,
        dip=dip if module in ("high", "narrow") else None,
        climb=climb if module == "wall" else 0.0,
    )
    r = get_reward(module)(tab, None)
    d = _distance(duration)
    assert r["distance"] == pytest.approx(d, abs=1e-9)
    slip = _slip(win, tab["time"])
    assert r["slippage"] == pytest.approx(slip, abs=2.0 / np.sum(win))
    if module == "wall":
        z = tab["body_z"][win]
        gamma = min(8.0, 120 * np.std(z))  # the climb adds to the height's spread
        assert r["climb"] == pytest.approx(z[-1] - z[0], abs=1e-12)
        assert r["climb"] == pytest.approx(climb, abs=2 * amp + 1e-9)
    else:
        gamma = 120 * amp  # a ±amp square wave has std amp
        assert r["instability"] == pytest.approx(gamma, rel=1e-3)
    lam_y, lam_z = dip, 0.09 - amp - BODY_REST_HEIGHT
    if module in ("high", "narrow"):
        assert r["min_width"] == pytest.approx(lam_y, abs=1e-12)
    if module in ("high", "low"):
        assert r["min_height"] == pytest.approx(lam_z, abs=1e-12)
    # Paper IV eqs. 10–14 with their published weights.
    s = r["slippage"]
    expected = {
        "high": lambda: 3 * d - (10 * gamma + 1 * s - 2 * lam_y - 15 * lam_z),
        "low": lambda: 3 * d - (10 * gamma + 1 * s + 60 * lam_z),
        "narrow": lambda: 3 * d - (10 * gamma + 1 * s + 60 * lam_y),
        "pipe": lambda: 5 * d - (1 * gamma + 0.75 * s),
        "wall": lambda: 0.6 * d - (1 * gamma + 0.75 * s - 6 * r["climb"]),
    }[module]()
    assert r["reward"] == pytest.approx(expected, rel=1e-3)


def test_the_rewards_rank_what_each_behaviour_wants():
    """Lower body: better for low, worse for high; narrower feet: better for narrow.

    (Not the wall: there γ's 120·std(z) penalises a steady climb c over the
    window by 120·c/√12 ≈ 34.6·c, more than eq. 14's 6·c rewards it.)
    """
    low_body, _ = _trajectory(6, z0=0.05, slide=False)
    high_body, _ = _trajectory(6, z0=0.12, slide=False)
    assert (
        get_reward("low")(low_body, None)["reward"] > get_reward("low")(high_body, None)["reward"]
    )
    assert (
        get_reward("high")(high_body, None)["reward"]
        > get_reward("high")(low_body, None)["reward"]
    )
    narrow, _ = _trajectory(6, width=0.30, slide=False)
    wide, _ = _trajectory(6, width=0.45, slide=False)
    assert (
        get_reward("narrow")(narrow, None)["reward"] > get_reward("narrow")(wide, None)["reward"]
    )
