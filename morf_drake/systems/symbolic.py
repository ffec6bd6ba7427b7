"""Building blocks for mechanisms made of Drake's C++ systems (no Python while they run).

A 60 Hz mechanism ``x(n+1) = f(x(n), u(n), p)`` is built as
:class:`DiscreteLaw`:

.. code-block:: text

            ┌─────────────────────────────────────────────────────────┐
    u ─────►│ Multiplexer ─► SymbolicVectorSystem f ─► register x ─┬──┼──► x
    p ─────►│   ▲            (stateless)                (AffineSystem) │  │
            │   └─────────────────────────────────────────────────────┘  │
            └──────────────────────────────────────────────────────────┘

* ``f`` is a stateless ``SymbolicVectorSystem``: Drake evaluates its
  expressions in C++ (a few microseconds instead of a Python callback with
  numpy on small vectors, about 15–50 µs).
* The state lives in a discrete ``AffineSystem`` used as a register
  (``x(n+1) = u``, ``y = x``; A = 0, B = C = I, D = 0) with the
  construction's initial value as its default state. Its output depends on
  its state only, so whatever reads it is recomputed once per controller
  step. (A ``SymbolicVectorSystem``'s own output, like a ``Multiplexer``'s,
  depends on time, so everything behind it would be recomputed at every
  plant step.) ``f`` is evaluated only by the register's update.
* Parameters are the value of a ``ConstantVectorSource``
  (:func:`parameter_source`): a Context parameter with the construction
  value as default, which the mechanisms' setters write. (A
  ``SymbolicVectorSystem``'s own parameters default to NaN and its state to
  zero; hence the source, and the register for a non-zero initial state.)
* A law whose outputs only other 60 Hz updates and the logs read can drop
  the register (``DiscreteLaw(..., outputs=...)``, the *fused* form: the
  ``SymbolicVectorSystem`` holds a zero initial state itself): two systems
  fewer, and the framework's per-step cost (events, cache invalidation)
  grows with the number of systems.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.symbolic import Variable
from pydrake.systems.primitives import (
    AffineSystem,
    ConstantVectorSource,
    MatrixGain,
    Multiplexer,
    SymbolicVectorSystem,
)


def variables(name: str, n: int) -> list[Variable]:
    """``n`` symbolic variables ``name0`` … ``name{n-1}``."""
    return [Variable(f"{name}{i}") for i in range(n)]


def register(period: float, initial: Sequence[float], gain=None) -> AffineSystem:
    """A discrete ``AffineSystem`` holding a vector: ``x(n+1) = B u(n)``, output ``x``.

    ``gain``: B (n × m; default the identity), e.g. a selection of the input's
    entries. (The products are dense: keep registers small.)
    """
    x0 = np.asarray(initial, dtype=float)
    n = x0.size
    b = np.eye(n) if gain is None else np.asarray(gain, dtype=float)
    m = b.shape[1]
    reg = AffineSystem(
        np.zeros((n, n)), b, np.zeros(n), np.eye(n), np.zeros((n, m)), np.zeros(n), period
    )
    reg.configure_default_state(x0)
    return reg


class DiscreteLaw:
    """``x(n+1) = f(x(n), inputs)`` added to a builder (see the module docstring).

    ``state``: the state variables and ``initial`` their default values;
    ``inputs``: groups of input variables (each group one port of the
    ``Multiplexer``, in order, after the state); ``dynamics``: expressions
    of the state and input variables, one per state variable.

    ``outputs`` (expressions of the state variables only) asks for the
    *fused* form instead: one ``SymbolicVectorSystem`` holds the state,
    computes the update and outputs ``outputs`` (no register; its default
    state is zero, so ``initial`` must be zero). Its output depends on time
    (Drake's default prerequisites), so use it only for a law whose outputs
    are read at the controller rate (by other updates and the logs), not by
    something evaluated at every plant step. Being expressions of the state
    only, the outputs have no direct feedthrough from the inputs.

    Attributes: ``mux`` (input port ``k + 1``, fused: ``k``, takes group
    ``k``; None in the fused form with one input group), ``law`` (the
    ``SymbolicVectorSystem``), ``register`` (the state's ``AffineSystem``;
    None in the fused form), ``output_port`` (the state, or the fused
    form's outputs).
    """

    def __init__(
        self,
        builder,
        name: str,
        state: Sequence[Variable],
        initial: Sequence[float],
        inputs: Sequence[Sequence[Variable]],
        dynamics,
        period: float,
        *,
        outputs=None,
    ):
        state = list(state)
        flat = [v for group in inputs for v in group]
        if outputs is not None:
            if np.any(np.asarray(initial, dtype=float) != 0.0):
                raise ValueError(f"DiscreteLaw {name}: the fused form starts from zero state")
            self.law = builder.AddNamedSystem(
                name,
                SymbolicVectorSystem(
                    state=state,
                    input=flat,
                    dynamics=list(dynamics),
                    output=list(outputs),
                    time_period=period,
                ),
            )
            self.register = None
            self.mux = None
            if len(inputs) > 1:
                self.mux = builder.AddNamedSystem(
                    f"{name}_inputs", Multiplexer([len(g) for g in inputs])
                )
                builder.Connect(self.mux.get_output_port(), self.law.get_input_port())
            self._first_input = 0
            self.output_port = self.law.get_output_port()
            return
        self.mux = builder.AddNamedSystem(
            f"{name}_inputs", Multiplexer([len(state), *(len(g) for g in inputs)])
        )
        self.law = builder.AddNamedSystem(
            f"{name}_law", SymbolicVectorSystem(input=[*state, *flat], output=list(dynamics))
        )
        self.register = builder.AddNamedSystem(name, register(period, initial))
        builder.Connect(self.register.get_output_port(), self.mux.get_input_port(0))
        builder.Connect(self.mux.get_output_port(), self.law.get_input_port())
        builder.Connect(self.law.get_output_port(), self.register.get_input_port())
        self._first_input = 1
        self.output_port = self.register.get_output_port()

    def input_port(self, group: int):
        """The input of input group ``group`` (a ``Multiplexer`` input, or the law's own)."""
        if self.mux is None:
            return self.law.get_input_port()
        return self.mux.get_input_port(group + self._first_input)

    def _holder(self):
        return self.law if self.register is None else self.register

    def get_state(self, diagram, context) -> np.ndarray:
        ctx = diagram.GetSubsystemContext(self._holder(), context)
        return ctx.get_discrete_state_vector().CopyToVector()

    def set_state(self, diagram, context, x) -> None:
        ctx = diagram.GetMutableSubsystemContext(self._holder(), context)
        ctx.get_mutable_discrete_state_vector().SetFromVector(np.asarray(x, dtype=float))


def select(builder, port, rows: Sequence[int], name: str):
    """A ``MatrixGain`` picking entries ``rows`` of ``port`` (its output keeps the port's
    dependencies, unlike a ``Demultiplexer``'s, which depends on time)."""
    sel = np.zeros((len(rows), port.size()))
    for i, r in enumerate(rows):
        sel[i, r] = 1.0
    gain = builder.AddNamedSystem(name, MatrixGain(sel))
    builder.Connect(port, gain.get_input_port())
    return gain.get_output_port()


def parameter_source(builder, values, name: str) -> ConstantVectorSource:
    """A ``ConstantVectorSource`` holding a mechanism's parameters (its Context parameter)."""
    return builder.AddNamedSystem(name, ConstantVectorSource(np.asarray(values, dtype=float)))


def read_parameters(diagram, source, context) -> np.ndarray:
    """The parameter vector of ``source`` (a subsystem of ``diagram``) in ``context``."""
    ctx = diagram.GetSubsystemContext(source, context)
    return source.get_source_value(ctx).CopyToVector()


def write_parameters(diagram, source, context, values) -> None:
    """Set the parameter vector of ``source`` in ``context`` (the Diagram's)."""
    ctx = diagram.GetMutableSubsystemContext(source, context)
    source.get_mutable_source_value(ctx).SetFromVector(np.asarray(values, dtype=float))
