"""Statistics over study tables: frequency–tracking-error curves, the knee, φ*(β), comparisons.

Every function takes "a table": a mapping from column name to a 1-D array
(``morf_drake.study.store.read_results``) or a pandas DataFrame. Only
numpy and the standard library are used. Rows whose ``status`` is not
``ok`` are left out.

* :func:`curves` — per value of an axis (e.g. ``controller.phi0``) and per
  group (supply, robot, ...): mean, SD and count over seeds of any recorded
  quantities (sensor amplitude, target amplitude, amplitude error, forward-
  model error ...).
* :func:`knee` — where a curve that is flat and then falls starts to fall
  (a plateau-then-slope fit), with a bootstrap over seeds for its spread.
* :func:`crossing` — where a curve first crosses a level (e.g. the error
  crossing the bias β: the DIL's predicted set point φ*(β),
  :func:`predicted_set_point`), with the same bootstrap.
* :func:`compare` — mean ± SD per condition, the ordering, and Welch's
  t-test (and Mann–Whitney's U) between neighbours in the ordering.
* learning studies' curves: :func:`pooled_cot` (the CoT of a set of
  roll-outs), :func:`first_reach` and :func:`reach` (when a seed-mean learning
  curve first reaches a level).

Every mean ± SD is :func:`morf_drake.sample_stats.mean_sd` (SD 0 for a
single trial in these tables).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from morf_drake.learning.figures import stack_curves
from morf_drake.sample_stats import format_mean_sd, mean_sd

# --------------------------------------------------------------------------- tables


def columns(table) -> dict[str, np.ndarray]:
    """Any table → {column: numpy array} (a DataFrame's columns, or the mapping's)."""
    if hasattr(table, "columns") and hasattr(table, "to_numpy"):
        return {str(c): table[c].to_numpy() for c in table.columns}
    return {str(k): np.asarray(v) for k, v in dict(table).items()}


def ok_rows(table) -> dict[str, np.ndarray]:
    cols = columns(table)
    if "status" not in cols:
        return cols
    keep = np.asarray(cols["status"]).astype(str) == "ok"
    return {k: v[keep] for k, v in cols.items()}


def as_float(a) -> np.ndarray:
    """A column as floats (NaN where a value is not a number)."""
    out = np.empty(len(a))
    for i, v in enumerate(a):
        try:
            out[i] = float(v)
        except (TypeError, ValueError):
            out[i] = np.nan
    return out


#: The group key of an empty cell (an axis that does not apply to a condition's rows).
NOT_APPLICABLE = "—"


def key_value(v):
    """A group-key value: an empty (NaN) cell becomes :data:`NOT_APPLICABLE`, so they group."""
    return NOT_APPLICABLE if isinstance(v, float) and math.isnan(v) else v


def _keys(cols: Mapping[str, np.ndarray], names: Sequence[str]) -> list[tuple]:
    if not names:
        return [()] * len(next(iter(cols.values()), []))
    for n in names:
        if n not in cols:
            raise KeyError(f"no column {n!r} in the table; columns: {sorted(cols)}")
    columns = [[key_value(v) for v in np.asarray(cols[n]).tolist()] for n in names]
    return list(zip(*columns, strict=True))


# --------------------------------------------------------------------------- curves


@dataclass
class Curve:
    """One curve: per x, the mean, SD (ddof 1; 0 for one sample) and count of each quantity.

    ``samples[q][i]`` holds the per-seed values at ``x[i]`` (for bootstraps).
    """

    group: dict
    x: np.ndarray
    mean: dict[str, np.ndarray] = field(default_factory=dict)
    sd: dict[str, np.ndarray] = field(default_factory=dict)
    n: dict[str, np.ndarray] = field(default_factory=dict)
    samples: dict[str, list[np.ndarray]] = field(default_factory=dict)


def curves(table, x: str, quantities: Sequence[str], group_by: Sequence[str] = ()) -> list[Curve]:
    """Mean ± SD over seeds of ``quantities`` per value of column ``x``, per group."""
    cols = ok_rows(table)
    if x not in cols:
        raise KeyError(f"no column {x!r} in the table; columns: {sorted(cols)}")
    xs = as_float(cols[x])
    keys = _keys(cols, group_by)
    out = []
    for g in sorted(set(keys), key=lambda k: tuple(map(str, k))):
        rows = np.array([k == g for k in keys], dtype=bool)
        gx = np.unique(xs[rows & np.isfinite(xs)])
        c = Curve(dict(zip(group_by, g, strict=True)), gx)
        for q in quantities:
            if q not in cols:
                raise KeyError(f"no column {q!r} in the table; columns: {sorted(cols)}")
            y = as_float(cols[q])
            samples = [y[rows & (xs == xv)] for xv in gx]
            stats = [mean_sd(s, single_sd=0.0) for s in samples]
            c.mean[q] = np.array([s[0] for s in stats])
            c.sd[q] = np.array([s[1] for s in stats])
            c.n[q] = np.array([s[2] for s in stats])
            c.samples[q] = [s[np.isfinite(s)] for s in samples]
        out.append(c)
    return out


#: The quantities of the frequency–tracking-error curve (recorded by every study).
CURVE_QUANTITIES = (
    "sensor_amplitude",
    "target_amplitude",
    "amplitude_error",
    "forward_model_error",
)


def frequency_error_curve(
    table, x: str = "controller.phi0", group_by: Sequence[str] = ()
) -> list[Curve]:
    """The frequency–tracking-error curve(s): :data:`CURVE_QUANTITIES` against φ."""
    cols = columns(table)
    qs = [q for q in CURVE_QUANTITIES if q in cols]
    return curves(table, x, qs, group_by)


# --------------------------------------------------------------------------- knee


@dataclass
class Estimate:
    """A value read off a curve, its bootstrap SD over seeds and the grid's half step.

    ``uncertainty`` is the larger of the two. ``value`` is NaN when the curve
    does not show the feature (no fall, no crossing).
    """

    value: float
    sd: float
    resolution: float
    samples: int = 0

    @property
    def uncertainty(self) -> float:
        return max(self.sd, self.resolution)

    def __str__(self) -> str:
        if not math.isfinite(self.value):
            return "n/a"
        return f"{self.value:.4g} ± {self.uncertainty:.2g}"


def _hinge_fit(x: np.ndarray, y: np.ndarray, candidates: np.ndarray) -> float:
    """k minimising the squared error of y ≈ c (x ≤ k), c + s (x − k) (x > k), s < 0."""
    yc = y - y.mean()
    sse = np.empty(candidates.size)
    for i in range(0, candidates.size, 256):  # bounded memory for long curves
        k = candidates[i : i + 256]
        h = np.maximum(0.0, x[None, :] - k[:, None])  # (K, N)
        hc = h - h.mean(axis=1, keepdims=True)
        shh = np.sum(hc * hc, axis=1)
        shy = hc @ yc
        valid = shh > 1e-15
        slope = np.where(valid, shy / np.where(valid, shh, 1.0), 0.0)
        part = np.sum(yc * yc) - np.where(valid, shy * slope, 0.0)
        sse[i : i + 256] = np.where(valid & (slope < 0), part, np.inf)
    if not np.isfinite(sse).any():
        return float("nan")
    # The first of equally good knees (a plateau's end is where the fall starts).
    return float(candidates[int(np.argmin(sse + 1e-12 * np.arange(sse.size)))])


def _half_step(x: np.ndarray) -> float:
    return 0.5 * float(np.max(np.diff(x))) if x.size > 1 else float("nan")


def _bootstrap(x, samples, estimator, n_boot: int, seed: int) -> tuple[float, int]:
    """SD of ``estimator(x, y*)`` over curves y* resampled from the per-x seed samples."""
    if not samples or min(len(s) for s in samples) < 2:
        return 0.0, 0
    rng = np.random.default_rng(seed)
    vals = []
    for _ in range(n_boot):
        y = np.array([np.mean(rng.choice(s, size=len(s), replace=True)) for s in samples])
        v = estimator(x, y)
        if math.isfinite(v):
            vals.append(v)
    if len(vals) < 2:
        return float("nan"), len(vals)
    return float(np.std(vals, ddof=1)), len(vals)


def knee(
    x,
    y,
    samples: Sequence[np.ndarray] | None = None,
    *,
    n_boot: int = 200,
    seed: int = 0,
) -> Estimate:
    """Where ``y(x)`` stops being flat and starts to fall (e.g. the sensor amplitude vs φ).

    Fits a plateau followed by a straight fall, the knee anywhere between the
    first and last x (searched on a grid 20 × finer than the data's, at most
    2001 candidates), and
    bootstraps over the per-x seed ``samples`` for the SD. NaN when the best
    fit does not fall.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    good = np.isfinite(x) & np.isfinite(y)
    x, y = x[good], y[good]
    if samples is not None:
        samples = [s for s, g in zip(samples, good, strict=True) if g]
    if x.size < 3:
        return Estimate(float("nan"), float("nan"), _half_step(x))
    order = np.argsort(x)
    x, y = x[order], y[order]
    if samples is not None:
        samples = [samples[i] for i in order]
    cand = np.linspace(x[0], x[-1], min(20 * (x.size - 1), 2000) + 1)

    def est(xx, yy):
        return _hinge_fit(xx, yy, cand)

    value = est(x, y)
    sd, nb = _bootstrap(x, samples, est, n_boot, seed) if samples is not None else (0.0, 0)
    return Estimate(value, sd, _half_step(x), nb)


