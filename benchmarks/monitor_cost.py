"""CPU cost of the run monitor (morf_drake.monitor) on whole scenario runs.

    python benchmarks/monitor_cost.py [--duration 10] [--repeats 5] [NAME ...]

For each scenario, times the ``AdvanceTo`` calls of ``run.simulate`` (process
CPU time; interleaved rounds, the sum of each simulated second's minimum, with
ranges: ``harness.py``) of the Diagram as ``build_scenario`` makes it, whose
:class:`RunMonitorSystem` checks with a publish event every
``SCENARIO_CHECK_PERIOD`` (0.5 s); of the same Diagram built again (the A/A
ratio, the resolution); and of it with a :class:`RunMonitor` installed as
the Simulator's monitor as well (a Python call after every plant step, the
alternative the Diagram's event replaced). Prints each estimate and the
ratio of the Simulator monitor's run to the Diagram's.
"""

from __future__ import annotations

import argparse
import warnings

import harness
from pydrake.systems.analysis import Simulator

from morf_drake.build import build_scenario
from morf_drake.monitor import RunMonitor
from morf_drake.paths import scenarios_dir
from morf_drake.scenario import ScenarioWarning, load_scenario
from morf_drake.simulation import simulate

AS_BUILT = "RunMonitorSystem"
AGAIN = "RunMonitorSystem (again)"
BOTH = "RunMonitorSystem + Simulator monitor"


def scenario_run(built, simulator_monitor: bool):
    """A ``run() -> CPU s of each AdvanceTo`` of ``run.simulate`` in a fresh Simulator."""

    def run() -> list[float]:
        sim = harness.LapSimulator(Simulator(built.diagram))
        if simulator_monitor:
            sc = built.scenario
            RunMonitor.for_robot(built.robot, sc.robot.name, sc.robot.on_stand).install(sim)
        simulate(built, simulator=sim)
        return sim.laps

    return run


def measure(name: str, duration: float, rounds: int) -> dict:
    """:func:`harness.measure` of the three variants of one bundled scenario."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ScenarioWarning)
        sc = load_scenario(scenarios_dir() / f"{name}.yaml", [f"duration={duration}"])
    built, again = build_scenario(sc), build_scenario(sc)
    variants = {
        AS_BUILT: scenario_run(built, False),
        AGAIN: scenario_run(again, False),
        BOTH: scenario_run(built, True),
    }
    return harness.measure(variants, rounds, pairs=[(BOTH, AS_BUILT)], again=(AGAIN, AS_BUILT))


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "names",
        nargs="*",
        default=["morf_open_loop", "morf_stand_dil_high_phi", "sled_light_dil"],
    )
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument(
        "--repeats", "--rounds", dest="rounds", type=int, default=5, help="interleaved rounds"
    )
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error(f"--repeats must be >= 1, got {args.rounds}")
    results = {}
    for i, name in enumerate(args.names):
        results[name] = m = measure(name, args.duration, args.rounds)
        if i == 0:
            print(f"{args.duration:g} s simulated; CPU s of the AdvanceTo calls of run.simulate")
        harness.print_table(m, label=name, column="scenario", head=i == 0)
    return results


if __name__ == "__main__":
    main()
