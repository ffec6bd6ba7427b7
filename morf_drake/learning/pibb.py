"""PIBB: policy improvement with black-box optimisation (Stulp & Sigaud 2013; mechanisms §2.9).

One iteration n with K roll-outs::

    ε_k ~ N(0, σ_n² I),  R_k = rollout(θ + ε_k)                     k = 1..K
    S_k = exp( h · (R_k − min R) / (max R − min R) )   (S_k = 1 when max R = min R)
    P_k = S_k / Σ S_k
    θ ← θ + Σ_k P_k ε_k

Exploration schedule of the reference implementation (σ is a standard
deviation):

    σ_0 = 0              (iteration 0: the baseline, every roll-out at θ)
    σ_1 = b · σ0         (the first-iteration boost, b = 2)
    σ_n = σ0 · γ^n       (n ≥ 2, decay γ = 0.995)

The reward is maximised, hence exp(+h · normalised reward) (the thesis writes
exp(−λ ·) of a cost). K = 8, h = 10.

:class:`Pibb` is ask/tell: :meth:`Pibb.ask` returns the K parameter vectors to
try, :meth:`Pibb.tell` takes their rewards and updates θ. Its whole state
(θ, iteration, best roll-out, the random generator's state) is a plain dict
(:meth:`Pibb.state_dict`), so a checkpointed run resumes exactly.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from morf_drake.validation import check_array, check_int, check_nonnegative, check_positive

#: Reference settings (mechanisms §2.9).
DEFAULT_ROLLOUTS = 8
DEFAULT_H = 10.0
DEFAULT_DECAY = 0.995
DEFAULT_FIRST_BOOST = 2.0


def pibb_sigma(
    iteration: int,
    sigma0: float,
    decay: float = DEFAULT_DECAY,
    first_boost: float = DEFAULT_FIRST_BOOST,
    baseline: bool = True,
) -> float:
    """Exploration σ of ``iteration`` (mechanisms §2.9 schedule, see the module docstring).

    ``baseline=False`` drops the σ = 0 iteration 0 and the boost: σ_n = σ0·γ^n.
    """
    n = check_int("iteration", iteration, low=0)
    if baseline:
        if n == 0:
            return 0.0
        if n == 1:
            return first_boost * sigma0
    return sigma0 * decay**n


def pibb_weights(rewards, h: float = DEFAULT_H) -> np.ndarray:
    """P_k = S_k / Σ S_k, S_k = exp(h·(R_k − min R)/(max R − min R)); all equal if max = min."""
    r = np.asarray(rewards, dtype=float)
    if r.ndim != 1 or r.size == 0 or not np.all(np.isfinite(r)):
        raise ValueError(f"rewards must be a non-empty vector of finite numbers, got {rewards!r}")
    span = float(r.max() - r.min())
    if span == 0.0:
        return np.full(r.size, 1.0 / r.size)
    s = np.exp(h * (r - r.min()) / span)
    return s / s.sum()


@dataclass(frozen=True)
class PibbSettings:
    """K roll-outs, h, σ0, decay γ, first-iteration boost, baseline iteration."""

    rollouts: int = DEFAULT_ROLLOUTS
    h: float = DEFAULT_H
    sigma0: float = 0.02
    decay: float = DEFAULT_DECAY
    first_boost: float = DEFAULT_FIRST_BOOST
    baseline: bool = True

    def __post_init__(self):
        check_int("rollouts", self.rollouts, low=2)
        check_positive("h", self.h)
        check_nonnegative("sigma0", self.sigma0)
        if not 0.0 < self.decay <= 1.0:
            raise ValueError(f"decay must be in (0, 1], got {self.decay!r}")
        check_nonnegative("first_boost", self.first_boost)


class Pibb:
    """Ask/tell PIBB optimiser over a parameter vector θ (maximises the reward).

    ``seed`` seeds the exploration noise (NumPy ``PCG64``). Attributes:
    ``theta`` (current mean), ``iteration`` (the next iteration to ask),
    ``best_theta``/``best_reward`` (best roll-out so far, its parameters).
    """

    def __init__(self, theta0, settings: PibbSettings | None = None, *, seed: int = 0):
        self.settings = settings or PibbSettings()
        theta0 = np.asarray(theta0, dtype=float)
        self.theta = check_array("theta0", theta0, (theta0.size,)).copy()
        self.iteration = 0
        self.best_theta = self.theta.copy()
        self.best_reward = -np.inf
        self.best_iteration = -1
        self._rng = np.random.Generator(np.random.PCG64(check_int("seed", seed, low=0)))
        self._pending: np.ndarray | None = None

    @property
    def dimension(self) -> int:
        return int(self.theta.size)

    def sigma(self, iteration: int | None = None) -> float:
        """σ of ``iteration`` (default: the next one to ask)."""
        s = self.settings
        n = self.iteration if iteration is None else iteration
        return pibb_sigma(n, s.sigma0, s.decay, s.first_boost, s.baseline)

    def ask(self) -> np.ndarray:
        """The K parameter vectors θ + ε_k of this iteration, array (K, D).

        Asking again before :meth:`tell` returns the same samples.
        """
        if self._pending is None:
            k, d = self.settings.rollouts, self.dimension
            sigma = self.sigma()
            eps = self._rng.standard_normal((k, d)) * sigma if sigma > 0 else np.zeros((k, d))
            self._pending = eps
        return self.theta[None, :] + self._pending

    @property
    def pending_noise(self) -> np.ndarray | None:
        """ε (K, D) of the asked iteration, or None."""
        return None if self._pending is None else self._pending.copy()

    def tell(self, rewards) -> dict:
        """Update θ from the rewards of the asked samples; returns the iteration's summary."""
        if self._pending is None:
            raise RuntimeError("tell() without ask(): ask for this iteration's samples first")
        r = check_array("rewards", rewards, (self.settings.rollouts,))
        if not np.all(np.isfinite(r)):
            raise ValueError("rewards must be finite")
        p = pibb_weights(r, self.settings.h)
        eps = self._pending
        samples = self.theta[None, :] + eps
        k_best = int(np.argmax(r))
        if r[k_best] > self.best_reward:
            self.best_reward = float(r[k_best])
            self.best_theta = samples[k_best].copy()
            self.best_iteration = self.iteration
        info = {
            "iteration": self.iteration,
            "sigma": self.sigma(),
            "mean_reward": float(np.mean(r)),
            "max_reward": float(np.max(r)),
            "min_reward": float(np.min(r)),
            "weights": p,
        }
        self.theta = self.theta + p @ eps
        self.iteration += 1
        self._pending = None
        return info

    # -- checkpoints -------------------------------------------------------
    def state_dict(self) -> dict:
        """Everything needed to continue exactly (JSON-serialisable)."""
        s = self.settings
        return {
            "settings": {
                "rollouts": s.rollouts,
                "h": s.h,
                "sigma0": s.sigma0,
                "decay": s.decay,
                "first_boost": s.first_boost,
                "baseline": s.baseline,
            },
            "theta": self.theta.tolist(),
            "iteration": self.iteration,
            "best_theta": self.best_theta.tolist(),
            "best_reward": self.best_reward if np.isfinite(self.best_reward) else None,
            "best_iteration": self.best_iteration,
            "rng": copy.deepcopy(self._rng.bit_generator.state),
            "pending": None if self._pending is None else self._pending.tolist(),
        }

    @classmethod
    def from_state(cls, state: dict) -> Pibb:
        """Inverse of :meth:`state_dict`."""
        opt = cls(state["theta"], PibbSettings(**state["settings"]))
        opt.iteration = int(state["iteration"])
        opt.best_theta = np.asarray(state["best_theta"], dtype=float)
        br = state["best_reward"]
        opt.best_reward = -np.inf if br is None else float(br)
        opt.best_iteration = int(state["best_iteration"])
        rng_state = copy.deepcopy(state["rng"])
        opt._rng.bit_generator.state = rng_state
        pending = state.get("pending")
        opt._pending = None if pending is None else np.asarray(pending, dtype=float)
        return opt
