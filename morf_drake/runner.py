"""Run one built Diagram many times: one Simulator, its Context reset between runs.

Tunable numbers of every mechanism are Context parameters, so a sweep or a
roll-out changes the Context instead of rebuilding the Diagram::

    from morf_drake.runner import Runner

    runner = Runner(build_scenario(load_scenario("quickstart")))   # or Runner(diagram, logs)
    for bias in (0.01, 0.02, 0.03):
        adapter = runner.built.adapter
        adapter.set_bias(runner.context_of(adapter), bias)
        table = runner.run(duration=10.0)     # from t = 0, the new bias, same Diagram

Between runs :meth:`Runner.run` puts time back to 0 and every state
(oscillators, learners, plant, log sinks) back to the Diagram's default,
while the **parameters keep what was set** in :attr:`Runner.context`;
:meth:`Runner.reset_parameters` restores their defaults. A run of a
:class:`~morf_drake.build.BuiltScenario` is exactly :func:`morf_drake.run.simulate`
(initial posture, warm-up, run monitor, derived columns, Meshcat recording),
so it returns the same table as a fresh build; note that the scenario's
start-of-run settings (MORF's link masses, the initial posture) are written
again at every run.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram
from pydrake.systems.primitives import VectorLogSink

from morf_drake.simulation import collect_logs


def _log_sinks(diagram: Diagram) -> list[VectorLogSink]:
    """Every VectorLogSink in ``diagram``, nested Diagrams included."""
    out: list[VectorLogSink] = []
    for system in diagram.GetSystems():
        if isinstance(system, VectorLogSink):
            out.append(system)
        elif isinstance(system, Diagram):
            out += _log_sinks(system)
    return out


class Runner:
    """A reusable Simulator for one Diagram (or one built scenario).

    ``Runner(built)`` with a :class:`~morf_drake.build.BuiltScenario`: each
    :meth:`run` returns the scenario's table (``time`` and one 1-D column per
    logged signal, as ``morf_drake.run.simulate`` gives) and raises
    :class:`~morf_drake.monitor.RunAborted` when the robot falls.

    ``Runner(diagram, logs={"name": sink, ...}, initialize=fn)`` with a
    hand-built Diagram: each :meth:`run` returns ``{"t": sample times, name:
    data (size × samples)}`` of the given log sinks
    (:func:`morf_drake.simulation.collect_logs`); ``initialize(root_context)``,
    if given, is called after every reset (e.g. ``handles.set_initial_state``
    to put a robot in its start posture).

    Attributes:
        diagram: the Diagram simulated.
        built: the BuiltScenario, or None for a hand-built Diagram.
        simulator: the one Simulator, kept across runs.
        context: its root Context; set parameters here (they persist across runs).
    """

    def __init__(
        self,
        system,
        logs: Mapping[str, VectorLogSink] | None = None,
        initialize: Callable[[object], None] | None = None,
    ):
        from morf_drake.build import BuiltScenario

        if isinstance(system, BuiltScenario):
            if logs is not None:
                raise ValueError("logs: a built scenario logs its own columns; pass none")
            self.built, self.diagram = system, system.diagram
        elif isinstance(system, Diagram):
            self.built, self.diagram = None, system
        else:
            raise TypeError(
                f"Runner takes a Diagram or a BuiltScenario, got {type(system).__name__}"
            )
        self.logs = dict(logs or {})
        self.initialize = initialize
        self.simulator = Simulator(self.diagram)
        self.context = self.simulator.get_mutable_context()
        self._sinks = _log_sinks(self.diagram)
        self.runs = 0

    def context_of(self, system):
        """The mutable Context of a subsystem inside :attr:`context` (for its setters)."""
        return system.GetMyMutableContextFromRoot(self.context)

    def reset(self) -> None:
        """Time 0, every state at its default and empty logs; parameters are kept."""
        fresh = self.diagram.CreateDefaultContext()
        fresh.get_mutable_parameters().SetFrom(self.context.get_parameters())
        self.context.SetTimeStateAndParametersFrom(fresh)
        for sink in self._sinks:
            sink.FindMutableLog(self.context).Clear()

    def reset_parameters(self) -> None:
        """Every parameter back to the Diagram's default (the state too; time 0)."""
        self.context.SetTimeStateAndParametersFrom(self.diagram.CreateDefaultContext())
        for sink in self._sinks:
            sink.FindMutableLog(self.context).Clear()

    def run(self, duration: float | None = None, progress: bool = False) -> dict[str, np.ndarray]:
        """Reset (:meth:`reset`) and simulate from t = 0 for ``duration`` s.

        ``duration`` defaults to the scenario's; a hand-built Diagram needs one.
        """
        self.reset()
        self.runs += 1
        if self.built is not None:
            from morf_drake.run import simulate

            built = self.built
            if duration is not None:
                scenario = dataclasses.replace(built.scenario, duration=float(duration))
                built = dataclasses.replace(built, scenario=scenario)
            return simulate(built, progress=progress, simulator=self.simulator)
        if duration is None or not duration > 0:
            raise ValueError(f"duration must be > 0 s for a hand-built Diagram, got {duration}")
        if self.initialize is not None:
            self.initialize(self.context)
        self.simulator.Initialize()
        self.simulator.AdvanceTo(float(duration))
        return collect_logs(self.simulator, self.logs)
