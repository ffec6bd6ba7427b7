"""Wall-time cost of the run monitor (morf_drake.monitor) on whole scenario runs.

    python benchmarks/monitor_cost.py [--duration 20] [--repeats 3] [NAME ...]

For each scenario, simulates the same built Diagram with and without a
RunMonitor installed (alternating, best of ``--repeats``) and prints the
monitor's calls per simulated second, µs per call and the relative cost.
"""

from __future__ import annotations

import argparse
import time

from pydrake.systems.analysis import Simulator

from morf_drake.build import build_scenario
from morf_drake.monitor import RunMonitor
from morf_drake.paths import scenarios_dir
from morf_drake.run import _set_initial_conditions
from morf_drake.scenario import load_scenario


class _Counting(RunMonitor):
    calls = 0

    def __call__(self, root_context):
        self.calls += 1
        return super().__call__(root_context)


def _run(built, monitor: RunMonitor | None) -> float:
    sim = Simulator(built.diagram)
    _set_initial_conditions(built, sim.get_mutable_context())
    if monitor is not None:
        monitor.install(sim)
    sim.Initialize()
    t0 = time.perf_counter()
    sim.AdvanceTo(built.scenario.duration)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=["morf_open_loop", "sled_light_dil"])
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print("| scenario | wall without (s) | wall with (s) | calls per sim s | µs per call | cost |")
    print("|---|---|---|---|---|---|")
    for name in args.names:
        sc = load_scenario(scenarios_dir() / f"{name}.yaml", [f"duration={args.duration}"])
        built = build_scenario(sc)
        bare, with_mon, calls = [], [], 0
        for _ in range(args.repeats):
            bare.append(_run(built, None))
            mon = _Counting.for_robot(built.robot, sc.robot.name, sc.robot.on_stand)
            with_mon.append(_run(built, mon))
            calls = mon.calls
        b, w = min(bare), min(with_mon)
        print(
            f"| {name} | {b:.2f} | {w:.2f} | {calls / args.duration:.0f} | "
            f"{(w - b) / calls * 1e6:.1f} | {100 * (w - b) / b:+.1f} % |"
        )


if __name__ == "__main__":
    main()
