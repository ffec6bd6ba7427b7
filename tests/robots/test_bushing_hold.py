"""BushingHold (the plant's own bushing, switched between segments) against BodyHold."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from morf_drake.robots.perturbations import BASE_HOLD_GAINS, BodyHold, BushingHold

STEP = 0.008


def _box_run(kind: str, end: float = 0.5, until: float = 0.8, start: float = 0.0):
    """A 3 kg box under gravity held at its origin; z at 0.1 s steps from the release on."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=STEP), builder)
    box = plant.AddRigidBody(
        "box", SpatialInertia(3.0, np.zeros(3), UnitInertia.SolidBox(0.2, 0.1, 0.05))
    )
    bushing = BushingHold.for_base(plant, box, start, end) if kind == "bushing" else None
    plant.Finalize()
    if kind == "python":
        hold = BodyHold.connect(builder, plant, box, start, end, **BASE_HOLD_GAINS)
        force_input = plant.get_applied_spatial_force_input_port()
        builder.Connect(hold.spatial_forces_output_port, force_input)
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pctx = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetFreeBodyPose(pctx, box, RigidTransform([0.0, 0.0, 1.0]))
    events = bushing.events() if bushing else []
    if bushing:
        bushing.reset(ctx)
    sim.Initialize()
    zs, active = [], []
    stops = sorted({t for t, _ in events} | {round(0.1 * k, 10) for k in range(1, 9)})
    for stop in [t for t in stops if t <= until]:
        sim.AdvanceTo(stop)
        for t, apply in events:
            if t == stop:
                apply(ctx)
        if abs(stop / 0.1 - round(stop / 0.1)) < 1e-9:
            zs.append(plant.EvalBodyPoseInWorld(pctx, box).translation()[2])
            if bushing:
                active.append(bushing.is_active(ctx))
    return np.array(zs), active


def test_box_held_like_body_hold_and_released():
    # Pure translation (no torque): the two laws are the same, so the box
    # follows BodyHold's trajectory to round-off, including its anchor taken
    # after the plant's first step and the release at 0.5 s (then free fall).
    z_py, _ = _box_run("python")
    z_bu, active = _box_run("bushing")
    np.testing.assert_allclose(z_bu, z_py, atol=1e-9)
    assert active == [True] * 5 + [False] * 3  # released at 0.504 s (63 steps)
    # Held: the spring carries the weight (sag m·g/k below the anchor) ...
    assert 1.0 - 3 * 9.81 / 5000 - 2e-3 < z_bu[3] < 1.0
    # ... released: it falls.
    assert z_bu[-1] < z_bu[3] - 0.03


def test_hold_starting_later_captures_where_the_body_is():
    z_py, _ = _box_run("python", start=0.2, end=0.6)
    z_bu, active = _box_run("bushing", start=0.2, end=0.6)
    np.testing.assert_allclose(z_bu, z_py, atol=1e-9)
    assert active[:1] == [False] and active[2] is True and active[-1] is False


def test_bushing_must_come_before_finalize():
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=STEP), builder)
    box = plant.AddRigidBody("box", SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidSphere(0.1)))
    plant.Finalize()
    with pytest.raises(ValueError, match="before Finalize"):
        BushingHold(plant, box, 0.0, 1.0)
    with pytest.raises(ValueError, match="end must be > start"):
        builder2 = DiagramBuilder()
        plant2, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=STEP), builder2)
        box2 = plant2.AddRigidBody(
            "box", SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidSphere(0.1))
        )
        BushingHold(plant2, box2, 1.0, 0.5)


def test_learning_rollout_hold_matches_body_hold(monkeypatch):
    """MORF's 1 s base hold in a roll-out: C++ bushing vs the Python BodyHold."""
    import morf_drake.build as build
    from morf_drake.learning.rollout import simulate_rollout
    from morf_drake.learning.task import load_task, rollout_scenario

    # Sampled output ports: the Python hold then reads the state each plant step
    # leaves, as the bushing inside the plant does. (Computed when read, MORF's
    # default, it reads the state before the step it acts in: 0.7 mm apart.)
    task = load_task(
        "base_walking",
        [
            "rollout.set=[robot.time_step=0.008,duration=1.5,"
            "robot.plant.use_sampled_output_ports=true]"
        ],
    )
    sc = rollout_scenario(task)
    new = build.build_scenario(sc)
    assert [type(h).__name__ for h in new.timed_holds] == ["BushingHold"]
    assert not any(isinstance(s, BodyHold) for s in new.diagram.GetSystems())
    monkeypatch.setattr(build, "base_hold_bushing", lambda *a: None)
    old = build.build_scenario(sc)
    assert any(isinstance(s, BodyHold) for s in old.diagram.GetSystems())
    weights = np.asarray(task.initial.weights, float).reshape(3, -1)
    a, _, _ = simulate_rollout(old, weights, 1)
    b, _, _ = simulate_rollout(new, weights, 1)
    held = a["time"] <= 1.0
    for c in ("body_x", "body_y", "body_z"):
        assert np.max(np.abs(a[c][held] - b[c][held])) < 3e-4, c
    for c in ("body_roll", "body_pitch", "body_yaw"):
        assert np.max(np.abs(a[c][held] - b[c][held])) < 5e-3, c
    # Held, the body stays near where it started; after the release it drops
    # onto its legs in both.
    assert np.max(np.abs(b["body_x"][held] - b["body_x"][0])) < 0.03
    # Reusing the Diagram (a second roll-out) gives the same table.
    c, _, _ = simulate_rollout(new, weights, 1)
    for k in b:
        np.testing.assert_array_equal(b[k], c[k])
