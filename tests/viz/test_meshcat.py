"""Meshcat helpers: MORF renders, and a recorded run becomes a self-contained HTML replay."""

import base64
import re

import numpy as np
import pytest
from pydrake.geometry import MeshcatParams
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from morf_drake.robots.morf import MorfOptions, add_morf
from morf_drake.viz.meshcat import add_meshcat_visualizer, record_html_replay, start_meshcat


@pytest.fixture(scope="module")
def meshcat():
    return start_meshcat(MeshcatParams(host="localhost", port=0))


def _morf_with_viz(meshcat, **kw):
    builder = DiagramBuilder()
    robot = add_morf(builder, MorfOptions())
    viz = add_meshcat_visualizer(builder, robot.scene_graph, meshcat, **kw)
    src = builder.AddSystem(ConstantVectorSource(robot.options.joint_positions0()))
    builder.Connect(src.get_output_port(), robot.joint_targets)
    return Simulator(builder.Build()), viz


def test_morf_renders_in_meshcat(meshcat):
    meshcat.Delete()
    sim, viz = _morf_with_viz(meshcat)
    sim.Initialize()
    sim.AdvanceTo(0.05)
    assert meshcat.HasPath("/drake/visualizer/morf/body")
    for leg in range(6):
        for seg in ("coxa", "femur", "tibia"):
            assert meshcat.HasPath(f"/drake/visualizer/morf/{seg}_{leg}"), (seg, leg)
    assert not meshcat.HasPath("/drake/visualizer/morf/no_such_link")


def test_proximity_role_and_bad_role(meshcat):
    meshcat.Delete()
    sim, viz = _morf_with_viz(meshcat, role="proximity")
    sim.AdvanceTo(0.02)
    assert meshcat.HasPath("/drake/collision/morf/tibia_0")
    with pytest.raises(ValueError, match="role"):
        add_meshcat_visualizer(DiagramBuilder(), None, meshcat, role="x")


def test_html_replay_of_a_short_run(meshcat, tmp_path):
    meshcat.Delete()
    sim, viz = _morf_with_viz(meshcat)
    path = record_html_replay(sim, viz, meshcat, 0.5, tmp_path / "replay" / "morf.html")
    assert path.exists()
    text = path.read_text()
    assert len(text) > 100_000
    assert "<html" in text.lower() and "meshcat" in text.lower()
    # The scene and the animation are embedded as base64 msgpack commands.
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", text)
    data = b"".join(base64.b64decode(b) for b in blobs)
    assert b"set_object" in data and b"set_animation" in data
    assert b"/drake/visualizer/morf/tibia_0" in data
    assert np.isclose(sim.get_context().get_time(), 0.5)
