"""PIBB (SPEC 2.9): the σ schedule, the weighting, ask/tell, checkpoints, a known objective."""

import json
import math

import numpy as np
import pytest

from morf_drake.learning.pibb import Pibb, PibbSettings, pibb_sigma, pibb_weights


def test_sigma_schedule_matches_spec_2_9():
    # Iteration 0: baseline (σ = 0); iteration 1: 2·σ0; then σ0·γ^n.
    assert pibb_sigma(0, 0.02) == 0.0
    assert pibb_sigma(1, 0.02) == pytest.approx(0.04)
    assert pibb_sigma(2, 0.02) == pytest.approx(0.02 * 0.995**2)
    assert pibb_sigma(100, 0.02) == pytest.approx(0.02 * 0.995**100)
    assert pibb_sigma(3, 0.1, decay=0.9, first_boost=3.0) == pytest.approx(0.1 * 0.9**3)
    assert pibb_sigma(1, 0.1, decay=0.9, first_boost=3.0) == pytest.approx(0.3)
    # Without the baseline: plain decay from iteration 0.
    assert pibb_sigma(0, 0.02, baseline=False) == pytest.approx(0.02)
    assert pibb_sigma(1, 0.02, baseline=False) == pytest.approx(0.02 * 0.995)


def test_weights_are_exp_of_plus_h_times_normalised_reward():
    r = np.array([1.0, 2.0, 3.0, 2.5])
    p = pibb_weights(r, h=10.0)
    s = np.exp(10.0 * np.array([0.0, 0.5, 1.0, 0.75]))
    np.testing.assert_allclose(p, s / s.sum(), rtol=1e-12)
    assert np.argmax(p) == 2  # the highest reward weighs most (maximisation)
    # Invariant to an affine change of the rewards.
    np.testing.assert_allclose(pibb_weights(5 * r - 7), p, rtol=1e-12)
    # All equal when max = min.
    np.testing.assert_array_equal(pibb_weights([0.3] * 8), np.full(8, 1 / 8))
    with pytest.raises(ValueError, match="finite"):
        pibb_weights([1.0, math.nan])


def test_baseline_iteration_does_not_move_theta_and_first_iteration_is_boosted():
    opt = Pibb(np.ones(5), PibbSettings(rollouts=4, sigma0=0.1), seed=3)
    x = opt.ask()
    np.testing.assert_array_equal(x, np.ones((4, 5)))
    info = opt.tell([0.0, 0.0, 0.0, 0.0])
    assert info["sigma"] == 0.0
    np.testing.assert_array_equal(opt.theta, np.ones(5))
    x = opt.ask()
    eps = x - 1.0
    # 4 × 5 samples of N(0, 0.2²): their SD is near 0.2, not 0.1.
    assert 0.12 < eps.std() < 0.3
    rewards = [-1.0, 1.0, 0.5, 0.2]
    p = pibb_weights(rewards, 10.0)
    opt.tell(rewards)
    np.testing.assert_allclose(opt.theta, 1.0 + p @ eps, rtol=1e-12)
    assert opt.best_reward == 1.0
    np.testing.assert_array_equal(opt.best_theta, x[1])


def test_ask_twice_returns_the_same_samples_and_tell_needs_ask():
    opt = Pibb(np.zeros(3), seed=1)
    with pytest.raises(RuntimeError, match="ask"):
        opt.tell(np.zeros(8))
    a = opt.ask()
    np.testing.assert_array_equal(a, opt.ask())
    with pytest.raises(ValueError, match="rewards"):
        opt.tell(np.zeros(3))


def test_state_dict_round_trip_continues_exactly():
    def f(x):
        return -np.sum((x - 0.5) ** 2, axis=1)

    a = Pibb(np.zeros(10), PibbSettings(sigma0=0.05), seed=9)
    for _ in range(4):
        a.tell(f(a.ask()))
    a.ask()  # a pending iteration is part of the state too
    state = json.loads(json.dumps(a.state_dict()))
    b = Pibb.from_state(state)
    for _ in range(5):
        ra, rb = f(a.ask()), f(b.ask())
        np.testing.assert_array_equal(ra, rb)
        a.tell(ra)
        b.tell(rb)
    np.testing.assert_array_equal(a.theta, b.theta)
    assert a.best_reward == b.best_reward


def test_same_seed_same_run_other_seed_other_run():
    runs = []
    for seed in (4, 4, 5):
        opt = Pibb(np.zeros(6), seed=seed)
        for _ in range(3):
            x = opt.ask()
            opt.tell(-np.sum(x**2, axis=1) + x[:, 0])
        runs.append(opt.theta.copy())
    np.testing.assert_array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])


