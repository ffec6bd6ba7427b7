"""Where each mechanism's φ sits on the robot's own error curve (E4, E5 diagnosis).

    python benchmarks/na_error_curves.py --preset e4 [--workers 2] [--duration 30]
    python benchmarks/na_error_curves.py --preset e5 [--workers 2] [--duration 20]

Runs the robot without adaptation (NA, no sensor noise) at a grid of fixed φ
and measures, over the last half of each run, from the true (noise-free)
joint angle of the fed-back BC joint:

* ``A_cmd``, ``A_sens``: half the peak-to-peak of the command and of the
  angle, per CPG cycle, averaged (rad);
* ``amp_err`` = A_cmd − A_sens: the Papers I/II tracking error a DL/DIL
  drives to its bias β, so a DIL's set point is φ*(β) where ``amp_err``
  first reaches β;
* ``fm_err``: mean |command(n − d) − angle(n)|, the sample-wise error (d: the
  robot's identified delay);
* ``lag``: phase of the angle behind its command at the CPG frequency (rad,
  from the complex Fourier coefficients over whole cycles); AFDC locks where
  this lag equals its Δφ (0.2π = 0.628 rad);
* ``v_peak``: the largest |joint velocity| (rad/s) against ``v_req`` = A_cmd·ω,
  the peak speed the sinusoidal command asks for, and the servo's no-load
  speed at the supply (``v_0``);
* ``CoT``, speed.

Then prints, per condition, φ*(β) for the biases given and the φ where the lag
reaches 0.2π, by linear interpolation between grid points.

Presets: ``e4``: the light and heavy sled legs and walking MORF at the E4
settings (amplitude error, BC / BC1), at full power and with the E4 current
cut; ``e5``: walking MORF (BC0) at 15.5 V and 12.8 V.
"""

from __future__ import annotations

import argparse
import math
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

PRESETS = {
    # (label, base scenario, overrides, phi grid)
    "e4": [
        (
            f"{robot} {power}",
            "sled_light_none",
            [
                f"robot.name={robot}",
                f"controller.tracking_error={{joints: [{joint}], form: amplitude}}",
                "perturbations.current="
                + ("[]" if power == "full" else f"[{{time: 0.0, reduction: {cut}}}]"),
            ],
            grid,
        )
        for robot, joint, cut, grid in [
            ("sled_light", "BC", 1.5, np.round(np.arange(0.16, 0.601, 0.04), 3)),
            ("sled_heavy", "BC", 1.5, np.round(np.arange(0.12, 0.601, 0.04), 3)),
            ("morf", "BC1", 1.05, np.round(np.arange(0.16, 0.601, 0.04), 3)),
        ]
        for power in ("full", "cut")
    ],
    "e5": [
        (
            f"morf {v} V",
            "morf_supply_drop_none",
            [
                "perturbations.supply=[]",
                f"robot.supply_voltage={v}",
                "controller.tracking_error={joints: [BC0], form: amplitude}",
            ],
            np.round(np.arange(0.16, 0.561, 0.04), 3),
        )
        for v in (15.5, 12.8)
    ],
}


def _fourier(t, y, f):
    return np.sum((y - y.mean()) * np.exp(-2j * math.pi * f * t))


