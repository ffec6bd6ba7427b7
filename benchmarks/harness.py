"""The timing harness of the speed benchmarks: interleaved rounds, piecewise minima, ranges.

A *variant* is a callable that runs the thing measured once and returns its
*sample*: the CPU seconds of the run in *pieces* that add up to the whole run
(a number is one piece; a sequence of numbers is its pieces; a phase record
of :func:`time_run` is cut into setup, each ``AdvanceTo`` call, the rest of
the advance phase and post). :func:`measure` runs every variant once
untimed, then ``rounds`` rounds that each run every variant once, in an
order shuffled per round (the same seeded generator draws the orders and
the bootstrap resamples).

On a shared machine the noise only ever slows a run (slow episodes of
seconds), so a variant's *estimate* is a minimum over the rounds: with the
``segments`` estimator (the default) the sum over the pieces of each
piece's minimum, so that each piece (e.g. each simulated second) needs only
one fast sample; with ``min`` the minimum of the whole runs. A ratio is the
ratio of two estimates. Its *range* runs from the lowest to the highest of
the 5 % and 95 % quantiles of the ratio over bootstrap resamples of whole
rounds (the same rounds drawn for both variants) and the ratios of the even
and of the odd rounds alone (the *halves*). An estimate's own range is made
the same way. The *A/A* ratio is the ratio of two variants that run the
same thing: it is 1 but for the measurement's error, so its range is the
resolution of every other ratio.

Benchmarks import this module as a sibling (``import harness``): ``python
benchmarks/NAME.py`` puts the folder on the path, and so does
``morf-drake bench`` (:func:`morf_drake.bench.load`).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Mapping, Sequence

import numpy as np

#: Estimators of a variant's noise-free CPU time from its pieces (rows: rounds,
#: columns: pieces): the minimum of the whole runs, or the sum of each piece's
#: minimum over the rounds (each piece needs only one fast sample).
ESTIMATORS: dict[str, Callable[[np.ndarray], float]] = {
    "min": lambda p: float(p.sum(axis=-1).min(axis=-1)),
    "segments": lambda p: float(p.min(axis=-2).sum(axis=-1)),
}

#: How each estimator is named in a table's heading.
ESTIMATOR_TEXT = {
    "min": "the minimum",
    "segments": "the sum of each piece's minimum (setup, each simulated second, post)",
}

#: The same, in the heading of a table of any pieces (:func:`heading`).
PIECES_TEXT = {"min": "the minimum", "segments": "the sum of each piece's minimum"}

#: The estimator unless a benchmark names another.
DEFAULT_ESTIMATOR = "segments"
#: Bootstrap resamples of the rounds for each range.
BOOTSTRAP = 400
#: A range: this low and high quantile of the bootstrap (widened to the halves).
RANGE_QUANTILES = (0.05, 0.95)

#: Phases of a timed run (:func:`time_run`): ``setup`` (initial state,
#: ``Initialize``), ``advance`` (``AdvanceTo``), ``post`` (after the run).
PHASES = ("setup", "advance", "post")


# --------------------------------------------------------------------------- one run


class LapSimulator:
    """A Simulator that records the CPU seconds of each ``AdvanceTo`` call in ``laps``."""

    def __init__(self, simulator):
        self._simulator = simulator
        self.laps: list[float] = []

    def AdvanceTo(self, t: float):  # noqa: N802 (Drake's name)
        c0 = time.process_time()
        try:
            return self._simulator.AdvanceTo(t)
        finally:
            self.laps.append(time.process_time() - c0)

    def __getattr__(self, name: str):
        return getattr(self._simulator, name)


def time_run(run: Callable[[dict], object]) -> dict:
    """{phase: (wall s, CPU s)} of one ``run(timings)``, plus ``total``.

    ``run`` writes the phases of :data:`PHASES` into ``timings`` (as
    ``morf_drake.run.simulate`` does) and ``segments``: the CPU seconds of each
    ``AdvanceTo`` call, whose sum is the ``advance`` phase's but for the loop
    around them.
    """
    timings: dict = {}
    run(timings)
    timings["total"] = tuple(sum(timings[p][i] for p in PHASES) for i in (0, 1))
    return timings


def advance_pieces(run: Callable[[dict], object]) -> list[float]:
    """CPU seconds of one ``run(timings)``'s advance phase alone: each ``AdvanceTo``, the rest."""
    timings = time_run(run)
    segments = list(timings.get("segments", ()))
    return [*segments, timings["advance"][1] - sum(segments)]


def cpu_seconds(fn: Callable[[], object]) -> float:
    """CPU seconds of this process spent in one call of ``fn``."""
    c0 = time.process_time()
    fn()
    return time.process_time() - c0


