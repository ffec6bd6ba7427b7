"""SwitchedBodyHold: a body hold gripped and released by its ``hold`` input."""

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from morf_drake.robots.switched_hold import SwitchedBodyHold


def _falling_ball(**kwargs):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.004), builder)
    ball = plant.AddRigidBody("ball", SpatialInertia.SolidSphereWithMass(1.0, 0.05))
    plant.Finalize()
    hold = SwitchedBodyHold.connect(builder, plant, ball, stiffness=1.0e4, damping=50.0, **kwargs)
    builder.Connect(hold.spatial_forces_output_port, plant.get_applied_spatial_force_input_port())
    builder.ExportInput(hold.hold_input_port, "hold")
    diagram = builder.Build()
    sim = Simulator(diagram)
    return sim, diagram, plant, ball, hold


def test_hold_grips_where_the_body_is_and_lets_go():
    sim, diagram, plant, ball, hold = _falling_ball()
    ctx = sim.get_mutable_context()
    hold_in = diagram.get_input_port(0)
    pctx = plant.GetMyContextFromRoot(ctx)
    hctx = hold.GetMyContextFromRoot(ctx)

    def z():
        return plant.EvalBodyPoseInWorld(pctx, ball).translation()[2]

    hold_in.FixValue(ctx, [0.0])
    sim.AdvanceTo(0.2)
    assert z() < -0.15  # fell freely (g t²/2 ≈ 0.2 m)
    assert hold.active_output_port.Eval(hctx)[0] == 0.0
    hold_in.FixValue(ctx, [1.0])
    sim.AdvanceTo(0.2 + 0.004 + 1e-9)
    assert hold.active_output_port.Eval(hctx)[0] == 1.0
    anchor = hctx.get_discrete_state_vector().get_value()[2]
    assert anchor == pytest.approx(-0.196, abs=0.02)
    sim.AdvanceTo(0.6)
    # Settled at the anchor, less the spring's sag m g / k ≈ 1 mm.
    assert z() == pytest.approx(anchor - 9.81 / 1.0e4, abs=1e-3)
    hold_in.FixValue(ctx, [0.0])
    sim.AdvanceTo(0.8)
    assert hold.active_output_port.Eval(hctx)[0] == 0.0
    assert len(hold.spatial_forces_output_port.Eval(hctx)) == 0
    assert z() < anchor - 0.1
    # Gripping again takes a new anchor where the body is now.
    hold_in.FixValue(ctx, [1.0])
    sim.AdvanceTo(1.0)
    new_anchor = hctx.get_discrete_state_vector().get_value()[2]
    assert new_anchor < anchor - 0.1
    assert np.isclose(z(), new_anchor, atol=0.03)


def test_switch_sampled_at_controller_ticks_plus_one_plant_step():
    sim, diagram, plant, ball, hold = _falling_ball(switch_period=1 / 60, switch_offset=0.004)
    ctx = sim.get_mutable_context()
    hctx = hold.GetMyContextFromRoot(ctx)
    diagram.get_input_port(0).FixValue(ctx, [0.0])
    sim.AdvanceTo(0.105)
    diagram.get_input_port(0).FixValue(ctx, [1.0])
    # Samples at k/60 + 0.004 s: the next is 7/60 + 0.004 = 0.1207 s.
    sim.AdvanceTo(0.1205)
    assert hold.active_output_port.Eval(hctx)[0] == 0.0
    sim.AdvanceTo(0.121)
    assert hold.active_output_port.Eval(hctx)[0] == 1.0
    with pytest.raises(ValueError, match="switch_period"):
        _falling_ball(switch_period=0.0)
