"""Real-time factor of whole scenario runs (build excluded), per bundled scenario.

    morf-drake bench scenario_speed [--duration 10] [--reps 3]

Prints one row per scenario: build time, simulated seconds, wall and CPU
(process) seconds of ``run.simulate`` (and how much of the CPU was inside
``AdvanceTo`` and after it: the table, the feet, the derived columns) and the
real-time factor (simulated / wall), medians of
``--reps`` interleaved repetitions. Figures depend on the machine; the table
in docs/performance.md was measured on 2 shared cores.
"""

from __future__ import annotations

import argparse
import statistics
import time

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


def measure(names, duration: float, reps: int) -> dict:
    samples: dict[str, list] = {n: [] for n in names}
    for _ in range(reps):
        for name in names:
            sc = load_scenario(scenarios_dir() / f"{name}.yaml", [f"duration={duration}"])
            t0 = time.perf_counter()
            built = build_scenario(sc)
            t1, c1 = time.perf_counter(), time.process_time()
            phases: dict = {}
            simulate(built, timings=phases)
            t2, c2 = time.perf_counter(), time.process_time()
            samples[name].append(
                (t1 - t0, t2 - t1, c2 - c1, phases["advance"][1], phases["post"][1])
            )
    out = {}
    for name, s in samples.items():
        wall = statistics.median(x[1] for x in s)
        out[name] = {
            "build": statistics.median(x[0] for x in s),
            "wall": wall,
            "cpu": statistics.median(x[2] for x in s),
            "advance_cpu": statistics.median(x[3] for x in s),
            "post_cpu": statistics.median(x[4] for x in s),
            "real_time_factor": duration / wall,
        }
    return {"duration": duration, "reps": reps, "scenarios": out}


def main(argv=None) -> dict:
    from morf_drake.bench import write_json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=list(DEFAULT))
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds each")
    parser.add_argument("--reps", type=int, default=3, help="interleaved repetitions (median)")
    parser.add_argument("--json", default=None, help="where to write the JSON results")
    args = parser.parse_args(argv)
    results = measure(args.names, args.duration, args.reps)
    print(f"medians of {args.reps} interleaved repetitions")
    print(
        "| scenario | build (s) | simulated (s) | wall (s) | CPU (s) | of which AdvanceTo "
        "| of which after the run | real-time factor |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name, r in results["scenarios"].items():
        print(
            f"| {name} | {r['build']:.2f} | {args.duration:.1f} | {r['wall']:.2f} | "
            f"{r['cpu']:.2f} | {r['advance_cpu']:.2f} | {r['post_cpu']:.3f} | "
            f"{r['real_time_factor']:.1f} |"
        )
    write_json("scenario_speed", results, args.json)
    return results


if __name__ == "__main__":
    main()
