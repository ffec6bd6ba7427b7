"""Ground and obstacles welded to the world of a MultibodyPlant (ground, boxes, plates, steps).

:func:`add_adjustable_box` adds a box whose top height is a Context parameter
(one built Diagram serves many heights, e.g. E11's random platforms);
:func:`add_marker` a visual-only sphere (a target that no sensor or foot
touches).

All geometry gets point-contact material (Coulomb friction, point stiffness and
Hunt–Crossley dissipation, see :class:`ContactMaterial`); call these before
``plant.Finalize()``, on the plant the robot was added to. Heights in m, world
frame x forward, y left, z up, ground surface at z = 0.
:func:`assign_contact_material` changes the material of a geometry that is
already registered (a robot's feet) through SceneGraph, before Finalize.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    AddContactMaterial,
    Box,
    GeometryId,
    ProximityProperties,
    RoleAssign,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import CoulombFriction
from pydrake.multibody.tree import FixedOffsetFrame, SpatialInertia, WeldJoint

from morf_drake.validation import (
    check_array,
    check_choice,
    check_int,
    check_nonnegative,
    check_positive,
    check_range,
)

TERRAINS: tuple[str, ...] = ("flat", "none")
#: Side of the flat ground (m). A box this large holds any run: at MORF's
#: fastest 0.33 m/s the edge is 40 h of walking away. (A HalfSpace would be
#: unbounded, but SceneGraph warns about it for deformable contact.)
GROUND_SIZE = 1.0e5
#: Side of the ground's visual box (m): Meshcat's renderer draws nothing of
#: the scene with a visual box as large as GROUND_SIZE.
GROUND_VISUAL_SIZE = 1000.0


@dataclass(frozen=True)
class ContactMaterial:
    """Point-contact material of a geometry.

    Attributes:
        friction: Coulomb μ (static = dynamic), ≥ 0. Drake combines two
            materials as 2μ₁μ₂/(μ₁+μ₂) (foot 7, floor 1 → 1.75).
        stiffness: point-contact stiffness (N/m), > 0; two materials combine in
            series. ``None``: unset, so the plant's default applies (derived
            from its penetration allowance).
        dissipation: Hunt–Crossley dissipation (s/m), ≥ 0; ``None``: the
            plant's default.
    """

    friction: float = 1.0
    stiffness: float | None = 2.0e4
    dissipation: float | None = 10.0

    def __post_init__(self):
        check_nonnegative("friction", self.friction)
        if self.stiffness is not None:
            check_positive("stiffness", self.stiffness)
        if self.dissipation is not None:
            check_nonnegative("dissipation", self.dissipation)

    def properties(self, props: ProximityProperties | None = None) -> ProximityProperties:
        """``props`` (or new properties) with this material's friction, stiffness, dissipation."""
        props = ProximityProperties() if props is None else props
        for name in ("coulomb_friction", "point_contact_stiffness", "hunt_crossley_dissipation"):
            if props.HasProperty("material", name):
                props.RemoveProperty("material", name)
        AddContactMaterial(
            dissipation=self.dissipation,
            point_stiffness=self.stiffness,
            friction=CoulombFriction(self.friction, self.friction),
            properties=props,
        )
        return props


def _register(
    plant, name: str, shape, X_WG: RigidTransform, material: ContactMaterial, color, visual=None
):
    world = plant.world_body()
    plant.RegisterCollisionGeometry(world, X_WG, shape, name, material.properties())
    visual = shape if visual is None else visual
    plant.RegisterVisualGeometry(world, X_WG, visual, f"{name}_visual", np.asarray(color, float))


def assign_contact_material(
    plant, scene_graph, geometry_id: GeometryId, material: ContactMaterial
) -> None:
    """Replace the contact material of a registered collision geometry (before Finalize).

    Copies the geometry's proximity properties, sets the material's friction,
    stiffness and dissipation (``None`` ones are removed, so the plant's
    default applies) and assigns them with ``RoleAssign.kReplace``.
    """
    if plant.is_finalized():
        raise ValueError("assign_contact_material must be called before plant.Finalize()")
    old = scene_graph.model_inspector().GetProximityProperties(geometry_id)
    props = material.properties(ProximityProperties(old))
    scene_graph.AssignRole(plant.get_source_id(), geometry_id, props, RoleAssign.kReplace)


