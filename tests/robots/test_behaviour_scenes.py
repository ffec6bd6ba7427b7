"""Advanced behaviours' environments (E13): real contact geometry, Context sizes, outcomes."""

import math

import numpy as np
import pytest
from pydrake.geometry import Box, Cylinder
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from morf_drake.build import build_scenario
from morf_drake.build_modules import ModuleSensing, module_scenario
from morf_drake.policy.files import read_policy
from morf_drake.policy.names import resolve_policy_name
from morf_drake.robots.behaviour_scenes import (
    BEHAVIOUR_ENVIRONMENTS,
    BEHAVIOUR_PRESETS,
    HighObstacles,
    LowCeiling,
    NarrowPassage,
    Pipe,
    WallGap,
)
from morf_drake.robots.scenes import ENVIRONMENTS, environment
from morf_drake.runner import Runner

BASE = read_policy(resolve_policy_name("base_walking_s1")).base_weights


def _plant_with(env):
    """A bare plant with ``env`` (no robot), finalised; (diagram, context, scene, scene_graph)."""
    builder = DiagramBuilder()
    plant, sg = AddMultibodyPlantSceneGraph(builder, 0.008)
    scene = env(plant, sg)
    plant.Finalize()
    diagram = builder.Build()
    return diagram, diagram.CreateDefaultContext(), scene, sg


def _pose(sg, diagram, ctx, gid):
    query = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(ctx))
    return query.GetPoseInWorld(gid)


def _box_ids(sg, name_prefix):
    inspector = sg.model_inspector()
    return {
        inspector.GetName(g).split("::")[-1]: g
        for g in inspector.GetAllGeometryIds()
        if inspector.GetName(g).split("::")[-1].startswith(name_prefix)
        and inspector.GetProximityProperties(g) is not None
    }


def test_presets_are_registered_with_the_primitive_environments():
    for name, envs in BEHAVIOUR_ENVIRONMENTS.items():
        assert ENVIRONMENTS[name] == envs
    assert {environment(p)[0].module for p in BEHAVIOUR_PRESETS.values()} == set(BEHAVIOUR_PRESETS)
    assert environment("pipe", diameter=0.6)[0].diameter == 0.6


def test_the_pipe_is_a_cylinder_of_the_published_size_and_friction():
    diagram, ctx, scene, sg = _plant_with(Pipe())
    inspector = sg.model_inspector()
    shape = inspector.GetShape(scene.geometry_id)
    assert isinstance(shape, Cylinder)
    assert shape.radius() == pytest.approx(0.35) and shape.length() == pytest.approx(6.0)
    X = _pose(sg, diagram, ctx, scene.geometry_id)
    # The axis lies along world x, 0.35 m up: the top line at 0.7 m.
    np.testing.assert_allclose(X.rotation().matrix()[:, 2], [1, 0, 0], atol=1e-12)
    assert X.translation()[2] == pytest.approx(0.35) and scene.top == pytest.approx(0.7)
    props = inspector.GetProximityProperties(scene.geometry_id)
    assert props.GetProperty("material", "coulomb_friction").static_friction() == 1.0
    assert scene.surface_height([0.0, 0.21])[1] == pytest.approx(
        0.35 + math.sqrt(0.35**2 - 0.21**2)
    )


