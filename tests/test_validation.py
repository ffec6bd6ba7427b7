import math

import numpy as np
import pytest

from morf_drake.validation import (
    check_array,
    check_choice,
    check_int,
    check_nonnegative,
    check_phi,
    check_positive,
    check_range,
)


def test_range_accepts_values_inside_and_bounds_when_closed():
    assert check_range("x", 0.5, 0.0, 1.0) == 0.5
    assert check_range("x", 0.0, 0.0, 1.0) == 0.0
    assert check_positive("x", 1e-9) == 1e-9


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: check_range("a_f", 1.0, 0.0, 1.0, high_open=True), r"a_f must be in \[0, 1\)"),
        (lambda: check_positive("alpha", 0.0), r"alpha must be in \(0, inf\)"),
        (lambda: check_positive("alpha", math.inf), r"alpha must be in \(0, inf\)"),
        (lambda: check_nonnegative("rate", -math.inf), r"rate must be in \[0, inf\)"),
        (lambda: check_nonnegative("rate", math.nan), r"rate must be in \[0, inf\)"),
        (lambda: check_phi("phi", math.pi), r"phi must be in \(0, 3\.14159\)"),
        (lambda: check_range("x", "abc"), "x must be a number"),
        (lambda: check_int("steps", 1.5, 0), "steps must be an integer"),
        (lambda: check_int("steps", None, 0), "steps must be an integer"),
        (lambda: check_int("steps", True, 0), "steps must be an integer"),
        (lambda: check_int("steps", -1, 0), r"steps must be an integer in \[0, inf\]"),
        (lambda: check_array("w", np.zeros(3), (2,)), r"w must have shape \(2,\)"),
        (lambda: check_array("w", [np.nan, 0.0], (2,)), "w must contain only finite"),
        (lambda: check_choice("encoding", "diagonal", ["direct"]), "encoding must be one of"),
    ],
)
def test_bad_values_name_the_field_and_range(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_range_note_says_where_the_bounds_come_from():
    expected = r"^v must be in \[10, 16\] \(V, the servo's range\), got 3$"
    with pytest.raises(ValueError, match=expected):
        check_range("v", 3, 10.0, 16.0, note="V, the servo's range")