def _first_crossing(x: np.ndarray, y: np.ndarray, level: float) -> float:
    s = y - level
    if s[0] == 0:
        return float(x[0])
    for i in range(len(s) - 1):
        if s[i] == 0 or s[i] * s[i + 1] < 0 or s[i + 1] == 0:
            if s[i + 1] == s[i]:
                return float(x[i])
            return float(x[i] + (x[i + 1] - x[i]) * (-s[i]) / (s[i + 1] - s[i]))
    return float("nan")


def crossing(
    x,
    y,
    level: float,
    samples: Sequence[np.ndarray] | None = None,
    *,
    n_boot: int = 200,
    seed: int = 0,
) -> Estimate:
    """First x (ascending) at which ``y`` crosses ``level`` (linear interpolation)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    order = np.argsort(x)
    x, y = x[order], y[order]
    if samples is not None:
        samples = [samples[i] for i in order]

    def est(xx, yy):
        return _first_crossing(xx, yy, level)

    value = est(x, y)
    sd, nb = _bootstrap(x, samples, est, n_boot, seed) if samples is not None else (0.0, 0)
    # Linear interpolation between grid points: a quarter step is generous.
    return Estimate(value, sd, 0.5 * _half_step(x) if x.size > 1 else float("nan"), nb)


def curve_knee(curve: Curve, quantity: str = "sensor_amplitude", **kw) -> Estimate:
    return knee(curve.x, curve.mean[quantity], curve.samples[quantity], **kw)


def predicted_set_point(
    curve: Curve, bias: float, quantity: str = "amplitude_error", **kw
) -> Estimate:
    """φ*(β): where the tracking error curve reaches the bias β — where a DIL,
    whose steady-state error is β, is predicted to settle."""
    return crossing(curve.x, curve.mean[quantity], bias, curve.samples[quantity], **kw)


@dataclass
class SetPointFit:
    """A calibration: the value of a parameter column that puts φ*(β) at a target.

    ``value``: the fitted parameter (nan when no two neighbouring values
    bracket the target). ``parameters``, ``set_points``: φ*(β) per value of
    the parameter (ascending). ``bracket``: the two parameter values the
    interpolation used.
    """

    value: float
    parameters: np.ndarray
    set_points: np.ndarray
    bracket: tuple[float, float]


def fit_set_point(
    table, parameter: str, x: str, bias: float, target: float, error: str = "amplitude_error"
) -> SetPointFit:
    """The value of column ``parameter`` that puts φ*(``bias``) of ``error`` at ``target``.

    One curve of ``error`` against ``x`` per value of ``parameter``; its
    set point (:func:`predicted_set_point`); then linear interpolation of the
    parameter between the first two neighbouring values whose set points lie
    on either side of ``target``.
    """
    per = curves(table, x, [error], group_by=[parameter])
    pars = np.array([float(c.group[parameter]) for c in per])
    sps = np.array([predicted_set_point(c, bias, error).value for c in per])
    order = np.argsort(pars)
    pars, sps = pars[order], sps[order]
    for i in range(len(pars) - 1):
        a, b = sps[i] - target, sps[i + 1] - target
        if np.isfinite(a) and np.isfinite(b) and a * b <= 0 and a != b:
            value = float(pars[i] + (pars[i + 1] - pars[i]) * (-a) / (b - a))
            return SetPointFit(value, pars, sps, (float(pars[i]), float(pars[i + 1])))
    return SetPointFit(float("nan"), pars, sps, (float("nan"), float("nan")))


# --------------------------------------------------------------------------- tests


def _betacf(a: float, b: float, x: float) -> float:
    """Continued fraction of the regularised incomplete beta (modified Lentz)."""
    tiny, eps = 1e-300, 3e-16
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 500):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c if abs(1.0 + aa / c) > tiny else tiny
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c if abs(1.0 + aa / c) > tiny else tiny
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < eps:
            break
    return h


def betainc(a: float, b: float, x: float) -> float:
    """Regularised incomplete beta I_x(a, b)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    lbt = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x)
    lbt += b * math.log1p(-x)
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(lbt) * _betacf(a, b, x) / a
    return 1.0 - math.exp(lbt) * _betacf(b, a, 1.0 - x) / b


