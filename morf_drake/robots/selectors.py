"""Selector helpers used by every robot builder and the servo model.

:func:`add_selector` (Drake's C++ ``Selector``: one-hot picks of vector
elements from one or more ports), :func:`select_rows`,
:func:`add_state_selector` and :func:`add_joint_selectors` (picks of the
plant's state).
"""

from __future__ import annotations

from collections.abc import Sequence

from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Selector, SelectorParams


def add_selector(
    builder: DiagramBuilder,
    sources: Sequence[OutputPort | int],
    picks: Sequence[tuple[int, int]],
    name: str,
) -> Selector:
    """A C++ ``Selector`` named ``name`` whose one output picks ``picks`` from ``sources``.

    ``sources``: per input, an OutputPort (connected here; its size is the
    input's) or an int size (the input is left for the caller to connect).
    ``picks``: (input index, element index) per output element, in order.
    Inputs are named ``u0``, ``u1``, …; the output ``y0``.
    """
    P = SelectorParams
    sizes = [s if isinstance(s, int) else s.size() for s in sources]
    for k, (i, j) in enumerate(picks):
        if not (0 <= i < len(sizes) and 0 <= j < sizes[i]):
            raise ValueError(f"picks[{k}] = {(i, j)} is outside the inputs of sizes {sizes}")
    params = P(
        inputs=[P.InputPortParams(name=f"u{i}", size=n) for i, n in enumerate(sizes)],
        outputs=[
            P.OutputPortParams(
                name="y0",
                selections=[
                    P.OutputSelection(input_port_index=int(i), input_offset=int(j))
                    for i, j in picks
                ],
            )
        ],
    )
    selector = builder.AddSystem(Selector(params))
    selector.set_name(name)
    for i, src in enumerate(sources):
        if not isinstance(src, int):
            builder.Connect(src, selector.get_input_port(i))
    return selector


def select_rows(builder: DiagramBuilder, source: OutputPort, rows: Sequence[int], name: str):
    """Output port (``len(rows)``) of a :func:`add_selector` picking ``rows`` of ``source``."""
    return add_selector(builder, [source], [(0, int(r)) for r in rows], name).get_output_port(0)


def add_state_selector(builder, plant, rows: Sequence[int], name: str):
    """Output port (``len(rows)``) picking ``rows`` of the plant's state (q, then v)."""
    return select_rows(builder, plant.get_state_output_port(), rows, name)


def add_joint_selectors(builder, plant, joints, name: str):
    """Output ports (q, v) of the 1-DoF ``joints``, in their order, from the plant's state.

    Two :func:`add_state_selector` Selectors, ``{name}_joint_positions`` and
    ``{name}_joint_velocities``.
    """
    nq = plant.num_positions()
    return (
        add_state_selector(
            builder, plant, [j.position_start() for j in joints], f"{name}_joint_positions"
        ),
        add_state_selector(
            builder, plant, [nq + j.velocity_start() for j in joints], f"{name}_joint_velocities"
        ),
    )