def _predicted_distance(d0, sigmas, dim, rollouts=8, h=10.0):
    """Distance to the optimum of a quadratic predicted from the schedule.

    Far from the optimum the reward is locally linear along the gradient ĝ, so
    the update's component along ĝ is σ·κ with κ = E[Σ P_k u_k] (u_k the
    samples' standard-normal projections on ĝ, P their PIBB weights), and its
    perpendicular part adds σ²(D − 1)·E[Σ P_k²] to d². κ and E[Σ P²] are
    estimated by Monte Carlo, independently of the optimiser's code.
    """
    rng = np.random.default_rng(0)
    u = rng.standard_normal((100_000, rollouts))
    lo, hi = u.min(axis=1, keepdims=True), u.max(axis=1, keepdims=True)
    s = np.exp(h * (u - lo) / (hi - lo))
    p = s / s.sum(axis=1, keepdims=True)
    kappa, q = float((p * u).sum(axis=1).mean()), float((p**2).sum(axis=1).mean())
    d, out = d0, []
    for sigma in sigmas:
        d = math.sqrt((d - kappa * sigma) ** 2 + sigma**2 * (dim - 1) * q)
        out.append(d)
    return np.array(out)


def test_shifted_quadratic_in_60_dimensions_converges_as_the_schedule_predicts():
    dim, d0, n_it = 60, 3.0, 101
    settings = PibbSettings(sigma0=0.02)
    sigmas = [pibb_sigma(n, 0.02) for n in range(n_it)]
    predicted = _predicted_distance(d0, sigmas, dim)
    measured = []
    for seed in range(3):
        c = np.random.default_rng(100 + seed).standard_normal(dim)
        c *= d0 / np.linalg.norm(c)
        opt = Pibb(np.zeros(dim), settings, seed=seed)
        d = []
        for _ in range(n_it):
            x = opt.ask()
            opt.tell(-np.sum((x - c) ** 2, axis=1))
            d.append(np.linalg.norm(opt.theta - c))
        measured.append(d)
    mean = np.mean(measured, axis=0)
    assert mean[0] == pytest.approx(d0)  # the baseline iteration does not move
    for n in (10, 50, 100):
        assert mean[n] == pytest.approx(predicted[n], rel=0.08), n
    # The schedule matters: with a constant σ0 (no boost, no decay) the same
    # prediction differs by more than the tolerance used above.
    flat = _predicted_distance(d0, [0.0] + [0.02] * (n_it - 1), dim)
    assert abs(flat[100] - predicted[100]) > 0.1 * predicted[100]


def test_quadratic_near_the_optimum_reaches_the_noise_floor():
    dim = 60
    c = np.linspace(-0.2, 0.2, dim)
    opt = Pibb(np.zeros(dim), PibbSettings(sigma0=0.02), seed=0)
    d0 = np.linalg.norm(c)
    for _ in range(101):
        x = opt.ask()
        opt.tell(-np.sum((x - c) ** 2, axis=1))
    # Exploration noise of σ ≈ 0.012 in 60 dimensions: a floor of about σ·√D·0.5.
    assert np.linalg.norm(opt.theta - c) < 0.3 * d0
    assert -np.sum((opt.best_theta - c) ** 2) > -0.1 * d0**2


def test_h_2_weights_the_update_by_h_2():
    """θ moves by Σ P_k ε_k with P_k ∝ exp(2 · normalised reward), not the default h = 10."""
    opt = Pibb(np.zeros(3), PibbSettings(rollouts=4, h=2.0, sigma0=0.1, baseline=False), seed=5)
    eps = opt.ask()
    rewards = np.array([0.0, 1.0, 0.25, 0.5])
    info = opt.tell(rewards)
    s = np.exp(2.0 * np.array([0.0, 1.0, 0.25, 0.5]))
    want = s / s.sum()
    np.testing.assert_allclose(info["weights"], want, rtol=1e-12)
    np.testing.assert_allclose(opt.theta, want @ eps, rtol=1e-12)
    # The default h would weigh the best roll-out far more: the check can tell them apart.
    s10 = np.exp(10.0 * np.array([0.0, 1.0, 0.25, 0.5]))
    assert abs((s10 / s10.sum())[1] - want[1]) > 0.3
    # A checkpoint keeps h.
    assert Pibb.from_state(json.loads(json.dumps(opt.state_dict()))).settings.h == 2.0
