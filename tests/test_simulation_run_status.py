"""A run that falls, leaves the terrain or diverges ends with a status and message."""

import json
import math

import numpy as np
import pytest
from pydrake.geometry import HalfSpace
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.framework import DiagramBuilder

from morf_drake import build, simulation
from morf_drake.cli.main import EXIT_RUN_ABORTED, main
from morf_drake.monitor import (
    FallLimits,
    RunAborted,
    RunMonitor,
    RunStatus,
    terrain_extent,
)
from morf_drake.robots.morf import MorfOptions, add_morf_model, wire_morf
from morf_drake.robots.terrain import ContactMaterial, add_box
from morf_drake.scenario import scenario_from_yaml

WALK = """
description: MORF walking open loop
duration: {duration}
robot: {{name: morf}}
controller:
  pattern: cpg
  phi0: 0.2
  adaptation: !NoAdaptation {{}}
"""

#: A 1 m × 1 m ground whose edge (x = 0.5 m) MORF, started at x = 0.3 m and
#: walking at ≈ 0.2 m/s, reaches after ≈ 1 s.
GROUND_HALF = 0.5
START_X = 0.3


def _patch_ground(monkeypatch, add_scene) -> None:
    """Build MORF without the default ground, with ``add_scene(plant)`` adding what there is."""

    def add_robot(builder, cfg, *args, **kwargs):
        opts = MorfOptions(terrain="none", initial_xy_yaw=(START_X, 0.0, 0.0))
        plant, scene_graph = AddMultibodyPlant(opts.plant_config(), builder)
        model = add_morf_model(plant, scene_graph, opts)
        if add_scene is not None:
            add_scene(plant)
        plant.Finalize()
        return wire_morf(builder, plant, scene_graph, model)

    monkeypatch.setattr(build.robots_registry, "add_robot", add_robot)


@pytest.fixture
def short_ground(monkeypatch):
    """MORF on a 1 m × 1 m ground box."""

    def small_ground(plant):
        add_box(plant, "test_ground", (2 * GROUND_HALF, 2 * GROUND_HALF, 1.0), (0, 0, -0.5))

    _patch_ground(monkeypatch, small_ground)


def test_walking_off_a_short_ground_ends_left_terrain(short_ground):
    built = build.build_scenario(scenario_from_yaml(WALK.format(duration=8.0)))
    with pytest.raises(RunAborted) as info:
        simulation.simulate(built)
    e = info.value
    assert e.status is RunStatus.LEFT_TERRAIN
    assert "outside the terrain" in e.message and "x [-0.50, 0.50]" in e.message
    assert 0.5 < e.time < 8.0
    # The table stops at the last healthy check, with the body still over the ground.
    t = e.table["time"]
    assert t[-1] <= e.last_ok_time <= e.time
    assert e.table["body_x"][-1] <= GROUND_HALF
    assert e.table["body_x"][-1] > START_X + 0.1  # it did walk there
    assert np.isfinite(e.table["body_z"]).all()


def test_cli_reports_status_line_exit_code_and_summary(short_ground, tmp_path, capsys):
    path = tmp_path / "walk.yaml"
    path.write_text(WALK.format(duration=8.0))
    out = tmp_path / "out"
    rc = main(["run", str(path), "--out", str(out), "--no-progress"])
    assert rc == EXIT_RUN_ABORTED == 4
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("morf-drake: run ended early: left_terrain at t =")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "left_terrain"
    assert "outside the terrain" in summary["status_message"]
    # Metrics cover the healthy part only: the distance is what was walked on the ground.
    assert summary["duration"]["value"] < 8.0
    assert 0.1 < summary["distance"]["value"] < GROUND_HALF - START_X + 0.05


def test_no_ground_ends_fallen(monkeypatch):
    _patch_ground(monkeypatch, None)
    built = build.build_scenario(scenario_from_yaml(WALK.format(duration=3.0)))
    with pytest.raises(RunAborted) as info:
        simulation.simulate(built)
    e = info.value
    assert e.status is RunStatus.FALLEN
    assert "below the terrain surface z = 0.000" in e.message
    assert e.time < 1.0  # free fall from 0.08 m to −0.05 m takes ≈ 0.16 s


