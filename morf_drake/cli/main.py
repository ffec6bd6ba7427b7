"""The ``morf-drake`` command line.

Subcommands (one entry each in :data:`SUBCOMMANDS`):

* ``quickstart --out DIR``: the main job on its small default — MORF walking
  with the Dual Integral Learner adapting its frequency through a supply drop;
  writes the run summary, time series, overview figure and a Meshcat HTML
  replay into DIR.
* ``run SCENARIO.yaml --out DIR [--set k=v ...] [--duration S] [--html FILE]
  [--meshcat] [--interactive] [--no-progress]``: run one scenario file;
  ``--interactive`` runs it in real time with Meshcat sliders and buttons
  (``morf_drake.interactive.session``) until Stop or Ctrl-C.
* ``diagram SCENARIO.yaml --svg FILE``: draw the built Diagram's system graph.
* ``list``: the bundled scenarios, studies and learning tasks, with a
  one-line description each.
* ``learn TASK --out DIR ...`` and ``policy export|show ...``: PIBB learning
  of CPG-RBF weights and policy files (:mod:`morf_drake.cli.learn`).

Errors a user can act on (an unknown key, a value out of range, a missing
file, an option with a bad value, an output path that cannot be written)
print one line naming the field or option and exit with status 2 before any
simulation starts; a scenario that cannot run here for a stated reason (an
absent policy file it marks ``skip_if_missing``) prints the reason and exits
with status 3; Ctrl-C exits with status 130. None of these leaves outputs
behind: a run writes its files only once it has finished (see
:func:`morf_drake.run.run_scenario`). A run that ends early because the robot
fell, left the terrain or the simulation diverged (``morf_drake.monitor``)
writes its outputs up to its last healthy moment, prints one line with the
status, time and cause, and exits with status 4.

Adding a subcommand: write ``_configure_NAME(parser)`` (its arguments) and
``_cmd_NAME(args) -> int`` and append one :class:`Subcommand` to
:data:`SUBCOMMANDS`.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import threading
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import yaml

from morf_drake import typed_yaml
from morf_drake.bench import configure_bench, run_bench
from morf_drake.build import ScenarioSkipped, build_scenario
from morf_drake.cli import learn as learning_cli
from morf_drake.cli import study as sweeps_cli
from morf_drake.executors import Terminated, raise_on_sigterm
from morf_drake.interactive.app import run_interactive
from morf_drake.interactive.session import InteractiveOptions
from morf_drake.paths import bundled_names, scenarios_dir, studies_dir, tasks_dir
from morf_drake.run import check_output_file, check_output_paths, run_scenario
from morf_drake.scenario import ScenarioError, ScenarioWarning, load_scenario, scenario_description
from morf_drake.viz.graphs import write_diagram_svg

QUICKSTART_SCENARIO = "quickstart.yaml"
#: Exit status of a user error (bad option, file, key or value).
EXIT_USAGE = 2
#: Exit status of a run that could not start for a stated reason (e.g. an absent
#: policy file with ``skip_if_missing``).
EXIT_SKIPPED = 3
#: Exit status of a run that ended early: fallen, left_terrain or diverged.
EXIT_RUN_ABORTED = 4
#: Exit status after Ctrl-C (128 + SIGINT), as shells report it.
EXIT_INTERRUPTED = 130
#: Exit status after SIGTERM (128 + SIGTERM), as shells report it.
EXIT_TERMINATED = 143


def bundled_scenarios() -> list[tuple[str, str]]:
    """(name, one-line description) of every bundled scenario, sorted by name."""
    out = []
    for p in sorted(scenarios_dir().glob("*.yaml")):
        try:
            desc = scenario_description(p)
        except ScenarioError:
            desc = "(unreadable YAML)"
        out.append((p.stem, desc))
    return out


def version_text() -> str:
    """``morf-drake X (Drake Y)``: this package's and Drake's installed versions."""
    from importlib.metadata import PackageNotFoundError, version

    def _v(dist: str) -> str:
        try:
            return version(dist)
        except PackageNotFoundError:
            return "unknown"

    return f"morf-drake {_v('morf-drake')} (Drake {_v('drake')})"


# --------------------------------------------------------------------------- option checks


def _positive_seconds(text: str) -> float:
    """argparse type: a finite duration > 0 in seconds."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a duration > 0 s, got {text}")
    return value


