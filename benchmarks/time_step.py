"""Choose MORF's plant settings: walk an open-loop gait at several steps and contact settings.

A *setting* is a plant step, a discrete contact approximation (``lagged``,
``sap``, ``similar``) and whether the plant's output ports are sampled
(``use_sampled_output_ports``). For each setting (``--settings``, default
:data:`SETTINGS`: 1 ms, 1/240 s, 4 ms, 1/120 s, 8 ms and 1/90 s, each ``lagged`` and
``sap`` with sampled outputs off, beside the 1 ms reference and today's
default, both sampled) MORF walks for 10 s (body held by a
spring-damper during the first 1 s, metrics over the remaining 9 s) with the
reference learned base gait (``RL_job_base.json`` through SO(2) → RbfLayer →
MotorLayer, φ = 0.015π) when the reference folder is present, else with a
simple sinusoidal tripod gait (``--gait tripod`` forces it). Printed per
setting: walking distance (m), mean BC tracking error (rad, |target − q| at
60 Hz), cost of transport (SPEC 2.11, P = Σ|τ·ω| logged every plant step,
g = 9.82), the E2 knee (MORF on the stand, the CPG tripod gait replayed at
φ = 0.10 … 0.50, the φ where the BC0 amplitude falls below 90 % of its
target's, interpolated; ``--no-knee`` skips it), the CPU cost as a ratio to
today's default (4 ms ``lagged``, sampled) measured in the same run
(``--rounds`` interleaved rounds in a shuffled order, the minimum CPU seconds
of each setting's walks), and whether distance, BC error and CoT stay within
:data:`TOLERANCE` (5 %) and the knee within :data:`KNEE_TOLERANCE` (0.02 in
φ) of the 1 ms reference (``--reference``, default 1 ms ``lagged``). The
cheapest setting within tolerance is printed last.

``--rollouts`` checks the steps on learning roll-outs instead (what a plant
step for learning must pass): one 6 s base-walking roll-out per step with
the learning protocol (CPG warm-up, body held 1 s, statistics after 1.3 s)
for the reference base policy (when the reference folder is present, else
the task's initial weights) and a learned policy (``--policy``, default the
bundled ``base_walking_s1``); printed: distance and reward against the 1 ms
roll-out and whether both stay within ``--rollout-tolerance`` (2 %). The
roll-outs use the task's own plant settings unless ``--approximation`` /
``--sampled`` set them.

Usage: ``python benchmarks/time_step.py [--duration 10] [--gait auto|tripod]
[--settings 4:lagged:on 4.1667:sap:off ...] [--rounds 3] [--json OUT.json]
[--rollouts [--policy POLICY.json] [--approximation sap] [--sampled off]]``
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import random
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from morf_drake.layout import MORF_START_POSTURE, RIGHT_LEGS, TRIPOD_DELAYED_LEGS
from morf_drake.measures import measure_amplitude
from morf_drake.paths import reference_dir
from morf_drake.robots.morf import MorfOptions, add_morf
from morf_drake.robots.perturbations import connect_spatial_forces, hold_base
from morf_drake.timing import CONTROL_PERIOD

STEPS = (1e-3, 2e-3, 4e-3, 8e-3, 1 / 120, 1e-2, 1 / 90, 1 / 60)
G = 9.82
HOLD = 1.0
#: Relative tolerance of distance, BC tracking error and CoT against the 1 ms reference.
TOLERANCE = 0.05
#: Absolute tolerance of the E2 knee (φ, rad per controller step).
KNEE_TOLERANCE = 0.02
#: Tolerance of a learning roll-out's reward and distance against 1 ms (``--rollouts``).
ROLLOUT_TOLERANCE = 0.02
#: φ of the E2-knee sweep and the seconds per point (the last half measured).
KNEE_PHIS = tuple(np.round(np.arange(0.10, 0.5001, 0.025), 4))
KNEE_SECONDS = 3.0


@dataclasses.dataclass(frozen=True)
class Setting:
    """One plant setting: step (s), discrete contact approximation, sampled output ports."""

    step: float
    approximation: str = "lagged"
    sampled: bool = True

    @property
    def label(self) -> str:
        sampled = "sampled" if self.sampled else "unsampled"
        return f"{self.step * 1e3:.3f} ms {self.approximation} {sampled}"

    @classmethod
    def parse(cls, text: str) -> Setting:
        """``STEP_MS[:APPROX[:on|off]]``, e.g. ``4:sap:off``; a step of 1/240 s as ``1/240``."""
        parts = text.split(":")
        step = parts[0]
        h = 1.0 / float(step.split("/")[1]) if "/" in step else float(step) * 1e-3
        approx = parts[1] if len(parts) > 1 else "lagged"
        sampled = (parts[2] if len(parts) > 2 else "on") in ("on", "true", "yes")
        return cls(h, approx, sampled)

    @classmethod
    def parse_exact(cls, text: str) -> Setting:
        """``STEP_S:APPROX:on|off`` with the step in seconds (``repr`` of a float)."""
        step, approx, sampled = text.split(":")
        return cls(float(step), approx, sampled == "on")

    def options(self, **kwargs) -> MorfOptions:
        return MorfOptions(
            time_step=self.step,
            contact_approximation=self.approximation,
            use_sampled_output_ports=self.sampled,
            **kwargs,
        ).validate()


#: Today's default (the cost ratios' denominator) and the reference of the metrics.
TODAY = Setting(4e-3, "lagged", True)
REFERENCE = Setting(1e-3, "lagged", True)
SETTINGS = tuple(
    Setting(h, a, False)
    for h in (1e-3, 1 / 240, 4e-3, 1 / 120, 8e-3, 1 / 90)
    for a in ("lagged", "sap")
)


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


def build_walk(setting: Setting, duration: float, gait_name: str = "auto"):
    """(simulator, logs, robot, gait name) of one walk, built and not yet run."""
    builder = DiagramBuilder()
    robot = add_morf(builder, setting.options())
    targets = _reference_gait(builder) if gait_name != "tripod" else None
    gait = "reference learned base gait"
    if targets is None:
        targets, gait = _tripod_gait(builder, duration), "sinusoidal tripod"
    builder.Connect(targets, robot.joint_targets)
    hold = hold_base(builder, robot.plant, robot.body, 0.0, HOLD)
    connect_spatial_forces(builder, robot.plant, [hold.spatial_forces_output_port])
    logs = {
        "pose": LogVectorOutput(robot.body_pose, builder, CONTROL_PERIOD),
        "target": LogVectorOutput(targets, builder, CONTROL_PERIOD),
        "q": LogVectorOutput(robot.joint_positions, builder, CONTROL_PERIOD),
        "tau": LogVectorOutput(robot.joint_torques, builder, setting.step),
        "v": LogVectorOutput(robot.joint_velocities, builder, setting.step),
    }
    return Simulator(builder.Build()), logs, robot, gait


def walk(setting: Setting, duration: float, gait_name: str = "auto") -> dict:
    """Walk once: distance, BC error, CoT, the CPU seconds of ``AdvanceTo`` and the gait."""
    sim, logs, robot, gait = build_walk(setting, duration, gait_name)
    sim.Initialize()
    cpu = time.process_time()
    sim.AdvanceTo(duration)
    cpu = time.process_time() - cpu
    ctx = sim.get_context()

    def data(name):
        d = logs[name].FindLog(ctx)
        return d.sample_times(), d.data()

    tp, xp = data("pose")
    i = int(np.searchsorted(tp, HOLD))
    distance = float(xp[4, -1] - xp[4, i])
    speed = distance / (tp[-1] - tp[i])
    tt, xt = data("target")
    _, xq = data("q")
    m = min(xt.shape[1], xq.shape[1])
    k = tt[:m] >= HOLD
    bc_err = float(np.mean(np.abs(xt[0::3, :m][:, k] - xq[0::3, :m][:, k])))
    ts, xs = data("tau")
    _, xv = data("v")
    m = min(xs.shape[1], xv.shape[1])
    kp = ts[:m] >= HOLD
    power = np.sum(np.abs(xs[:, :m] * xv[:, :m]), axis=0)[kp].mean()
    cot = float(power / (robot.total_mass * G * speed)) if speed > 0 else math.inf
    return {"distance": distance, "bc_error": bc_err, "cot": cot, "cpu": cpu, "gait": gait}


def stand_knee(setting: Setting, phis=KNEE_PHIS, seconds: float = KNEE_SECONDS) -> float:
    """The E2 knee: the φ where MORF's BC0 amplitude on the stand falls below 90 % of its target's.

    The CPG tripod gait (``plant_floor.gait_targets``) replayed at each φ for
    ``seconds``; amplitudes over the last half; linear interpolation between
    the two φ around 0.9 (NaN when the ratio never falls below it).
    """
    import plant_floor  # sibling benchmark script (the CPG tripod's targets)

    ratios = []
    for phi in phis:
        times, q = plant_floor.gait_targets(seconds, float(phi))
        builder = DiagramBuilder()
        robot = add_morf(builder, setting.options(on_stand=True))
        src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(times, q)))
        builder.Connect(src.get_output_port(), robot.joint_targets)
        log = LogVectorOutput(robot.joint_positions, builder, CONTROL_PERIOD)
        sim = Simulator(builder.Build())
        sim.AdvanceTo(seconds)
        d = log.FindLog(sim.get_context())
        keep = d.sample_times() >= seconds / 2
        target = np.interp(d.sample_times()[keep], times, q[0])
        ratios.append(measure_amplitude(d.data()[0, keep]) / measure_amplitude(target))
    ratios = np.asarray(ratios)
    below = np.nonzero(ratios < 0.9)[0]
    if len(below) == 0 or below[0] == 0:
        return math.nan
    k = int(below[0])
    r0, r1 = ratios[k - 1], ratios[k]
    return float(phis[k - 1] + (r0 - 0.9) / (r0 - r1) * (phis[k] - phis[k - 1]))


def study(settings, duration: float, gait: str, rounds: int, knee: bool, seed: int = 0) -> dict:
    """Metrics of every setting (first walk), CPU minimum over ``rounds`` interleaved walks."""
    settings = list(dict.fromkeys([REFERENCE, TODAY, *settings]))
    rows = {s: walk(s, duration, gait) for s in settings}
    cpu = {s: [rows[s]["cpu"]] for s in settings}
    rng = random.Random(seed)
    for _ in range(rounds - 1):
        # The 1 ms reference's cost is not the question: it walks once.
        order = [s for s in settings if s != REFERENCE]
        rng.shuffle(order)
        for s in order:
            cpu[s].append(walk(s, duration, gait)["cpu"])
    knees: dict = {}
    if knee:
        # On the stand nothing touches: the contact approximation and the sampling
        # cannot change the motion. The knee is swept once per step, and once more
        # with `sap` at today's step to show it.
        by_step: dict = {}
        for s in settings:
            if s.step not in by_step:
                by_step[s.step] = stand_knee(Setting(s.step))
            knees[s] = by_step[s.step]
        check = Setting(TODAY.step, "sap", False)
        knees["sap check"] = (stand_knee(check), by_step[TODAY.step])
    base = min(cpu[TODAY])
    ref = rows[REFERENCE]
    out = []
    for s in settings:
        r = dict(rows[s])
        r.update(setting=dataclasses.asdict(s), label=s.label, cpu_min=min(cpu[s]))
        r["cpu_ratio"] = min(cpu[s]) / base
        r["cpu_ratio_median"] = float(np.median(cpu[s]) / np.median(cpu[TODAY]))
        r["cpu_samples"] = cpu[s]
        r["rel"] = {k: r[k] / ref[k] - 1 for k in ("distance", "bc_error", "cot")}
        r["knee"] = knees.get(s, math.nan)
        r["knee_diff"] = r["knee"] - knees.get(REFERENCE, math.nan) if knee else math.nan
        ok = all(abs(v) <= TOLERANCE for v in r["rel"].values())
        if knee:
            ok = ok and abs(r["knee_diff"]) <= KNEE_TOLERANCE
        r["within"] = bool(ok)
        out.append(r)
    return {
        "duration": duration,
        "gait": ref["gait"],
        "rounds": rounds,
        "reference": REFERENCE.label,
        "today": TODAY.label,
        "tolerance": TOLERANCE,
        "knee_tolerance": KNEE_TOLERANCE,
        "rows": out,
        "knee_sap_check": knees.get("sap check"),
    }


def print_study(res: dict) -> None:
    print(
        f"MORF, {res['gait']}, {res['duration']:g} s (hold {HOLD:g} s); reference "
        f"{res['reference']}; CPU: minimum of {res['rounds']} interleaved walks, ratio to "
        f"{res['today']} (today's default) in the same run"
    )
    print(
        "| setting | distance (m) | vs ref | BC error (rad) | vs ref | CoT | vs ref | "
        "E2 knee φ | vs ref | CPU (s) | CPU / today (min, median) | within |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in res["rows"]:
        rel = r["rel"]
        print(
            f"| {r['label']} | {r['distance']:.4f} | {100 * rel['distance']:+.1f} % | "
            f"{r['bc_error']:.4f} | {100 * rel['bc_error']:+.1f} % | {r['cot']:.3f} | "
            f"{100 * rel['cot']:+.1f} % | {r['knee']:.3f} | {r['knee_diff']:+.3f} | "
            f"{r['cpu_min']:.2f} | {r['cpu_ratio']:.2f}, {r['cpu_ratio_median']:.2f} | "
            f"{'yes' if r['within'] else 'no'} |"
        )
    if res.get("knee_sap_check"):
        sap, lagged = res["knee_sap_check"]
        print(f"E2 knee at {TODAY.step * 1e3:g} ms: sap unsampled {sap:.4f}, lagged {lagged:.4f}")
    ok = [r for r in res["rows"] if r["within"]]
    if ok:
        best = min(ok, key=lambda r: r["cpu_ratio"])
        print(
            f"cheapest setting within {TOLERANCE:.0%} (knee {KNEE_TOLERANCE}) of the reference: "
            f"{best['label']} (CPU {best['cpu_ratio']:.2f} x today's)"
        )


def _setting_text(s: Setting) -> str:
    return f"{s.step!r}:{s.approximation}:{'on' if s.sampled else 'off'}"


def count_instructions(settings, duration: float, gait: str, jobs: int = 2) -> dict:
    """{setting label: instructions inside ``AdvanceTo``} of one walk per setting (callgrind).

    Each walk runs in a subprocess under ``valgrind --tool=callgrind`` with
    the instrumentation switched on after the build (``callgrind_control``),
    counting only ``Simulator::AdvanceTo``: deterministic and independent of
    the machine's load (``plant_floor``'s command line).
    """
    import concurrent.futures
    import subprocess
    import sys
    import tempfile

    import plant_floor  # sibling benchmark script (the callgrind command line)

    settings = list(dict.fromkeys([TODAY, *settings]))
    with tempfile.TemporaryDirectory() as folder:

        def count(item):
            i, s = item
            cg = Path(folder) / f"callgrind {i}.out"
            cmd = plant_floor.callgrind_command(cg)
            cmd.insert(2, "--instr-atstart=no")
            cmd += [sys.executable, str(Path(__file__).resolve()), "--callgrind-worker"]
            cmd += [_setting_text(s), "--duration", repr(duration), "--gait", gait]
            env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
            done = subprocess.run(cmd, capture_output=True, text=True, check=False, env=env)
            if done.returncode != 0 or not cg.exists():
                tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
                raise RuntimeError(f"callgrind walk of {s.label} failed: {tail}")
            return s.label, plant_floor.callgrind_total(cg)

        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            return dict(pool.map(count, enumerate(settings)))


def callgrind_worker(setting: Setting, duration: float, gait: str) -> None:
    """Build one walk, switch callgrind's instrumentation on, advance (under callgrind)."""
    import subprocess

    sim, _, _, _ = build_walk(setting, duration, gait)
    sim.Initialize()
    for _ in range(20):  # callgrind_control can miss a process on a loaded machine
        done = subprocess.run(
            ["callgrind_control", "-i", "on", str(os.getpid())], capture_output=True, check=False
        )
        if done.returncode == 0:
            break
        time.sleep(1.0)
    else:
        raise SystemExit("callgrind_control could not switch the instrumentation on")
    sim.AdvanceTo(duration)


