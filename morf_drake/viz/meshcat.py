"""Meshcat helpers: live visualisation of a builder's scene graph and self-contained HTML replays.

Typical use::

    meshcat = start_meshcat()                       # or MeshcatParams(host="localhost", port=0)
    viz = add_meshcat_visualizer(builder, robot.scene_graph, meshcat)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    record_html_replay(simulator, viz, meshcat, duration=5.0, path="run.html")

The HTML file comes from ``Meshcat.StaticHtml()``: the scene and the recorded
animation are embedded, so it opens offline in any browser and can be shared.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    Meshcat,
    MeshcatParams,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Role,
)
from pydrake.math import RigidTransform

from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_positive

_ROLES = {"illustration": Role.kIllustration, "proximity": Role.kProximity}


#: Direction from the framed point to the camera (Drake world, z up): in front
#: of the robot's right side (−y), a little ahead (+x) and above.
CAMERA_DIRECTION = (0.55, -1.0, 0.6)
#: Camera distance per metre of the framed radius; with three.js' default 75°
#: vertical field of view the framed sphere fills about two thirds of the height.
CAMERA_DISTANCE_PER_RADIUS = 2.2
#: The scene-tree roots that hold world-fixed things: Drake's geometry and
#: Meshcat's own grid and axes. A follow camera moves these instead of the
#: camera, because the viewer's orbit target is fixed in the world.
WORLD_PATHS = ("/drake", "/Grid", "/Axes")


@contextmanager
def _drake_log_level(level: int):
    """Drake's Python logger (which Drake's C++ messages go through) at ``level`` for a while."""
    logger = logging.getLogger("drake")
    old = logger.level
    logger.setLevel(level)
    try:
        yield
    finally:
        logger.setLevel(old)


def start_meshcat(params: MeshcatParams | None = None, *, quiet: bool = False) -> Meshcat:
    """A Meshcat server (``MeshcatParams(host="localhost", port=0)`` picks a free port).

    Drake logs "Meshcat listening for connections at URL" when a server starts;
    ``quiet=True`` suppresses that line, for a Meshcat used only to write an
    HTML replay (nobody is meant to connect to it).
    """
    with _drake_log_level(logging.WARNING if quiet else logging.getLogger("drake").level):
        return Meshcat(params) if params is not None else Meshcat()


def frame_camera(
    meshcat: Meshcat,
    target: Sequence[float],
    radius: float,
    direction: Sequence[float] = CAMERA_DIRECTION,
) -> np.ndarray:
    """Point Meshcat's camera at ``target`` (m, world) from far enough to show ``radius`` m.

    The camera sits ``CAMERA_DISTANCE_PER_RADIUS · radius`` from the target
    along ``direction``; both go into ``StaticHtml()`` replays. Returns the
    camera position (world, m).
    """
    radius = check_positive("radius", radius)
    d = np.asarray(direction, dtype=float)
    target = np.asarray(target, dtype=float)
    camera = target + d / np.linalg.norm(d) * CAMERA_DISTANCE_PER_RADIUS * radius
    meshcat.SetCameraPose(camera, target)
    return camera


def follow_in_recording(
    animation,
    times: Sequence[float],
    xy: np.ndarray,
    start: Sequence[float],
    paths: Sequence[str] = WORLD_PATHS,
) -> int:
    """Keep a walking body where :func:`frame_camera` framed it, in a recorded animation.

    ``times`` (s) and ``xy`` (k×2, m) sample the body's horizontal position;
    ``start`` is where it was when it was framed. The viewer always looks at
    a fixed point of the world (its orbit target), so instead of moving the
    camera every world-fixed root in ``paths`` is shifted back by the body's
    horizontal travel: the robot stays in view and the ground and grid move
    under it, as seen from a camera that follows. One key frame per
    animation frame between the first and last sample; returns how many.
    """
    times = np.asarray(times, dtype=float)
    xy = np.asarray(xy, dtype=float)
    if times.size == 0:
        return 0
    fps = animation.frames_per_second()
    frames = range(int(np.ceil(times[0] * fps)), int(np.floor(times[-1] * fps)) + 1)
    for frame in frames:
        t = frame / fps
        shift = RigidTransform(
            [
                start[0] - np.interp(t, times, xy[:, 0]),
                start[1] - np.interp(t, times, xy[:, 1]),
                0.0,
            ]
        )
        for path in paths:
            animation.SetTransform(frame, path, shift)
    return len(frames)


def robot_extent(plant, model_instance, context) -> tuple[np.ndarray, float, np.ndarray]:
    """Centre (m, world), radius (m) and a camera direction for a robot, to frame it.

    From the origins of the bodies of ``model_instance`` in ``plant``, posed
    as in ``context`` (the Diagram's root Context, or the plant's). The camera
    looks from the side the robot's links reach out to (a sled leg's leg, not
    its sled); −y when symmetric. Pass the result to :func:`frame_camera` or
    :func:`frame_replay`.
    """
    pc = plant.GetMyContextFromRoot(context)
    pts = np.array(
        [
            plant.EvalBodyPoseInWorld(pc, plant.get_body(i)).translation()
            for i in plant.GetBodyIndices(model_instance)
        ]
    )
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    # Body origins sit inside the links: add a margin for the geometry around them.
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.1) + 0.06
    direction = np.array(CAMERA_DIRECTION, dtype=float)
    if pts[:, 1].mean() - pts[0, 1] > 0.02:
        direction[1] = -direction[1]
    return (lo + hi) / 2, radius, direction


def frame_replay(
    visualizer: MeshcatVisualizer,
    times: Sequence[float],
    track: np.ndarray | None,
    centre: Sequence[float],
    radius: float,
    direction: Sequence[float] = CAMERA_DIRECTION,
) -> None:
    """Aim a recorded replay's camera at a robot and, for one that walks, follow its body.

    ``centre``, ``radius``, ``direction``: where the robot was when framed
    (:func:`robot_extent`); ``track`` (k×2, m): the body's horizontal path at
    ``times`` (s), followed from its first point (:func:`follow_in_recording`),
    or None for a robot that does not move over the ground.
    """
    frame_camera(visualizer.meshcat, centre, radius, direction)
    if track is not None:
        follow_in_recording(visualizer.get_mutable_recording(), times, track, track[0])


def add_meshcat_visualizer(
    builder,
    scene_graph,
    meshcat: Meshcat | None = None,
    *,
    role: str = "illustration",
    publish_period: float = CONTROL_PERIOD,
    prefix: str | None = None,
) -> MeshcatVisualizer:
    """Add a MeshcatVisualizer for ``scene_graph`` to ``builder``.

    ``meshcat`` defaults to a new server on a free localhost port; it stays
    reachable as ``visualizer.meshcat``. ``role`` is "illustration" (visual
    geometry, default) or "proximity" (collision geometry). Published every
    ``publish_period`` s of simulated time (default 1/60 s).
    """
    if role not in _ROLES:
        raise ValueError(f"role must be one of {sorted(_ROLES)}, got {role!r}")
    publish_period = check_positive("publish_period", publish_period)
    if meshcat is None:
        meshcat = start_meshcat(MeshcatParams(host="localhost", port=0))
    params = MeshcatVisualizerParams()
    params.role = _ROLES[role]
    params.publish_period = publish_period
    if prefix is not None:
        params.prefix = prefix
    elif role == "proximity":
        params.prefix = "collision"
    viz = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
    viz.meshcat = meshcat
    return viz


def record_html_replay(
    simulator,
    visualizer: MeshcatVisualizer,
    meshcat: Meshcat,
    duration: float,
    path: str | Path,
) -> Path:
    """Advance ``simulator`` by ``duration`` s while recording, then write the HTML replay.

    Returns the path written. The recording is published to the live Meshcat
    too (play it from the Meshcat controls).
    """
    duration = check_positive("duration", duration)
    visualizer.StartRecording()
    simulator.AdvanceTo(simulator.get_context().get_time() + duration)
    visualizer.StopRecording()
    visualizer.PublishRecording()
    return write_html_replay(meshcat, path)


def write_html_replay(meshcat: Meshcat, path: str | Path) -> Path:
    """Write ``meshcat``'s scene and published recording as a standalone HTML file.

    ``Meshcat.StaticHtml()`` into ``path`` (UTF-8; its folder is created).
    Returns the path written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(meshcat.StaticHtml(), encoding="utf-8")
    return path


__all__ = [
    "add_meshcat_visualizer",
    "follow_in_recording",
    "frame_camera",
    "frame_replay",
    "record_html_replay",
    "robot_extent",
    "start_meshcat",
    "write_html_replay",
]
