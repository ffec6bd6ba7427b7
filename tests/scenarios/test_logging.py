"""The run's log: one shared sink, and foot positions computed after the run."""

from __future__ import annotations

import warnings

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform

from morf_drake.build import build_scenario
from morf_drake.run import simulate
from morf_drake.scenario import scenario_from_yaml

WALK = "duration: 0.5\nrobot: {name: morf}\ncontroller: {pattern: cpg, phi0: 0.3%s}\n"


def _run(extra: str = ""):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        built = build_scenario(scenario_from_yaml(WALK % extra))
    return built, simulate(built)


def test_one_shared_sink_and_the_table_in_the_columns_order():
    built, table = _run()
    # Everything in one sink; phi, the filtered error and the supply also on
    # their own (found by column name: a study's NA φ, an interactive readout).
    assert len(built.logs) == 4
    assert sorted(n[0] for n, _ in built.logs[1:]) == [
        "phi",
        "supply_voltage",
        "tracking_error_filtered",
    ]
    assert len(built.logs[0][0]) > 100
    assert list(table)[: len(built.columns)] == built.columns
    assert not any(k.startswith("_") for k in table)
    assert {f"foot{leg}_{a}" for leg in range(6) for a in "xyz"} <= table.keys()


def test_feet_after_the_run_equal_the_foot_positions_port_on_the_logged_state():
    built, table = _run(", adaptation: !DualIntegralLearner {}")
    robot = built.robot
    context = built.diagram.CreateDefaultContext()
    plant_ctx = robot.plant.GetMyMutableContextFromRoot(context)
    feet_sys = robot.foot_positions.get_system()
    feet_ctx = feet_sys.GetMyContextFromRoot(context)
    q = np.column_stack([table[f"position_{j}"] for j in robot.joint_names])
    pose = np.column_stack([table[f"body_{c}"] for c in ("qw", "qx", "qy", "qz", "x", "y", "z")])
    moved = 0.0
    joints = [robot.plant.GetJointByName(n, robot.model_instance) for n in robot.joint_names]
    for k in range(0, len(table["time"]), 7):
        # The logged body pose (normalised) and joint angles set in the plant.
        X = RigidTransform(Quaternion(pose[k, :4]), pose[k, 4:])
        robot.plant.SetFreeBodyPose(plant_ctx, robot.body, X)
        for joint, angle in zip(joints, q[k], strict=True):
            joint.set_angle(plant_ctx, angle)
        want = robot.foot_positions.Eval(feet_ctx)
        got = np.array([table[f"foot{leg}_{a}"][k] for leg in range(6) for a in "xyz"])
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
        moved = max(moved, float(np.abs(got - table["foot0_x"][0]).max()))
    assert moved > 0.01  # the feet moved: the comparison is not of a constant
