"""Quaternion → roll-pitch-yaw normalises first; logged body quaternions are unit norm."""

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix

from morf_drake.robots.morf import body_roll_pitch_yaw
from morf_drake.rotations import normalized_wxyz, roll_pitch_yaw


def test_roll_pitch_yaw_of_a_scaled_quaternion_is_that_of_the_unit_one():
    rpy = np.array([0.3, -0.2, 1.1])
    q = RotationMatrix(RollPitchYaw(rpy)).ToQuaternion().wxyz()
    for scale in (1.0, 1.007, 0.9):
        np.testing.assert_allclose(roll_pitch_yaw(scale * q), rpy, atol=1e-12)
    rows = np.vstack([q, 1.01 * q, 0.5 * q])
    np.testing.assert_allclose(roll_pitch_yaw(rows), np.tile(rpy, (3, 1)), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(normalized_wxyz(rows), axis=1), 1.0)
    # The robot helper is the same function on a pose 7-vector.
    np.testing.assert_allclose(body_roll_pitch_yaw(np.r_[1.007 * q, 1.0, 2.0, 3.0]), rpy)


def test_logged_body_quaternion_is_unit_norm_while_the_plant_state_drifts():
    from pydrake.systems.analysis import Simulator

    from morf_drake.build import add_computed_columns, build_scenario
    from morf_drake.scenario import scenario_from_yaml
    from morf_drake.simulation import derive_columns

    sc = scenario_from_yaml(
        "duration: 3.0\nrobot: {name: morf}\ncontroller: {pattern: cpg, phi0: 0.4}\n"
    )
    built = build_scenario(sc)
    sim = Simulator(built.diagram)
    sim.AdvanceTo(sc.duration)
    table = built.logged_table(sim.get_context())
    add_computed_columns(built, table)  # the body pose, copied out of the logged state
    raw = np.column_stack([table[f"body_q{c}"] for c in "wxyz"])
    drift = np.abs(np.linalg.norm(raw, axis=1) - 1.0).max()
    assert drift > 1e-5  # the discrete plant does not renormalise its quaternion
    derive_columns(table, built)
    q = np.column_stack([table[f"body_q{c}"] for c in "wxyz"])
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    assert table["body_yaw"][-1] == pytest.approx(roll_pitch_yaw(raw[-1])[2])
