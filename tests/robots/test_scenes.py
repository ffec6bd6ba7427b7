"""Module environments and sensors on the wired MORF Diagram (SPEC 2.8, E10–E12)."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator

from morf_drake.build import build_scenario
from morf_drake.build_modules import ModuleSensing, module_scenario
from morf_drake.policy.designed_gait import designed_base_weights
from morf_drake.robots.scenes import (
    E11_HEIGHT_RANGE,
    PlateObstacle,
    RightPlatform,
    TargetMarker,
    environment,
    random_heights,
)
from morf_drake.scenario import ModuleWindow, ScenarioError
from morf_drake.simulation import simulate
from morf_drake.systems.module_sensors import HEAD_SENSOR_TILT, MORF_HEAD_SENSOR_MOUNT
from morf_drake.systems.sensing import OBSTACLE_CUTOFF_DISTANCE


def _module_build(sc, scenes, modules=None, *, roll_sign=-1.0, heading_sign=-1.0, **weights):
    """``build_scenario`` with ``scenes`` and module sensing (the module roll-out's Diagram)."""
    sensing = ModuleSensing(roll_sign=roll_sign, heading_sign=heading_sign)
    return build_scenario(sc, scenes=scenes, sensing=sensing, modules=modules, **weights)


RNG = np.random.default_rng(7)
#: A base pattern and module weights that are not the reference's (no ../shared
#: needed): the project's designed tripod gait, random module weights.
BASE = designed_base_weights()
MODULE = 0.3 * RNG.standard_normal((3, 20))


def _built(env, modules=("obstacle",), duration=2.0, **kwargs):
    sc = module_scenario(duration)
    weights = {m: MODULE for m in modules}
    return _module_build(sc, env, modules, base_weights=BASE, module_weights=weights, **kwargs)


@pytest.fixture(scope="module")
def plate():
    built = _built("plate")
    ctx = built.diagram.CreateDefaultContext()
    built.robot.set_initial_state(ctx)
    return built, ctx


def _eval(port, ctx) -> np.ndarray:
    return np.asarray(port.Eval(port.get_system().GetMyContextFromRoot(ctx)))


def _place_body(built, ctx, x, z, roll=0.0):
    plant = built.robot.plant
    pose = RigidTransform(RollPitchYaw(roll, 0.0, 0.0), [x, 0.0, z])
    plant.SetFreeBodyPose(plant.GetMyMutableContextFromRoot(ctx), built.robot.body, pose)


def _head(built, ctx):
    head = built.sensors.head_sensor
    hc = head.GetMyContextFromRoot(ctx)
    return float(head.distance_output_port.Eval(hc)[0]), float(
        head.detection_output_port.Eval(hc)[0]
    )


def test_head_sensor_sees_ground_beyond_cutoff_and_fires_in_front_of_the_plate(plate):
    built, ctx = plate
    built.robot.set_initial_state(ctx)
    z0 = built.robot.plant.EvalBodyPoseInWorld(
        built.robot.plant.GetMyContextFromRoot(ctx), built.robot.body
    ).translation()[2]
    mount_z = z0 + MORF_HEAD_SENSOR_MOUNT[2]
    # Flat ground at the start (plate 0.5 m ahead): the ray meets z = 0 at
    # mount height / cos 30°, beyond the cut-off.
    d, det = _head(built, ctx)
    assert d == pytest.approx(mount_z / math.cos(HEAD_SENSOR_TILT), abs=1e-4)
    assert d > OBSTACLE_CUTOFF_DISTANCE and det == 0.0
    # Head 2 cm before the plate's front edge: the ray meets the plate's top.
    x_head = 0.5 - 0.02 - MORF_HEAD_SENSOR_MOUNT[0]
    _place_body(built, ctx, x_head, z0)
    d, det = _head(built, ctx)
    assert d == pytest.approx((mount_z - 0.04) / math.cos(HEAD_SENSOR_TILT), abs=1e-4)
    assert det == 1.0
    # 0.15 m before the edge: the ray lands on the ground in front of the plate.
    _place_body(built, ctx, 0.5 - 0.15 - MORF_HEAD_SENSOR_MOUNT[0], z0)
    assert _head(built, ctx)[1] == 0.0


@pytest.mark.parametrize("margin, fires", [(-1e-3, True), (1e-3, False)])
def test_head_sensor_cutoff_just_inside_and_just_outside(plate, margin, fires):
    """The plate's height is set in the Context so its top is 1 mm inside / outside 0.115 m."""
    built, ctx = plate
    scene = built.scenes[0]
    z = 0.12  # body held over the plate (a static query, no simulation)
    _place_body(built, ctx, 1.0, z)
    mount_z = z + MORF_HEAD_SENSOR_MOUNT[2]
    height = mount_z - (OBSTACLE_CUTOFF_DISTANCE + margin) * math.cos(HEAD_SENSOR_TILT)
    scene.set_height(ctx, height)
    try:
        d, det = _head(built, ctx)
        assert d == pytest.approx(OBSTACLE_CUTOFF_DISTANCE + margin, abs=1e-5)
        assert det == (1.0 if fires else 0.0)
    finally:
        scene.set_height(ctx, 0.04)


def test_head_sensor_cutoff_is_a_context_parameter(plate):
    built, ctx = plate
    head = built.sensors.head_sensor
    built.robot.set_initial_state(ctx)
    hc = head.GetMyMutableContextFromRoot(ctx)
    d, _ = _head(built, ctx)
    head.set_cutoff(hc, d + 0.01)
    try:
        assert _head(built, ctx)[1] == 1.0  # the low-walking module's longer reach
    finally:
        head.set_cutoff(hc, OBSTACLE_CUTOFF_DISTANCE)
    with pytest.raises(ValueError, match=r"cutoff must be in \(0, 0.15\]"):
        head.set_cutoff(hc, 0.5)


def test_head_sensor_ignores_the_robot_and_visual_markers():
    built = _built((PlateObstacle(), TargetMarker(distance=0.4, angle=0.0, radius=0.1)))
    ctx = built.diagram.CreateDefaultContext()
    built.robot.set_initial_state(ctx)
    # The marker sphere (visual only) sits right in front of the head: unseen.
    d, det = _head(built, ctx)
    assert d > OBSTACLE_CUTOFF_DISTANCE and det == 0.0


def test_platform_start_pose_and_imu_roll_sign():
    sc = module_scenario(2.0)
    built = _module_build(sc, "platform", base_weights=BASE, module_weights={"tilt": 0 * MODULE})
    ctx = built.diagram.CreateDefaultContext()
    built.robot.set_initial_state(ctx)
    robot = built.robot
    feet = _eval(robot.foot_positions, ctx).reshape(6, 3)
    r = robot.foot_radius
    # Left feet on the ground, right feet on the 0.04 m platform.
    assert feet[:3, 2].min() == pytest.approx(r, abs=1e-9)
    np.testing.assert_allclose(feet[3:, 2], 0.04 + r, atol=1.5e-3)
    orientation = built.sensors.orientation
    roll = _eval(orientation.roll_output_port, ctx)[0]
    span = feet[:3, 1].mean() - feet[3:, 1].mean()
    assert roll == pytest.approx(-math.asin(0.04 / span), abs=1e-3)  # right side up: roll < 0
    # Walking on it with the base alone (body held for 1 s): the roll stays
    # negative, and with the reference's tilt sign it drives the left legs.
    table = simulate(built)
    assert np.all(table["imu_roll"][table["time"] > 1.0] < 0.0)
    s = np.array([table[f"sensor_tilt_{k}"][-1] for k in range(6)])
    assert np.all(s[:3] > 0.1) and np.all(s[3:] == 0.0)


def test_platform_height_per_context_matches_e11_draws():
    built = _built("platform", modules=("tilt",))
    scene = built.scenes[0]
    heights = random_heights(seed=3, count=4)
    assert np.all((heights >= E11_HEIGHT_RANGE[0]) & (heights <= E11_HEIGHT_RANGE[1]))
    np.testing.assert_array_equal(heights, random_heights(seed=3, count=4))
    assert not np.array_equal(heights, random_heights(seed=4, count=4))
    ctx = built.diagram.CreateDefaultContext()
    orientation = built.sensors.orientation
    rolls = []
    for h in heights:
        scene.set_height(ctx, h)
        built.robot.set_initial_state(ctx)
        assert scene.height(ctx) == pytest.approx(h)
        rolls.append(_eval(orientation.roll_output_port, ctx)[0])
    # A higher platform tilts the start pose more (one Diagram, four heights).
    order = np.argsort(heights)
    assert np.all(np.diff(np.asarray(rolls)[order]) < 0)


def test_heading_error_positive_with_the_target_to_the_right():
    built = _built("target_right", modules=("direction",))
    ctx = built.diagram.CreateDefaultContext()
    built.robot.set_initial_state(ctx)
    bearing = built.sensors.target_bearing
    bc = bearing.GetMyContextFromRoot(ctx)
    assert bearing.heading_error_output_port.Eval(bc)[0] == 0.0  # not there yet
    ctx.SetTime(2.0)  # it appears at 2 s, 45° to the right
    assert bearing.bearing_output_port.Eval(bc)[0] == pytest.approx(-math.pi / 4, abs=1e-9)
    assert bearing.heading_error_output_port.Eval(bc)[0] == pytest.approx(math.pi / 4, abs=1e-9)
    # Turned 90° to the right, the target is 45° to the left: negative error.
    _place = RigidTransform(RollPitchYaw(0, 0, -math.pi / 2), [0.0, 0.0, 0.08])
    plant = built.robot.plant
    plant.SetFreeBodyPose(plant.GetMyMutableContextFromRoot(ctx), built.robot.body, _place)
    assert bearing.heading_error_output_port.Eval(bc)[0] == pytest.approx(-math.pi / 4, abs=1e-9)


def test_direction_module_needs_a_target():
    with pytest.raises(ScenarioError, match="'direction' needs a target environment"):
        _built("plate", modules=("direction",))


def test_presets_and_bad_values_name_the_field():
    assert environment("plate_high")[0].height == 0.07
    assert environment("plate", height=0.06)[0].height == 0.06
    with pytest.raises(ValueError, match="environment must be one of"):
        environment("moon")
    with pytest.raises(ValueError, match=r"height must be in \(0, 0.1\]"):
        PlateObstacle(height=0.2)
    with pytest.raises(ValueError, match=r"y_edge must be in \[-0.17, -0.07\]"):
        RightPlatform(y_edge=0.0)
    with pytest.raises(ValueError, match="fields are"):
        environment("plate", heigth=0.05)


def test_disabling_the_module_online_returns_the_motor_output_to_the_base_exactly():
    """Plate close ahead, so the head fires at once; module off from 0.5 s to 1.2 s."""
    near = PlateObstacle(x_start=0.3)
    sc = module_scenario(1.5)
    sc.perturbations.modules = [ModuleWindow(module="obstacle", start=0.5, end=1.2, enabled=False)]
    on = _module_build(sc, near, base_weights=BASE, module_weights={"obstacle": MODULE})
    base = _module_build(
        module_scenario(1.5), near, base_weights=BASE, module_weights={"obstacle": 0 * MODULE}
    )
    a, b = simulate(on), simulate(base)
    t = a["time"]
    cols = [c for c in a if c.startswith("target_")]
    ta = np.array([a[c] for c in cols])
    tb = np.array([b[c] for c in cols])
    off = (t > 0.5 + 1e-9) & (t < 1.2 - 1e-9)
    sensed = np.asarray(a["sensor_obstacle_0"]) > 0.1
    assert sensed[off].all()  # the module's input is active in the window...
    np.testing.assert_array_equal(ta[:, off], tb[:, off])  # ...yet the output is the base's
    before = (t < 0.5) & sensed
    assert before.any() and np.abs(ta[:, before] - tb[:, before]).max() > 1e-3


def test_disabled_module_static_output_equals_zero_module_weights(plate):
    built, ctx = plate
    ctx = ctx.Clone()
    motor = built.motor
    pre = built.sensors.preprocessing["obstacle"]
    pre.set_filter_state(pre.GetMyMutableContextFromRoot(ctx), [1.0, 1.0, 1.0])
    mc = motor.GetMyMutableContextFromRoot(ctx)
    port = motor.GetOutputPort("joint_targets")
    with_module = np.array(port.Eval(mc))
    motor.set_enabled(mc, "obstacle", False)
    disabled = np.array(port.Eval(mc))
    motor.set_enabled(mc, "obstacle", True)
    motor.set_module_weights(mc, "obstacle", np.zeros((3, 20)))
    np.testing.assert_array_equal(disabled, np.array(port.Eval(mc)))
    assert np.abs(with_module - disabled).max() > 1e-3


def test_simulator_reuses_the_built_diagram_across_heights():
    """One Diagram, two plate heights set in the Context: the sensor reading follows."""
    built = _built("plate")
    sim = Simulator(built.diagram)
    ctx = sim.get_mutable_context()
    scene = built.scenes[0]
    readings = []
    for h in (0.05, 0.09):
        scene.set_height(ctx, h)
        built.robot.set_initial_state(ctx)
        _place_body(built, ctx, 1.0, 0.12)
        readings.append(_head(built, ctx)[0])
    assert readings[0] - readings[1] == pytest.approx(0.04 / math.cos(HEAD_SENSOR_TILT), abs=1e-4)


def test_height_set_in_the_context_runs_like_a_diagram_built_at_that_height():
    """Change the Context, not the Diagram: a 0.06 m platform set in the Context of a
    0.04 m build gives the roll-out of a 0.06 m build, bit for bit."""
    weights = {"tilt": 0 * MODULE}
    sc = module_scenario(1.5)
    reused = _module_build(sc, "platform", base_weights=BASE, module_weights=weights)
    ctx = reused.diagram.CreateDefaultContext()
    reused.scenes[0].set_height(ctx, 0.06)
    a = simulate(reused, context=ctx)
    fresh = _module_build(
        sc, RightPlatform(height=0.06), base_weights=BASE, module_weights=weights
    )
    b = simulate(fresh)
    for col in ("body_z", "imu_roll", "foot3_z", "target_CF3"):
        np.testing.assert_array_equal(a[col], b[col])
    assert a["foot3_z"][0] == pytest.approx(0.06 + reused.robot.foot_radius, abs=2e-3)


def test_one_diagram_serves_successive_rollouts_with_weights_set_in_the_context():
    """A roll-out worker's loop: a fresh Context of the one Diagram, module weights set in
    it, simulate (a fresh Context, since the log sinks keep their samples in it)."""
    near = PlateObstacle(x_start=0.3)
    built = _module_build(module_scenario(1.5), near, ("obstacle",), base_weights=BASE)
    motor, diagram = built.motor, built.diagram
    runs = []
    for w in (MODULE, 0.5 * MODULE, MODULE):
        ctx = diagram.CreateDefaultContext()
        motor.set_module_weights(motor.GetMyMutableContextFromRoot(ctx), "obstacle", w)
        runs.append(simulate(built, context=ctx))
    fresh = simulate(
        _module_build(
            module_scenario(1.5), near, base_weights=BASE, module_weights={"obstacle": MODULE}
        )
    )
    for col in ("target_BC0", "body_x", "head_distance", "sensor_obstacle_0"):
        np.testing.assert_array_equal(runs[0][col], fresh[col])
        np.testing.assert_array_equal(runs[2][col], fresh[col])
    assert np.abs(runs[1]["target_BC0"] - runs[0]["target_BC0"]).max() > 1e-3
