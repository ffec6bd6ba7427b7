"""Choose MORF's plant time step: walk an open-loop gait at several steps and compare.

For each plant step (1, 2, 4, 8, 8.33, 10, 11.1, 16.7 ms) MORF walks for 10 s (body held by a
spring-damper during the first 1 s, metrics over the remaining 9 s) with the
reference learned base gait (``RL_job_base.json`` through SO(2) → RbfLayer →
MotorLayer, φ = 0.015π) when the reference folder is present, else with a
simple sinusoidal tripod gait. Printed per step: forward speed (m/s), mean
BC tracking error (rad, |target − q| at 60 Hz), cost of transport (SPEC 2.11,
P = Σ|τ·ω| logged every plant step, g = 9.82), real-time factor, and whether
speed, error and CoT stay within 5 % of the 1 ms run. The default step is the
largest that does.

``--rollouts`` checks the steps on learning roll-outs instead (what a plant
step for learning must pass): one 6 s base-walking roll-out per step with
the learning protocol (CPG warm-up, body held 1 s, statistics after 1.3 s)
for the reference base policy (when the reference folder is present, else
the task's initial weights) and a learned policy (``--policy``, default the
bundled ``base_walking_s1``); printed: distance and reward against the 1 ms
roll-out and whether both stay within 5 %.

Usage: ``python benchmarks/time_step.py [--duration 10] [--gait auto|tripod]
[--rollouts [--policy POLICY.json]]``
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from morf_drake.layout import MORF_START_POSTURE, RIGHT_LEGS, TRIPOD_DELAYED_LEGS
from morf_drake.paths import reference_dir
from morf_drake.robots.morf import MorfOptions, add_morf
from morf_drake.robots.perturbations import connect_spatial_forces, hold_base
from morf_drake.timing import CONTROL_PERIOD

STEPS = (1e-3, 2e-3, 4e-3, 8e-3, 1 / 120, 1e-2, 1 / 90, 1 / 60)
G = 9.82
HOLD = 1.0
TOLERANCE = 0.05


def _reference_gait(builder):
    from morf_drake.policy.files import read_reference_job
    from morf_drake.systems.cpg_rbf import add_cpg_rbf
    from morf_drake.systems.so2 import SO2Oscillator

    ref = reference_dir()
    path = ref / "cpg_rbfn_framework" / "RL_job_base.json" if ref else None
    if path is None or not path.exists():
        return None
    weights = read_reference_job(path).base_weights
    cpg = builder.AddSystem(SO2Oscillator(phi=0.015 * math.pi))
    _, motor = add_cpg_rbf(builder, cpg.cpg_output_port, weights)
    return motor.GetOutputPort("joint_targets")


def _tripod_gait(builder, duration, freq=0.45):
    """Sinusoidal tripod at 60 Hz: BC ±0.3 rad, CF lifted in swing (plant joint angles)."""
    n = int(duration / CONTROL_PERIOD) + 2
    t = np.arange(n) * CONTROL_PERIOD
    q = np.tile(np.asarray(MORF_START_POSTURE)[:, None], (6, n))
    for leg in range(6):
        theta = 2 * math.pi * freq * t + (math.pi if leg in TRIPOD_DELAYED_LEGS else 0.0)
        bc = 0.3 * np.sin(theta)  # positive = foot backward (motor-layer convention)
        q[3 * leg] = -bc if leg in RIGHT_LEGS else bc
        q[3 * leg + 1] += 0.3 * np.maximum(0.0, -np.cos(theta))  # lift while swinging
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(t, q)))
    return src.get_output_port()


def walk(time_step: float, duration: float, gait_name: str = "auto") -> dict:
    builder = DiagramBuilder()
    robot = add_morf(builder, MorfOptions(time_step=time_step))
    targets = _reference_gait(builder) if gait_name != "tripod" else None
    gait = "reference learned base gait"
    if targets is None:
        targets, gait = _tripod_gait(builder, duration), "sinusoidal tripod (no reference)"
    builder.Connect(targets, robot.joint_targets)
    hold = hold_base(builder, robot.plant, robot.body, 0.0, HOLD)
    connect_spatial_forces(builder, robot.plant, [hold.spatial_forces_output_port])
    pose = LogVectorOutput(robot.body_pose, builder, CONTROL_PERIOD)
    tgt = LogVectorOutput(targets, builder, CONTROL_PERIOD)
    q = LogVectorOutput(robot.joint_positions, builder, CONTROL_PERIOD)
    tau = LogVectorOutput(robot.joint_torques, builder, time_step)
    v = LogVectorOutput(robot.joint_velocities, builder, time_step)
    sim = Simulator(builder.Build())
    sim.Initialize()
    wall = time.perf_counter()
    sim.AdvanceTo(duration)
    wall = time.perf_counter() - wall
    ctx = sim.get_context()

    def data(log):
        d = log.FindLog(ctx)
        return d.sample_times(), d.data()

    tp, xp = data(pose)
    i = int(np.searchsorted(tp, HOLD))
    speed = (xp[4, -1] - xp[4, i]) / (tp[-1] - tp[i])
    tt, xt = data(tgt)
    _, xq = data(q)
    m = min(xt.shape[1], xq.shape[1])
    k = tt[:m] >= HOLD
    bc_err = float(np.mean(np.abs(xt[0::3, :m][:, k] - xq[0::3, :m][:, k])))
    ts, xs = data(tau)
    _, xv = data(v)
    m = min(xs.shape[1], xv.shape[1])
    kp = ts[:m] >= HOLD
    power = np.sum(np.abs(xs[:, :m] * xv[:, :m]), axis=0)[kp].mean()
    cot = power / (robot.total_mass * G * speed) if speed > 0 else math.inf
    return {
        "step": time_step,
        "speed": speed,
        "bc_error": bc_err,
        "cot": cot,
        "rtf": duration / wall,
        "gait": gait,
    }


def reference_theta(task) -> tuple[np.ndarray, str]:
    """θ (indirect) of the reference base policy, else of ``task``'s initial weights."""
    from morf_drake.policy.files import read_reference_job

    ref = reference_dir()
    path = ref / "cpg_rbfn_framework" / "RL_job_base.json" if ref else None
    if path is not None and path.is_file():
        return read_reference_job(path).base_weights.ravel(), "reference base policy"
    return np.asarray(task.initial.weights).ravel(), "initial weights (no reference folder)"


