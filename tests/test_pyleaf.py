"""no_witness_lookup: the per-step override lookup is answered once; behaviour unchanged."""

import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from morf_drake.pyleaf import no_witness_lookup


def _counting_class():
    """A LeafSystem whose attribute lookups of DoGetWitnessFunctions are counted."""
    seen = []

    class Counted(LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareVectorInputPort("u", 1)
            self.DeclarePeriodicUnrestrictedUpdateEvent(0.01, 0.0, lambda c, s: None)

        def __getattribute__(self, name):
            if name == "DoGetWitnessFunctions":
                seen.append(name)
            return super().__getattribute__(name)

    return Counted, seen


def _run(cls, steps=20):
    builder = DiagramBuilder()
    system = builder.AddSystem(cls())
    source = builder.AddSystem(ConstantVectorSource([1.0]))
    builder.Connect(source.get_output_port(), system.get_input_port())
    sim = Simulator(builder.Build())
    sim.AdvanceTo(steps * 0.01)
    return sim


def test_lookup_repeats_every_step_without_and_once_with_the_decorator():
    plain, seen_plain = _counting_class()
    _run(plain)
    decorated, seen_decorated = _counting_class()
    _run(no_witness_lookup(decorated))
    assert len(seen_plain) >= 20  # once per unrestricted update, at least
    assert len(seen_decorated) <= 2


def test_a_class_with_its_own_witness_functions_keeps_them():
    class Own(LeafSystem):
        def DoGetWitnessFunctions(self, context):
            return []

    assert no_witness_lookup(Own).DoGetWitnessFunctions is Own.__dict__["DoGetWitnessFunctions"]


def test_only_leaf_systems_are_decorated():
    with pytest.raises(TypeError, match="LeafSystem"):
        no_witness_lookup(int)


def test_every_python_leaf_system_of_the_package_skips_the_lookup():
    """Each LeafSystem subclass the package defines carries the decorator (or its own
    witness functions), so none repeats the failed lookup at every plant step."""
    import importlib
    import inspect
    import pkgutil

    import morf_drake

    found = []
    for info in pkgutil.walk_packages(morf_drake.__path__, "morf_drake."):
        if info.name.endswith(".__main__"):  # runs the command line when imported
            continue
        module = importlib.import_module(info.name)
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if cls.__module__ == info.name and issubclass(cls, LeafSystem):
                found.append(cls)
    assert len(found) >= 20
    missing = [
        cls.__qualname__
        for cls in found
        if not any("DoGetWitnessFunctions" in vars(b) for b in cls.__mro__ if b is not LeafSystem)
    ]
    assert missing == []
