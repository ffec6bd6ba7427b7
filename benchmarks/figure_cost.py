"""CPU cost of the overview figure ``morf-drake run`` writes (morf_drake.viz.figures).

    python benchmarks/figure_cost.py [--duration 1] [--reps 5] [--against FILE] [NAME ...]

Simulates each bundled scenario once (``--duration`` seconds), then times
(process CPU time, median of ``--reps``; robust to other load on a shared
machine) :func:`overview_figure` of its table: building the figure with its
layout, and writing the PNG. A synthetic 600 s table (36 000 samples, the
length of a long study run) shows the line thinning. ``--against FILE`` loads
another version of ``morf_drake/viz/figures.py`` (e.g. from a worktree of an
older commit) and times it interleaved with the current one, printing the
ratio. Writes ``results/bench/figure_cost.json`` (``morf-drake bench --out``).
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import tempfile
import time
import warnings
from pathlib import Path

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


def _time_one(module, table, title, options, out: Path) -> tuple[float, float]:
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
    return t1 - t0, t2 - t1


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=list(DEFAULT_NAMES))
    parser.add_argument("--duration", type=float, default=1.0)
    parser.add_argument("--reps", type=int, default=5)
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
            cases.append((name, result.table, sc.description, result.figure_options))
        cases.append(("synthetic 600 s", _long_table(), "long run", {}))
        rows = {}
        head = ("figure", "samples", "build+layout", "write PNG", "total")
        print(f"{head[0]:28s} {head[1]:>7s} {head[2]:>13s} {head[3]:>10s} {head[4]:>8s}")
        for label, table, title, options in cases:
            versions = {"current": figures} | ({"against": other} if other else {})
            times = {k: [] for k in versions}
            for module in versions.values():  # warm-up (font cache, first-use imports)
                _time_one(module, table, title, options, tmp / "o.png")
            for rep in range(args.reps):
                order = list(versions) if rep % 2 == 0 else list(versions)[::-1]
                for key in order:
                    sample = _time_one(versions[key], table, title, options, tmp / "o.png")
                    times[key].append(sample)
            row = {}
            for key, samples in times.items():
                build = statistics.median(s[0] for s in samples)
                write = statistics.median(s[1] for s in samples)
                total = statistics.median(s[0] + s[1] for s in samples)
                row[key] = {"build_layout_s": build, "write_png_s": write, "total_s": total}
                print(
                    f"{label + ('' if key == 'current' else ' [against]'):28s} "
                    f"{len(table['time']):7d} {build * 1e3:10.0f} ms {write * 1e3:7.0f} ms "
                    f"{total * 1e3:5.0f} ms"
                )
            if other:
                row["ratio"] = row["current"]["total_s"] / row["against"]["total_s"]
                print(f"{'':28s} current / against: {row['ratio']:.2f}")
            rows[label] = row
    results = {"duration_s": args.duration, "reps": args.reps, "figures": rows}
    from morf_drake.bench import write_json

    write_json("figure_cost", results)
    return results


if __name__ == "__main__":
    main()
