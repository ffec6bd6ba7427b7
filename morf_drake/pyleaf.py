"""Python ``LeafSystem`` classes on a Diagram's per-step path: one lookup fewer per step.

A Simulator asks every system for its witness functions after each
unrestricted update (a ``MultibodyPlant`` step is one, so at every plant
step). For a Python ``LeafSystem`` pydrake's trampoline first looks for a
Python override named ``DoGetWitnessFunctions``; pybind11 remembers only a
*found* C++ attribute as "not overridden", so for a class without the
attribute every step repeats the failed lookup and raises and clears an
``AttributeError`` inside it (≈ 1.2 µs per system per step with warm
caches, several µs between two contact solves; ≈ 4 % of a MORF run with
its two Python leaf systems at 16.7 ms). :func:`no_witness_lookup` gives
the class that attribute as a C++ function (pydrake's own
``GetWitnessFunctions``), so the first lookup is remembered and later
steps skip it; the system still has no witness functions.
"""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

_NAME = "DoGetWitnessFunctions"


def no_witness_lookup(cls: type) -> type:
    """Class decorator for a Python ``LeafSystem`` without witness functions (see module doc).

    A class that defines its own ``DoGetWitnessFunctions`` (in Python) is left as it is.
    """
    if not (isinstance(cls, type) and issubclass(cls, LeafSystem)):
        raise TypeError(f"no_witness_lookup decorates LeafSystem subclasses, got {cls!r}")
    if not any(_NAME in vars(base) for base in cls.__mro__ if base is not LeafSystem):
        setattr(cls, _NAME, LeafSystem.GetWitnessFunctions)
    return cls
