"""Choose the GummiArm's plant settings: saw at 0.3 Hz at several steps and compare.

For each plant setting (step, contact approximation, sampled outputs; default
:data:`SETTINGS`: 1, 2, 1/240, 4 and 1/120 ms, ``lagged`` and ``sap``, sampled
outputs off, and today's 2 ms ``lagged`` sampled) the arm saws for 10 s (SO(2) CPG at 0.3 Hz,
shoulder pitch = −0.5·o0/0.198, elbow = +0.5·o0/0.198, default co-contraction
0.5) and the forearm is then held for 3 s (two points, 5000 N/m each).
Printed: mean tracking error |target − q| over shoulder pitch and elbow before
and during the block (rad), the ratio, the CPU seconds and their ratio to
today's setting in the same run, and whether the free and the blocked
tracking errors stay within 5 % of the 1 ms run.

Usage: ``python benchmarks/bench_gummiarm_time_step.py [--settings 2:lagged:on 1/240:sap:off ...]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import time_step  # sibling benchmark script: the plant settings
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from morf_drake.robots.gummiarm import GUMMIARM_JOINT_NAMES, GummiArmOptions, add_gummiarm
from morf_drake.robots.perturbations import BodyHold, connect_spatial_forces
from morf_drake.systems.so2 import SO2Oscillator
from morf_drake.timing import hz_to_phi

Setting = time_step.Setting
TODAY = Setting(2e-3)
SETTINGS = (
    Setting(1e-3),
    TODAY,
    *(Setting(h, a, False) for h in (2e-3, 1 / 240, 4e-3, 1 / 120) for a in ("lagged", "sap")),
)
BLOCK = (10.0, 13.0)
JOINTS = [GUMMIARM_JOINT_NAMES.index(j) for j in ("shoulder_pitch", "elbow")]


def run(setting: Setting):
    builder = DiagramBuilder()
    options = GummiArmOptions(
        time_step=setting.step,
        contact_approximation=setting.approximation,
        use_sampled_output_ports=setting.sampled,
    )
    h = add_gummiarm(builder, options)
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
    cpu = time.process_time()
    sim.AdvanceTo(BLOCK[1])
    cpu = time.process_time() - cpu
    ctx = sim.get_context()
    t = log_q.FindLog(ctx).sample_times()
    q, target = log_q.FindLog(ctx).data().T, log_t.FindLog(ctx).data().T
    err = np.mean(np.abs(q[:, JOINTS] - target[:, JOINTS]), axis=1)
    free = (t >= BLOCK[0] - 2 / 0.3) & (t < BLOCK[0])
    held = (t >= BLOCK[0] + 0.5) & (t < BLOCK[1])
    return err[free].mean(), err[held].mean(), cpu


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--settings", nargs="*", type=Setting.parse, default=list(SETTINGS))
    args = parser.parse_args(argv)
    settings = list(dict.fromkeys([Setting(1e-3), TODAY, *args.settings]))
    print("| setting | err free | err blocked | ratio | CPU (s) | CPU / today | within 5 % |")
    print("|---|---|---|---|---|---|---|")
    ref = today = None
    for setting in settings:
        free, held, cpu = run(setting)
        ref = (free, held) if ref is None else ref
        today = cpu if setting == TODAY else today
        ok = abs(free / ref[0] - 1) <= 0.05 and abs(held / ref[1] - 1) <= 0.05
        ratio = f"{cpu / today:.2f}" if today else ""
        print(
            f"| {setting.label} | {free:.4f} | {held:.4f} | {held / free:.1f} | {cpu:.2f} | "
            f"{ratio} | {'yes' if ok else 'no'} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