def test_context_sizes_move_the_contact_geometry():
    # Walls over the gap: inner faces 0.41 m apart, then 0.435 m in the same Diagram.
    diagram, ctx, scene, sg = _plant_with(WallGap())
    ids = _box_ids(sg, "walls_")
    thick = WallGap().wall_thickness

    def inner(c):
        y = [_pose(sg, diagram, c, ids[k]).translation()[1] for k in ("walls_left", "walls_right")]
        return y[0] - y[1] - thick

    assert inner(ctx) == pytest.approx(0.41) and scene.distance(ctx) == pytest.approx(0.41)
    scene.set_distance(ctx, 0.435)
    assert inner(ctx) == pytest.approx(0.435)
    assert isinstance(sg.model_inspector().GetShape(ids["walls_left"]), Box)
    floor = sg.model_inspector().GetShape(scene.floor_id)
    assert floor.height() == pytest.approx(0.5)  # the floor's top; the pit beyond
    with pytest.raises(ValueError, match="distance"):
        scene.set_distance(ctx, 0.1)
    # The ceiling's underside.
    diagram, ctx, scene, sg = _plant_with(LowCeiling())
    gid = _box_ids(sg, "ceiling")["ceiling"]
    assert _pose(sg, diagram, ctx, gid).translation()[2] - 0.025 == pytest.approx(0.146)
    scene.set_clearance(ctx, 0.2)
    assert _pose(sg, diagram, ctx, gid).translation()[2] - 0.025 == pytest.approx(0.2)
    # The passage's width and the bars' height.
    diagram, ctx, scene, sg = _plant_with(NarrowPassage())
    assert scene.width(ctx) == pytest.approx(0.40)
    scene.set_width(ctx, 0.5)
    ids = _box_ids(sg, "passage_")
    y = _pose(sg, diagram, ctx, ids["passage_left"]).translation()[1]
    assert y - 0.025 == pytest.approx(0.25)
    diagram, ctx, scene, sg = _plant_with(HighObstacles())
    assert len(scene.bars) == 3 and scene.height(ctx) == pytest.approx(0.08)
    scene.set_height(ctx, 0.05)
    assert all(b.height(ctx) == pytest.approx(0.05) for b in scene.bars)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Pipe(diameter=0.1), "diameter"),
        (lambda: Pipe(friction=-1), "friction"),
        (lambda: WallGap(distance=2.0), "distance"),
        (lambda: HighObstacles(height=0.3), "height"),
        (lambda: LowCeiling(clearance=0.0), "clearance"),
        (lambda: NarrowPassage(width=0.0), "width"),
    ],
)
def test_bad_sizes_name_the_field(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def _outcome_table(x, z, y=None):
    t = np.linspace(0.0, 6.0, x.size)
    return {"time": t, "body_x": x, "body_y": np.zeros_like(x) if y is None else y, "body_z": z}


def test_outcomes_on_hand_made_tables():
    n = 61
    x = np.linspace(0.0, 1.2, n)
    # Pipe: on the top (0.7 m + standing 0.035) until x = 0.6 m, then falls beside it.
    scene = environment("pipe")[0](*_bare_plant())
    z = np.where(x <= 0.6, 0.74, 0.2)
    out = scene.outcome(_outcome_table(x, z))
    assert out["fell_off"] and out["distance_on_pipe"] == pytest.approx(0.6 - x[13], abs=0.021)
    out = scene.outcome(_outcome_table(x, np.full(n, 0.74)))
    assert not out["fell_off"] and out["distance_on_pipe"] == pytest.approx(1.2 - x[13])
    # Walls: the floor's edge at 0.3 m; falls at x = 1.0 m.
    scene = environment("walls")[0](*_bare_plant())
    out = scene.outcome(_outcome_table(x, np.where(x < 1.0, 0.55, 0.1)))
    assert out["fell"] and out["gap_cleared"] == pytest.approx(0.7, abs=0.021)
    # Bars end at 0.5, 0.9, 1.3 m: the body got to 1.2 m.
    scene = environment("high_bars")[0](*_bare_plant())
    assert scene.outcome(_outcome_table(x, np.full(n, 0.15)))["passed"] == 2
    # Ceiling / passage from 0.35 to 0.85 m.
    for preset, key in (("low_ceiling", "under"), ("narrow_passage", "inside")):
        scene = environment(preset)[0](*_bare_plant())
        out = scene.outcome(_outcome_table(0.5 * x, np.full(n, 0.05)))
        assert out["passed"] == 0 and out[key] == pytest.approx(0.6 - 0.35)
        assert scene.outcome(_outcome_table(x, np.full(n, 0.05)))["passed"] == 1
    # The gait's own width: feet 0.25 m either side while they are before the entrance.
    tab = _outcome_table(0.5 * x, np.full(n, 0.08))
    for k in range(6):
        tab[f"foot{k}_x"] = tab["body_x"] + 0.1
        tab[f"foot{k}_y"] = np.where(tab["body_x"] + 0.1 < 0.33, 0.25, 0.1) * (1 if k < 3 else -1)
    assert scene.outcome(tab)["feet_span"] == pytest.approx(0.5)


def _bare_plant():
    builder = DiagramBuilder()
    return AddMultibodyPlantSceneGraph(builder, 0.008)


# --------------------------------------------------------------------------- MORF in them


def _foot_contacts_with(built, runner, geometry_ids) -> set[int]:
    """Legs whose foot geometry touches one of ``geometry_ids`` in the runner's Context now."""
    plant = built.robot.plant
    results = plant.get_contact_results_output_port().Eval(
        plant.GetMyContextFromRoot(runner.context)
    )
    inspector = built.robot.scene_graph.model_inspector()
    feet = {int(b.index()): k for k, b in enumerate(built.robot.foot_bodies)}
    legs = set()
    for i in range(results.num_point_pair_contacts()):
        pair = results.point_pair_contact_info(i).point_pair()
        for mine, other in ((pair.id_A, pair.id_B), (pair.id_B, pair.id_A)):
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(mine))
            if other in geometry_ids and body is not None and int(body.index()) in feet:
                legs.add(feet[int(body.index())])
    return legs


def _run(preset, module, module_weights, duration=2.0):
    sc = module_scenario(duration, time_step=0.008)
    built = build_scenario(
        sc,
        scenes=environment(preset),
        sensing=ModuleSensing(),
        modules=[module],
        base_weights=BASE,
        module_weights={module: module_weights},
    )
    runner = Runner(built)
    runner.restore()
    table = runner.simulate(sc)
    return built, runner, table


def test_morf_walks_with_its_feet_on_the_pipe():
    # A hand-made module that lowers the femurs (CF row −0.3 rad): the feet
    # reach down the pipe's sides; MORF is on the pipe, not beside it.
    weights = np.zeros_like(BASE)
    weights[1, :] = -0.3
    built, runner, table = _run("pipe", "pipe", weights)
    scene = built.scenes[0]
    legs = _foot_contacts_with(built, runner, {scene.geometry_id})
    assert len(legs) >= 3, legs
    assert np.all(table["body_z"] > scene.top)
    assert not scene.outcome(table)["fell_off"]


def test_morf_between_the_walls_touches_them():
    # The base gait alone: its stance (feet up to 0.3 m from the midline) is
    # wider than the 0.41 m between the walls, so its feet press on them.
    built, runner, table = _run("walls", "wall", np.zeros_like(BASE))
    scene = built.scenes[0]
    walls = {scene.left.geometry_id, scene.right.geometry_id}
    legs = _foot_contacts_with(built, runner, walls)
    assert legs & {0, 1, 2} and legs & {3, 4, 5}, legs  # both walls
    assert np.all(table["body_z"] > 0.5)  # on the raised floor, not in the pit
