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

Usage: ``python benchmarks/module_sensors.py [--repeats 2000] [--duration 4]``.
Figures depend on the machine's load; the script prints the cores and the load
average it saw, and CPU time (this process) beside wall time.
"""

from __future__ import annotations

import argparse
import os
import time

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


def _cast_costs(repeats: int) -> None:
    built = build_scenario(
        module_scenario(1.0),
        scenes="plate",
        sensing=ModuleSensing(),
        modules=("obstacle",),
        base_weights=designed_base_weights(),
    )
    ctx = built.diagram.CreateDefaultContext()
    built.robot.set_initial_state(ctx)
    plant, body, head = built.robot.plant, built.robot.body, built.sensors.head_sensor
    pc = plant.GetMyMutableContextFromRoot(ctx)
    hc = head.GetMyContextFromRoot(ctx)
    sg = built.robot.scene_graph
    z0 = plant.EvalBodyPoseInWorld(pc, body).translation()[2]
    for label, x in POSES.items():
        dz = 0.04 if x > 0.5 else 0.0
        plant.SetFreeBodyPose(pc, body, RigidTransform([x, 0.0, z0 + dz]))
        query = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(ctx))
        d, steps = head.trace(query)
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(repeats):
            head.trace(query)
        cast_us = (time.perf_counter() - t0) / repeats * 1e6
        cast_cpu = (time.process_time() - c0) / repeats * 1e6
        # Through the port, the plant state changed each time (pose update included).
        q = plant.GetPositions(pc)
        n = max(1, repeats // 4)
        t0, c0 = time.perf_counter(), time.process_time()
        for k in range(n):
            q[4] = x + 1e-7 * (k % 2)
            plant.SetPositions(pc, q)
            head.detection_output_port.Eval(hc)
        tick_us = (time.perf_counter() - t0) / n * 1e6
        tick_cpu = (time.process_time() - c0) / n * 1e6
        print(
            f"{label:17s}: distance {d:.4f} m in {steps} queries; cast {cast_us:6.1f} µs wall "
            f"({cast_cpu:5.1f} µs CPU); tick (state changed, port eval) {tick_us:6.1f} µs wall "
            f"({tick_cpu:5.1f} µs CPU)"
        )


def _rollout_cost(duration: float) -> None:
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
    simulate(built)  # warm up caches and imports
    spent.update(calls=0, cpu=0.0)
    t0, c0 = time.perf_counter(), time.process_time()
    simulate(built)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    ticks = duration / CONTROL_PERIOD
    print(
        f"roll-out {duration:g} s ({ticks:.0f} ticks): wall {wall:.2f} s, CPU {cpu:.2f} s; "
        f"{spent['calls'] / ticks:.2f} ray casts per tick, "
        f"{spent['cpu'] / ticks * 1e6:.0f} µs CPU per tick in them "
        f"({100 * spent['cpu'] / cpu:.1f} % of the roll-out's CPU)"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=2000)
    p.add_argument("--duration", type=float, default=4.0)
    args = p.parse_args()
    print(f"cores: {os.cpu_count()}, load average: {os.getloadavg()[0]:.1f}")
    _cast_costs(args.repeats)
    _rollout_cost(args.duration)


if __name__ == "__main__":
    main()