def pieces(sample) -> list[float]:
    """CPU seconds of a sample in pieces that add up to its total.

    A number is one piece, a sequence its pieces; a phase record
    (:func:`time_run`): setup, each ``AdvanceTo`` segment, the rest of the
    advance phase, post.
    """
    if isinstance(sample, Mapping):
        segments = list(sample.get("segments", ()))
        rest = sample["advance"][1] - sum(segments)
        return [sample["setup"][1], *segments, rest, sample["post"][1]]
    if isinstance(sample, Sequence):
        return [float(x) for x in sample]
    return [float(sample)]


def total(sample) -> float:
    """CPU seconds of a whole sample (a phase record's ``total``)."""
    if isinstance(sample, Mapping):
        return sample["total"][1]
    return float(sum(pieces(sample)))


def pieces_array(samples: Sequence) -> np.ndarray:
    """Rows: rounds, columns: pieces; whole runs only when the rounds differ in pieces."""
    split = [pieces(x) for x in samples]
    if len({len(x) for x in split}) == 1:
        return np.array(split)
    return np.array([[total(x)] for x in samples])


# --------------------------------------------------------------------------- rounds


def interleave(
    runners: Mapping[str, Callable[[], object]],
    rounds: int,
    rng: np.random.Generator,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, list]:
    """{name: [sample per round]}: ``rounds`` rounds of every runner once, order shuffled.

    ``progress(done, rounds)`` is called after each round.
    """
    samples: dict[str, list] = {k: [] for k in runners}
    for r in range(rounds):
        for name in rng.permutation(list(runners)):
            samples[name].append(runners[name]())
        if progress:
            progress(r + 1, rounds)
    return samples


# --------------------------------------------------------------------------- estimates


def _spread(stat: Callable[[object], float], n: int, rng: np.random.Generator) -> dict:
    """A statistic of the rounds (``stat(rows)``, rows a slice or an index array), its
    bootstrap range widened to its halves, and the halves."""
    value = stat(slice(None))
    if n < 2:
        return {"ratio": value, "low": value, "high": value, "even": value, "odd": value}
    idx = rng.integers(0, n, size=(BOOTSTRAP, n))
    boot = np.array([stat(i) for i in idx])
    even, odd = stat(slice(0, None, 2)), stat(slice(1, None, 2))
    low, high = np.quantile(boot, RANGE_QUANTILES)
    return {
        "ratio": value,
        "low": float(min(low, even, odd, value)),
        "high": float(max(high, even, odd, value)),
        "bootstrap": [float(low), float(high)],
        "even": even,
        "odd": odd,
    }


def _rows(x) -> np.ndarray:
    x = np.asarray(x, float)
    return x.reshape(len(x), -1)


def ratio_spread(num, den, rng: np.random.Generator, estimator: str = "min") -> dict:
    """Ratio of the estimates of paired samples (rows: rounds, columns: pieces; 1-D:
    one piece), its range (``low``, ``high``; ``bootstrap``: the quantiles alone)
    and its halves (``even``, ``odd``)."""
    num, den = _rows(num), _rows(den)
    est = ESTIMATORS[estimator]
    return _spread(lambda i: est(num[i]) / est(den[i]), len(num), rng)


def estimate_spread(p, rng: np.random.Generator, estimator: str = DEFAULT_ESTIMATOR) -> dict:
    """A variant's estimate (under ``ratio``), its range and halves, as :func:`ratio_spread`."""
    p = _rows(p)
    est = ESTIMATORS[estimator]
    return _spread(lambda i: est(p[i]), len(p), rng)


def summarise(
    samples: Mapping[str, Sequence],
    rng: np.random.Generator,
    *,
    estimator: str = DEFAULT_ESTIMATOR,
    baseline: str | None = None,
    pairs: Sequence[tuple[str, str]] = (),
    again: tuple[str, str] | None = None,
) -> dict:
    """Per-variant estimates with ranges, and ratios with ranges, of interleaved samples.

    ``baseline``: every other variant's ratio to it; ``pairs``: more ratios
    ``(numerator, denominator)``; ``again``: the A/A pair (the same thing
    measured as two variants), its ratio by every estimator.
    """
    variants: dict = {}
    for name, s in samples.items():
        p = pieces_array(s)
        whole = [total(x) for x in s]
        variants[name] = {
            "estimate": ESTIMATORS[estimator](p),
            "range": estimate_spread(p, rng, estimator),
            "min": min(whole),
            "median": statistics.median(whole),
            "cpu_samples": whole,
            "pieces": p.tolist(),
        }
    wanted = [(n, baseline) for n in samples if baseline is not None and n != baseline]
    wanted += [tuple(x) for x in pairs]
    ratios = {
        f"{a} / {b}": ratio_spread(variants[a]["pieces"], variants[b]["pieces"], rng, estimator)
        for a, b in wanted
        if a in variants and b in variants
    }
    out = {
        "estimator": estimator,
        "rounds": len(next(iter(samples.values()), ())),
        "range_quantiles": list(RANGE_QUANTILES),
        "variants": variants,
        "ratios": ratios,
    }
    if again is not None and all(n in variants for n in again):
        a, b = again
        out["a_a"] = {
            "pair": [a, b],
            **{
                how: ratio_spread(variants[a]["pieces"], variants[b]["pieces"], rng, how)
                for how in ESTIMATORS
            },
        }
    return out


