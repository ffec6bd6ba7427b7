"""Paper V's course, the ``environments`` scenario field and the slow-servo stretch (E14)."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator

from morf_drake.build import build_scenario
from morf_drake.robots.course import (
    CourseScene,
    ServoSlowdown,
    StepCourse,
    path_lengths,
    path_point,
    path_position,
)
from morf_drake.robots.scenes import ENVIRONMENTS, environment
from morf_drake.robots.servo import XM430_W350
from morf_drake.scenario import ScenarioError, scenario_from_yaml
from morf_drake.simulation import simulate
from morf_drake.timing import CONTROL_PERIOD

COURSE = StepCourse()
SLOW = COURSE.zones["slow"]

SCENARIO = f"""
description: the course, slow stretch by path position
duration: 0.5
environments: [{{preset: course}}]
perturbations:
  servo_slowdowns: [{{start: {SLOW[0]!r}, end: {SLOW[1]!r}, factor: 0.7}}]
"""


def test_path_position_is_arc_length_of_the_closest_point():
    w = [(0.0, 0.0), (1.0, 0.0), (1.0, 2.0)]
    assert path_lengths(w).tolist() == [0.0, 1.0, 3.0]
    assert path_position(w, 0.4, -0.3) == pytest.approx(0.4)
    assert path_position(w, 1.2, 1.5) == pytest.approx(2.5)  # on the second segment
    assert path_position(w, -0.5, 0.0) == pytest.approx(-0.5)  # before the start
    assert path_position(w, 1.0, 2.7) == pytest.approx(3.7)  # continued past the end
    assert path_point(w, 2.0).tolist() == pytest.approx([1.0, 1.0])


def test_course_zones_follow_the_layout():
    s = path_lengths(COURSE.waypoints)
    zones = COURSE.zones
    assert zones["slow"][1] - zones["slow"][0] == pytest.approx(1.5)  # Paper V: 1.5 m
    # The zones follow one another and the steps start where the slow stretch ends.
    assert zones["wall"][1] == zones["slow"][0]
    assert zones["slow"][1] == pytest.approx(zones["steps"][0])
    assert zones["steps"][1] == pytest.approx(s[-1])
    # The first step's edge is where the path reaches the end of the slow stretch.
    x, y = path_point(COURSE.waypoints, zones["steps"][0])
    assert (x, y) == pytest.approx((COURSE.steps_x, 0.0))
    # The detour clears the wall's end by more than MORF's half width (0.19 m).
    assert COURSE.detour_y - COURSE.wall_end_y > 0.19
    assert "course" in ENVIRONMENTS
    assert environment("course", slow_length=1.0)[0].zones["slow"][1] == pytest.approx(
        zones["slow"][0] + 1.0
    )


def test_environments_field_builds_the_course_scene():
    sc = scenario_from_yaml(SCENARIO)
    built = build_scenario(sc)
    (scene,) = built.scenes
    assert isinstance(scene, CourseScene)
    inspector = built.robot.scene_graph.model_inspector()
    geometry = {inspector.GetName(g) for g in inspector.GetAllGeometryIds()}
    assert {"course_wall", "course_step0", "course_step2"} <= geometry
    assert any(n.startswith("course_zone_slow") for n in geometry)
    assert scene.step_heights == pytest.approx((0.04, 0.08, 0.12))


@pytest.mark.parametrize(
    "text, field",
    [
        ("environments: [{preset: nowhere}]", "environments[0].preset"),
        ("environments: [{preset: course, overrides: {wall_height: -1}}]", "environments[0]"),
        (
            "perturbations: {servo_slowdowns: [{start: 2, end: 1}]}",
            "perturbations.servo_slowdowns[0].end",
        ),
        (
            "perturbations: {servo_slowdowns: [{start: 0, end: 1, factor: 1.5}]}",
            "perturbations.servo_slowdowns[0].factor",
        ),
        (
            "robot: {on_stand: true}\nenvironments: [{preset: course}]",
            "environments",
        ),
    ],
)
def test_bad_environment_and_slowdown_values_name_the_field(text, field):
    with pytest.raises(ScenarioError) as e:
        scenario_from_yaml(text)
    assert str(e.value).split(" ")[0].startswith(field) or field in str(e.value)


def _place(built, ctx, x, y):
    plant = built.robot.plant
    pctx = plant.GetMyMutableContextFromRoot(ctx)
    X = plant.EvalBodyPoseInWorld(pctx, built.robot.body)
    plant.SetFreeBodyPose(pctx, built.robot.body, RigidTransform(X.rotation(), [x, y, 0.12]))


def test_moving_past_the_marker_switches_the_servo_limit():
    """Place the body before, inside and past the slow stretch: the servos' speed limit follows.

    The maximum velocity is the torque–speed line's intercept τ_stall/b; in the
    stretch the extra joint damping makes it τ_stall/(b + Δb) = 0.7·τ_stall/b,
    read both from the zone and from the force it applies to a moving joint.
    """
    built = build_scenario(scenario_from_yaml(SCENARIO))
    zone, plant = built.slowdown_zone, built.robot.plant
    ctx = built.diagram.CreateDefaultContext()
    built.robot.set_initial_state(ctx)
    x_in, y_in = path_point(COURSE.waypoints, SLOW[0] + 0.05)
    x_out, y_out = path_point(COURSE.waypoints, SLOW[1] + 0.05)
    _place(built, ctx, SLOW[0] - 0.8, 0.0)  # before: the straight and the detour
    sim = Simulator(built.diagram, ctx)
    sim.Initialize()
    zctx = zone.GetMyContextFromRoot(ctx)
    assert zone.velocity_factor(zctx) == 1.0

    spec = built.robot.servo_spec  # the robot's own servos (the calibrated XM430-W350)
    assert spec.name == XM430_W350.name
    b = spec.back_emf_damping
    tau = spec.stall_torque(spec.nominal_voltage)
    _place(built, ctx, x_in, y_in)
    sim.AdvanceTo(1.5 * CONTROL_PERIOD)  # the zone looks at the next controller tick
    assert zone.path_position_output_port.Eval(zctx)[0] == pytest.approx(SLOW[0] + 0.05, abs=0.02)
    assert zone.velocity_factor(zctx) == pytest.approx(0.7, rel=1e-12)
    no_load = tau / (b + zone.extra_damping_output_port.Eval(zctx)[0])
    assert no_load == pytest.approx(0.7 * tau / b, rel=1e-12)
    # The force on a joint moving at 1 rad/s is −Δb (the plant's own damping b aside).
    force = plant.get_applied_generalized_force_input_port().Eval(plant.GetMyContextFromRoot(ctx))
    v = plant.GetVelocities(plant.GetMyContextFromRoot(ctx))
    joint = plant.GetJointByName("BC0", built.robot.model_instance)
    k = joint.velocity_start()
    assert force[k] == pytest.approx(-b * (1 / 0.7 - 1) * v[k], rel=1e-9, abs=1e-15)
    assert np.all(force[:6] == 0.0)  # nothing on the floating base

    _place(built, ctx, x_out, y_out)
    sim.AdvanceTo(2.5 * CONTROL_PERIOD)
    assert zone.velocity_factor(zctx) == 1.0
    assert not np.any(
        plant.get_applied_generalized_force_input_port().Eval(plant.GetMyContextFromRoot(ctx))
    )


def test_slowdown_without_a_course_is_along_x_and_slows_a_walking_robot():
    """Along +x without a course; over a run the slowed servos' joints move slower."""
    text = """
duration: 1.0
controller: {phi0: 0.25}
perturbations:
  servo_slowdowns: [{start: -10, end: 10, factor: 0.5}]
"""
    slow = simulate(build_scenario(scenario_from_yaml(text)))
    fast = simulate(build_scenario(scenario_from_yaml("duration: 1.0\ncontroller: {phi0: 0.25}")))
    assert np.all(slow["servo_extra_damping"][1:] > 0)
    peak = [np.max(np.abs(t["velocity_BC0"])) for t in (slow, fast)]
    assert peak[0] < peak[1]
    assert math.isfinite(slow["path_position"][-1])
    assert ServoSlowdown(0.0, 1.0).factor == 0.7
