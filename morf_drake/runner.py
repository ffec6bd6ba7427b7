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
:class:`~morf_drake.build.BuiltScenario` is exactly
:func:`morf_drake.simulation.simulate` (initial posture, warm-up, run
monitor, derived columns, Meshcat recording), so it returns the same table
as a fresh build; note that the scenario's start-of-run settings (MORF's
link masses, the initial posture) are written again at every run.

A study trial or a learning roll-out starts each run from the pristine
Context instead (:meth:`Runner.restore`: time, state, parameters and logs
as the Diagram made them), writes its own values into it and simulates
(:meth:`Runner.simulate`), so its result does not depend on what ran
before. :class:`RunnerCache` keeps a process's few Runners, keyed by the
structure of the scenario they were built for (a study's points, a learning
task's roll-outs reuse them); :mod:`morf_drake.context_values` writes a
scenario's Context-settable values.
"""

from __future__ import annotations

import dataclasses
from collections import OrderedDict
from collections.abc import Callable, Hashable, Mapping

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram
from pydrake.systems.primitives import VectorLogSink

from morf_drake.build import BuiltScenario
from morf_drake.scenario import Scenario
from morf_drake.simulation import collect_logs, simulate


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
    logged signal, as :func:`morf_drake.simulation.simulate` gives) and
    raises :class:`~morf_drake.monitor.RunAborted` when the robot falls.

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
        runs: how many runs this Runner has simulated.
    """

    def __init__(
        self,
        system: BuiltScenario | Diagram,
        logs: Mapping[str, VectorLogSink] | None = None,
        initialize: Callable[[object], None] | None = None,
    ):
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
        self._pristine = self.diagram.CreateDefaultContext()
        self._sinks = _log_sinks(self.diagram)
        self.runs = 0

    def context_of(self, system):
        """The mutable Context of a subsystem inside :attr:`context` (for its setters)."""
        return system.GetMyMutableContextFromRoot(self.context)

    def _clear_logs(self) -> None:
        for sink in self._sinks:
            sink.FindMutableLog(self.context).Clear()

    def reset(self) -> None:
        """Time 0, every state at its default and empty logs; parameters are kept."""
        fresh = self.diagram.CreateDefaultContext()
        fresh.get_mutable_parameters().SetFrom(self.context.get_parameters())
        self.context.SetTimeStateAndParametersFrom(fresh)
        self._clear_logs()

    def restore(self):
        """Time, state and parameters as the Diagram made them, empty logs; the :attr:`context`.

        The start of a run that must not depend on earlier runs (a study
        trial, a learning roll-out): write its values into the returned
        Context, then :meth:`simulate`.
        """
        self.context.SetTimeStateAndParametersFrom(self._pristine)
        self._clear_logs()
        return self.context

    def reset_parameters(self) -> None:
        """Every parameter back to the Diagram's default (the state too; time 0)."""
        self.restore()

    def simulate(
        self,
        scenario: Scenario | None = None,
        progress: bool = False,
        timings: dict | None = None,
    ) -> dict[str, np.ndarray]:
        """Simulate the built scenario from :attr:`context` as it stands (no reset).

        ``scenario``: the scenario this run stands for, in place of the one
        the Diagram was built for (same structure; its Context-settable
        values already written into :attr:`context`, e.g. by
        :func:`morf_drake.context_values.set_context_values`); it sets the
        duration, the start of run and the seed of what
        :func:`morf_drake.simulation.simulate` does.
        """
        if self.built is None:
            raise TypeError("simulate: a hand-built Diagram runs with run(duration)")
        built = self.built
        if scenario is not None:
            built = dataclasses.replace(built, scenario=scenario)
        self.runs += 1
        return simulate(built, progress=progress, simulator=self.simulator, timings=timings)

    def run(self, duration: float | None = None, progress: bool = False) -> dict[str, np.ndarray]:
        """Reset (:meth:`reset`) and simulate from t = 0 for ``duration`` s.

        ``duration`` defaults to the scenario's; a hand-built Diagram needs one.
        """
        self.reset()
        if self.built is not None:
            scenario = None
            if duration is not None:
                scenario = dataclasses.replace(self.built.scenario, duration=float(duration))
            return self.simulate(scenario, progress=progress)
        self.runs += 1
        if duration is None or not duration > 0:
            raise ValueError(f"duration must be > 0 s for a hand-built Diagram, got {duration}")
        if self.initialize is not None:
            self.initialize(self.context)
        self.simulator.Initialize()
        self.simulator.AdvanceTo(float(duration))
        return collect_logs(self.simulator, self.logs)


class RunnerCache:
    """A process's few :class:`Runner`\\ s, least recently used dropped first.

    Keyed by what makes two scenarios need different Diagrams (a study's
    :func:`~morf_drake.context_values.structure_key`, a learning task's
    scenario text); :meth:`get` builds on a miss. :attr:`stats` counts
    ``builds`` and ``reuses`` (tests and benchmarks read them).

    Args:
        size: how many Runners to keep.
        stats: the dict to count into (default: a new one).
    """

    def __init__(self, size: int, stats: dict | None = None):
        self.size = int(size)
        self.stats = stats if stats is not None else {}
        self.stats.setdefault("builds", 0)
        self.stats.setdefault("reuses", 0)
        self._runners: OrderedDict[Hashable, Runner] = OrderedDict()

    def get(
        self, key: Hashable, build: Callable[[], BuiltScenario | Diagram | Runner]
    ) -> tuple[Runner, bool]:
        """``(runner, True)`` for a known ``key``, else ``(Runner(build()), False)`` kept.

        ``build()`` returns a BuiltScenario, a Diagram or a ready Runner.
        """
        runner = self._runners.get(key)
        if runner is not None:
            self._runners.move_to_end(key)
            self.stats["reuses"] += 1
            return runner, True
        self.stats["builds"] += 1
        made = build()
        runner = made if isinstance(made, Runner) else Runner(made)
        self._runners[key] = runner
        while len(self._runners) > self.size:
            self._runners.popitem(last=False)
        return runner, False

    def clear(self) -> None:
        """Forget every Runner (the counts stay)."""
        self._runners.clear()

    def __len__(self) -> int:
        return len(self._runners)

    def __contains__(self, key: Hashable) -> bool:
        return key in self._runners


__all__ = ["Runner", "RunnerCache"]