def t_sf_two_sided(t: float, df: float) -> float:
    """P(|T| ≥ |t|) for Student's t with ``df`` degrees of freedom."""
    if not math.isfinite(t):
        return 0.0
    return betainc(0.5 * df, 0.5, df / (df + t * t))


@dataclass
class TestResult:
    statistic: float
    df: float
    p_value: float


def welch_t_test(a, b) -> TestResult:
    """Welch's two-sample t-test (unequal variances), two-sided."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    if a.size < 2 or b.size < 2:
        return TestResult(float("nan"), float("nan"), float("nan"))
    va, vb = np.var(a, ddof=1) / a.size, np.var(b, ddof=1) / b.size
    diff = float(np.mean(a) - np.mean(b))
    if va + vb == 0:
        return TestResult(
            math.copysign(math.inf, diff) if diff else 0.0, math.nan, 0.0 if diff else 1.0
        )
    t = diff / math.sqrt(va + vb)
    df = (va + vb) ** 2 / (va**2 / (a.size - 1) + vb**2 / (b.size - 1))
    return TestResult(float(t), float(df), float(t_sf_two_sided(t, df)))


def _u_distribution(n1: int, n2: int) -> np.ndarray:
    """Counts of the orderings of n1 + n2 distinct values giving U = 0 … n1·n2."""
    # f[i][j] over U, built up one sample at a time: the last value is from a
    # (it is above all j values of b: U grows by j) or from b (U unchanged).
    f = [[None] * (n2 + 1) for _ in range(n1 + 1)]
    for i in range(n1 + 1):
        for j in range(n2 + 1):
            if i == 0 or j == 0:
                f[i][j] = np.zeros(i * j + 1)
                f[i][j][0] = 1.0
                continue
            c = np.zeros(i * j + 1)
            c[j : j + (i - 1) * j + 1] += f[i - 1][j]
            c[: i * (j - 1) + 1] += f[i][j - 1]
            f[i][j] = c
    return f[n1][n2]


def mann_whitney_u(a, b) -> TestResult:
    """Mann–Whitney U, two-sided.

    Exact (the distribution of U over all orderings) without ties and with
    n1·n2 ≤ 400; otherwise the normal approximation with tie and continuity
    corrections. ``statistic`` is U of ``a``; ``df`` is NaN.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    n1, n2 = a.size, b.size
    if n1 == 0 or n2 == 0:
        return TestResult(float("nan"), float("nan"), float("nan"))
    allv = np.concatenate([a, b])
    order = np.argsort(allv, kind="mergesort")
    ranks = np.empty(allv.size)
    sv = allv[order]
    i = 0
    ties = 0.0
    while i < sv.size:
        j = i
        while j + 1 < sv.size and sv[j + 1] == sv[i]:
            j += 1
        ranks[order[i : j + 1]] = 0.5 * (i + j) + 1.0
        t = j - i + 1
        ties += t**3 - t
        i = j + 1
    u1 = float(np.sum(ranks[:n1]) - n1 * (n1 + 1) / 2.0)
    if ties == 0 and n1 * n2 <= 400:
        dist = _u_distribution(n1, n2)
        k = int(round(u1))
        tail = min(dist[: k + 1].sum(), dist[k:].sum()) / dist.sum()
        return TestResult(u1, float("nan"), float(min(1.0, 2.0 * tail)))
    mu = n1 * n2 / 2.0
    n = n1 + n2
    var = n1 * n2 / 12.0 * ((n + 1) - ties / (n * (n - 1))) if n > 1 else 0.0
    if var <= 0:
        return TestResult(u1, float("nan"), 1.0)
    z = (abs(u1 - mu) - 0.5) / math.sqrt(var)
    p = math.erfc(max(z, 0.0) / math.sqrt(2.0))
    return TestResult(u1, float("nan"), min(1.0, p))


