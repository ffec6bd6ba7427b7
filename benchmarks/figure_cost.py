"""CPU cost of the overview figure ``morf-drake run`` writes (morf_drake.viz.figures).

    python benchmarks/figure_cost.py [--duration 1] [--reps 5] [--against FILE] [NAME ...]

Simulates each bundled scenario once (``--duration`` seconds), then times
(process CPU time in ``--reps`` interleaved rounds, the sum of each piece's
minimum with its range: ``harness.py``) :func:`overview_figure` of its
table in two pieces: building the figure with its layout, and writing the
PNG. A synthetic 600 s table (36 000 samples, the
length of a long study run) shows the line thinning. ``--against FILE`` loads
another version of ``morf_drake/viz/figures.py`` (e.g. from a worktree of an
older commit) and times it interleaved with the current one, printing the
ratio with its range. Writes ``results/bench/figure_cost.json`` (``morf-drake bench --out``).
"""

from __future__ import annotations

import argparse
import functools
import importlib.util
import tempfile
import time
import warnings
from pathlib import Path

import harness
import numpy as np

from morf_drake.paths import scenarios_dir
from morf_drake.run import run_scenario
from morf_drake.scenario import ScenarioWarning, load_scenario
from morf_drake.viz import figures

DEFAULT_NAMES = ("quickstart", "sled_light_dil", "gummiarm_sawing_dil_block")


def _load_figures(path: str):
    spec = importlib.util.spec_from_file_location("figure_cost_against", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _long_table() -> dict:
    t = np.arange(0.0, 600.0, 1 / 60)
    rng = np.random.default_rng(0)
    err = np.abs(np.sin(3 * t)) * 0.05 + rng.normal(0, 0.005, len(t))
    return {
        "time": t,
        "phi": 0.1 + 0.02 * np.tanh(t / 100),
        "tracking_error": err,
        "tracking_error_filtered": np.convolve(err, np.ones(60) / 60, mode="same"),
        "body_x": 0.3 * t,
    }


def _time_one(module, table, title, options, out: Path) -> list[float]:
    """(build + layout, PNG write) CPU seconds of one overview figure."""
    t0 = time.process_time()
    fig = module.make_overview_figure(table, title, **options)
    t1 = time.process_time()
    if hasattr(module, "save"):  # current module: the shared writer
        module.save(fig, out)
    else:
        fig.savefig(out, dpi=getattr(module, "DPI", 110))
    t2 = time.process_time()
    import matplotlib.pyplot as plt

    plt.close("all")  # older versions made pyplot figures
    return [t1 - t0, t2 - t1]


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=list(DEFAULT_NAMES))
    parser.add_argument("--duration", type=float, default=1.0)
    parser.add_argument("--reps", type=int, default=5, help="interleaved rounds")
    parser.add_argument("--against", help="another figures.py to time interleaved")
    args = parser.parse_args(argv)
    other = _load_figures(args.against) if args.against else None
    cases = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name in args.names:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ScenarioWarning)
                sc = load_scenario(scenarios_dir() / f"{name}.yaml", [f"duration={args.duration}"])
                result = run_scenario(sc, tmp / name, progress=False)
            # The options carry the run's own title (overview_options); the table's is used.
            options = {k: v for k, v in result.figure_options.items() if k != "title"}
            title = result.figure_options.get("title", sc.description)
            cases.append((name, result.table, title, options))
        cases.append(("synthetic 600 s", _long_table(), "long run", {}))
        rows = {}
        for label, table, title, options in cases:
            versions = {"current": figures} | ({"against": other} if other else {})
            variants = {
                key: functools.partial(_time_one, module, table, title, options, tmp / "o.png")
                for key, module in versions.items()
            }
            # The warm-up run (font cache, first-use imports) is the harness's untimed one.
            m = harness.measure(variants, args.reps, pairs=[("current", "against")] * bool(other))
            if not rows:
                print("pieces of a sample: build + layout, write the PNG")
            case = f"{label} ({len(table['time'])} samples)"
            harness.print_table(
                m, label=case, column="figure", unit="ms", scale=1e3, digits=0, head=not rows
            )
            row = {}
            for key, v in m["variants"].items():
                build, write = (min(col) for col in zip(*v["pieces"], strict=True))
                row[key] = {
                    "build_layout_s": build,
                    "write_png_s": write,
                    "total_s": v["estimate"],
                }
            if other:
                row["ratio"] = m["ratios"]["current / against"]["ratio"]
                row["ratio_spread"] = m["ratios"]["current / against"]
            rows[label] = row
    results = {"duration_s": args.duration, "reps": args.reps, "figures": rows}
    from morf_drake.bench import write_json

    write_json("figure_cost", results)
    return results


if __name__ == "__main__":
    main()