def test_non_finite_controller_state_ends_diverged(monkeypatch):
    original = simulation.set_initial_conditions

    def inject_nan(built, context):
        original(built, context)
        cpg = built.cpg
        state = cpg.GetSubsystemByName("so2")  # the register holding (o0, o1)
        state.GetMyMutableContextFromRoot(context).get_mutable_discrete_state(0).SetFromVector(
            [math.nan, math.nan]
        )

    monkeypatch.setattr(simulation, "set_initial_conditions", inject_nan)
    built = build.build_scenario(scenario_from_yaml(WALK.format(duration=1.0)))
    with pytest.raises(RunAborted) as info:
        simulation.simulate(built)
    assert info.value.status is RunStatus.DIVERGED
    assert "NaN" in info.value.message


def _free_box_plant(ground: str):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.01)
    body = plant.AddRigidBody("box", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
    if ground == "box":
        add_box(plant, "a", (2.0, 1.0, 1.0), (0.0, 0.0, -0.5), ContactMaterial())
        add_box(plant, "b", (1.0, 1.0, 0.2), (3.0, 0.0, 0.1), ContactMaterial(), yaw=math.pi / 2)
    elif ground == "halfspace":
        plant.RegisterCollisionGeometry(
            plant.world_body(),
            RigidTransform(),
            HalfSpace(),
            "floor",
            ContactMaterial().properties(),
        )
    plant.Finalize()
    diagram = builder.Build()
    return diagram, plant, scene_graph, body


def test_terrain_extent_of_boxes_and_halfspace():
    _, _, sg, _ = _free_box_plant("box")
    ext = terrain_extent(sg)
    assert ext.bounded and len(ext.boxes) == 2
    assert ext.support_height(0.9, 0.4) == pytest.approx(0.0)
    assert ext.support_height(3.0, 0.45) == pytest.approx(0.2)  # inside b (turned 90°)
    assert ext.support_height(1.5, 0.0) is None  # the gap between a and b
    _, _, sg, _ = _free_box_plant("halfspace")
    ext = terrain_extent(sg)
    assert not ext.bounded and ext.support_height(1e4, -1e4) == pytest.approx(0.0)


@pytest.mark.parametrize(
    ("xyz", "rpy", "status", "words"),
    [
        ((0.0, 0.0, 0.2), (0.0, 0.0, 0.0), None, None),
        ((1.5, 0.0, 0.2), (0.0, 0.0, 0.0), RunStatus.LEFT_TERRAIN, "outside the terrain"),
        ((0.0, 0.0, -0.06), (0.0, 0.0, 0.0), RunStatus.FALLEN, "below the terrain surface"),
        ((0.0, 0.0, 0.2), (0.0, 1.2, 0.0), RunStatus.FALLEN, "tilt 68.8°"),
        ((0.0, 0.0, 0.2), (1.0, 0.0, 0.0), None, None),  # 57° < 60°
        ((0.0, 0.0, 2e6), (0.0, 0.0, 0.0), RunStatus.DIVERGED, "norm exceeds"),
    ],
)
def test_monitor_checks(xyz, rpy, status, words):
    from pydrake.math import RollPitchYaw

    diagram, plant, sg, body = _free_box_plant("box")
    ctx = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetFreeBodyPose(pc, body, RigidTransform(RollPitchYaw(*rpy), list(xyz)))
    monitor = RunMonitor(plant, body, terrain_extent(sg), FallLimits())
    problem = monitor.check(ctx)
    if status is None:
        assert problem is None
    else:
        assert problem[0] is status and words in problem[1]


def test_monitor_flags_non_finite_plant_state_and_stops_the_simulator():
    from pydrake.systems.analysis import Simulator

    diagram, plant, sg, body = _free_box_plant("box")
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetFreeBodyPose(pc, body, RigidTransform([0.0, 0.0, 0.2]))
    monitor = RunMonitor(plant, body, terrain_extent(sg), check_period=1e-6).install(sim)
    sim.AdvanceTo(0.1)
    assert monitor.status is RunStatus.OK and monitor.last_ok_time > 0.09
    x = pc.get_discrete_state(0).CopyToVector()
    x[-1] = math.inf
    pc.SetDiscreteState(0, x)
    sim.AdvanceTo(1.0)
    assert monitor.status is RunStatus.DIVERGED, monitor.message
    assert "non-finite" in monitor.message and ctx.get_time() < 0.2