def add_flat_ground(
    plant,
    material: ContactMaterial | None = None,
    name: str = "ground",
    size: float = GROUND_SIZE,
) -> None:
    """Flat ground whose surface is the plane z = 0: a ``size`` × ``size`` × 1 m box.

    (A box rather than a HalfSpace: same contact for point contact, and no
    deformable-contact warning from SceneGraph. The default size,
    :data:`GROUND_SIZE`, holds any run.)
    """
    material = material or ContactMaterial()
    check_positive("size", size)
    X = RigidTransform([0.0, 0.0, -0.5])
    seen = min(size, GROUND_VISUAL_SIZE)
    color = [0.55, 0.55, 0.5, 1.0]
    _register(plant, name, Box(size, size, 1.0), X, material, color, Box(seen, seen, 1.0))


def add_terrain(plant, terrain: str, material: ContactMaterial | None = None) -> None:
    """The named terrain of :data:`TERRAINS`: ``"flat"`` ground or ``"none"``."""
    check_choice("terrain", terrain, TERRAINS)
    if terrain == "flat":
        add_flat_ground(plant, material)


def add_box(
    plant,
    name: str,
    size,
    center,
    material: ContactMaterial | None = None,
    yaw: float = 0.0,
    color=(0.45, 0.35, 0.25, 1.0),
) -> None:
    """A box obstacle of ``size`` (x, y, z) centred at ``center`` (world), turned by ``yaw``."""
    size = check_array("size", size, (3,))
    if np.any(size <= 0):
        raise ValueError(f"size must be positive in x, y, z, got {size.tolist()}")
    center = check_array("center", center, (3,))
    X = RigidTransform(RotationMatrix.MakeZRotation(float(yaw)), center)
    _register(plant, name, Box(*size), X, material or ContactMaterial(), color)


def add_plate(
    plant,
    name: str,
    x_start: float,
    length: float,
    height: float,
    width: float = 1.0,
    y_center: float = 0.0,
    material: ContactMaterial | None = None,
) -> None:
    """A plate on the ground from ``x_start`` forward, ``height`` thick (E10: 0.04 m)."""
    check_positive("length", length)
    check_positive("height", height)
    check_positive("width", width)
    add_box(
        plant,
        name,
        (length, width, height),
        (x_start + length / 2, y_center, height / 2),
        material,
    )


def add_steps(
    plant,
    name: str,
    x_start: float,
    rise: float,
    run: float,
    count: int,
    width: float = 1.0,
    material: ContactMaterial | None = None,
) -> None:
    """A staircase of ``count`` steps going up along +x, each ``rise`` high and ``run`` deep."""
    check_positive("rise", rise)
    check_positive("run", run)
    check_positive("width", width)
    count = check_int("count", count, low=1)
    for k in range(count):
        h = rise * (k + 1)
        add_box(
            plant,
            f"{name}_{k}",
            (run, width, h),
            (x_start + run * (k + 0.5), 0.0, h / 2),
            material,
        )


def _hanging_pose(center_xy, yaw: float, height: float, thickness: float) -> RigidTransform:
    """Pose of a level box of ``thickness`` whose top is at ``height``."""
    z = float(height) - float(thickness) / 2
    return RigidTransform(RotationMatrix.MakeZRotation(float(yaw)), [*center_xy, z])


