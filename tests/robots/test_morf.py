"""MORF plant: mass, model data, standing, walking the learned gait, knee, bad options."""

import json
import math

import numpy as np
import pytest
from morf_helpers import bc_amplitude_and_error, reference_base_weights, walk_reference_gait
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from morf_drake.layout import MORF_JOINT_NAMES, morf_joint_limits
from morf_drake.robots.morf import (
    DEFAULT_TIME_STEP,
    MorfOptions,
    add_morf,
    body_roll_pitch_yaw,
    set_morf_state,
)


def _build(**kw):
    builder = DiagramBuilder()
    robot = add_morf(builder, MorfOptions(**kw))
    return builder, robot


@pytest.mark.parametrize("mass", [4.2, 3.0, 5.5])
@pytest.mark.parametrize("distribution", ["body", "uniform"])
def test_total_mass(mass, distribution):
    builder, robot = _build(total_mass=mass, mass_distribution=distribution)
    plant = robot.plant
    root = builder.Build().CreateDefaultContext()
    set_morf_state(robot, root)  # writes the options' masses (Context parameters)
    ctx = plant.GetMyContextFromRoot(root)
    bodies = plant.GetBodyIndices(robot.model_instance)
    m = sum(plant.get_body(b).get_mass(ctx) for b in bodies)
    assert m == pytest.approx(mass, rel=1e-9)
    assert robot.total_mass == pytest.approx(mass, rel=1e-9)
    legs = sum(plant.get_body(b).get_mass(ctx) for b in bodies if b != robot.body.index())
    if distribution == "body":  # the legs keep the reference masses
        assert legs == pytest.approx(1.45608, abs=1e-5)
    else:  # every link scales by total / 3.26 kg
        assert legs == pytest.approx(1.45608 * mass / (1.45608 + 1.80667), rel=1e-9)


def test_joint_names_axes_limits_and_leg_layout(reference):
    model = json.loads((reference / "morf_coppeliasim_model.json").read_text())
    _, robot = _build()
    plant = robot.plant
    assert robot.joint_names == list(MORF_JOINT_NAMES)
    limits = morf_joint_limits()
    ctx = plant.CreateDefaultContext()
    body = robot.body
    for k, name in enumerate(MORF_JOINT_NAMES):
        joint = plant.GetJointByName(name, robot.model_instance)
        leg, jt = k // 3, name[:2]
        key = {"BC": "TC", "CF": "CF", "FT": "FT"}[jt]
        # Axis in the body frame (all links share the body's orientation at q = 0).
        assert np.allclose(joint.revolute_axis(), model["legs"][str(leg)][key]["axis"], atol=1e-6)
        assert joint.position_lower_limits()[0] == pytest.approx(limits[k][0])
        assert joint.position_upper_limits()[0] == pytest.approx(limits[k][1])
    # Joint positions relative to the body at q = 0 match the decoded model.
    for name in MORF_JOINT_NAMES:
        plant.GetJointByName(name, robot.model_instance).set_angle(ctx, 0.0)
    for leg in range(6):
        for jt, key in (("BC", "TC"), ("CF", "CF"), ("FT", "FT")):
            joint = plant.GetJointByName(f"{jt}{leg}", robot.model_instance)
            X = plant.CalcRelativeTransform(ctx, body.body_frame(), joint.frame_on_child())
            assert np.allclose(X.translation(), model["legs"][str(leg)][key]["pos"], atol=1e-5)
    # SPEC 1: legs 0-2 left (y > 0) front to hind, 3-5 right.
    diagram_builder, robot = _build()
    diagram = diagram_builder.Build()
    dctx = diagram.CreateDefaultContext()
    p = robot.foot_positions.Eval(
        diagram.GetSubsystemContext(diagram.GetSubsystemByName("morf_foot_positions"), dctx)
    ).reshape(6, 3)
    assert np.all(p[:3, 1] > 0.1) and np.all(p[3:, 1] < -0.1)
    assert p[0, 0] > p[1, 0] > p[2, 0] and p[3, 0] > p[4, 0] > p[5, 0]
    assert np.allclose(p[:, 2], 0.0 + 0.01874 / 2, atol=1e-3)


def test_positive_bc_moves_left_foot_backward_right_foot_forward():
    builder, robot = _build(on_stand=True)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    q = np.tile([0.0, 2.0595, 0.0], 6)
    set_morf_state(robot, ctx, q)
    feet_ctx = diagram.GetSubsystemContext(diagram.GetSubsystemByName("morf_foot_positions"), ctx)
    p0 = robot.foot_positions.Eval(feet_ctx).reshape(6, 3).copy()
    q[0::3] = 0.2
    set_morf_state(robot, ctx, q)
    p1 = robot.foot_positions.Eval(feet_ctx).reshape(6, 3)
    assert np.all(p1[:3, 0] < p0[:3, 0] - 0.01)
    assert np.all(p1[3:, 0] > p0[3:, 0] + 0.01)


