"""E14: MORF's forward-model delay, identified by the delay study, is the one scenarios use."""

import numpy as np
import pytest

from morf_drake.measures import best_lag, lag_errors
from morf_drake.robots.registry import IDENTIFIED_DELAY_STEPS
from studies.e14_delay.run import run_one


def test_lag_errors_find_a_known_delay():
    t = np.arange(300) / 60.0
    c = np.column_stack([np.sin(2 * t), np.cos(3 * t)])
    a = np.roll(c, 4, axis=0)
    assert best_lag(c, a, 8) == 4
    assert lag_errors(c, a, 8)[4] == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ValueError):
        lag_errors(c, a[:, :1], 3)


def test_identified_delay_of_walking_morf_is_the_registry_value():
    """A short run of the study (learned pattern, φ = 0.1): d equals what scenarios use."""
    row = run_one("cpg_rbf", 0.1, 3.0)
    assert row["d_all"] == row["d_bc0"] == IDENTIFIED_DELAY_STEPS["morf"]
    e = row["errors_all"]
    assert e[row["d_all"]] < 0.7 * e[0]  # the delay matters: d = 0 is clearly worse