def rollout_step_check(theta, what: str, steps=STEPS) -> list[dict]:
    """One base-walking learning roll-out of ``theta`` per plant step; distance, reward vs 1 ms."""
    from morf_drake.learning.encodings import Encoding
    from morf_drake.learning.rollout import rollout_task, run_rollout
    from morf_drake.learning.task import load_task, rollout_scenario
    from morf_drake.scenario import dump_scenario

    rows = []
    print(f"plant step check, {what}, one 6 s roll-out each (reward: base_walking)")
    print(
        f"{'step (ms)':>9} {'distance (m)':>12} {'reward':>8} {'d vs 1 ms':>10} "
        f"{'R vs 1 ms':>10} {'within 5 %':>10}"
    )
    for step in steps:
        task = load_task("base_walking", [f"rollout.set=[robot.time_step={step!r}]"])
        sc = dump_scenario(rollout_scenario(task))
        r = run_rollout(
            rollout_task(
                sc,
                Encoding("indirect"),
                theta,
                "base_walking",
                task.reward.settings(),
                task_seed=task.seed,
                iteration=0,
                index=0,
            )
        )
        rows.append({"step": step, "distance": r["distance"], "reward": r["reward"]})
        d0, r0 = rows[0]["distance"], rows[0]["reward"]
        dd, dr = r["distance"] / d0 - 1, r["reward"] / r0 - 1
        ok = abs(dd) <= TOLERANCE and abs(dr) <= TOLERANCE
        rows[-1]["within"] = ok
        print(
            f"{step * 1e3:9.2f} {r['distance']:12.4f} {r['reward']:8.4f} "
            f"{100 * dd:+9.1f}% {100 * dr:+9.1f}% {'yes' if ok else 'no':>10}",
            flush=True,
        )
    return rows


def _rollout_checks(policy: str) -> None:
    from importlib import resources

    from morf_drake.learning.task import load_task
    from morf_drake.policy.files import read_policy

    theta, what = reference_theta(load_task("base_walking"))
    path = policy or resources.files("morf_drake.learning.policies") / "base_walking_s1.json"
    learned = read_policy(path).base_weights.ravel()
    rows = rollout_step_check(theta, what) + rollout_step_check(learned, f"policy {path}")
    both = [s for s in STEPS if all(r["within"] for r in rows if r["step"] == s)]
    print(
        f"steps within {TOLERANCE:.0%} of 1 ms on distance and reward for both policies: "
        f"{', '.join(f'{s * 1e3:.2f}' for s in both)} ms"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--gait", choices=("auto", "tripod"), default="auto")
    parser.add_argument("--rollouts", action="store_true", help="check learning roll-outs")
    parser.add_argument("--policy", default="", help="learned (indirect) policy for --rollouts")
    args = parser.parse_args()
    if args.rollouts:
        _rollout_checks(args.policy)
        return
    rows = [walk(h, args.duration, args.gait) for h in STEPS]
    ref = rows[0]
    print(f"MORF, {rows[0]['gait']}, {args.duration:g} s (hold {HOLD:g} s)")
    print("| step (ms) | speed (m/s) | BC error (rad) | CoT | real-time factor | within 5 % |")
    print("|---|---|---|---|---|---|")
    best = ref["step"]
    for r in rows:
        ok = all(
            abs(r[key] - ref[key]) <= TOLERANCE * abs(ref[key])
            for key in ("speed", "bc_error", "cot")
        )
        if ok and r["step"] > best:
            best = r["step"]
        print(
            f"| {r['step'] * 1e3:.2f} | {r['speed']:.4f} | {r['bc_error']:.4f} | "
            f"{r['cot']:.3f} | {r['rtf']:.1f} | {'yes' if ok else 'no'} |"
        )
    print(f"largest step within {TOLERANCE:.0%} of the 1 ms run: {best * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