def _nonnegative_int(text: str) -> int:
    """argparse type: an integer ≥ 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {value}")
    return value


# --------------------------------------------------------------------------- commands


def _first_line(path: Path) -> str:
    """The first line of a YAML file's top-level ``description`` ("" if none or unreadable)."""
    try:
        raw = typed_yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError):
        return "(unreadable YAML)"
    text = " ".join(str(raw.get("description", "")).split()) if isinstance(raw, dict) else ""
    return text if len(text) <= LIST_WIDTH else text[: LIST_WIDTH - 3].rstrip() + "..."


#: Characters of a description ``morf-drake list`` shows (longer ones end in "...").
LIST_WIDTH = 100


def bundled_files() -> list[tuple[str, str, list[tuple[str, str]]]]:
    """(heading, command, [(name, one-line description)]) per kind of bundled file."""
    # The names "not found" lists (``paths.bundled_names``: none starting with "_",
    # such as the scoreboard's registry _scoreboard.yaml).
    studies = [(n, _first_line(studies_dir() / f"{n}.yaml")) for n in bundled_names(studies_dir())]
    tasks = [(n, _first_line(tasks_dir() / f"{n}.yaml")) for n in bundled_names(tasks_dir())]
    return [
        ("scenarios", "morf-drake run NAME --out DIR", bundled_scenarios()),
        ("studies", "morf-drake study NAME --out DIR", studies),
        ("learning tasks", "morf-drake learn NAME --out DIR", tasks),
    ]


def _cmd_list(_args) -> int:
    """Every bundled scenario, study and learning task, with its one-line description."""
    groups = bundled_files()
    width = max((len(n) for _, _, rows in groups for n, _ in rows), default=0)
    for i, (heading, command, rows) in enumerate(groups):
        print(f"{'' if i == 0 else chr(10)}{heading} ({command}):")
        for name, desc in rows:
            print(f"  {name:<{width}}  {desc}")
    return 0


def _wait_for_viewer(meshcat) -> None:
    """Keep the Meshcat server up until Enter; Ctrl-D or Ctrl-C end the wait too."""
    try:
        input(f"Meshcat is serving the recorded run at {meshcat.web_url()}; press Enter to exit. ")
    except (EOFError, KeyboardInterrupt):
        # End the prompt's line; leaving is what the user asked for.
        print(file=sys.stderr)


def _cmd_run(args) -> int:
    out = Path(args.out)
    html = Path(args.html) if args.html else None
    check_output_paths(out, html, out_label="--out", html_label="--html")
    # The scenario loader checks the --set syntax and values and names the
    # option that set a bad field (--set ... or --duration).
    scenario = load_scenario(args.scenario, list(args.set or []), duration=args.duration)
    flush_warnings()  # the inputs are good: say what has no effect before the run
    options = _interactive_options(args)
    if options is not None:
        result = run_interactive(scenario, out_dir=out, html=html, options=options)
    else:
        result = run_scenario(
            scenario,
            out_dir=out,
            html=html,
            meshcat=args.meshcat,
            progress=not args.no_progress,
        )
    print(result.report())
    if result.aborted is not None:
        print(f"morf-drake: run ended early: {result.aborted}", file=sys.stderr)
    if result.meshcat is not None and sys.stdin.isatty():
        # The server lives as long as this process: keep it for the viewer.
        _wait_for_viewer(result.meshcat)
    return EXIT_RUN_ABORTED if result.aborted is not None else 0


def _interactive_options(args):
    """``--interactive``: a real-time session until Stop/Ctrl-C, or ``--duration`` if given."""
    if not getattr(args, "interactive", False):
        return None
    return InteractiveOptions(until=args.duration)


def _cmd_quickstart(args) -> int:
    out = Path(args.out)
    args.scenario = str(scenarios_dir() / QUICKSTART_SCENARIO)
    args.html = str(out / "replay.html")
    args.set = []
    args.duration = None
    args.meshcat = False
    return _cmd_run(args)


