"""Terrain helpers: obstacles land where asked, bad sizes raise errors naming the argument."""

import numpy as np
import pytest
from pydrake.geometry import Box, GeometrySet, Role
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from morf_drake.robots.terrain import (
    ContactMaterial,
    add_box,
    add_flat_ground,
    add_plate,
    add_steps,
)


def _plant():
    plant, _ = AddMultibodyPlantSceneGraph(DiagramBuilder(), 1e-3)
    return plant


def _world_boxes(add, role=Role.kProximity):
    """Call ``add(plant)``, finalize, and return {name: (lower corner, upper corner)} in world.

    Read back from SceneGraph: each geometry's shape (a Box) and its pose in the
    world frame, so a wrong size or a wrong pose both show.
    """
    plant, scene_graph = AddMultibodyPlantSceneGraph(DiagramBuilder(), 1e-3)
    add(plant)
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    out = {}
    for gid in inspector.GetGeometryIds(GeometrySet(inspector.GetAllFrameIds()), role):
        assert inspector.GetFrameId(gid) == inspector.world_frame_id()
        shape = inspector.GetShape(gid)
        assert isinstance(shape, Box), shape
        X = inspector.GetPoseInFrame(gid)
        half = 0.5 * np.array([shape.width(), shape.depth(), shape.height()])
        np.testing.assert_allclose(X.rotation().matrix(), np.eye(3), atol=1e-12)
        out[inspector.GetName(gid)] = (X.translation() - half, X.translation() + half)
    return out


def test_steps_rise_along_x():
    x_start, rise, run, width = 0.5, 0.02, 0.1, 0.6
    for role in (Role.kProximity, Role.kIllustration):
        boxes = _world_boxes(
            lambda p: add_steps(
                p, "stairs", x_start=x_start, rise=rise, run=run, count=3, width=width
            ),
            role,
        )
        names = sorted(boxes)
        assert len(names) == 3, names
        for k, name in enumerate(names):
            lo, hi = boxes[name]
            # Step k spans [x_start + k·run, x_start + (k+1)·run] and stands on
            # the ground with its top at (k+1)·rise: each one is higher.
            np.testing.assert_allclose(lo, [x_start + k * run, -width / 2, 0.0], atol=1e-12)
            np.testing.assert_allclose(
                hi, [x_start + (k + 1) * run, width / 2, (k + 1) * rise], atol=1e-12
            )


def test_plate_box_and_ground_sit_where_asked():
    boxes = _world_boxes(
        lambda p: (
            add_flat_ground(p, size=10.0),
            add_plate(p, "plate", x_start=0.3, length=0.5, height=0.04, width=0.8, y_center=0.1),
            add_box(p, "box", (0.1, 0.2, 0.3), (1.0, -0.5, 0.15)),
        )
    )
    np.testing.assert_allclose(boxes["ground"][0], [-5, -5, -1], atol=1e-12)
    np.testing.assert_allclose(boxes["ground"][1], [5, 5, 0], atol=1e-12)  # surface at z = 0
    np.testing.assert_allclose(boxes["plate"][0], [0.3, -0.3, 0.0], atol=1e-12)
    np.testing.assert_allclose(boxes["plate"][1], [0.8, 0.5, 0.04], atol=1e-12)
    np.testing.assert_allclose(boxes["box"][0], [0.95, -0.6, 0.0], atol=1e-12)
    np.testing.assert_allclose(boxes["box"][1], [1.05, -0.4, 0.3], atol=1e-12)


def test_material_reaches_the_geometry():
    plant, scene_graph = AddMultibodyPlantSceneGraph(DiagramBuilder(), 1e-3)
    add_box(plant, "b", (0.1, 0.1, 0.1), (0, 0, 0.05), ContactMaterial(0.3, 5e4, 2.0))
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    (gid,) = plant.GetCollisionGeometriesForBody(plant.world_body())
    props = inspector.GetProximityProperties(gid)
    friction = props.GetProperty("material", "coulomb_friction")
    assert (friction.static_friction(), friction.dynamic_friction()) == (0.3, 0.3)
    assert props.GetProperty("material", "point_contact_stiffness") == 5e4
    assert props.GetProperty("material", "hunt_crossley_dissipation") == 2.0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(rise=0.0), "rise"),
        (dict(run=-0.1), "run"),
        (dict(width=0.0), "width"),
        (dict(count=0), "count"),
        (dict(count=2.5), "count"),
    ],
)
def test_bad_steps_name_the_argument(kwargs, match):
    args = dict(x_start=0.0, rise=0.02, run=0.1, count=2)
    with pytest.raises(ValueError, match=match):
        add_steps(_plant(), "stairs", **{**args, **kwargs})


def test_bad_boxes_and_materials_raise():
    with pytest.raises(ValueError, match="size"):
        add_box(_plant(), "b", (0.1, 0.0, 0.1), (0, 0, 0))
    with pytest.raises(ValueError, match="stiffness"):
        ContactMaterial(stiffness=0.0)
    with pytest.raises(ValueError, match="dissipation"):
        ContactMaterial(dissipation=-1.0)
    # None leaves the value to the plant's default: the property is not set.
    props = ContactMaterial(stiffness=None, dissipation=None).properties()
    assert not props.HasProperty("material", "point_contact_stiffness")
    assert not props.HasProperty("material", "hunt_crossley_dissipation")
    plant = _plant()
    add_flat_ground(plant, ContactMaterial(stiffness=None, dissipation=None))
    with pytest.raises(ValueError, match="size"):
        add_flat_ground(_plant(), size=0.0)
