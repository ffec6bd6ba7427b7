"""The reference's learned module weight sets in our module environments, with and without.

Cross-checks environment + sensor + pre-processing wiring: each module of
the reference (CPG-RBFN-framework ``RL_job_<module>.json``,
``SensorParameterSet``) runs on the reference base policy in its
environment, beside the base alone (the module's weights zero), over
trials that differ in the CPG's warm-up (301–600 steps, drawn from the
trial's seed, as the reference's roll-outs did):

* obstacle (plate 0.04 m, 14 s): how many trials end with all feet on the
  plate, with the front and middle feet on it, and the final body x;
* tilt (platform under the right legs, 0.04 m, 6 s): mean |roll| after 1.3 s;
* direction (target 45° right, 10 s): final |heading error|.

Usage::

    python benchmarks/reference_modules.py [--trials 10] [--modules obstacle tilt direction]
        [--height 0.04]

Needs the reference material (``MORF_DRAKE_REFERENCE`` or
``shared/reference`` beside the checkout); prints one line per trial and a
summary per module.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from morf_drake.learning.environments import environment, random_heights
from morf_drake.learning.module_diagram import build_module_scenario, module_scenario
from morf_drake.learning.policy_files import read_reference_job
from morf_drake.monitor import RunAborted
from morf_drake.paths import reference_dir
from morf_drake.run import simulate

SETUP = {
    # module: (environment preset, roll-out length in s, reference job)
    "obstacle": ("plate", 14.0, "RL_job_obstacle.json"),
    "tilt": ("platform", 6.0, "RL_job_tilt.json"),
    "direction": ("target_right", 10.0, "RL_job_direction.json"),
}
STATS_START = 1.3


def warmup_steps(seed: int) -> int:
    """The CPG warm-up of trial ``seed``: 301–600 steps, as the reference's roll-outs."""
    return int(np.random.default_rng(seed).integers(301, 601))


def trial(module: str, with_module: bool, seed: int, height: float | None = None) -> dict:
    """One roll-out; ``height``: the plate's or platform's (m), or None for the preset's."""
    env, duration, job = SETUP[module]
    if reference_dir() is None:
        raise SystemExit("reference material not found (set MORF_DRAKE_REFERENCE)")
    ref = reference_dir() / "cpg_rbfn_framework"
    base = read_reference_job(ref / "RL_job_base.json").base_weights
    w = read_reference_job(ref / job).sensor_weights
    sc = module_scenario(duration, seed=seed)
    sc.controller.warmup_steps = warmup_steps(seed)
    envs = env if height is None else environment(env, height=height)
    built = build_module_scenario(
        sc, envs, base_weights=base, module_weights={module: w if with_module else 0 * w}
    )
    t0 = time.perf_counter()
    status = "ok"
    try:
        table = simulate(built)
    except RunAborted as e:
        table, status = e.table, e.status.value
    wall = time.perf_counter() - t0
    t = table["time"]
    keep = t >= STATS_START
    out = {"status": status, "wall": wall, "final_x": float(table["body_x"][-1])}
    if module == "obstacle":
        x0 = built.systems["scenes"][0].environment.x_start
        feet = np.array([table[f"foot{k}_x"][-1] for k in range(6)])
        out["all_on"] = bool(np.all(feet > x0))
        out["front_middle_on"] = bool(np.all(feet[[0, 1, 3, 4]] > x0))
    elif module == "tilt":
        out["mean_abs_roll_deg"] = float(np.degrees(np.mean(np.abs(table["imu_roll"][keep]))))
    else:
        out["final_abs_heading_error_deg"] = float(np.degrees(abs(table["heading_error"][-1])))
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--modules", nargs="+", default=list(SETUP), choices=list(SETUP))
    p.add_argument("--height", type=float, default=None, help="plate/platform height (m)")
    p.add_argument(
        "--random-heights",
        action="store_true",
        help="E11: each trial's height drawn from its seed in [0.035, 0.075] m",
    )
    args = p.parse_args()
    for module in args.modules:
        rows = {False: [], True: []}
        for seed in range(args.trials):
            for with_module in (False, True):
                h = random_heights(seed, 1)[0] if args.random_heights else args.height
                r = trial(module, with_module, seed, h)
                r["height"] = h
                rows[with_module].append(r)
                label = module if with_module else "base"
                fields = {k: v for k, v in r.items() if k != "wall"}
                print(
                    f"{module} seed {seed} {label:9s} wall {r['wall']:5.1f} s {fields}", flush=True
                )
        for with_module in (False, True):
            rs = rows[with_module]
            label = f"{module} module" if with_module else "base alone"
            if module == "obstacle":
                n_all = sum(r["all_on"] for r in rs)
                n_fm = sum(r["front_middle_on"] for r in rs)
                xs = [r["final_x"] for r in rs]
                print(
                    f"SUMMARY {module}: {label}: all feet on the plate {n_all}/{len(rs)}, "
                    f"front+middle feet on it {n_fm}/{len(rs)}, final body x "
                    f"{np.mean(xs):.3f} ± {np.std(xs):.3f} m"
                )
            elif module == "tilt":
                v = [r["mean_abs_roll_deg"] for r in rs]
                print(
                    f"SUMMARY {module}: {label}: mean |roll| {np.mean(v):.2f} ± {np.std(v):.2f}°"
                )
            else:
                v = [r["final_abs_heading_error_deg"] for r in rs]
                print(
                    f"SUMMARY {module}: {label}: final |heading error| "
                    f"{np.mean(v):.1f} ± {np.std(v):.1f}° (max {max(v):.1f}°)"
                )
        if module == "tilt":
            b = np.mean([r["mean_abs_roll_deg"] for r in rows[False]])
            m = np.mean([r["mean_abs_roll_deg"] for r in rows[True]])
            print(f"SUMMARY tilt: mean |roll| lowered by {100 * (1 - m / b):.1f} %")


if __name__ == "__main__":
    main()
