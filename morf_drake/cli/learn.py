"""The ``learn`` and ``policy`` subcommands of ``morf-drake``.

* ``learn TASK --out DIR [--workers N] [--dask-local N | --scheduler ADDRESS]
  [--set KEY=VALUE ...] [--resume] [--html FILE] [--no-progress]``: run a
  learning task (a task file or a bundled task's name, e.g. ``base_walking``),
  or every condition × seed of a learning-study file (``--conditions NAME
  [NAME ...]``: only these conditions; ``--seeds N``: seeds 1..N).
* ``policy export POLICY --format reference --out FILE.json [--module NAME]``:
  write a project policy in the reference CPG-RBFN-framework JSON format.
* ``policy show POLICY``: print a policy's encoding, shape and metadata; a
  reference-format file (what ``policy export`` writes) shows its encoding,
  shapes, iteration and roll-outs.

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

from morf_drake.cli.options import add_conditions_option, add_executor_options, set_help
from morf_drake.cli.study import check_run_options, run_learning_study_file
from morf_drake.learning.replay import replay_policy
from morf_drake.learning.task import load_task
from morf_drake.learning.train import learn
from morf_drake.policy.files import export_reference_job, read_policy, read_reference_job
from morf_drake.run import check_output_file
from morf_drake.study.spec import is_learning_study

EXIT_INTERRUPTED = 130
#: Exit status after SIGTERM (128 + 15).
EXIT_TERMINATED = 143


def configure_learn(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "task",
        help="task file, a bundled task's name (e.g. base_walking), or a learning-study "
        "file (top-level conditions: every condition × seed, evaluated, with a report)",
    )
    # --out, --workers, --dask-local/--scheduler, --seeds N (learning studies:
    # seeds 1..N), --resume, --no-progress: as for studies.
    add_executor_options(p)
    set_help(p, "resume", "continue the learning run in --out from its checkpoint")
    set_help(p, "seeds", "learning studies: run seeds 1..N (instead of the study's seeds)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a task key (dotted, YAML value), e.g. pibb.iterations=5",
    )
    p.add_argument("--html", metavar="FILE", help="write a Meshcat replay of the best roll-out")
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
    conditions = args.conditions
    if is_learning_study(args.task):
        return run_learning_study_file(args.task, args)
    if conditions is not None:
        raise ValueError(f"--conditions applies to learning-study files only, not {args.task!r}")
    task = load_task(args.task, args.set)
    check_run_options(args)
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
    if outcome.iterations_done or not outcome.interrupted:
        print(
            f"wrote {outcome.out_dir}/learning.csv, policy.json, policy_final.json, "
            f"checkpoint.json, learning_curve.png, sub_rewards.png\n"
            f"  iterations: {outcome.iterations_done}  best reward: {outcome.best_reward:.4f} "
            f"(iteration {outcome.best_iteration})  last mean reward: "
            f"{outcome.final_mean_reward:.4f}  wall: {outcome.wall_time:.1f} s"
        )
    if outcome.interrupted:
        what = "terminated (SIGTERM)" if outcome.stopped_by == "SIGTERM" else "interrupted"
        print(
            f"morf-drake: {what} after {outcome.iterations_done} finished iteration(s), kept "
            f"in {args.out}/learning.csv and checkpoint.json; continue with --resume",
            file=sys.stderr,
        )
        return EXIT_TERMINATED if outcome.stopped_by == "SIGTERM" else EXIT_INTERRUPTED
    if args.html:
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


def is_reference_job(path) -> bool:
    """Whether ``path`` is a JSON object in the reference format (a ``ParameterSet`` field)."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False  # read_policy names the problem
    return isinstance(data, dict) and "ParameterSet" in data


def run_policy(args) -> int:
    if args.policy_command == "show":
        if is_reference_job(args.policy):
            job = read_reference_job(args.policy)
            shape = lambda w: None if w is None else list(w.shape)  # noqa: E731
            print(
                json.dumps(
                    {
                        "format": "reference (CPG-RBFN-framework job)",
                        "encoding": job.encoding,
                        "shape": shape(job.base_weights),
                        "sensor_shape": shape(job.sensor_weights),
                        "num_kernels": job.num_kernels,
                        "iteration": job.iteration,
                        "rollouts": job.rollouts,
                    },
                    indent=1,
                )
            )
            return 0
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
    check_output_file(Path(args.out), "--out")
    pol = read_policy(args.policy)
    path = export_reference_job(pol, args.out, module=args.module or None)
    print(f"wrote {path}")
    return 0
