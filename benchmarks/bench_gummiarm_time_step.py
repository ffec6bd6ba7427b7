"""Choose the GummiArm's plant time step: saw at 0.3 Hz at several steps and compare.

For each plant step (1, 2, 4 ms) the arm saws for 10 s (SO(2) CPG at 0.3 Hz,
shoulder pitch = −0.5·o0/0.198, elbow = +0.5·o0/0.198, default co-contraction
0.5) and the forearm is then held for 3 s (two points, 5000 N/m each).
Printed: mean tracking error |target − q| over shoulder pitch and elbow before
and during the block (rad), the ratio, the real-time factor, and whether the
free tracking error stays within 5 % of the 1 ms run.

Usage: ``python benchmarks/bench_gummiarm_time_step.py``
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from morf_drake.robots.gummiarm import GUMMIARM_JOINT_NAMES, GummiArmOptions, add_gummiarm
from morf_drake.robots.perturbations import BodyHold, connect_spatial_forces
from morf_drake.systems.so2 import SO2Oscillator
from morf_drake.timing import hz_to_phi

STEPS = (1e-3, 2e-3, 4e-3)
BLOCK = (10.0, 13.0)
JOINTS = [GUMMIARM_JOINT_NAMES.index(j) for j in ("shoulder_pitch", "elbow")]


def run(time_step: float):
    builder = DiagramBuilder()
    h = add_gummiarm(builder, GummiArmOptions(time_step=time_step))
    cpg = builder.AddSystem(SO2Oscillator(phi=hz_to_phi(0.3)))
    gain = np.zeros((7, 2))
    gain[JOINTS[0], 0], gain[JOINTS[1], 0] = -0.5 / 0.198, 0.5 / 0.198
    pattern = builder.AddSystem(MatrixGain(gain))
    builder.Connect(cpg.cpg_output_port, pattern.get_input_port())
    builder.Connect(pattern.get_output_port(), h.joint_targets)
    holds = [
        BodyHold.connect(
            builder, h.plant, h.forearm_body, *BLOCK, point_in_body=p,
            stiffness=5000.0, damping=30.0,
        )
        for p in ((0.0, 0.0, 0.0), (0.0795, 0.0, -0.04))
    ]  # fmt: skip
    connect_spatial_forces(builder, h.plant, [x.spatial_forces_output_port for x in holds])
    log_q = LogVectorOutput(h.joint_positions, builder, 1 / 60)
    log_t = LogVectorOutput(pattern.get_output_port(), builder, 1 / 60)
    sim = Simulator(builder.Build())
    wall = time.perf_counter()
    sim.AdvanceTo(BLOCK[1])
    rtf = BLOCK[1] / (time.perf_counter() - wall)
    ctx = sim.get_context()
    t = log_q.FindLog(ctx).sample_times()
    q, target = log_q.FindLog(ctx).data().T, log_t.FindLog(ctx).data().T
    err = np.mean(np.abs(q[:, JOINTS] - target[:, JOINTS]), axis=1)
    free = (t >= BLOCK[0] - 2 / 0.3) & (t < BLOCK[0])
    held = (t >= BLOCK[0] + 0.5) & (t < BLOCK[1])
    return err[free].mean(), err[held].mean(), rtf


def main():
    print("step(ms)  err free  err blocked  ratio   RTF  within 5 %")
    ref = None
    for step in STEPS:
        free, held, rtf = run(step)
        ref = free if ref is None else ref
        ok = abs(free / ref - 1) <= 0.05
        print(
            f"{step * 1e3:8.2f}  {free:8.4f}  {held:11.4f}  {held / free:5.1f}  {rtf:4.1f}  "
            f"{'yes' if ok else 'no'}"
        )


if __name__ == "__main__":
    main()
