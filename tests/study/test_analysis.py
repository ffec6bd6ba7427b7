"""Analysis functions on synthetic tables with known answers."""

import math

import numpy as np
import pytest

from morf_drake.study import statistics as an


def _table(x_values, curve, seeds=4, noise=0.01, group=None, rng_seed=0):
    """A results-like table: one row per x × seed, sensor amplitude = curve(x) + noise."""
    rng = np.random.default_rng(rng_seed)
    rows = {
        "controller.phi0": [],
        "sensor_amplitude": [],
        "amplitude_error": [],
        "status": [],
        "seed_index": [],
        "group": [],
    }
    for xv in x_values:
        for k in range(seeds):
            a = curve(xv) + rng.normal(0.0, noise)
            rows["controller.phi0"].append(xv)
            rows["sensor_amplitude"].append(a)
            rows["amplitude_error"].append(1.0 - a)
            rows["status"].append("ok")
            rows["seed_index"].append(k)
            rows["group"].append(group or "g")
    return {
        k: np.array(v, dtype=object if k in ("status", "group") else float)
        for k, v in rows.items()
    }


def _merge(*tables):
    return {k: np.concatenate([t[k] for t in tables]) for k in tables[0]}


def plateau_then_fall(knee, level=1.0, slope=-3.0):
    return lambda x: level if x <= knee else level + slope * (x - knee)


@pytest.mark.parametrize("true_knee", [0.17, 0.26, 0.33, 0.41])
def test_knee_of_a_plateau_then_fall_is_found_within_one_grid_step(true_knee):
    x = np.round(np.arange(0.05, 0.6001, 0.05), 10)
    table = _table(x, plateau_then_fall(true_knee), noise=0.01)
    (curve,) = an.frequency_error_curve(table)
    k = an.curve_knee(curve)
    assert abs(k.value - true_knee) <= 0.05, k
    assert 0 < k.sd < 0.05 and k.resolution == pytest.approx(0.025)
    assert k.samples > 100


def test_knee_of_a_smooth_curve_and_of_a_flat_one():
    x = np.linspace(0.05, 0.6, 23)
    step = x[1] - x[0]
    # Smooth roll-off: 1 / sqrt(1 + (x / xc)^8) falls by ~1 % at 0.56 xc.
    xc = 0.4
    y = 1.0 / np.sqrt(1.0 + (x / xc) ** 8)
    k = an.knee(x, y)
    assert 0.5 * xc <= k.value <= xc + step
    # A curve that never falls has no knee.
    assert math.isnan(an.knee(x, 1.0 + 0.1 * x).value)


def test_knee_uncertainty_grows_with_the_noise():
    x = np.round(np.arange(0.05, 0.6001, 0.05), 10)
    quiet = an.curve_knee(
        an.curves(
            _table(x, plateau_then_fall(0.3), noise=0.002), "controller.phi0", ["sensor_amplitude"]
        )[0]
    )
    noisy = an.curve_knee(
        an.curves(
            _table(x, plateau_then_fall(0.3), noise=0.08), "controller.phi0", ["sensor_amplitude"]
        )[0]
    )
    assert noisy.sd > 3 * quiet.sd


def test_predicted_set_point_is_where_the_error_crosses_the_bias():
    x = np.round(np.arange(0.05, 0.6001, 0.05), 10)
    table = _table(x, plateau_then_fall(0.25, slope=-2.0), noise=0.0, seeds=2)
    (curve,) = an.frequency_error_curve(table)
    # error = 1 − amplitude = 2 (x − 0.25) beyond the knee: 0.05 at x = 0.275.
    est = an.predicted_set_point(curve, bias=0.05)
    assert est.value == pytest.approx(0.275, abs=1e-9)
    assert math.isnan(an.predicted_set_point(curve, bias=5.0).value)


def test_curves_per_group_with_mean_sd_and_counts():
    x = [0.1, 0.2, 0.3]
    t = _merge(
        _table(x, plateau_then_fall(0.15), group="15.5V", seeds=3),
        _table(x, plateau_then_fall(0.1), group="12.8V", seeds=3, rng_seed=1),
    )
    t["status"][0] = "failed"  # left out
    cs = an.curves(t, "controller.phi0", ["sensor_amplitude"], group_by=["group"])
    assert [c.group["group"] for c in cs] == ["12.8V", "15.5V"]
    high = cs[1]
    assert list(high.n["sensor_amplitude"]) == [2, 3, 3]
    vals = t["sensor_amplitude"][3:6]  # the 15.5 V rows at x = 0.1 (rows 1, 2 of the first)
    assert high.mean["sensor_amplitude"][1] == pytest.approx(np.mean(vals))
    assert high.sd["sensor_amplitude"][1] == pytest.approx(np.std(vals, ddof=1))
    ka, kb = (an.curve_knee(c) for c in cs)
    assert ka.value < kb.value


