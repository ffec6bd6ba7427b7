"""Real-time factor of whole scenario runs (build excluded), per bundled scenario.

    morf-drake bench scenario_speed [--duration 10] [--reps 3]

Prints one row per scenario: build time, simulated seconds, wall and CPU
(process) seconds of ``run.simulate`` (and how much of the CPU was inside
``AdvanceTo`` and after it: the table, the feet, the derived columns) and the
real-time factor (simulated / wall), medians of
``--reps`` interleaved rounds in an order shuffled per round, and the CPU
estimate of ``harness.py`` (the sum of each piece's minimum: setup, each
simulated second, post) with its range. Figures depend on the machine; the table
in docs/performance.md was measured on 2 shared cores.
"""

from __future__ import annotations

import argparse
import statistics
import time

import harness
from pydrake.systems.analysis import Simulator

from morf_drake.build import build_scenario
from morf_drake.paths import scenarios_dir
from morf_drake.scenario import load_scenario
from morf_drake.simulation import simulate

DEFAULT = (
    "quickstart",
    "morf_open_loop",
    "morf_supply_drop_afdc",
    "morf_stand_dil_high_phi",
    "sled_light_dil",
    "sled_heavy_dil",
    "gummiarm_sawing_dil_block",
)


def scenario_run(name: str, duration: float):
    """A ``run() -> phase record`` of a bundled scenario: load and build (``build``,
    not a piece of the estimate), then ``run.simulate`` in a fresh Simulator."""

    def run() -> dict:
        sc = load_scenario(scenarios_dir() / f"{name}.yaml", [f"duration={duration}"])
        t0, c0 = time.perf_counter(), time.process_time()
        built = build_scenario(sc)
        made = (time.perf_counter() - t0, time.process_time() - c0)
        sim = harness.LapSimulator(Simulator(built.diagram))
        phases: dict = {}
        simulate(built, timings=phases, simulator=sim)
        phases["total"] = tuple(sum(phases[p][i] for p in harness.PHASES) for i in (0, 1))
        return {**phases, "segments": sim.laps, "build": made}

    return run


def measure(names, duration: float, reps: int) -> dict:
    """:func:`harness.measure` of each scenario (no warm-up run: each round builds anew)."""
    m = harness.measure({n: scenario_run(n, duration) for n in names}, reps, warm=0)
    out = {}
    for name, s in m["samples"].items():
        wall = statistics.median(x["total"][0] for x in s)
        out[name] = {
            "build": statistics.median(x["build"][0] for x in s),
            "wall": wall,
            "cpu": statistics.median(x["total"][1] for x in s),
            "advance_cpu": statistics.median(x["advance"][1] for x in s),
            "post_cpu": statistics.median(x["post"][1] for x in s),
            "real_time_factor": duration / wall,
            "cpu_estimate": m["variants"][name]["range"],
        }
    return {"duration": duration, "reps": reps, "scenarios": out}


def main(argv=None) -> dict:
    from morf_drake.bench import write_json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=list(DEFAULT))
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds each")
    parser.add_argument("--reps", type=int, default=3, help="interleaved rounds (median)")
    parser.add_argument("--json", default=None, help="where to write the JSON results")
    args = parser.parse_args(argv)
    results = measure(args.names, args.duration, args.reps)
    print(
        f"medians of {args.reps} interleaved rounds (order shuffled per round); CPU estimate: "
        "the sum of each piece's minimum (setup, each simulated second, post) with its range "
        "(bootstrap 5-95 % and halves)"
    )
    print(
        "| scenario | build (s) | simulated (s) | wall (s) | CPU (s) | of which AdvanceTo "
        "| of which after the run | real-time factor | CPU estimate (s) [range] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name, r in results["scenarios"].items():
        print(
            f"| {name} | {r['build']:.2f} | {args.duration:.1f} | {r['wall']:.2f} | "
            f"{r['cpu']:.2f} | {r['advance_cpu']:.2f} | {r['post_cpu']:.3f} | "
            f"{r['real_time_factor']:.1f} | {harness.fmt_spread(r['cpu_estimate'], 2)} |"
        )
    write_json("scenario_speed", results, args.json)
    return results


if __name__ == "__main__":
    main()
