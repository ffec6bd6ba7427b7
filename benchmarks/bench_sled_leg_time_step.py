"""Choose the sled legs' plant settings: walk at 0.5 Hz and sweep φ at several steps.

For each plant setting (step, contact approximation, sampled outputs; default
:data:`SETTINGS`: 1, 1/240, 4 and 1/120 ms, ``lagged`` and ``sap``, with
sampled outputs on and off at 4 ms and off otherwise) and each variant
(light, heavy) the leg
is driven by the SO(2) CPG (BC = A·o0/0.198 with A = bc_range/2, CF = −0.05 −
1.5·o1, FT = −0.3) on the sled for 10 s. Printed: forward speed over 2-10 s
(m/s), mean BC tracking error |target − q| (rad), the frequency-response knee
(φ where the BC amplitude falls below 90 % of the command, sweep 0.1-0.5 in
steps of 0.025, 3 s per point), the CPU seconds of the 10 s walk and their
ratio to today's 4 ms ``lagged`` sampled setting in the same run, with
whether speed and error stay within 5 % and the knee within 0.02 of the
1 ms ``lagged`` run.

Usage: ``python benchmarks/bench_sled_leg_time_step.py [--settings 4:lagged:on 1/240:sap:off ...]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import time_step  # sibling benchmark script: the plant settings
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, LogVectorOutput, MatrixGain

from morf_drake.measures import measure_amplitude
from morf_drake.robots.sled_leg import SledLegOptions, add_sled_leg
from morf_drake.systems.so2 import SO2Oscillator
from morf_drake.timing import hz_to_phi

Setting = time_step.Setting
SETTINGS = (
    Setting(1e-3),
    Setting(4e-3),
    Setting(4e-3, "lagged", False),
    Setting(4e-3, "sap", False),
    Setting(1 / 240, "lagged", False),
    Setting(1 / 240, "sap", False),
    Setting(1 / 120, "lagged", False),
    Setting(1 / 120, "sap", False),
)
PHIS = np.round(np.arange(0.1, 0.5001, 0.025), 4)
TOLERANCE = 0.05


def build(variant: str, setting: Setting):
    builder = DiagramBuilder()
    options = SledLegOptions(
        variant=variant,
        time_step=setting.step,
        contact_approximation=setting.approximation,
        use_sampled_output_ports=setting.sampled,
    )
    h = add_sled_leg(builder, options)
    cpg = builder.AddSystem(SO2Oscillator(phi=hz_to_phi(0.5)))
    a = h.bc_amplitude / 0.198
    gain = builder.AddSystem(MatrixGain(np.array([[a, 0.0], [0.0, -1.5], [0.0, 0.0]])))
    offset = builder.AddSystem(ConstantVectorSource(np.array([0.0, -0.05, -0.3])))
    targets = builder.AddSystem(Adder(2, 3))
    builder.Connect(cpg.cpg_output_port, gain.get_input_port())
    builder.Connect(gain.get_output_port(), targets.get_input_port(0))
    builder.Connect(offset.get_output_port(), targets.get_input_port(1))
    builder.Connect(targets.get_output_port(), h.joint_targets)
    logs = [
        LogVectorOutput(port, builder, 1 / 60)
        for port in (h.body_pose, h.joint_positions, targets.get_output_port())
    ]
    sim = Simulator(builder.Build())
    ctx = sim.get_mutable_context()
    pc = h.plant.GetMyMutableContextFromRoot(ctx)
    h.plant.GetJointByName("CF").set_angle(pc, -0.05)
    h.plant.GetJointByName("FT").set_angle(pc, -0.3)
    return sim, cpg, logs, ctx.Clone()


def run(sim, cpg, logs, initial, duration, phi=None):
    ctx = sim.get_mutable_context()
    ctx.SetTimeStateAndParametersFrom(initial)
    if phi is not None:
        cpg.set_phi(cpg.GetMyMutableContextFromRoot(ctx), phi)
    for log in logs:
        log.FindMutableLog(ctx).Clear()
    sim.Initialize()
    sim.AdvanceTo(duration)
    t = logs[0].FindLog(ctx).sample_times()
    return t, [log.FindLog(ctx).data().T for log in logs]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--settings", nargs="*", type=Setting.parse, default=list(SETTINGS))
    args = parser.parse_args(argv)
    settings = list(dict.fromkeys([Setting(1e-3), Setting(4e-3), *args.settings]))
    for variant in ("light", "heavy"):
        ref = None
        today = None
        print(f"\n{variant}:")
        print("| setting | speed (m/s) | BC err (rad) | knee φ | CPU (s) | CPU / today | within |")
        print("|---|---|---|---|---|---|---|")
        for setting in settings:
            sim, cpg, logs, initial = build(variant, setting)
            cpu = time.process_time()
            t, (pose, q, target) = run(sim, cpg, logs, initial, 10.0)
            cpu = time.process_time() - cpu
            i = np.searchsorted(t, 2.0)
            speed = (pose[-1, 4] - pose[i, 4]) / (t[-1] - t[i])
            err = np.mean(np.abs(q[i:, 0] - target[i:, 0]))
            ratios = []
            for phi in PHIS:
                t, (_, q, target) = run(sim, cpg, logs, initial, 3.0, phi)
                keep = t >= 1.5
                ratios.append(measure_amplitude(q[keep, 0]) / measure_amplitude(target[keep, 0]))
            ratios = np.array(ratios)
            k = int(np.nonzero(ratios < 0.9)[0][0])
            r0, r1 = ratios[k - 1], ratios[k]
            knee = PHIS[k - 1] + (r0 - 0.9) / (r0 - r1) * (PHIS[k] - PHIS[k - 1])
            if ref is None:
                ref = (speed, err, knee)
            if setting == Setting(4e-3):
                today = cpu
            ok = (
                abs(speed / ref[0] - 1) <= TOLERANCE
                and abs(err / ref[1] - 1) <= TOLERANCE
                and abs(knee - ref[2]) <= 0.02
            )
            ratio = f"{cpu / today:.2f}" if today else ""
            print(
                f"| {setting.label} | {speed:.4f} | {err:.4f} | {knee:.3f} | {cpu:.2f} | "
                f"{ratio} | {'yes' if ok else 'no'} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
