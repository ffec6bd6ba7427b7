"""The ``learn`` and ``policy`` subcommands of ``morf-drake``.

* ``learn TASK --out DIR [--workers N] [--dask-local N | --scheduler ADDRESS]
  [--set KEY=VALUE ...] [--resume] [--html FILE] [--no-progress]``: run a
  learning task (a task file or a bundled task's name, e.g. ``base_walking``),
  or every condition × seed of a learning-study file (``--conditions NAME
  [NAME ...]``: only these conditions; ``--seeds N``: seeds 1..N).
* ``policy export POLICY --format reference --out FILE.json [--module NAME]``:
  write a project policy in the reference CPG-RBFN-framework JSON format.
* ``policy show POLICY``: print a policy's encoding, shape and metadata.

Exit status: 0 done; 2 a bad option, task or value (one line naming it);
130 after Ctrl-C (the checkpoint holds every finished iteration; ``--resume``
continues).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

EXIT_INTERRUPTED = 130


def configure_learn(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "task",
        help="task file, a bundled task's name (e.g. base_walking), or a learning-study "
        "file (top-level conditions: every condition × seed, evaluated, with a report)",
    )
    from morf_drake.cli.study import _add_executor_options

    # --out, --workers, --dask-local/--scheduler, --seeds N (learning studies:
    # seeds 1..N), --resume, --no-progress: as for studies.
    _add_executor_options(p)
    for action in p._actions:
        if action.dest == "resume":
            action.help = "continue the learning run in --out from its checkpoint"
        elif action.dest == "seeds":
            action.help = "learning studies: run seeds 1..N (instead of the study's seeds)"
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a task key (dotted, YAML value), e.g. pibb.iterations=5",
    )
    p.add_argument("--html", metavar="FILE", help="write a Meshcat replay of the best roll-out")
    from morf_drake.study.learning import add_conditions_option

    add_conditions_option(
        p, "learning studies: run only these conditions (default: every condition)"
    )


def _command_line(args) -> str:
    words = ["morf-drake", "learn", args.task]
    for item in args.set:
        words += ["--set", item]
    for opt in ("workers", "dask_local", "scheduler", "html"):
        v = getattr(args, opt, None)
        if v not in (None, 0, ""):
            words += [f"--{opt.replace('_', '-')}", str(v)]
    return shlex.join(words + ["--out", args.out] + (["--resume"] if args.resume else []))


def run_learn(args) -> int:
    from morf_drake.learning.task import load_task
    from morf_drake.learning.train import learn
    from morf_drake.run import check_output_file, check_output_folder
    from morf_drake.study.learning import (
        is_learning_study,
        load_learning_study,
        run_learning_study,
        select_conditions,
    )

    conditions = args.conditions
    if is_learning_study(args.task):
        if conditions is not None:  # checked before anything is written
            select_conditions(load_learning_study(args.task), conditions, "--conditions")
        check_output_folder(Path(args.out), "--out")
        if args.seeds is not None and args.seeds < 1:
            raise ValueError(f"--seeds must be at least 1, got {args.seeds}")
        seeds = list(range(1, args.seeds + 1)) if args.seeds else None
        out = run_learning_study(
            args.task,
            args.out,
            workers=args.workers,
            dask_local=args.dask_local,
            scheduler=args.scheduler,
            overrides=args.set,
            seeds=seeds,
            conditions=conditions,
            progress=not args.no_progress,
        )
        print(f"wrote {out}/summary.csv, report.md and the per-condition figures")
        return 0
    if conditions is not None:
        raise ValueError(f"--conditions applies to learning-study files only, not {args.task!r}")
    task = load_task(args.task, args.set)
    check_output_folder(Path(args.out), "--out")
    if args.html:
        check_output_file(Path(args.html), "--html")
    outcome = learn(
        task,
        args.out,
        workers=args.workers,
        dask_local=args.dask_local,
        scheduler=args.scheduler,
        resume=args.resume,
        progress=not args.no_progress,
        command=_command_line(args),
    )
    print(
        f"wrote {outcome.out_dir}/learning.csv, policy.json, policy_final.json, "
        f"checkpoint.json, learning_curve.png, sub_rewards.png\n"
        f"  iterations: {outcome.iterations_done}  best reward: {outcome.best_reward:.4f} "
        f"(iteration {outcome.best_iteration})  last mean reward: "
        f"{outcome.final_mean_reward:.4f}  wall: {outcome.wall_time:.1f} s"
    )
    if outcome.interrupted:
        print("morf-drake: interrupted; continue with --resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    if args.html:
        from morf_drake.learning.replay import replay_policy

        replay_policy(task, Path(args.out) / "policy.json", Path(args.html))
        print(f"wrote {args.html}")
    return 0


def configure_policy(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="policy_command", required=True)
    e = sub.add_parser("export", help="write a policy in another format")
    e.add_argument("policy", help="a project policy file (policy.json)")
    e.add_argument("--format", required=True, choices=["reference"], help="target format")
    e.add_argument("--out", required=True, help="output JSON file")
    e.add_argument(
        "--module",
        default="",
        help="export this module's weights as SensorParameterSet (default: none, zeros)",
    )
    s = sub.add_parser("show", help="print a policy's encoding, shape and metadata")
    s.add_argument("policy")


def run_policy(args) -> int:
    from morf_drake.policy.files import export_reference_job, read_policy

    if args.policy_command == "show":
        pol = read_policy(args.policy)
        print(
            json.dumps(
                {
                    "encoding": pol.encoding,
                    "shape": list(pol.base_weights.shape),
                    "modules": sorted(pol.modules),
                    "phi": pol.phi,
                    "sigma2": pol.sigma2,
                    "metadata": pol.metadata,
                },
                indent=1,
            )
        )
        return 0
    from morf_drake.run import check_output_file

    check_output_file(Path(args.out), "--out")
    pol = read_policy(args.policy)
    path = export_reference_job(pol, args.out, module=args.module or None)
    print(f"wrote {path}")
    return 0