def reference_theta(task) -> tuple[np.ndarray, str]:
    """θ (indirect) of the reference base policy, else of ``task``'s initial weights."""
    from morf_drake.policy.files import read_reference_job

    ref = reference_dir()
    path = ref / "cpg_rbfn_framework" / "RL_job_base.json" if ref else None
    if path is not None and path.is_file():
        return read_reference_job(path).base_weights.ravel(), "reference base policy"
    return np.asarray(task.initial.weights).ravel(), "initial weights (no reference folder)"


def rollout_step_check(
    theta, what: str, steps=STEPS, plant: tuple[str, ...] = (), tolerance=ROLLOUT_TOLERANCE
) -> list[dict]:
    """One base-walking learning roll-out of ``theta`` per plant step; distance, reward vs 1 ms.

    ``plant``: extra ``robot.plant.X=v`` overrides (the contact approximation,
    the output sampling) applied at every step.
    """
    from morf_drake.learning.encodings import Encoding
    from morf_drake.learning.rollout import rollout_task, run_rollout
    from morf_drake.learning.task import load_task, rollout_scenario
    from morf_drake.scenario import dump_scenario

    rows = []
    print(f"plant step check, {what}, one 6 s roll-out each (reward: base_walking) {plant}")
    print(
        f"{'step (ms)':>9} {'distance (m)':>12} {'reward':>8} {'d vs 1 ms':>10} "
        f"{'R vs 1 ms':>10} {'within':>7} {'CPU (s)':>8}"
    )
    for step in steps:
        sets = [f"robot.time_step={step!r}", *plant]
        task = load_task("base_walking", [f"rollout.set=[{', '.join(sets)}]"])
        sc = dump_scenario(rollout_scenario(task))
        cpu = time.process_time()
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
        cpu = time.process_time() - cpu
        rows.append({"step": step, "distance": r["distance"], "reward": r["reward"], "cpu": cpu})
        d0, r0 = rows[0]["distance"], rows[0]["reward"]
        dd, dr = r["distance"] / d0 - 1, r["reward"] / r0 - 1
        ok = abs(dd) <= tolerance and abs(dr) <= tolerance
        rows[-1]["within"] = ok
        print(
            f"{step * 1e3:9.2f} {r['distance']:12.4f} {r['reward']:8.4f} "
            f"{100 * dd:+9.1f}% {100 * dr:+9.1f}% {'yes' if ok else 'no':>7} {cpu:8.2f}",
            flush=True,
        )
    return rows


