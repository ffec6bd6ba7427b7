"""The ``study``, ``sweep`` and ``scoreboard`` subcommands of ``morf-drake``.

Exit status: 0 when every point of the study is ``ok``; :data:`EXIT_FAILED_POINTS`
(4) when the table holds failed points (the others are complete); 2 for a
bad study file, option or value (one line naming it, nothing written); 130
after Ctrl-C and 143 after SIGTERM (the worker processes are ended, the
table holds every point finished so far; ``--resume`` completes it).
"""

from __future__ import annotations

import csv
import shlex
import sys
from pathlib import Path

from morf_drake import executors
from morf_drake.cli.options import add_conditions_option, add_executor_options, set_help
from morf_drake.executors import Terminated
from morf_drake.run import check_output_folder
from morf_drake.study.engine import run_study
from morf_drake.study.learning import run_learning_study
from morf_drake.study.scoreboard import scoreboard_markdown, write_scoreboard
from morf_drake.study.spec import (
    StudyError,
    load_learning_study,
    load_study,
    read_study_raw,
    resolve_study_path,
    select_conditions,
    study_from_raw,
    study_kind,
)
from morf_drake.study.store import RESULTS

#: Exit status when some points of the study failed (their rows say why).
EXIT_FAILED_POINTS = 4
EXIT_INTERRUPTED = 130
#: Exit status after SIGTERM (128 + 15): the table is as after Ctrl-C.
EXIT_TERMINATED = 143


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


def interruption_message(out: Path, error: BaseException) -> str:
    """What an interrupted study left in ``out``, read from the folder itself."""
    what = "terminated (SIGTERM)" if isinstance(error, Terminated) else "interrupted"
    table = out / RESULTS
    if not table.is_file():
        return f"{what} before any point finished; nothing written to {table}"
    with table.open(newline="") as f:
        rows = list(csv.DictReader(f))
    n = sum(1 for r in rows if r.get("status") in ("ok", "failed"))
    return f"{what}; {table} holds the {n} point(s) finished so far (complete it with --resume)"


def _run(study, args) -> int:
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
    except KeyboardInterrupt as e:
        print(f"morf-drake: {interruption_message(Path(args.out), e)}", file=sys.stderr)
        return EXIT_TERMINATED if isinstance(e, Terminated) else EXIT_INTERRUPTED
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


def run_learning_study_file(path, args) -> int:
    """Run every condition × seed of the learning-study file ``path`` as ``args`` say.

    ``args``: ``--out``, the executor options, ``--set`` (task overrides for
    every run), ``--seeds N`` (seeds 1..N instead of the study's) and
    ``--conditions``; they are checked before anything is written.
    """
    conditions = args.conditions
    if conditions is not None:
        select_conditions(load_learning_study(path), conditions, "--conditions")
    check_run_options(args)
    seeds = list(range(1, args.seeds + 1)) if args.seeds else None
    try:
        out = run_learning_study(
            path,
            args.out,
            workers=args.workers,
            dask_local=args.dask_local,
            scheduler=args.scheduler,
            overrides=args.set or [],
            seeds=seeds,
            conditions=conditions,
            progress=not args.no_progress,
        )
    except KeyboardInterrupt as e:
        what = "terminated (SIGTERM)" if isinstance(e, Terminated) else "interrupted"
        print(
            f"morf-drake: {what}; every run under {args.out} keeps its finished iterations "
            "(learning.csv, checkpoint.json); the same command continues them",
            file=sys.stderr,
        )
        return EXIT_TERMINATED if isinstance(e, Terminated) else EXIT_INTERRUPTED
    print(f"wrote {out}/summary.csv, report.md and the per-condition figures")
    return 0