def measure(
    variants: Mapping[str, Callable[[], object]],
    rounds: int,
    *,
    warm: int = 1,
    seed: int = 0,
    estimator: str = DEFAULT_ESTIMATOR,
    baseline: str | None = None,
    pairs: Sequence[tuple[str, str]] = (),
    again: tuple[str, str] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> dict:
    """Time named variants in interleaved rounds; estimates and ratios with ranges.

    Each variant runs ``warm`` times untimed first. The result is
    :func:`summarise`'s, with ``seed``, ``warm`` and the raw ``samples``
    ({name: [sample per round]}).
    """
    if rounds < 1:
        raise ValueError(f"rounds must be >= 1, got {rounds}")
    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator must be one of {', '.join(ESTIMATORS)}, not {estimator!r}")
    rng = np.random.default_rng(seed)
    for run in variants.values():
        for _ in range(warm):
            run()
    samples = interleave(variants, rounds, rng, progress)
    out = summarise(samples, rng, estimator=estimator, baseline=baseline, pairs=pairs, again=again)
    out.update(seed=seed, warm=warm, samples=samples)
    return out


# --------------------------------------------------------------------------- tables


def fmt_spread(s: dict | None, digits: int = 3, scale: float = 1.0) -> str:
    """``value [low–high]`` of a spread (its range)."""
    if s is None:
        return ""
    v, lo, hi = (scale * s[k] for k in ("ratio", "low", "high"))
    return f"{v:.{digits}f} [{lo:.{digits}f}–{hi:.{digits}f}]"


def fmt_halves(s: dict | None, digits: int = 3, scale: float = 1.0) -> str:
    """``even / odd``: a spread's value over the even and over the odd rounds alone."""
    return "" if s is None else f"{scale * s['even']:.{digits}f} / {scale * s['odd']:.{digits}f}"


def met(s: dict | None, target: float) -> str:
    """True/False, with "(unresolved)" when the ratio's range straddles the target."""
    if s is None:
        return ""
    ok = str(s["ratio"] <= target)
    return ok if s["high"] <= target or s["low"] > target else f"{ok} (unresolved)"


def heading(result: dict, what: str = "process CPU seconds") -> str:
    """One sentence saying how a :func:`measure` result was estimated."""
    lo, hi = (f"{100 * q:.0f} %" for q in result.get("range_quantiles", RANGE_QUANTILES))
    return (
        f"{what}, {PIECES_TEXT[result['estimator']]} of {result['rounds']} interleaved "
        f"rounds (order shuffled per round); in brackets the range: the {lo} and {hi} "
        "quantiles over bootstrap resamples of the rounds and the halves; 'halves': the "
        "even and the odd rounds alone"
    )


def print_table(
    result: dict,
    *,
    label: str = "",
    column: str = "case",
    unit: str = "s",
    scale: float = 1.0,
    digits: int = 4,
    head: bool = True,
    what: str = "process CPU seconds",
) -> None:
    """Print a :func:`measure` result: estimates, ratios and the A/A row, with ranges.

    ``label`` (e.g. a plant step) is the first column (``column``) of every row; ``scale``
    and ``unit``: the estimates in another unit (e.g. 1e6, "µs"); ``what``: the
    quantity timed, for the heading.
    """
    first = "| " + (f"{label} | " if label else "")
    if head:
        print(heading(result, what) + ".")
        print(
            (f"| {column} " if label else "")
            + f"| variant | estimate ({unit}) [range] | halves | min ({unit}) | median ({unit}) |"
        )
        print("|---" * (5 + bool(label)) + "|")
    for name, v in result["variants"].items():
        print(
            f"{first}{name} | {fmt_spread(v['range'], digits, scale)} | "
            f"{fmt_halves(v['range'], digits, scale)} | {scale * v['min']:.{digits}f} | "
            f"{scale * v['median']:.{digits}f} |"
        )
    for name, s in result["ratios"].items():
        print(f"{first}**{name}** | **{fmt_spread(s)}** | {fmt_halves(s)} | | |")
    aa = result.get("a_a")
    if aa is not None:
        a, b = aa["pair"]
        for how in ESTIMATORS:
            print(f"{first}A/A: {a} / {b} (estimator {how}) | {fmt_spread(aa[how])} | | | |")