@pytest.mark.parametrize(
    "t, df, p",
    [(2.228, 10, 0.05), (1.812, 10, 0.10), (12.706, 1, 0.05), (2.576, 1e7, 0.01), (0.0, 5, 1.0)],
)
def test_student_t_two_sided_p_values(t, df, p):
    assert an.t_sf_two_sided(t, df) == pytest.approx(p, rel=2e-3, abs=1e-6)


def test_welch_and_mann_whitney_on_known_samples():
    w = an.welch_t_test([1, 2, 3, 4], [3, 4, 5, 6])
    assert w.statistic == pytest.approx(-2.19089, rel=1e-5)
    assert w.df == pytest.approx(6.0)
    assert w.p_value == pytest.approx(0.07099, rel=1e-3)
    # Unequal variances: Welch–Satterthwaite df.
    w = an.welch_t_test([10.1, 9.8, 10.3, 10.0, 9.9], [11.0, 12.5, 9.5, 13.0, 12.0])
    va, vb = (
        np.var([10.1, 9.8, 10.3, 10.0, 9.9], ddof=1) / 5,
        np.var([11.0, 12.5, 9.5, 13.0, 12.0], ddof=1) / 5,
    )
    assert w.df == pytest.approx((va + vb) ** 2 / (va**2 / 4 + vb**2 / 4))
    # Exact: complete separation of 4 and 4 is 2 of C(8, 4) = 70 orderings.
    mw = an.mann_whitney_u([1, 2, 3, 4], [5, 6, 7, 8])
    assert mw.statistic == 0.0 and mw.p_value == pytest.approx(2 / 70)
    assert an.mann_whitney_u([1, 2, 3], [4, 5, 6]).p_value == pytest.approx(2 / 20)
    # U = 1 of 3 vs 3: P(U <= 1) = 2/20, two-sided 0.2.
    assert an.mann_whitney_u([1, 2, 4], [3, 5, 6]).p_value == pytest.approx(0.2)
    assert an.mann_whitney_u([1, 2, 3], [1, 2, 3]).p_value == pytest.approx(1.0)
    # Ties or large samples: normal approximation (continuity-corrected).
    mw = an.mann_whitney_u([1, 2, 3, 4, 4], [4, 5, 6, 7, 8])
    assert 0.01 < mw.p_value < 0.05


def test_comparison_ordering_and_significance():
    rng = np.random.default_rng(3)
    conds, vals = [], []
    for name, mean in (("NA", 0.14), ("DL", 0.135), ("AFDC", 0.09), ("DIL", 0.128)):
        for _ in range(10):
            conds.append(name)
            vals.append(mean + rng.normal(0, 0.002 if name != "DL" else 0.01))
    table = {
        "condition": np.array(conds, dtype=object),
        "mean_tracking_error": np.array(vals),
        "status": np.array(["ok"] * len(vals), dtype=object),
    }
    (c,) = an.compare(table, "mean_tracking_error")
    assert c.ordering == ["AFDC", "DIL", "DL", "NA"]
    assert [s.name for s in c.stats] == ["NA", "DL", "AFDC", "DIL"]
    assert all(s.n == 10 for s in c.stats)
    (a, b, welch, _), *_ = c.tests
    assert (a, b) == ("AFDC", "DIL") and welch.p_value < 1e-6
    text = c.ordering_text()
    assert text.startswith("AFDC < DIL")
    md = c.markdown("rad")
    assert "| AFDC | 0.09" in md and "Welch t" in md


def test_analysis_accepts_a_dataframe():
    pd = pytest.importorskip("pandas", reason="pandas is not installed")
    x = np.round(np.arange(0.05, 0.6001, 0.05), 10)
    t = _table(x, plateau_then_fall(0.3))
    df = pd.DataFrame({k: list(v) for k, v in t.items()})
    (c,) = an.frequency_error_curve(df)
    assert abs(an.curve_knee(c).value - 0.3) <= 0.05