def _rollout_checks(policy: str, plant: tuple[str, ...], tolerance: float) -> None:
    from importlib import resources

    from morf_drake.learning.task import load_task
    from morf_drake.policy.files import read_policy

    theta, what = reference_theta(load_task("base_walking"))
    path = policy or resources.files("morf_drake.learning.policies") / "base_walking_s1.json"
    learned = read_policy(path).base_weights.ravel()
    steps = (1e-3, 4e-3, 1 / 240, 1 / 120, 8e-3, 1 / 90, 1e-2, 1 / 60)
    rows = rollout_step_check(theta, what, steps, plant, tolerance)
    rows += rollout_step_check(learned, f"policy {path}", steps, plant, tolerance)
    both = [s for s in steps if all(r["within"] for r in rows if r["step"] == s)]
    print(
        f"steps within {tolerance:.0%} of 1 ms on distance and reward for both policies: "
        f"{', '.join(f'{s * 1e3:.2f}' for s in both)} ms; the largest: {max(both) * 1e3:.2f} ms"
    )


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--gait", choices=("auto", "tripod"), default="auto")
    parser.add_argument(
        "--settings",
        nargs="*",
        type=Setting.parse,
        default=list(SETTINGS),
        help="STEP_MS[:APPROX[:on|off]] (a step as 1/N is N Hz)",
    )
    parser.add_argument("--rounds", type=int, default=3, help="interleaved walks per setting")
    parser.add_argument("--no-knee", action="store_true", help="skip the E2 knee sweeps")
    parser.add_argument("--json", default="", help="write the figures to this JSON file")
    parser.add_argument("--rollouts", action="store_true", help="check learning roll-outs")
    parser.add_argument("--policy", default="", help="learned (indirect) policy for --rollouts")
    parser.add_argument("--approximation", default="", help="--rollouts: contact approximation")
    parser.add_argument("--sampled", choices=("", "on", "off"), default="", help="--rollouts")
    parser.add_argument("--rollout-tolerance", type=float, default=ROLLOUT_TOLERANCE)
    parser.add_argument(
        "--instructions",
        action="store_true",
        help="count the instructions inside AdvanceTo of one walk per setting (callgrind)",
    )
    parser.add_argument("--instructions-jobs", type=int, default=2)
    parser.add_argument("--callgrind-worker", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.callgrind_worker:
        callgrind_worker(Setting.parse_exact(args.callgrind_worker), args.duration, args.gait)
        return
    if args.instructions:
        jobs = args.instructions_jobs
        counts = count_instructions(args.settings, args.duration, args.gait, jobs)
        base = counts[TODAY.label]
        print(f"instructions inside AdvanceTo, {args.duration:g} s walk ({args.gait} gait)")
        print("| setting | instructions (G) | / today |")
        print("|---|---|---|")
        for label, n in counts.items():
            print(f"| {label} | {n / 1e9:.3f} | {n / base:.3f} |")
        if args.json:
            Path(args.json).write_text(json.dumps(counts, indent=1) + "\n", encoding="utf-8")
        return
    if args.rollouts:
        plant = []
        if args.approximation:
            plant.append(f"robot.plant.discrete_contact_approximation={args.approximation}")
        if args.sampled:
            plant.append(f"robot.plant.use_sampled_output_ports={args.sampled == 'on'}")
        _rollout_checks(args.policy, tuple(plant), args.rollout_tolerance)
        return
    res = study(args.settings, args.duration, args.gait, args.rounds, not args.no_knee)
    print_study(res)
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
