"""CPU cost of the run monitor (morf_drake.monitor) on whole scenario runs.

    python benchmarks/monitor_cost.py [--duration 10] [--repeats 5] [NAME ...]

For each scenario, simulates (best of ``--repeats``, process CPU time, which
is robust to other load on a shared machine): the Diagram without any
monitor; with the :class:`RunMonitorSystem` the scenario builder adds (a
publish event every ``SCENARIO_CHECK_PERIOD``, 0.1 s); and without it but
with a :class:`RunMonitor` installed as the Simulator's monitor (a Python
call after every step). Prints the CPU seconds and the relative cost of each.
"""

from __future__ import annotations

import argparse
import time

from pydrake.systems.analysis import Simulator

from morf_drake import monitor as monitor_module
from morf_drake.build import build_scenario
from morf_drake.monitor import RunMonitor
from morf_drake.paths import scenarios_dir
from morf_drake.scenario import load_scenario
from morf_drake.simulation import set_initial_conditions


def _build(sc, with_system: bool):
    if with_system:
        return build_scenario(sc)
    original = monitor_module.add_run_monitor
    monitor_module.add_run_monitor = lambda *args, **kwargs: None
    try:
        return build_scenario(sc)
    finally:
        monitor_module.add_run_monitor = original


def _run(built, install: bool) -> float:
    sim = Simulator(built.diagram)
    set_initial_conditions(built, sim.get_mutable_context())
    sc = built.scenario
    if install:
        RunMonitor.for_robot(built.robot, sc.robot.name, sc.robot.on_stand).install(sim)
    sim.Initialize()
    t0 = time.process_time()
    sim.AdvanceTo(sc.duration)
    return time.process_time() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "names",
        nargs="*",
        default=["morf_open_loop", "morf_stand_dil_high_phi", "sled_light_dil"],
    )
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print("| scenario | no monitor (CPU s) | RunMonitorSystem | Simulator monitor |")
    print("|---|---|---|---|")
    for name in args.names:
        sc = load_scenario(scenarios_dir() / f"{name}.yaml", [f"duration={args.duration}"])
        bare, with_system = _build(sc, False), _build(sc, True)
        t = {"none": [], "system": [], "simulator": []}
        for _ in range(args.repeats):
            t["none"].append(_run(bare, False))
            t["system"].append(_run(with_system, False))
            t["simulator"].append(_run(bare, True))
        b, s, m = (min(t[k]) for k in ("none", "system", "simulator"))
        print(
            f"| {name} | {b:.2f} | {s:.2f} ({100 * (s - b) / b:+.1f} %) | "
            f"{m:.2f} ({100 * (m - b) / b:+.1f} %) |"
        )


if __name__ == "__main__":
    main()
