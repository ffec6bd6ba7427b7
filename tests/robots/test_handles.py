"""Selector helper, typed handles and their deprecated dict view."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from morf_drake.robots.selectors import add_selector, select_rows


def test_selector_picks_elements_from_several_ports_in_order():
    builder = DiagramBuilder()
    a = builder.AddSystem(ConstantVectorSource([10.0, 11.0, 12.0]))
    sel = add_selector(builder, [a.get_output_port(), 2], [(1, 1), (0, 2), (0, 0)], "pick")
    rows = select_rows(builder, a.get_output_port(), [2, 2, 1], "rows")
    builder.ExportInput(sel.get_input_port(1), "u1")
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    diagram.get_input_port(0).FixValue(ctx, [20.0, 21.0])
    y = sel.get_output_port(0).Eval(sel.GetMyContextFromRoot(ctx))
    np.testing.assert_array_equal(y, [21.0, 12.0, 10.0])
    z = rows.Eval(rows.get_system().GetMyContextFromRoot(ctx))
    np.testing.assert_array_equal(z, [12.0, 12.0, 11.0])
    assert type(sel).__name__ == "Selector"  # Drake's C++ system, not a Python one


@pytest.mark.parametrize("picks", [[(0, 3)], [(1, 0)], [(-1, 0)]])
def test_selector_rejects_picks_outside_the_inputs(picks):
    with pytest.raises(ValueError, match="picks"):
        add_selector(DiagramBuilder(), [3], picks, "bad")


def test_typed_handles_and_the_deprecated_extras_view():
    from morf_drake.robots.gummiarm import GummiArmHandles, add_gummiarm
    from morf_drake.robots.sled_leg import SledLegHandles, add_sled_leg

    sled = add_sled_leg(DiagramBuilder())
    assert isinstance(sled, SledLegHandles)
    assert sled.extras["bc_amplitude"] == sled.bc_amplitude
    assert sled.extras["current_limit"] is sled.current_limit
    assert sled.block_target("foot")[0].name() == "tibia"
    assert sled.nominal_current_limit() == pytest.approx(8.4 / 2.19, rel=1e-3)
    arm = add_gummiarm(DiagramBuilder())
    assert isinstance(arm, GummiArmHandles)
    assert arm.current_limit is None and arm.foot_positions is None
    with pytest.raises(ValueError, match="current-limit"):
        arm.nominal_current_limit()
    with pytest.raises(ValueError, match="not a body"):
        arm.block_target("tail")
    assert arm.block_target("forearm")[0].name() == "forearm"