def check_run_options(args) -> None:
    """The options every study, sweep and learning run checks before anything is written."""
    if not str(args.out).strip():
        raise ValueError("--out must name a folder, got an empty path")
    if args.seeds is not None and args.seeds < 1:
        raise ValueError(f"--seeds must be at least 1, got {args.seeds}")
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    if args.dask_local < 0:
        raise ValueError(f"--dask-local must be >= 1, got {args.dask_local}")
    if (args.dask_local or args.scheduler) and not executors.dask_available():
        raise ValueError('--dask-local/--scheduler need Dask: pip install "morf-drake[dask]"')
    check_output_folder(Path(args.out), "--out")


def _cmd_study(args) -> int:
    check_run_options(args)
    path = resolve_study_path(args.file)
    if study_kind(read_study_raw(path)) == "learning":
        return run_learning_study_file(path, args)
    if args.conditions is not None:
        raise ValueError(f"--conditions applies to learning-study files only, not {args.file!r}")
    overrides = list(args.set or [])
    if args.seeds is not None:
        overrides.append(f"seeds={args.seeds}")
    return _run(load_study(args.file, overrides), args)


def sweep_study_raw(scenario: str, axes: list[str], seeds: int, duration, sets: list[str]):
    """The study a ``sweep`` command line describes (raw study data)."""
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
    check_run_options(args)
    seeds = args.seeds if args.seeds is not None else 1
    raw = sweep_study_raw(args.scenario, args.axis, seeds, args.duration, list(args.set or []))
    return _run(study_from_raw(raw, "sweep"), args)


def _cmd_scoreboard(args) -> int:
    root = Path(args.results_root)
    if not root.is_dir():
        raise StudyError(f"results_root: {root} is not a folder")
    if args.out:
        path = write_scoreboard(root, Path(args.out))
        print(f"wrote {path}")
    else:
        print(scoreboard_markdown(root), end="")
    return 0


def add_subcommands(sub) -> None:
    """Register ``study``, ``sweep`` and ``scoreboard`` on the ``morf-drake`` subparsers."""
    p = sub.add_parser(
        "study",
        help="run a study file (sweeps, conditions, seeds) on all cores or a Dask cluster",
        description=(
            "Run every point × seed of a study file and write DIR/results.csv (one row per "
            "trial, written as they finish), units.json, study.yaml (resolved, re-runnable), "
            "provenance.json, report.md with its figures and, if the study keeps them, "
            "timeseries/*.csv.gz. Points already in DIR are not run again. Exit status 4 "
            "when some points failed. A learning-study file (a task, conditions and a list "
            "of seeds) runs as `learn` runs it: every condition × seed into "
            "DIR/<condition>/seed_<s>, evaluated, with summary.csv, curves.csv and report.md."
        ),
    )
    p.add_argument("file", help="a study YAML file, or the name of a bundled one")
    p.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a key of the study file, e.g. seeds=2 or base.duration=20; of a "
        "learning study: a key of every run's task, e.g. pibb.iterations=5 (repeatable)",
    )
    add_executor_options(p)
    set_help(
        p,
        "seeds",
        "trials per point (overrides the study's seeds); learning studies: seeds 1..N",
    )
    add_conditions_option(
        p, "learning studies: run only these conditions (default: every condition)"
    )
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
    add_executor_options(p)
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser(
        "scoreboard",
        help="write the reproduction scoreboard (E1-E14) from the studies' result folders",
        description=(
            "Write the reproduction scoreboard: one row per thesis experiment E1-E14 with the "
            "published outcome, ours (from RESULTS_ROOT/<folder>/report.md, the study's own "
            '"published vs ours" rows), the verdict and its reason (the study file\'s '
            "`scoreboard` section, or studies/_scoreboard.yaml), the command and the study "
            "file. E.g. `morf-drake scoreboard results --out docs/reproduction.md`."
        ),
    )
    p.add_argument("results_root", help="folder holding one results folder per study (e.g. e4)")
    p.add_argument("--out", help="the Markdown file to write (default: print it)")
    p.set_defaults(func=_cmd_scoreboard)