def run_point(args) -> dict:
    label, base, overrides, phi, duration = args
    from morf_drake.build import build_scenario, forward_model_delay_steps
    from morf_drake.measures import cycle_amplitude, measure_frequency, upward_crossings
    from morf_drake.metrics import summarize
    from morf_drake.robots.servo import SERVO_SPECS
    from morf_drake.scenario import load_scenario
    from morf_drake.simulation import simulate

    sc = load_scenario(base, [*overrides, f"controller.phi0={phi}", f"duration={duration}"])
    built = build_scenario(sc)
    tab = simulate(built)
    s = summarize(tab, total_mass=built.robot.total_mass)
    joint = sc.controller.tracking_error.joints[0]
    t = np.asarray(tab["time"])
    m = t >= t[-1] - duration / 2
    o0 = np.asarray(tab["cpg_o0"])[m]
    starts = upward_crossings(t[m], o0, 0.0)
    f = measure_frequency(t[m], o0, 0.0)
    tgt, pos = np.asarray(tab[f"target_{joint}"]), np.asarray(tab[f"position_{joint}"])
    vel = np.asarray(tab[f"velocity_{joint}"])
    a_c, a_s = cycle_amplitude(t[m], tgt[m], starts), cycle_amplitude(t[m], pos[m], starts)
    d = forward_model_delay_steps(sc)
    shifted = np.concatenate([np.full(d, tgt[0]), tgt[: len(tgt) - d]]) if d else tgt
    whole = (t >= starts[0]) & (t < starts[-1]) if len(starts) >= 2 else m
    lag = float(np.angle(_fourier(t[whole], tgt[whole], f) / _fourier(t[whole], pos[whole], f)))
    servo = SERVO_SPECS["XM430-W350" if sc.robot.name == "morf" else "MX-106"]
    volt = float(np.asarray(tab["supply_voltage"])[m].mean())
    v0 = float(np.interp(volt, servo.voltages, servo.no_load_speeds_rpm)) * 2 * math.pi / 60
    return {
        "label": label,
        "phi": phi,
        "hz": f,
        "A_cmd": a_c,
        "A_sens": a_s,
        "amp_err": a_c - a_s,
        "fm_err": float(np.mean(np.abs(shifted[m] - pos[m]))),
        "lag": lag,
        "v_peak": float(np.max(np.abs(vel[m]))),
        "v_req": a_c * 2 * math.pi * f,
        "v_0": v0,
        "CoT": s.get("cost_of_transport", {}).get("value", float("nan")),
        "speed": s.get("mean_speed", {}).get("value", float("nan")),
    }


def crossing(x, y, level) -> float:
    """First x where y reaches ``level`` (linear interpolation), NaN if never."""
    for i in range(1, len(x)):
        if (y[i - 1] - level) * (y[i] - level) <= 0 and y[i] != y[i - 1]:
            return float(x[i - 1] + (level - y[i - 1]) * (x[i] - x[i - 1]) / (y[i] - y[i - 1]))
    return float("nan")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--preset", choices=sorted(PRESETS), required=True)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--duration", type=float, default=30.0, help="s per point")
    p.add_argument("--biases", type=float, nargs="+", default=None)
    p.add_argument("--only", default="", help="run only conditions whose label contains this")
    p.add_argument("--phi", type=float, nargs="+", default=None, help="φ grid (default: preset's)")
    args = p.parse_args(argv)
    biases = args.biases or ([0.05] if args.preset == "e4" else [0.008, 0.03])
    tasks = [
        (label, base, ov, float(phi), args.duration)
        for label, base, ov, grid in PRESETS[args.preset]
        if args.only in label
        for phi in (args.phi or grid)
    ]
    t0 = time.perf_counter()
    rows = []
    with ProcessPoolExecutor(args.workers) as ex:
        for r in ex.map(run_point, tasks):
            rows.append(r)
            print(f"done {r['label']} phi {r['phi']:.3f}", flush=True)
    cols = ["phi", "hz", "A_cmd", "A_sens", "amp_err", "fm_err", "lag", "v_peak", "v_req", "v_0"]
    cols += ["CoT", "speed"]
    for label in dict.fromkeys(r["label"] for r in rows):
        rs = [r for r in rows if r["label"] == label]
        print(f"\n## {label}")
        print(" ".join(f"{c:>8}" for c in cols))
        for r in rs:
            print(" ".join(f"{r[c]:8.4f}" for c in cols))
        x = np.array([r["phi"] for r in rs])
        e = np.array([r["amp_err"] for r in rs])
        lag = np.array([r["lag"] for r in rs])
        fm = np.array([r["fm_err"] for r in rs])
        for b in biases:
            print(f"phi*(amp_err = {b:g}) = {crossing(x, e, b):.3f}", end="; ")
            print(f"phi where fm_err = {b:g}: {crossing(x, fm, b):.3f}")
        print(f"phi where lag = 0.2 pi: {crossing(x, lag, 0.2 * math.pi):.3f}")
    print(f"\n{len(tasks)} runs of {args.duration:g} s in {time.perf_counter() - t0:.0f} s wall")


if __name__ == "__main__":
    main()