def _cmd_diagram(args) -> int:
    svg = check_output_file(Path(args.svg), "--svg")
    scenario = load_scenario(args.scenario, list(args.set or []))
    built = build_scenario(scenario)
    path = write_diagram_svg(built.diagram, svg, max_depth=args.depth)
    print(f"wrote {path}")
    return 0


# --------------------------------------------------------------------------- parser


def _configure_run(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="a scenario YAML file, or the name of a bundled one")
    p.add_argument(
        "--out",
        required=True,
        help="output folder (created if needed); a re-run into it replaces the previous "
        "run's files (summary.json, timeseries.csv, scenario.yaml, overview.png, "
        "replay.html) and leaves other files alone",
    )
    p.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a scenario field by its dotted key, e.g. controller.phi0=0.2 "
        "(value parsed as YAML; repeatable)",
    )
    p.add_argument(
        "--duration",
        type=_positive_seconds,
        metavar="S",
        help="override the duration in seconds (> 0)",
    )
    p.add_argument("--html", help="also save a self-contained Meshcat HTML replay to FILE")
    p.add_argument(
        "--meshcat",
        action="store_true",
        help="serve the run live in Meshcat and print its URL; on a terminal the "
        "server stays up (with the recording to replay) until you press Enter",
    )
    p.add_argument(
        "--interactive",
        action="store_true",
        help="run in real time in Meshcat (implies --meshcat) with sliders and buttons for "
        "the supply, phi or the adapter's bias, blocking, modules, pause, save replay and "
        "stop; runs until Stop or Ctrl-C (or --duration), then writes the outputs",
    )
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bar (one is drawn only when stderr is a terminal)",
    )


def _configure_quickstart(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="results/quickstart", help="output folder")
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bar (one is drawn only when stderr is a terminal)",
    )


def _configure_diagram(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="a scenario YAML file, or the name of a bundled one")
    p.add_argument("--svg", required=True, help="output SVG file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a field")
    p.add_argument(
        "--depth",
        type=_nonnegative_int,
        default=1,
        help="how many Diagram levels to expand (an integer >= 0)",
    )


def _configure_nothing(_p: argparse.ArgumentParser) -> None:
    pass


@dataclass(frozen=True)
class Subcommand:
    """One ``morf-drake NAME`` subcommand: its help, its arguments and what it does."""

    name: str
    help: str
    configure: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]
    description: str | None = None


#: Every subcommand, in the order ``morf-drake --help`` lists them.
SUBCOMMANDS: list[Subcommand] = [
    Subcommand(
        "run",
        "run one scenario file",
        _configure_run,
        _cmd_run,
        "Build the Diagram a scenario file describes, simulate it and write "
        "DIR/summary.json (metrics with units), DIR/timeseries.csv (one named "
        "column per logged signal), DIR/scenario.yaml (the fully resolved "
        "scenario, rerunnable as is) and DIR/overview.png. The files appear only "
        "when the run has finished.",
    ),
    Subcommand(
        "quickstart",
        "the main job: MORF walking with DIL frequency adaptation",
        _configure_quickstart,
        _cmd_quickstart,
        "Run the bundled quickstart scenario (MORF walking, DIL adapting the CPG "
        "frequency through a supply drop) and write its summary, time series, "
        "overview figure and an HTML replay (DIR/replay.html).",
    ),
    Subcommand("diagram", "draw a scenario's Diagram as SVG", _configure_diagram, _cmd_diagram),
    Subcommand(
        "list",
        "list the bundled scenarios, studies and learning tasks",
        _configure_nothing,
        _cmd_list,
    ),
    Subcommand(
        "bench",
        "run speed benchmarks (print tables, write JSON)",
        configure_bench,
        run_bench,
        "Run benchmarks/NAME.py from the source checkout (default: plant_floor and "
        "scenario_speed); each prints a table and writes DIR/NAME.json.",
    ),
    Subcommand(
        "learn",
        "learn CPG-RBF weights with PIBB (a task file or a bundled task)",
        learning_cli.configure_learn,
        learning_cli.run_learn,
        "Run a learning task: PIBB iterations of parallel roll-outs; writes "
        "DIR/learning.csv, policy.json (best roll-out), policy_final.json, "
        "checkpoint.json (resume with --resume) and the learning-curve figures.",
    ),
    Subcommand(
        "policy",
        "export or show a policy file",
        learning_cli.configure_policy,
        learning_cli.run_policy,
    ),
]


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr (exit status 2)."""

    def error(self, message: str):  # noqa: D102 (argparse API)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


def make_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="morf-drake",
        description="Adaptive CPG-based locomotion control as Drake diagrams.",
    )
    parser.add_argument(
        "--version",
        action="version",
        version=version_text(),
        help="print the morf-drake and Drake versions and exit",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for cmd in SUBCOMMANDS:
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.description or cmd.help)
        cmd.configure(p)
        p.set_defaults(func=cmd.run)
    sweeps_cli.add_subcommands(sub)
    return parser


def _one_line(error: BaseException) -> str:
    return " ".join(str(error).split())


#: Warnings of the running command not printed yet (see :func:`flush_warnings`).
_PENDING_WARNINGS: list[str] = []


def _show_warning(message, category, *_args, **_kwargs) -> None:
    """Keep a warning until the command's inputs are checked (see :func:`flush_warnings`)."""
    _PENDING_WARNINGS.append(_one_line(message))


