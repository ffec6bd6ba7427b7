"""What the DIL reads on MORF's stand near φ = π/12, on two plant steps (E3's spread).

    python benchmarks/e3_plant_step_lock.py [--workers 1] [--duration 30] [--phi 0.25 0.2618 ...]

Runs MORF on the stand at 15.5 V without adaptation (NA, φ = φ0, no noise)
at each φ, once on MORF's plant step (1/240 s, a divisor of the 1/60 s
controller period, output ports computed when read) and once on the former
4 ms step (4.17 plant steps per controller tick, output ports sampled), and
prints per φ, over the last half of each run, for the BC0 joint:

* ``N``: controller ticks per CPG period (60 / f_cpg); at 4 ms the ticks'
  offsets from the last plant step repeat every 6 ticks, so where ``N`` is a
  multiple of 6 (24 at φ = 2π/24 = π/12) that pattern stands still against
  the gait;
* ``err``: the amplitude error as the DIL's post-processing reads it (each
  cycle's extrema valued by the parabola through the three samples around
  them, command minus joint), mean over cycles, and ``err_sd`` its SD over
  cycles (the ripple the DIL's gain turns into φ's ripple);
* ``eps``: the DIL's own filtered error (the ``tracking_error_filtered``
  column), mean;
* ``err_fund``: the same error from the amplitudes of the fundamental
  (Fourier over whole cycles), which does not depend on where the samples
  fall;
* ``tau_peak``: the largest motor torque |τ_m| = |τ + b·v| against the stall
  torque ``tau_stall`` (saturation), ``v_peak`` the largest |joint speed|
  against the no-load speed ``v0``.
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np

PLANTS = {
    "1/240 s": [],
    "4 ms": ["robot.time_step=0.004", "robot.plant.use_sampled_output_ports=true"],
}
DEFAULT_PHI = (0.25, 0.255, 0.26, math.pi / 12, 0.265, 0.27, 0.275, 0.28, 0.285, 0.29)


def _parabolic(y, i) -> float:
    a, b, c = y[i - 1], y[i], y[i + 1]
    den = a - 2.0 * b + c
    return float(b) if den == 0 else float(b - 0.25 * (a - c) ** 2 / den)


def _cycle_amplitudes(t, y, starts) -> np.ndarray:
    out = []
    for a, b in zip(starts[:-1], starts[1:], strict=True):
        idx = np.flatnonzero((t >= a) & (t < b))
        if idx.size < 3:
            continue
        hi, lo = idx[np.argmax(y[idx])], idx[np.argmin(y[idx])]
        if 0 < hi < len(y) - 1 and 0 < lo < len(y) - 1:
            out.append(0.5 * (_parabolic(y, hi) - _parabolic(y, lo)))
    return np.asarray(out)


def run_point(args) -> dict:
    plant, phi, duration, scale = args
    from morf_drake.build import build_scenario
    from morf_drake.measures import measure_frequency, upward_crossings
    from morf_drake.robots.servo import MORF_SERVO_SPEED_SCALE, XM430_W350
    from morf_drake.scenario import load_scenario
    from morf_drake.simulation import simulate

    k = MORF_SERVO_SPEED_SCALE if scale is None else scale
    sc = load_scenario(
        "morf_stand_dil_high_phi",
        [
            "controller.adaptation=!NoAdaptation {}",
            "robot.supply_voltage=15.5",
            f"robot.servo_speed_scale={k}",
            f"controller.phi0={phi}",
            f"duration={duration}",
            *PLANTS[plant],
        ],
    )
    tab = simulate(build_scenario(sc))
    t = np.asarray(tab["time"])
    m = t >= t[-1] - duration / 2
    o0 = np.asarray(tab["cpg_o0"])
    starts = upward_crossings(t[m], o0[m], 0.0)
    f = measure_frequency(t[m], o0[m], 0.0)
    tgt, pos = np.asarray(tab["target_BC0"]), np.asarray(tab["position_BC0"])
    vel, tau = np.asarray(tab["velocity_BC0"]), np.asarray(tab["torque_BC0"])
    a_c, a_s = _cycle_amplitudes(t, tgt, starts), _cycle_amplitudes(t, pos, starts)
    n = min(a_c.size, a_s.size)
    err = a_c[:n] - a_s[:n]
    whole = (t >= starts[0]) & (t < starts[-1])

    def fundamental(y):
        z = np.sum((y[whole] - y[whole].mean()) * np.exp(-2j * math.pi * f * t[whole]))
        return 2.0 * abs(z) / whole.sum()

    spec = XM430_W350.derated(k)
    tau_m = tau + spec.back_emf_damping * vel
    return {
        "plant": plant,
        "phi": phi,
        "N": 60.0 / f,
        "err": float(err.mean()),
        "err_sd": float(err.std()),
        "eps": float(np.mean(np.asarray(tab["tracking_error_filtered"])[m])),
        "err_fund": fundamental(tgt) - fundamental(pos),
        "tau_peak": float(np.max(np.abs(tau_m[m]))),
        "tau_stall": spec.stall_torque(15.5),
        "v_peak": float(np.max(np.abs(vel[m]))),
        "v0": spec.no_load_speed(15.5),
    }


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--duration", type=float, default=30.0, help="s per point")
    p.add_argument("--phi", type=float, nargs="+", default=list(DEFAULT_PHI))
    p.add_argument("--scale", type=float, default=None, help="servo factor (default MORF's)")
    args = p.parse_args(argv)
    tasks = [(plant, phi, args.duration, args.scale) for plant in PLANTS for phi in args.phi]
    with ProcessPoolExecutor(args.workers) as ex:
        rows = list(ex.map(run_point, tasks))
    cols = [
        "phi",
        "N",
        "err",
        "err_sd",
        "eps",
        "err_fund",
        "tau_peak",
        "tau_stall",
        "v_peak",
        "v0",
    ]
    for plant in PLANTS:
        print(f"\n## plant step {plant}")
        print(" ".join(f"{c:>9}" for c in cols))
        for r in (r for r in rows if r["plant"] == plant):
            print(" ".join(f"{r[c]:9.5f}" for c in cols))


if __name__ == "__main__":
    main()
