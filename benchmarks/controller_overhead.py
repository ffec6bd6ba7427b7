"""A bundled MORF controller's cost over its own replay: min of many interleaved short runs.

    python benchmarks/controller_overhead.py [--steps 0.004 0.016666666666666666]
        [--controllers quickstart ...] [--duration 2] [--reps 30]

For each plant step and controller the script builds the scenario (as
``plant_floor.py`` does) and its own replay (``plant_floor.build_replay``:
the scenario's targets and schedules through ``TrajectorySource`` into the
same robot, no controller, no logs), then times ``AdvanceTo`` alone (CPU
seconds, ``time.process_time``) for ``--reps`` interleaved repetitions of
every variant, each twice (``A`` and ``B``: the same Diagram timed as two
variants, whose ratio shows the resolution). Slow episodes of the host only
ever lengthen a run, so the minimum over the repetitions is the figure;
the median is printed beside it. Printed per step: each variant's min and
median, and ``scenario / replay`` of the minima (A with A, B with B).
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

from pydrake.systems.analysis import Simulator

DEFAULT_CONTROLLERS = ("quickstart", "morf_supply_drop_afdc", "morf_supply_drop_dl")


def _plant_floor():
    """``benchmarks/plant_floor.py`` (its builders), loaded as ``morf-drake bench`` loads it."""
    from morf_drake.bench import _load

    return _load("plant_floor")


def scenario_run(name: str, step: float, duration: float):
    """A ``run() -> CPU s of AdvanceTo`` of a bundled scenario (initial state as ``simulate``)."""
    from morf_drake import simulation

    _, built = _plant_floor()._build_bundled(name, step, duration)

    def run() -> float:
        sim = Simulator(built.diagram)
        context = sim.get_mutable_context()
        simulation.set_initial_conditions(built, context)
        monitor = built.run_monitor
        if monitor is not None:
            monitor.reset()
        for hold in built.timed_holds:
            hold.reset(context)
        sim.Initialize()
        c0 = time.process_time()
        sim.AdvanceTo(duration)
        return time.process_time() - c0

    return run


def replay_run(name: str, step: float, duration: float):
    """A ``run() -> CPU s of AdvanceTo`` of the scenario's own replay."""
    pf = _plant_floor()
    (sc, table), _ = pf.record_controller(name, step, duration)
    diagram, init, _ = pf.build_replay(sc, table)

    def run() -> float:
        sim = Simulator(diagram)
        init(sim.get_mutable_context())
        sim.Initialize()
        c0 = time.process_time()
        sim.AdvanceTo(duration)
        return time.process_time() - c0

    return run


def measure(steps, controllers, duration: float, reps: int) -> dict:
    results: dict = {"duration": duration, "reps": reps, "steps": {}}
    for h in steps:
        runs = {}
        for name in controllers:
            for copy in ("A", "B"):
                runs[f"{name} {copy}"] = scenario_run(name, h, duration)
                runs[f"{name} replay {copy}"] = replay_run(name, h, duration)
        samples: dict[str, list[float]] = {k: [] for k in runs}
        for _ in range(reps):
            for k, run in runs.items():
                samples[k].append(run())
        row = {
            k: {"min": min(s), "median": statistics.median(s), "cpu": s}
            for k, s in samples.items()
        }
        for name in controllers:
            for copy in ("A", "B"):
                row[f"{name} {copy}"]["ratio_to_replay"] = (
                    row[f"{name} {copy}"]["min"] / row[f"{name} replay {copy}"]["min"]
                )
        results["steps"][f"{h * 1e3:.1f} ms"] = row
    return results


def print_table(results: dict) -> None:
    print(
        f"{results['duration']:g} s simulated, {results['reps']} interleaved repetitions, "
        "CPU s of AdvanceTo (min and median); A and B are the same Diagram timed twice"
    )
    print("| plant step | variant | min | median | scenario / replay (min) |")
    print("|---|---|---|---|---|")
    for label, row in results["steps"].items():
        for k, r in row.items():
            ratio = f"**{r['ratio_to_replay']:.3f}**" if "ratio_to_replay" in r else ""
            print(f"| {label} | {k} | {r['min']:.4f} | {r['median']:.4f} | {ratio} |")


def main(argv=None) -> dict:
    from morf_drake.bench import write_json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=float, nargs="+", default=[0.004, 1 / 60])
    parser.add_argument("--controllers", nargs="+", default=list(DEFAULT_CONTROLLERS))
    parser.add_argument("--duration", type=float, default=2.0, help="simulated s per run")
    parser.add_argument("--reps", type=int, default=30, help="interleaved repetitions")
    parser.add_argument("--json", default=None, help="where to write the JSON results")
    args = parser.parse_args(argv)
    with warnings.catch_warnings():
        # Short runs end before the scenarios' schedules: their warnings say so.
        warnings.simplefilter("ignore")
        results = measure(args.steps, args.controllers, args.duration, args.reps)
    print_table(results)
    write_json("controller_overhead", results, args.json)
    return results


if __name__ == "__main__":
    main()