# --------------------------------------------------------------------------- comparisons


@dataclass
class ConditionStats:
    name: str
    mean: float
    sd: float
    n: int
    values: np.ndarray


@dataclass
class Comparison:
    """Mean ± SD per condition of one metric, the ordering (ascending mean) and,
    for each neighbouring pair in that ordering, Welch's t-test and Mann–Whitney's U."""

    metric: str
    group: dict
    stats: list[ConditionStats]
    ordering: list[str]
    tests: list[tuple[str, str, TestResult, TestResult]]

    def ordering_text(self, alpha: float = 0.05) -> str:
        """E.g. ``AFDC < DIL ≈ DL < NA`` ("≈" where Welch's p ≥ ``alpha``)."""
        if not self.ordering:
            return ""
        out = self.ordering[0]
        for (_, b, welch, _), _name in zip(self.tests, self.ordering[1:], strict=True):
            sig = math.isfinite(welch.p_value) and welch.p_value < alpha
            out += (" < " if sig else " ≈ ") + b
        return out

    def markdown(self, unit: str = "", fmt: str = ".4g") -> str:
        u = f" ({unit})" if unit else ""
        lines = [f"| condition | {self.metric}{u} mean ± SD | n |", "|---|---|---|"]
        for s in self.stats:
            lines.append(f"| {s.name} | {format_mean_sd(s.mean, s.sd, fmt=fmt)} | {s.n} |")
        lines.append("")
        lines.append(f"Ordering (ascending): {self.ordering_text()}")
        for a, b, w, mw in self.tests:
            lines.append(
                f"* {a} vs {b}: Welch t = {w.statistic:.3g} (df {w.df:.3g}), p = {w.p_value:.3g}; "
                f"Mann–Whitney U = {mw.statistic:.3g}, p = {mw.p_value:.3g}"
            )
        return "\n".join(lines)


