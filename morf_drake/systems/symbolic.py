"""Building blocks for mechanisms made of Drake's C++ systems (no Python while they run).

A 60 Hz mechanism is written as a discrete ``SymbolicVectorSystem`` whose
update and output are symbolic expressions. Drake evaluates those in C++, so
a step costs a few microseconds instead of a Python callback (about 15–50 µs
with the pybind11 call and numpy on small vectors).

``SymbolicVectorSystem`` has one vector input port, one output port, default
state zero and no way to give its numeric parameters defaults from Python.
:func:`parameter_source` and :class:`StartedState` make up for that:

* parameters are the value of a ``ConstantVectorSource`` (a Context
  parameter of that source, with the construction value as default),
  multiplexed behind the signal inputs;
* a state whose initial value is not zero carries a flag ``started`` (0 in a
  default Context): the expressions use the construction's initial value
  while it is 0, and the update sets it to 1. The arithmetic is the same as
  with the value in the state (no offset, no rounding).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.symbolic import Expression, Variable, if_then_else
from pydrake.systems.primitives import ConstantVectorSource


def variables(name: str, n: int) -> list[Variable]:
    """``n`` symbolic variables ``name0`` … ``name{n-1}``."""
    return [Variable(f"{name}{i}") for i in range(n)]


class StartedState:
    """A state vector with a construction-time initial value, and its ``started`` flag.

    ``x`` (the state variables as stored) and ``started`` are the variables of
    the ``SymbolicVectorSystem`` state ``[*x, started]``; :attr:`value` are the
    expressions to compute with (the initial value until the first update).
    """

    def __init__(self, name: str, initial: Sequence[float]):
        self.initial = np.asarray(initial, dtype=float)
        self.x = variables(name, len(self.initial))
        self.started = Variable(f"{name}_started")
        if np.any(self.initial != 0.0):
            self.value = [
                if_then_else(self.started > 0.5, xi, Expression(float(x0)))
                for xi, x0 in zip(self.x, self.initial, strict=True)
            ]
        else:
            self.value = [Expression(xi) for xi in self.x]

    @property
    def state(self) -> list[Variable]:
        return [*self.x, self.started]

    def stored(self, values) -> np.ndarray:
        """The state vector ``[*values, 1]`` that makes :attr:`value` equal ``values``."""
        return np.concatenate([np.asarray(values, dtype=float), [1.0]])

    def read(self, vector) -> np.ndarray:
        """The values :attr:`value` has for a stored state vector."""
        v = np.asarray(vector, dtype=float)
        return v[:-1].copy() if v[-1] > 0.5 else self.initial.copy()


def parameter_source(builder, values, name: str) -> ConstantVectorSource:
    """A ``ConstantVectorSource`` holding a mechanism's parameters (its Context parameter)."""
    src = builder.AddNamedSystem(name, ConstantVectorSource(np.asarray(values, dtype=float)))
    return src


def read_parameters(diagram, source, context) -> np.ndarray:
    """The parameter vector of ``source`` (a subsystem of ``diagram``) in ``context``."""
    ctx = diagram.GetSubsystemContext(source, context)
    return source.get_source_value(ctx).CopyToVector()


def write_parameters(diagram, source, context, values) -> None:
    """Set the parameter vector of ``source`` in ``context`` (the Diagram's)."""
    ctx = diagram.GetMutableSubsystemContext(source, context)
    source.get_mutable_source_value(ctx).SetFromVector(np.asarray(values, dtype=float))
