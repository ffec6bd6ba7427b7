"""The base gait (and optionally a module) in each advanced behaviour's environment (E13).

For each environment preset of ``morf_drake.robots.behaviour_scenes``, one
roll-out of the bundled base gait ``base_walking_s1`` with the behaviour's
module at zero weights (or ``--reference``: the reference's base and its
learned module of that behaviour, when the reference folder is there), and
prints what the body and the feet did after the 1 s hold (t ≥ 1.3 s): the
body height range, each foot's fraction of samples in plant contact, the
feet's lateral span, the lowest and highest foot, and the scene's outcome.
A body-geometry check beside the thesis's numbers: e.g. whether the base's
feet reach the pipe's surface at all, how wide its stance is against the
0.40 m passage and the 0.41 m walls.

    python benchmarks/behaviour_environments.py [--duration 8] [--reference]
        [--presets pipe walls high_bars low_ceiling narrow_passage]
"""

from __future__ import annotations

import argparse

import numpy as np

from morf_drake.build import build_scenario
from morf_drake.build_modules import ModuleSensing, module_scenario
from morf_drake.learning.module_eval import MODULE_SETUP
from morf_drake.monitor import RunAborted
from morf_drake.paths import reference_dir
from morf_drake.policy.files import read_policy, read_reference_job
from morf_drake.policy.names import resolve_policy_name
from morf_drake.robots.behaviour_scenes import BEHAVIOUR_PRESETS
from morf_drake.robots.scenes import environment
from morf_drake.runner import Runner


def weights(module: str, reference: bool) -> tuple[np.ndarray, np.ndarray]:
    """(base weights, module weights) of one roll-out."""
    if not reference:
        base = read_policy(resolve_policy_name("base_walking_s1")).base_weights
        return base, np.zeros_like(base)
    ref = reference_dir()
    if ref is None:
        raise SystemExit("reference material not found (set MORF_DRAKE_REFERENCE)")
    ref = ref / "cpg_rbfn_framework"
    base = read_reference_job(ref / "RL_job_base.json").base_weights
    job = read_reference_job(ref / MODULE_SETUP[module].reference_job)
    return base, np.asarray(job.sensor_weights, dtype=float)


def probe(preset: str, module: str, duration: float, reference: bool) -> str:
    base, mod = weights(module, reference)
    sc = module_scenario(duration, time_step=0.008)
    built = build_scenario(
        sc,
        scenes=environment(preset),
        sensing=ModuleSensing(),
        modules=[module],
        base_weights=base,
        module_weights={module: mod},
    )
    runner = Runner(built)
    runner.restore()
    try:
        table, status = runner.simulate(sc), "ok"
    except RunAborted as e:
        table, status = e.table, e.status.value
    keep = np.asarray(table["time"]) >= 1.3
    z = np.asarray(table["body_z"])[keep]
    fy = np.array([np.asarray(table[f"foot{k}_y"])[keep] for k in range(6)])
    fz = np.array([np.asarray(table[f"foot{k}_z"])[keep] for k in range(6)])
    contact = [float(np.mean(np.asarray(table[f"foot_in_contact_{k}"])[keep])) for k in range(6)]
    span = np.max(fy, axis=0) - np.min(fy, axis=0)
    outcome = {k: round(float(v), 3) for k, v in built.scenes[0].outcome(table).items()}
    return (
        f"{preset} ({'reference ' + module if reference else 'base alone'}, {duration:g} s, "
        f"{status}): body z {z.min():.3f}–{z.max():.3f} m; foot contact fraction "
        f"{[round(c, 2) for c in contact]}; feet lateral span {span.min():.3f}–{span.max():.3f} m"
        f"; foot z {fz.min():.3f}–{fz.max():.3f} m; outcome {outcome}"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=8.0)
    p.add_argument("--reference", action="store_true")
    p.add_argument("--presets", nargs="+", default=list(BEHAVIOUR_PRESETS.values()))
    args = p.parse_args()
    module_of = {preset: m for m, preset in BEHAVIOUR_PRESETS.items()}
    for preset in args.presets:
        if preset not in module_of:
            raise SystemExit(f"--presets must be among {sorted(module_of)}, got {preset!r}")
        print(probe(preset, module_of[preset], args.duration, args.reference), flush=True)


if __name__ == "__main__":
    main()
