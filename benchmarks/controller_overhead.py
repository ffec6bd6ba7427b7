"""A bundled MORF controller's cost over its own replay: min of many interleaved short runs.

    python benchmarks/controller_overhead.py [--steps 0.004 0.016666666666666666]
        [--controllers quickstart ...] [--duration 2] [--reps 30]

For each plant step and controller the script builds the scenario (as
``plant_floor.py`` does) and its own replay (``plant_floor.build_replay``:
the scenario's targets and schedules through ``TrajectorySource`` into the
same robot, no controller, no logs), then times the ``AdvanceTo`` calls alone (CPU
seconds, ``time.process_time``; one call per simulated second, as
``run.simulate`` makes them) for ``--reps`` interleaved rounds of every
variant, each twice (``A`` and ``B``: the same scenario built twice and
timed as two variants, whose ratio, the A/A row, shows the resolution).
The rounds, the estimate (the sum of each second's minimum over the rounds)
and the ranges are ``harness.py``'s. Printed per step: each variant's
estimate with its range and median, and ``scenario / replay`` with its range
(A with A, B with B).
"""

from __future__ import annotations

import argparse
import warnings

import harness
import plant_floor

DEFAULT_CONTROLLERS = ("quickstart", "morf_supply_drop_afdc", "morf_supply_drop_dl")


def scenario_run(name: str, step: float, duration: float):
    """A ``run() -> CPU s of each AdvanceTo`` of a bundled scenario (``run.simulate``)."""
    run, why = plant_floor.build_controller(name, step, duration)
    if run is None:
        raise SystemExit(f"controller_overhead: {name}: {why}")
    return lambda: harness.advance_pieces(run)


def replay_run(name: str, step: float, duration: float):
    """A ``run() -> CPU s of each AdvanceTo`` of the scenario's own replay."""
    (sc, table), _ = plant_floor.record_controller(name, step, duration)
    diagram, init, _ = plant_floor.build_replay(sc, table)
    return lambda: harness.advance_pieces(plant_floor.plant_run(diagram, init, duration))


def measure(steps, controllers, duration: float, reps: int, seed: int = 0) -> dict:
    """Per step: :func:`harness.measure` of every controller and its replay, each twice."""
    results: dict = {"duration": duration, "reps": reps, "steps": {}}
    for h in steps:
        runs = {}
        for name in controllers:
            for copy in ("A", "B"):
                runs[f"{name} {copy}"] = scenario_run(name, h, duration)
                runs[f"{name} replay {copy}"] = replay_run(name, h, duration)
        pairs = [(f"{n} {c}", f"{n} replay {c}") for n in controllers for c in ("A", "B")]
        first = controllers[0]
        m = harness.measure(runs, reps, seed=seed, pairs=pairs, again=(f"{first} B", f"{first} A"))
        row = {
            k: {"min": v["estimate"], "median": v["median"], "cpu": v["cpu_samples"]}
            for k, v in m["variants"].items()
        }
        for a, b in pairs:
            row[a]["ratio_to_replay"] = m["ratios"][f"{a} / {b}"]["ratio"]
            row[a]["ratio_to_replay_spread"] = m["ratios"][f"{a} / {b}"]
        results["steps"][f"{h * 1e3:.1f} ms"] = row
        results.setdefault("timing", {})[f"{h * 1e3:.1f} ms"] = m
    return results


def print_table(results: dict) -> None:
    first = next(iter(results["timing"].values()))
    print(
        f"{results['duration']:g} s simulated; "
        + harness.heading(first, "CPU s of the AdvanceTo calls")
        + "; A and B: the same scenario built and timed twice"
    )
    print(
        "| plant step | variant | estimate [range] | median | scenario / replay [range] | halves |"
    )
    print("|---|---|---|---|---|---|")
    for label, row in results["steps"].items():
        m = results["timing"][label]
        for k, r in row.items():
            s = r.get("ratio_to_replay_spread")
            ratio = f"**{harness.fmt_spread(s)}**" if s else ""
            print(
                f"| {label} | {k} | {harness.fmt_spread(m['variants'][k]['range'], 4)} | "
                f"{r['median']:.4f} | {ratio} | {harness.fmt_halves(s)} |"
            )
        aa = m["a_a"]
        a, b = aa["pair"]
        for how in harness.ESTIMATORS:
            print(
                f"| {label} | A/A: {a} / {b} (estimator {how}) | | | "
                f"{harness.fmt_spread(aa[how])} | {harness.fmt_halves(aa[how])} |"
            )


def main(argv=None) -> dict:
    from morf_drake.bench import write_json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=float, nargs="+", default=[0.004, 1 / 60])
    parser.add_argument("--controllers", nargs="+", default=list(DEFAULT_CONTROLLERS))
    parser.add_argument("--duration", type=float, default=2.0, help="simulated s per run")
    parser.add_argument("--reps", type=int, default=30, help="interleaved rounds")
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
