"""``morf-drake bench [NAME ...]``: run the speed benchmarks under ``benchmarks/``.

Each benchmark is a script ``benchmarks/NAME.py`` with a ``main(argv)`` that
prints a table and writes its figures as JSON (``results/bench/NAME.json``
unless ``--out`` names another folder). With no NAME the speed benchmarks in
:data:`SPEED_BENCHMARKS` run in turn. The scripts live in the source checkout
(they are not part of an installed wheel).
"""

from __future__ import annotations

import importlib
import json
import sys
from pathlib import Path

#: Benchmarks run by ``morf-drake bench`` without names (the speed targets).
SPEED_BENCHMARKS = ("plant_floor", "scenario_speed")

#: Folder of the JSON results unless ``--out`` is given.
DEFAULT_OUT = Path("results") / "bench"

_out_dir: Path = DEFAULT_OUT


def benchmarks_dir() -> Path:
    """The checkout's ``benchmarks/`` folder.

    Beside the package in an editable install (``pip install -e .``); after a
    plain ``pip install .`` the package lives in site-packages, and the
    folder is found in the working directory (the checkout one runs from)
    or, failing that, in a parent of it.
    """
    beside = Path(__file__).resolve().parent.parent / "benchmarks"
    if (beside / "harness.py").is_file():
        return beside
    here = Path.cwd().resolve()
    for folder in (here, *here.parents):
        if (folder / "benchmarks" / "harness.py").is_file():
            return folder / "benchmarks"
    return beside


def available() -> list[str]:
    """Names of the benchmark scripts (``benchmarks/*.py`` with a ``main(argv)``)."""
    folder = benchmarks_dir()
    if not folder.is_dir():
        return []
    return sorted(
        p.stem for p in folder.glob("*.py") if "def main(argv" in p.read_text(encoding="utf-8")
    )


def write_json(name: str, results: dict, path: str | Path | None = None) -> Path:
    """Write one benchmark's results to ``path`` (default ``<out>/<name>.json``)."""
    target = Path(path) if path else _out_dir / f"{name}.json"
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {target}")
    return target


def load(name: str):
    """The benchmark script ``benchmarks/NAME.py`` as the module ``NAME``.

    The folder goes on the import path first (once), as ``python
    benchmarks/NAME.py`` puts it there, so that the scripts import each other
    and their shared ``harness`` module as siblings (``import harness``).
    """
    folder = str(benchmarks_dir())
    if folder not in sys.path:
        sys.path.insert(0, folder)
    return importlib.import_module(name)


def configure_bench(p) -> None:
    """The ``bench`` subcommand's arguments."""
    p.add_argument(
        "names", nargs="*", help=f"benchmarks to run (default: {', '.join(SPEED_BENCHMARKS)})"
    )
    p.add_argument("--duration", type=float, help="simulated seconds per run")
    p.add_argument(
        "--reps",
        type=int,
        help="interleaved repetitions (plant_floor: rounds, estimate a minimum; "
        "scenario_speed: median)",
    )
    p.add_argument("--out", default=str(DEFAULT_OUT), help="folder of the JSON results")


def run_bench(args) -> int:
    """Run the named benchmarks; exit status 2 for an unknown name or a missing folder."""
    global _out_dir
    names = list(args.names) or list(SPEED_BENCHMARKS)
    known = available()
    if not known:
        print(
            "morf-drake: error: bench: the benchmarks are scripts of the source checkout, "
            "not of the installed package; run `morf-drake bench` inside the checkout "
            "(the folder holding benchmarks/), or `python benchmarks/NAME.py` there",
            file=sys.stderr,
        )
        return 2
    unknown = [n for n in names if n not in known]
    if unknown:
        print(
            f"morf-drake: error: bench: unknown benchmark {', '.join(unknown)}; "
            f"choose from {', '.join(known)}",
            file=sys.stderr,
        )
        return 2
    if args.duration is not None and args.duration <= 0:
        print("morf-drake: error: bench --duration must be > 0", file=sys.stderr)
        return 2
    if args.reps is not None and args.reps < 1:
        print("morf-drake: error: bench --reps must be >= 1", file=sys.stderr)
        return 2
    _out_dir = Path(args.out)
    for name in names:
        module = load(name)
        argv = []
        if args.duration is not None:
            argv += ["--duration", str(args.duration)]
        if args.reps is not None and name in SPEED_BENCHMARKS:
            argv += ["--reps", str(args.reps)]
        print(f"== {name}")
        module.main(argv)
    return 0
