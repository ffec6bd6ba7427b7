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
        [--height 0.04] [--random-heights] [--time-step 0.004]

Needs the reference material (``MORF_DRAKE_REFERENCE`` or
``shared/reference`` beside the checkout); prints one line per trial and a
summary per module. The trials and their judgement are
:mod:`morf_drake.learning.module_eval`'s, the same that judge a module
learned here (the E10 and E11 learning studies).
"""

from __future__ import annotations

import argparse

from morf_drake.learning.module_eval import (
    MODULE_SETUP,
    evaluate,
    roll_reduction,
    summarise,
    summary_line,
)
from morf_drake.paths import reference_dir
from morf_drake.policy.files import read_reference_job
from morf_drake.robots.scenes import random_heights


def reference_weights(module: str):
    """(reference base weights, the reference module's SensorParameterSet)."""
    if reference_dir() is None:
        raise SystemExit("reference material not found (set MORF_DRAKE_REFERENCE)")
    ref = reference_dir() / "cpg_rbfn_framework"
    base = read_reference_job(ref / "RL_job_base.json").base_weights
    return base, read_reference_job(ref / MODULE_SETUP[module].reference_job).sensor_weights


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--modules", nargs="+", default=list(MODULE_SETUP), choices=list(MODULE_SETUP))
    p.add_argument("--height", type=float, default=None, help="plate/platform height (m)")
    p.add_argument(
        "--random-heights",
        action="store_true",
        help="E11: each trial's height drawn from its seed in [0.035, 0.075] m",
    )
    p.add_argument("--time-step", type=float, default=None, help="plant step (s)")
    args = p.parse_args()
    seeds = list(range(args.trials))
    for module in args.modules:
        base, weights = reference_weights(module)
        heights = [random_heights(s, 1)[0] for s in seeds] if args.random_heights else None

        def show(label, r, module=module):
            fields = {k: v for k, v in r.items() if k not in ("wall", "seed")}
            name = module if label == "module" else "base"
            print(
                f"{module} seed {r['seed']} {name:9s} wall {r['wall']:5.1f} s {fields}",
                flush=True,
            )

        rows = evaluate(
            module,
            base,
            weights,
            seeds,
            heights=heights,
            on_trial=show,
            height=args.height,
            time_step=args.time_step,
        )
        sums = {k: summarise(module, v) for k, v in rows.items()}
        print("SUMMARY " + summary_line(module, "base alone", sums["base"]))
        print("SUMMARY " + summary_line(module, f"{module} module", sums["module"]))
        if module == "tilt":
            reduction = roll_reduction(sums["base"], sums["module"])
            print(f"SUMMARY tilt: mean |roll| lowered by {reduction:.1f} %")


if __name__ == "__main__":
    main()
