"""The ``study`` and ``sweep`` subcommands of ``morf-drake``.

Exit status: 0 when every point of the study is ``ok``; :data:`EXIT_FAILED_POINTS`
(4) when the table holds failed points (the others are complete); 2 for a
bad study file, option or value (one line naming it); 130 after Ctrl-C (the
table holds every point finished so far; ``--resume`` completes it).
"""

from __future__ import annotations

import argparse
import shlex
import sys

#: Exit status when some points of the study failed (their rows say why).
EXIT_FAILED_POINTS = 4
EXIT_INTERRUPTED = 130


def _add_executor_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, help="output folder (created if needed)")
    p.add_argument(
        "--workers",
        type=int,
        help="local worker processes (default: one per core; 1 runs serially in this process)",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--dask-local",
        type=int,
        metavar="N",
        default=0,
        help="run on a Dask LocalCluster of N worker processes on 127.0.0.1 "
        '(needs pip install "morf-drake[dask]")',
    )
    g.add_argument("--scheduler", default="", metavar="ADDRESS", help="join a Dask scheduler")
    p.add_argument("--seeds", type=int, help="trials per point (overrides the study's seeds)")
    p.add_argument(
        "--resume",
        action="store_true",
        help="complete the study in --out (re-running into the same folder also computes "
        "only the missing points)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress line")


def _command_line(args) -> str:
    """The command as typed, rebuilt from the parsed options (for provenance)."""
    words = ["morf-drake", args.command, getattr(args, "file", None) or args.scenario]
    for ax in getattr(args, "axis", None) or []:
        words += ["--axis", ax]
    for item in args.set or []:
        words += ["--set", item]
    for opt in ("duration", "seeds", "workers", "dask_local", "scheduler"):
        v = getattr(args, opt, None)
        if v not in (None, 0, ""):
            words += [f"--{opt.replace('_', '-')}", str(v)]
    words += ["--out", args.out] + (["--resume"] if args.resume else [])
    return shlex.join(words)


def _run(study, args) -> int:
    from morf_drake.study.engine import run_study

    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    if args.dask_local < 0:
        raise ValueError(f"--dask-local must be >= 1, got {args.dask_local}")
    try:
        out = run_study(
            study,
            args.out,
            workers=args.workers,
            dask_local=args.dask_local,
            scheduler=args.scheduler,
            resume=args.resume,
            progress=False if args.no_progress else None,
            run_info={"command": _command_line(args)},
        )
    except KeyboardInterrupt:
        print(
            f"morf-drake: interrupted; {args.out}/results.csv holds the points finished so "
            "far (complete it with --resume)",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    print(
        f"{out.out_dir}: {out.total} points, {out.ran} run now, {out.ok} ok, "
        f"{out.failed} failed ({out.wall_time:.1f} s); wrote results.csv, report.md"
    )
    if out.failed:
        print(
            f"morf-drake: {out.failed} point(s) failed; their rows in results.csv give the reason",
            file=sys.stderr,
        )
        return EXIT_FAILED_POINTS
    return 0


def _cmd_study(args) -> int:
    from morf_drake.study.spec import load_study

    overrides = list(args.set or [])
    if args.seeds is not None:
        overrides.append(f"seeds={args.seeds}")
    return _run(load_study(args.file, overrides), args)


def sweep_study_raw(scenario: str, axes: list[str], seeds: int, duration, sets: list[str]):
    """The study a ``sweep`` command line describes (raw study data)."""
    from morf_drake.study.spec import StudyError

    raw_axes = []
    for item in axes:
        if "=" not in item:
            raise StudyError(f"--axis: expected KEY=SPEC, got {item!r}")
        key, spec = item.split("=", 1)
        raw_axes.append({"key": key.strip(), "values": spec.strip()})
    base: dict = {"scenario": scenario, "set": list(sets)}
    if duration is not None:
        base["set"].append(f"duration={float(duration)!r}")
    return {"description": f"sweep of {scenario}", "base": base, "axes": raw_axes, "seeds": seeds}


def _cmd_sweep(args) -> int:
    from morf_drake.study.spec import study_from_raw

    raw = sweep_study_raw(
        args.scenario, args.axis, args.seeds or 1, args.duration, list(args.set or [])
    )
    return _run(study_from_raw(raw, "sweep"), args)


def add_subcommands(sub) -> None:
    """Register ``study`` and ``sweep`` on the ``morf-drake`` subparsers."""
    p = sub.add_parser(
        "study",
        help="run a study file (sweeps, conditions, seeds) on all cores or a Dask cluster",
        description=(
            "Run every point × seed of a study file and write DIR/results.csv (one row per "
            "trial, written as they finish), units.json, study.yaml (resolved, re-runnable), "
            "provenance.json, report.md with its figures and, if the study keeps them, "
            "timeseries/*.csv.gz. Points already in DIR are not run again. Exit status 4 "
            "when some points failed."
        ),
    )
    p.add_argument("file", help="a study YAML file, or the name of a bundled one")
    p.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a key of the study file, e.g. seeds=2 or base.duration=20 (repeatable)",
    )
    _add_executor_options(p)
    p.set_defaults(func=_cmd_study)

    p = sub.add_parser(
        "sweep",
        help="sweep scenario keys without a study file",
        description=(
            "Run a scenario over a grid of values of dotted keys and write the same outputs "
            "as `study`. SPEC: a comma-separated list, start:stop:step or linspace(a,b,n)."
        ),
    )
    p.add_argument("scenario", help="a scenario YAML file, or the name of a bundled one")
    p.add_argument(
        "--axis",
        action="append",
        required=True,
        metavar="KEY=SPEC",
        help="a swept key, e.g. controller.phi0=linspace(0.1,0.5,9) (repeatable: a grid)",
    )
    p.add_argument("--duration", type=float, help="override the scenario's duration (s)")
    p.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="override a scenario key (repeatable)"
    )
    _add_executor_options(p)
    p.set_defaults(func=_cmd_sweep)