@dataclass(frozen=True)
class AdjustableBox:
    """A level box welded to the world whose top height is a Context parameter.

    Made by :func:`add_adjustable_box`. The box is ``max_height`` thick and
    hangs from a :class:`~pydrake.multibody.tree.FixedOffsetFrame` of the
    world whose pose is a parameter of the plant's Context, so
    :meth:`set_height` moves it up or down without rebuilding the Diagram
    (its bottom stays at or below the ground, z = 0). Geometry of bodies
    welded to the world does not collide with the world's own geometry (the
    plant filters it), so the sunk part is inert.

    Attributes:
        plant: the plant it was added to.
        name: the box body's name.
        frame: the world-fixed frame it hangs from (its pose holds the height).
        size_xy: (length along its x, width along its y), m.
        center_xy: footprint centre (world x, y), m.
        yaw: rotation about world z, rad.
        default_height: the top height of a default Context, m.
        max_height: largest top height (the box's thickness), m.
    """

    plant: object
    name: str
    frame: object
    size_xy: tuple[float, float]
    center_xy: tuple[float, float]
    yaw: float
    default_height: float
    max_height: float

    def check_height(self, height: float, name: str = "height") -> float:
        """``height`` if in (0, max_height], else ``ValueError`` naming ``name``."""
        return check_range(name, height, 0.0, self.max_height, low_open=True)

    def set_height(self, root_context, height: float) -> None:
        """Put the box's top at ``height`` (m, in (0, max_height]) in a Diagram Context."""
        height = self.check_height(height)
        ctx = self.plant.GetMyMutableContextFromRoot(root_context)
        self.frame.SetPoseInParentFrame(
            ctx, _hanging_pose(self.center_xy, self.yaw, height, self.max_height)
        )

    def height(self, root_context) -> float:
        """The box's top height (m) in a Diagram Context."""
        ctx = self.plant.GetMyContextFromRoot(root_context)
        return float(self.frame.GetPoseInParentFrame(ctx).translation()[2] + self.max_height / 2)

    def contains_xy(self, x: float, y: float) -> bool:
        """Whether world (x, y) lies over the box's footprint."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        dx, dy = x - self.center_xy[0], y - self.center_xy[1]
        return abs(c * dx + s * dy) <= self.size_xy[0] / 2 and abs(c * dy - s * dx) <= (
            self.size_xy[1] / 2
        )


def add_adjustable_box(
    plant,
    name: str,
    size_xy,
    center_xy,
    height: float,
    max_height: float = 0.1,
    material: ContactMaterial | None = None,
    yaw: float = 0.0,
    color=(0.45, 0.35, 0.25, 1.0),
) -> AdjustableBox:
    """A box of footprint ``size_xy`` at ``center_xy`` whose top height is a Context parameter.

    ``height`` (m, in (0, ``max_height``]) is the default top height; change
    it per Context with :meth:`AdjustableBox.set_height`. Call before
    ``plant.Finalize()``. Returns the :class:`AdjustableBox`.
    """
    size_xy = check_array("size_xy", size_xy, (2,))
    if np.any(size_xy <= 0):
        raise ValueError(f"size_xy must be positive in x and y, got {size_xy.tolist()}")
    center_xy = check_array("center_xy", center_xy, (2,))
    check_positive("max_height", max_height)
    check_range("height", height, 0.0, max_height, low_open=True)
    center = (float(center_xy[0]), float(center_xy[1]))
    X_WF = _hanging_pose(center, float(yaw), height, max_height)
    # A model instance of its own (MORF adds one; AddRigidBody then needs one).
    if plant.HasModelInstanceNamed(name):
        raise ValueError(f"name {name!r} is already a model instance of the plant")
    instance = plant.AddModelInstance(name)
    body = plant.AddRigidBody(name, instance, SpatialInertia.Zero())
    frame = plant.AddFrame(FixedOffsetFrame(f"{name}_mount", plant.world_frame(), X_WF))
    plant.AddJoint(WeldJoint(f"{name}_weld", frame, body.body_frame(), RigidTransform()))
    shape = Box(float(size_xy[0]), float(size_xy[1]), float(max_height))
    material = material or ContactMaterial()
    plant.RegisterCollisionGeometry(body, RigidTransform(), shape, name, material.properties())
    plant.RegisterVisualGeometry(
        body, RigidTransform(), shape, f"{name}_visual", np.asarray(color, float)
    )
    return AdjustableBox(
        plant,
        name,
        frame,
        (float(size_xy[0]), float(size_xy[1])),
        center,
        float(yaw),
        float(height),
        float(max_height),
    )


def add_marker(
    plant, name: str, position, radius: float = 0.03, color=(0.9, 0.1, 0.1, 1.0)
) -> np.ndarray:
    """A visual-only sphere on the world (no collision: sensors and feet ignore it).

    For targets and waypoints. Returns its world position (3, m).
    """
    p = check_array("position", position, (3,))
    check_positive("radius", radius)
    plant.RegisterVisualGeometry(
        plant.world_body(), RigidTransform(p), Sphere(radius), name, np.asarray(color, float)
    )
    return p
