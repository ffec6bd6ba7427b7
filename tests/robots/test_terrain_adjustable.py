"""Adjustable boxes (height as a Context parameter) and visual-only markers."""

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from morf_drake.robots.terrain import add_adjustable_box, add_flat_ground, add_marker


def _scene(height=0.04):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), builder)
    add_flat_ground(plant)
    box = add_adjustable_box(plant, "plate", (1.0, 0.6), (0.8, -0.2), height, max_height=0.1)
    add_marker(plant, "target", (1.0, -1.0, 0.03), 0.03)
    plant.Finalize()
    diagram = builder.Build()
    return diagram, plant, scene_graph, box


def _query(diagram, scene_graph, ctx):
    return scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(ctx))


def test_box_top_follows_the_context_height_and_never_collides_with_the_ground():
    diagram, plant, scene_graph, box = _scene()
    ctx = diagram.CreateDefaultContext()
    for h in (0.04, 0.075, 0.01):
        box.set_height(ctx, h)
        assert box.height(ctx) == pytest.approx(h)
        q = _query(diagram, scene_graph, ctx)
        # The point 0.2 m above the footprint's centre is 0.2 − h from the top.
        (nearest,) = [
            r for r in q.ComputeSignedDistanceToPoint([0.8, -0.2, 0.2]) if r.distance < 0.2 - 1e-6
        ]
        assert nearest.distance == pytest.approx(0.2 - h, abs=1e-12)
        # The sunk part overlaps the ground, but bodies welded to the world are filtered.
        assert q.ComputePointPairPenetration() == []
    # A second Context keeps its own (default) height.
    assert box.height(diagram.CreateDefaultContext()) == pytest.approx(0.04)
    assert box.contains_xy(1.29, 0.09) and not box.contains_xy(1.31, 0.0)


def test_box_height_range_is_checked():
    diagram, _, _, box = _scene()
    ctx = diagram.CreateDefaultContext()
    with pytest.raises(ValueError, match=r"height must be in \(0, 0.1\]"):
        box.set_height(ctx, 0.15)
    with pytest.raises(ValueError, match=r"height must be in \(0, 0.1\]"):
        _scene(height=0.0)
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), builder)
    with pytest.raises(ValueError, match="size_xy must be positive"):
        add_adjustable_box(plant, "bad", (0.0, 1.0), (0.0, 0.0), 0.04)
    add_adjustable_box(plant, "twice", (1.0, 1.0), (0.0, 0.0), 0.04)
    with pytest.raises(ValueError, match="'twice' is already a model instance"):
        add_adjustable_box(plant, "twice", (1.0, 1.0), (0.0, 0.0), 0.04)


def test_marker_is_visual_only():
    _, plant, scene_graph, _ = _scene()
    inspector = scene_graph.model_inspector()
    world = inspector.world_frame_id()
    names = {
        role: {inspector.GetName(g) for g in inspector.GetGeometries(world, role)}
        for role in (Role.kProximity, Role.kIllustration)
    }
    assert "target" in names[Role.kIllustration] and "target" not in names[Role.kProximity]
    (gid,) = [
        g
        for g in inspector.GetGeometries(world, Role.kIllustration)
        if inspector.GetName(g) == "target"
    ]
    np.testing.assert_allclose(inspector.GetPoseInFrame(gid).translation(), [1.0, -1.0, 0.03])