def test_stand_pose_keeps_the_initial_yaw():
    builder, robot = _build(on_stand=True, initial_xy_yaw=(0.1, -0.2, 0.5))
    ctx = builder.Build().CreateDefaultContext()
    # The welded body and the body_pose output agree: x, y, stand height and yaw.
    X_WB = robot.plant.EvalBodyPoseInWorld(robot.plant.GetMyContextFromRoot(ctx), robot.body)
    pose = robot.body_pose.Eval(robot.body_pose.get_system().GetMyContextFromRoot(ctx))
    for p in (pose, np.r_[X_WB.rotation().ToQuaternion().wxyz(), X_WB.translation()]):
        assert p[4:] == pytest.approx([0.1, -0.2, 0.3])
        assert body_roll_pitch_yaw(p) == pytest.approx([0.0, 0.0, 0.5])


def test_stands_from_start_posture_for_10s():
    builder, robot = _build()
    q0 = robot.options.joint_positions0()
    src = builder.AddSystem(ConstantVectorSource(q0))
    builder.Connect(src.get_output_port(), robot.joint_targets)
    log = LogVectorOutput(robot.body_pose, builder, 0.05)
    sim = Simulator(builder.Build())
    sim.AdvanceTo(10.0)
    x = log.FindLog(sim.get_context()).data()
    rpy = np.array([body_roll_pitch_yaw(x[:, k]) for k in range(x.shape[1])])
    assert x[6].min() >= 0.04
    assert np.abs(rpy[:, :2]).max() < 0.05
    assert np.hypot(x[4, -1] - x[4, 0], x[5, -1] - x[5, 0]) < 0.01


# The plant steps of benchmarks/time_step.py.
BENCHMARK_STEPS = (1e-3, 2e-3, 4e-3, 8e-3, 1 / 120, 1 / 60)


@pytest.mark.parametrize("time_step", sorted({*BENCHMARK_STEPS, DEFAULT_TIME_STEP}))
def test_walks_with_reference_learned_gait(reference, time_step):
    result = walk_reference_gait(reference_base_weights(reference), time_step)
    assert 0.30 <= result["distance"] <= 0.50, result
    assert result["heading_drift_deg"] < 10.0, result
    assert result["min_height"] > 0.04, result  # no fall
    assert max(result["max_roll"], result["max_pitch"]) < 0.3, result


def _knee(phis, amps):
    """φ where the amplitude (relative to the slowest φ) first falls below 95 %."""
    rel = np.asarray(amps) / amps[0]
    for k in range(1, len(phis)):
        if rel[k] < 0.95:
            a, b = rel[k - 1], rel[k]
            return phis[k - 1] + (a - 0.95) / (a - b) * (phis[k] - phis[k - 1]), rel
    return math.inf, rel


def test_frequency_response_knee_on_stand_lower_at_low_voltage():
    # Five φ: the knees (about 0.31 at 15.5 V and 0.23 at 12.8 V) fall in
    # different intervals, with a φ above each knee + 0.1.
    phis = [0.05, 0.2, 0.3, 0.4, 0.5]
    knees = {}
    for volts in (15.5, 12.8):
        res = [bc_amplitude_and_error(phi, volts) for phi in phis]
        amps, errs = [r[0] for r in res], [r[1] for r in res]
        knee, rel = _knee(phis, amps)
        assert amps[0] == pytest.approx(0.38, rel=0.05)  # follows the CPG at low φ
        assert knee < phis[-1]
        above = [r for p, r in zip(phis, rel, strict=True) if p > knee + 0.1]
        assert above and min(above) < 0.8  # more than 20 % drop above the knee
        assert errs[-1] > 3 * errs[0]  # tracking error rises with φ
        knees[volts] = knee
    assert knees[12.8] < knees[15.5]


@pytest.mark.parametrize(
    "field,value",
    [
        ("total_mass", -1.0),
        ("foot_friction", -0.5),
        ("ground_friction", -1.0),
        ("time_step", 0.0),
        ("time_step", -1e-3),
        ("terrain", "lava"),
        ("contact_approximation", "tamsi"),
        ("initial_posture", (0.0, 1.0)),
    ],
)
def test_bad_options_raise(field, value):
    with pytest.raises(ValueError, match=field):
        _build(**{field: value})


def test_light_total_mass_with_body_distribution_is_rejected():
    with pytest.raises(ValueError, match="total_mass"):
        _build(total_mass=1.2)


def test_morf_d_holds_middle_legs_lifted():
    from morf_drake.robots.morf import MORF_D_LIFTED_POSTURE

    builder, robot = _build(morf_d=True)
    src = builder.AddSystem(ConstantVectorSource(np.tile([0.0, 2.0595, 0.0], 6)))
    builder.Connect(src.get_output_port(), robot.joint_targets)
    qlog = LogVectorOutput(robot.joint_positions, builder, 0.1)
    flog = LogVectorOutput(robot.foot_positions, builder, 0.1)
    sim = Simulator(builder.Build())
    sim.AdvanceTo(2.0)
    q = qlog.FindLog(sim.get_context()).data()[:, -1]
    feet = flog.FindLog(sim.get_context()).data()[:, -1].reshape(6, 3)
    for leg in (1, 4):
        assert np.allclose(q[3 * leg : 3 * leg + 3], MORF_D_LIFTED_POSTURE, atol=0.05)
        assert feet[leg, 2] > 0.03  # off the ground
    assert np.all(feet[[0, 2, 3, 5], 2] < 0.015)