def compare(
    table, metric: str, by: str = "condition", group_by: Sequence[str] = ()
) -> list[Comparison]:
    """Compare ``metric`` across the values of column ``by`` (over seeds), per group."""
    cols = ok_rows(table)
    for name in (metric, by):
        if name not in cols:
            raise KeyError(f"no column {name!r} in the table; columns: {sorted(cols)}")
    y = as_float(cols[metric])
    conds = np.asarray(cols[by]).astype(str)
    keys = _keys(cols, group_by)
    out = []
    for g in sorted(set(keys), key=lambda k: tuple(map(str, k))):
        rows = np.array([k == g for k in keys], dtype=bool)
        names = list(dict.fromkeys(conds[rows].tolist()))
        stats = []
        for name in names:
            v = y[rows & (conds == name)]
            v = v[np.isfinite(v)]
            m, sd, n = mean_sd(v, single_sd=0.0)
            stats.append(ConditionStats(name, m, sd, n, v))
        ranked = sorted([s for s in stats if s.n], key=lambda s: (s.mean, s.name))
        tests = [
            (a.name, b.name, welch_t_test(a.values, b.values), mann_whitney_u(a.values, b.values))
            for a, b in zip(ranked[:-1], ranked[1:], strict=True)
        ]
        out.append(
            Comparison(
                metric, dict(zip(group_by, g, strict=True)), stats, [s.name for s in ranked], tests
            )
        )
    return out


