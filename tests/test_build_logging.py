"""The run's log: one shared sink, and foot positions computed after the run."""

from __future__ import annotations

import warnings

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform

from morf_drake.build import build_scenario
from morf_drake.scenario import scenario_from_yaml
from morf_drake.simulation import simulate

WALK = "duration: 0.5\nrobot: {name: morf}\ncontroller: {pattern: cpg, phi0: 0.3%s}\n"


def _run(extra: str = ""):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        built = build_scenario(scenario_from_yaml(WALK % extra))
    return built, simulate(built)


def test_one_shared_sink_and_the_table_in_the_columns_order():
    built, table = _run()
    # Everything in one sink; only NA's constant φ has its own (a study finds
    # the constant through it). The robot's joints, body and feet come from
    # its logged instance state, after the run.
    assert len(built.logs) == 2
    assert built.logs[1][0] == ["phi"]
    assert len(built.logs[0][0]) > 80
    assert list(table)[: len(built.columns)] == built.columns
    assert not any(k.startswith("_") for k in table)
    assert {f"foot{leg}_{a}" for leg in range(6) for a in "xyz"} <= table.keys()
    adaptive, _ = _run(", adaptation: !DualIntegralLearner {}")
    assert len(adaptive.logs) == 1


def test_joint_and_body_columns_from_the_instance_state_equal_their_ports():
    """The columns copied out of the logged instance state are the ports' values."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

    from morf_drake.build import BuiltScenario, SharedLogs, add_computed_columns, add_robot_logs
    from morf_drake.robots import registry

    sc = scenario_from_yaml(WALK % "")
    builder = DiagramBuilder()
    robot = registry.add_robot(builder, sc.robot)
    # Targets away from the start posture, so that the joints and the body move.
    targets = robot.options.joint_positions0() + 0.3
    src = builder.AddSystem(ConstantVectorSource(targets))
    builder.Connect(src.get_output_port(), robot.joint_targets)
    supply = builder.AddSystem(ConstantVectorSource([robot.nominal_voltage]))
    builder.Connect(supply.get_output_port(), robot.supply_voltage)
    logs = SharedLogs(builder, sc.logging.period)
    add_robot_logs(sc, robot, logs)
    ports = {
        "position": robot.joint_positions,
        "velocity": robot.joint_velocities,
        "body_pose": robot.body_pose,
        "body_velocity": robot.body_velocity,
    }
    sinks = {k: LogVectorOutput(p, builder, sc.logging.period) for k, p in ports.items()}
    entries = logs.finish()
    built = BuiltScenario(scenario=sc, diagram=builder.Build(), robot=robot, logs=entries)
    built.columns = ["time"] + [c for c in logs.columns if not c.startswith("_")]
    # One sink: the instance state and the torques (no selector outputs).
    n = robot.instance_state.size() + len(robot.joint_names)
    assert len(entries) == 1 and len(entries[0][0]) == n
    sim = Simulator(built.diagram)
    robot.set_initial_state(sim.get_mutable_context())
    sim.AdvanceTo(0.3)
    table = built.logged_table(sim.get_context())
    add_computed_columns(built, table)
    want = {k: np.array(s.FindLog(sim.get_context()).data()) for k, s in sinks.items()}
    for i, j in enumerate(robot.joint_names):
        np.testing.assert_array_equal(table[f"position_{j}"], want["position"][i])
        np.testing.assert_array_equal(table[f"velocity_{j}"], want["velocity"][i])
    for i, c in enumerate(("qw", "qx", "qy", "qz", "x", "y", "z")):
        np.testing.assert_array_equal(table[f"body_{c}"], want["body_pose"][i])
    for i, c in enumerate(("wx", "wy", "wz", "vx", "vy", "vz")):
        np.testing.assert_array_equal(table[f"body_{c}"], want["body_velocity"][i])
    assert np.ptp(want["velocity"][1]) > 0.1 and np.ptp(want["body_pose"][6]) > 1e-4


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