def flush_warnings() -> None:
    """Print the kept warnings, one ``morf-drake: warning:`` line each.

    A command calls it once its inputs have passed every check (``run``
    before it simulates); :func:`main` calls it when the command ends. When
    the command fails on its inputs instead, the kept warnings become part
    of its one error line (:func:`_error_line`), so a bad input is still one
    line on stderr.
    """
    for text in _PENDING_WARNINGS:
        print(f"morf-drake: warning: {text}", file=sys.stderr)
    _PENDING_WARNINGS.clear()


def _error_line(error: BaseException) -> str:
    """The one stderr line of a failed command, with the warnings kept before it."""
    line = f"morf-drake: error: {_one_line(error)}"
    if _PENDING_WARNINGS:
        n = len(_PENDING_WARNINGS)
        line += f" (after {n} warning{'s' if n > 1 else ''}: {'; '.join(_PENDING_WARNINGS)})"
        _PENDING_WARNINGS.clear()
    return line


def main(argv: list[str] | None = None) -> int:
    """Run the command line ``argv``; returns the exit status.

    SIGTERM (a job scheduler's stop, ``kill``) is handled as Ctrl-C is: the
    running command ends its worker processes, keeps what has finished and
    the process exits with status 143 (130 after Ctrl-C).
    """
    previous = None
    main_thread = threading.current_thread() is threading.main_thread()
    if main_thread:
        previous = signal.signal(signal.SIGTERM, raise_on_sigterm)
    try:
        return _main(argv)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        if argv is None and main_thread:
            # The process's own command has finished and said so: a signal
            # in the interpreter's shutdown must not replace its exit status.
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)


def _main(argv: list[str] | None) -> int:
    _PENDING_WARNINGS.clear()
    try:
        args = make_parser().parse_args(argv)
        try:
            with warnings.catch_warnings():
                # A scenario value without effect (an event after the end) is one line too.
                warnings.simplefilter("always", ScenarioWarning)
                warnings.showwarning = _show_warning
                rc = args.func(args)
            flush_warnings()
            return rc
        except ScenarioSkipped as e:
            flush_warnings()
            print(f"morf-drake: skipped: {_one_line(e)}", file=sys.stderr)
            return EXIT_SKIPPED
        except (ScenarioError, FileNotFoundError, ValueError) as e:
            # ScenarioError is a ValueError; builders' option checks raise
            # ValueError naming the option. Either is the user's to fix.
            print(_error_line(e), file=sys.stderr)
            return EXIT_USAGE
        except Exception:
            flush_warnings()  # then the traceback of a failure that is not the user's
            raise
    except KeyboardInterrupt as e:
        flush_warnings()
        if sys.stderr.isatty():
            sys.stderr.write("\n")  # end a progress bar's or a prompt's line
        what = "terminated (SIGTERM)" if isinstance(e, Terminated) else "interrupted"
        print(f"morf-drake: {what}; no outputs written", file=sys.stderr)
        return EXIT_TERMINATED if isinstance(e, Terminated) else EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
