"""Cost of the module sensors per 60 Hz controller tick (the head ray cast above all).

Prints, for MORF in the 0.04 m plate environment:

* the head distance sensor's ray cast (sphere tracing on SceneGraph's
  ``ComputeSignedDistanceToPoint``) on a fixed QueryObject, in µs per call
  and signed-distance queries per cast, at poses along the approach to the
  plate (flat ground ahead, plate edge in view, over the plate);
* the same through the output port after the plant state changed (the
  SceneGraph pose update included), as a controller tick sees it;
* in a walking roll-out towards the plate: ray casts per tick and the CPU
  time they take, against the roll-out's CPU time.

Usage: ``python benchmarks/module_sensors.py [--repeats 500] [--rounds 5] [--duration 4]``.
CPU time of this process, in ``--rounds`` interleaved rounds (``--repeats``
calls a sample), estimates and ranges from ``harness.py``; the script prints
the cores and the load average it saw.
"""

from __future__ import annotations

import argparse
import os
import time

import harness
from pydrake.math import RigidTransform

from morf_drake.build import build_scenario
from morf_drake.build_modules import ModuleSensing, module_scenario
from morf_drake.policy.designed_gait import designed_base_weights
from morf_drake.simulation import simulate
from morf_drake.systems.module_sensors import MORF_HEAD_SENSOR_MOUNT
from morf_drake.timing import CONTROL_PERIOD

#: Body x positions (m) along the approach: ground ahead, edge in view, on the plate.
POSES = {
    "flat ground": 0.0,
    "plate edge ahead": 0.5 - 0.03 - MORF_HEAD_SENSOR_MOUNT[0],
    "over plate": 0.8,
}


def _cast_variants(repeats: int) -> tuple[dict, dict]:
    """({variant: run() -> CPU s per call}, {pose: (distance, queries)}): per pose, the
    ray cast on a fixed QueryObject, and the port read after a state change."""
    built = build_scenario(
        module_scenario(1.0),
        scenes="plate",
        sensing=ModuleSensing(),
        modules=("obstacle",),
        base_weights=designed_base_weights(),
    )
    plant, body, head = built.robot.plant, built.robot.body, built.sensors.head_sensor
    sg = built.robot.scene_graph
    variants, found = {}, {}
    n = max(1, repeats // 4)  # port reads per sample
    for label, x in POSES.items():
        ctx = built.diagram.CreateDefaultContext()  # one per pose: its own plant state
        built.robot.set_initial_state(ctx)
        pc = plant.GetMyMutableContextFromRoot(ctx)
        hc = head.GetMyContextFromRoot(ctx)
        z0 = plant.EvalBodyPoseInWorld(pc, body).translation()[2]
        dz = 0.04 if x > 0.5 else 0.0
        plant.SetFreeBodyPose(pc, body, RigidTransform([x, 0.0, z0 + dz]))
        query = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(ctx))
        found[label] = head.trace(query)

        def cast(query=query) -> float:
            return harness.cpu_seconds(lambda: [head.trace(query) for _ in range(repeats)])

        q = plant.GetPositions(pc)

        def tick(pc=pc, hc=hc, q=q, x=x) -> float:
            def ticks():
                for k in range(n):
                    q[4] = x + 1e-7 * (k % 2)
                    plant.SetPositions(pc, q)
                    head.detection_output_port.Eval(hc)

            return harness.cpu_seconds(ticks) * repeats / n  # per `repeats` calls

        variants[f"cast: {label}"] = cast
        variants[f"tick: {label}"] = tick
    return variants, found


def _cast_costs(repeats: int, rounds: int) -> dict:
    variants, found = _cast_variants(repeats)
    for label, (d, steps) in found.items():
        print(f"{label:17s}: distance {d:.4f} m in {steps} queries")
    m = harness.measure(variants, rounds)
    print(
        "cast: the ray cast on a fixed QueryObject; tick: the state changed, the port read "
        "(the SceneGraph pose update included); CPU µs per call"
    )
    harness.print_table(m, unit="µs per call", scale=1e6 / repeats, digits=1)
    return m


def _rollout_cost(duration: float, rounds: int) -> dict:
    """Time spent in the head sensor's ray casts during a walking roll-out towards the plate."""
    built = build_scenario(
        module_scenario(duration),
        scenes="plate",
        sensing=ModuleSensing(),
        modules=("obstacle",),
        base_weights=designed_base_weights(),
    )
    head = built.sensors.head_sensor
    spent = {"calls": 0, "cpu": 0.0}
    trace = head.trace

    def timed(query):
        c0 = time.process_time()
        out = trace(query)
        spent["cpu"] += time.process_time() - c0
        spent["calls"] += 1
        return out

    head.trace = timed  # this instance only

    def rollout() -> list[float]:
        """CPU s of one roll-out in two pieces: inside the ray casts, the rest."""
        spent.update(calls=0, cpu=0.0)
        cpu = harness.cpu_seconds(lambda: simulate(built))
        return [spent["cpu"], cpu - spent["cpu"]]

    m = harness.measure({"roll-out": rollout}, rounds)  # the warm-up fills caches, imports
    casts, rest = (min(col) for col in zip(*m["variants"]["roll-out"]["pieces"], strict=True))
    ticks = duration / CONTROL_PERIOD
    print(
        f"roll-out {duration:g} s ({ticks:.0f} ticks), CPU (each piece's minimum over "
        f"{rounds} rounds): {casts + rest:.2f} s; {spent['calls'] / ticks:.2f} ray casts per "
        f"tick, {casts / ticks * 1e6:.0f} µs CPU per tick in them "
        f"({100 * casts / (casts + rest):.1f} % of the roll-out's CPU)"
    )
    return m


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=500, help="calls per timed sample")
    p.add_argument("--rounds", type=int, default=5, help="interleaved rounds")
    p.add_argument("--duration", type=float, default=4.0)
    args = p.parse_args(argv)
    if args.repeats < 1 or args.rounds < 1:
        p.error("--repeats and --rounds must be >= 1")
    print(f"cores: {os.cpu_count()}, load average: {os.getloadavg()[0]:.1f}")
    _cast_costs(args.repeats, args.rounds)
    _rollout_cost(args.duration, args.rounds)


if __name__ == "__main__":
    main()