# --------------------------------------------------------------------------- learning curves


def nanmean(values) -> float:
    """The mean of the finite values (NaN when there is none)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return float(v.mean()) if v.size else float("nan")


def pooled_cot(power, speed, cot) -> float:
    """The CoT of a set of roll-outs: their mean power over m·g times their mean speed.

    Energy per distance, not the mean of their CoTs (which one near-standing
    roll-out's tiny speed dominates). m·g is recovered from the roll-outs'
    own CoT = P / (m g v) (the same robot in every row); NaN when no roll-out
    has a CoT or the mean speed is not forward (≤ 1e-6 m/s, as ``gait_metrics``).
    """
    power, speed, cot = (np.asarray(x, dtype=float) for x in (power, speed, cot))
    ok = np.isfinite(cot) & np.isfinite(power) & np.isfinite(speed) & (cot != 0)
    v = nanmean(speed)
    if not ok.any() or not v > 1e-6:
        return float("nan")
    mg = float(np.median(power[ok] / (cot[ok] * speed[ok])))
    return nanmean(power) / (mg * v)


def first_reach(curve, target: float, window: int = 1) -> int | None:
    """The first index i from which ``curve`` averages at least ``target`` (None: never).

    ``window`` 1: the first value ≥ ``target``. A longer window asks the mean of
    ``curve[i : i + window]`` to reach it (only full windows count), so neither
    one noisy iteration nor a start above a falling curve counts as reaching a
    level the learning holds (a ``1e-12`` tolerance lets a curve reach the mean
    of its own last window).
    """
    c = np.asarray(curve, dtype=float)
    w = max(1, int(window))
    if len(c) < w:
        return None
    means = np.convolve(c, np.ones(w) / w, mode="valid") if w > 1 else c
    hit = np.flatnonzero(means >= target - 1e-12 * max(1.0, abs(target)))
    return int(hit[0]) if hit.size else None


def reach(
    curves: dict[str, list[np.ndarray]],
    target: float,
    minutes_per_iteration: dict[str, float],
    window: int = 1,
) -> dict[str, dict]:
    """Per condition: when its seed-mean reward curve (and each seed's) first reaches ``target``.

    Reaching is :func:`first_reach` with ``window``.

    ``curves``: condition → one per-iteration mean-reward curve per seed (the
    seed-mean is over the iterations every seed ran). Returns condition →
    ``{"iteration", "minutes", "per_seed", "iterations_compared"}``, where
    ``minutes`` is the simulated time of the roll-outs of iterations 0..iteration
    (None when not reached).
    """
    out = {}
    for name, cs in curves.items():
        _, mean, _, _ = stack_curves(cs)
        it = first_reach(mean, target, window)
        per_it = minutes_per_iteration[name]
        out[name] = {
            "iteration": it,
            "minutes": None if it is None else (it + 1) * per_it,
            "per_seed": [first_reach(c, target, window) for c in cs],
            "iterations_compared": len(mean),
            "minutes_compared": len(mean) * per_it,
        }
    return out
