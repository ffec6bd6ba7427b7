"""E12's controller from the reference's learned weight sets (a cross-check, read at run time).

Writes one project policy file with the reference implementation's learned
base (``RL_job_base.json``) and its three primitive modules (obstacle reflex,
body posture, directional: ``RL_job_{obstacle,tilt,direction}.json``), read
from the reference folder (``morf_drake.paths.reference_dir``); nothing of
them is kept in the project. The E12 study then runs it::

    python studies/e12_obstacle_course/reference_policy.py --out results/e12_policy.json
    morf-drake study studies/e12_obstacle_course.yaml --out results/e12 --workers 2 \\
      --set 'base.set=[controller.policy.file=results/e12_policy.json]'

A policy learned by the project (E10's three runs) can be composed the same
way with ``--base``/``--module NAME=FILE`` pointing at project policy files.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from morf_drake.paths import reference_dir
from morf_drake.policy.files import Policy, policy_from_reference, read_policy, write_policy

MODULES = ("obstacle", "tilt", "direction")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, help="policy file to write")
    parser.add_argument("--base", help="a project policy file for the base (default: reference)")
    parser.add_argument(
        "--module", action="append", default=[], help="NAME=FILE: a project policy's module"
    )
    args = parser.parse_args(argv)
    if args.base:
        base = read_policy(args.base)
        modules = {}
        for item in args.module:
            name, _, path = item.partition("=")
            modules[name] = read_policy(path).modules[name]
        policy = Policy(
            base_weights=base.base_weights,
            encoding=base.encoding,
            num_kernels=base.num_kernels,
            modules=modules,
            metadata={"source": "composed for E12", "base": str(args.base)},
        )
    else:
        ref = reference_dir()
        if ref is None:
            print("the reference folder is absent (MORF_DRAKE_REFERENCE)", file=sys.stderr)
            return 2
        jobs = ref / "cpg_rbfn_framework"
        policy = policy_from_reference(
            jobs / "RL_job_base.json", {m: jobs / f"RL_job_{m}.json" for m in MODULES}
        )
    write_policy(Path(args.out), policy)
    print(f"wrote {args.out}: base + {sorted(policy.modules)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
