"""The ``morf-drake`` command line.

Subcommands:

* ``quickstart --out DIR``: the main job on its small default — MORF walking
  with the Dual Integral Learner adapting its frequency through a supply drop;
  writes the run summary, time series, overview figure and a Meshcat HTML
  replay into DIR.
* ``run SCENARIO.yaml --out DIR [--set k=v ...] [--duration S] [--html FILE]
  [--meshcat] [--no-progress]``: run one scenario file.
* ``diagram SCENARIO.yaml --svg FILE``: draw the built Diagram's system graph.
* ``list``: the bundled scenarios with a one-line description each.

Errors a user can act on (an unknown key, a value out of range, a missing
file) print one line naming the problem and exit with status 2; a scenario
that cannot run here for a stated reason (an absent policy file it marks
``skip_if_missing``) prints the reason and exits with status 3.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from morf_drake.paths import scenarios_dir
from morf_drake.scenario import ScenarioError
from morf_drake.sweeps import cli as sweeps_cli

QUICKSTART_SCENARIO = "quickstart.yaml"
#: Exit status of a run that could not start for a stated reason (e.g. an absent
#: policy file with ``skip_if_missing``).
EXIT_SKIPPED = 3


def _scenario_path(name: str) -> Path:
    """A path as given, or the name of a bundled scenario (with or without .yaml)."""
    p = Path(name)
    if p.is_file():
        return p
    bundled = scenarios_dir() / (name if name.endswith(".yaml") else f"{name}.yaml")
    if bundled.is_file():
        return bundled
    raise ScenarioError(
        f"scenario file not found: {name} (not a file, nor a bundled scenario; "
        "see `morf-drake list`)"
    )


def bundled_scenarios() -> list[tuple[str, str]]:
    """(name, one-line description) of every bundled scenario, sorted by name."""
    import yaml

    out = []
    for p in sorted(scenarios_dir().glob("*.yaml")):
        try:
            raw = yaml.safe_load(p.read_text()) or {}
            desc = str(raw.get("description", "")).strip().splitlines()
        except yaml.YAMLError:
            desc = ["(unreadable YAML)"]
        out.append((p.stem, desc[0] if desc else ""))
    return out


def _cmd_list(_args) -> int:
    rows = bundled_scenarios()
    width = max((len(n) for n, _ in rows), default=0)
    for name, desc in rows:
        print(f"{name:<{width}}  {desc}")
    return 0


def _cmd_run(args) -> int:
    from morf_drake.run import run_scenario
    from morf_drake.scenario import load_scenario

    overrides = list(args.set or [])
    if args.duration is not None:
        overrides.append(f"duration={args.duration}")
    scenario = load_scenario(_scenario_path(args.scenario), overrides)
    result = run_scenario(
        scenario,
        out_dir=Path(args.out),
        html=Path(args.html) if args.html else None,
        meshcat=args.meshcat,
        progress=not args.no_progress,
    )
    print(result.report())
    if result.meshcat is not None and sys.stdin.isatty():
        # The server lives as long as this process: keep it for the viewer.
        input(
            f"Meshcat is serving the recorded run at {result.meshcat.web_url()}; "
            "press Enter to exit. "
        )
    return 0


def _cmd_quickstart(args) -> int:
    out = Path(args.out)
    args.scenario = str(scenarios_dir() / QUICKSTART_SCENARIO)
    args.html = str(out / "replay.html")
    args.set = []
    args.duration = None
    args.meshcat = False
    return _cmd_run(args)


def _cmd_diagram(args) -> int:
    from morf_drake.build import build_scenario
    from morf_drake.scenario import load_scenario
    from morf_drake.viz.graphs import write_diagram_svg

    scenario = load_scenario(_scenario_path(args.scenario), list(args.set or []))
    built = build_scenario(scenario)
    path = write_diagram_svg(built.diagram, Path(args.svg), max_depth=args.depth)
    print(f"wrote {path}")
    return 0


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="morf-drake",
        description="Adaptive CPG-based locomotion control as Drake diagrams.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser(
        "run",
        help="run one scenario file",
        description=(
            "Build the Diagram a scenario file describes, simulate it and write "
            "DIR/summary.json (metrics with units), DIR/timeseries.csv (one named "
            "column per logged signal), DIR/scenario.yaml (the fully resolved "
            "scenario, rerunnable as is) and DIR/overview.png."
        ),
    )
    p.add_argument("scenario", help="a scenario YAML file, or the name of a bundled one")
    p.add_argument("--out", required=True, help="output folder (created if needed)")
    p.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a scenario field by its dotted key, e.g. controller.phi0=0.2 "
        "(value parsed as YAML; repeatable)",
    )
    p.add_argument("--duration", type=float, help="override the duration in seconds")
    p.add_argument("--html", help="also save a self-contained Meshcat HTML replay to FILE")
    p.add_argument(
        "--meshcat",
        action="store_true",
        help="serve the run live in Meshcat and print its URL; on a terminal the "
        "server stays up (with the recording to replay) until you press Enter",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser(
        "quickstart",
        help="the main job: MORF walking with DIL frequency adaptation",
        description=(
            "Run the bundled quickstart scenario (MORF walking, DIL adapting the CPG "
            "frequency through a supply drop) and write its summary, time series, "
            "overview figure and an HTML replay (DIR/replay.html)."
        ),
    )
    p.add_argument("--out", default="results/quickstart", help="output folder")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_quickstart)

    p = sub.add_parser("diagram", help="draw a scenario's Diagram as SVG")
    p.add_argument("scenario", help="a scenario YAML file, or the name of a bundled one")
    p.add_argument("--svg", required=True, help="output SVG file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a field")
    p.add_argument("--depth", type=int, default=1, help="how many Diagram levels to expand")
    p.set_defaults(func=_cmd_diagram)

    p = sub.add_parser("list", help="list the bundled scenarios")
    p.set_defaults(func=_cmd_list)
    sweeps_cli.add_subcommands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = make_parser().parse_args(argv)
    from morf_drake.build import ScenarioSkipped

    try:
        return args.func(args)
    except ScenarioSkipped as e:
        print(f"morf-drake: skipped: {e}", file=sys.stderr)
        return EXIT_SKIPPED
    except (ScenarioError, FileNotFoundError, ValueError) as e:
        # ScenarioError is a ValueError; builders' option checks raise
        # ValueError naming the option. Either is the user's to fix.
        print(f"morf-drake: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
