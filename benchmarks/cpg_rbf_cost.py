"""The CPG-RBF network's cost: ``morf_reference_policy`` with each implementation vs its replay.

For each plant step, builds the reference policy with the Python layers, the
C++ layers and the fused network (``add_cpg_rbf(implementation=...)``) and
the scenario's own replay (``plant_floor.build_replay``: its recorded
targets through a ``TrajectorySource``, no controller, no logs), then times
the ``AdvanceTo`` calls of each (CPU seconds) in ``--reps`` interleaved
rounds and prints each estimate (the sum of each simulated second's minimum
over the rounds: the noise of a shared machine only slows a run) and its
ratio to the replay, with their ranges (``harness.py``). A second replay
Diagram (``replay_b``) gives the A/A ratio, the resolution of the
measurement. Writes ``cpg_rbf_cost.json``.

Usage::

    python benchmarks/cpg_rbf_cost.py [--reps 7] [--steps 0.004 0.016666666666666666]
        [--durations 5 10] [--out results/bench]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import harness
import plant_floor

IMPLEMENTATIONS = ("python", "cxx", "fused")


def measure(step: float, duration: float, reps: int) -> dict:
    """:func:`harness.measure` of every implementation and two replays at one plant step."""
    variants = {}
    for layers in IMPLEMENTATIONS:
        run, why = plant_floor.build_controller("morf_reference_policy", step, duration, layers)
        if run is None:
            raise SystemExit(f"cpg_rbf_cost: {why}")
        variants[layers] = lambda run=run: harness.advance_pieces(run)
    (sc, table), _ = plant_floor.record_controller("morf_reference_policy", step, duration)
    for name in ("replay", "replay_b"):
        diagram, init, _ = plant_floor.build_replay(sc, table)
        run = plant_floor.plant_run(diagram, init, duration)
        variants[name] = lambda run=run: harness.advance_pieces(run)
    pairs = [(k, "replay") for k in IMPLEMENTATIONS]
    return harness.measure(variants, reps, pairs=pairs, again=("replay_b", "replay"))


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--reps", type=int, default=7, help="interleaved rounds")
    p.add_argument("--steps", type=float, nargs="+", default=[0.004, 1 / 60])
    p.add_argument("--durations", type=float, nargs="+", default=[5.0, 10.0])
    p.add_argument("--out", default="results/bench")
    a = p.parse_args(argv)
    if len(a.durations) != len(a.steps):
        p.error("--durations needs one value per --steps value")
    if a.reps < 1:
        p.error(f"--reps must be >= 1, got {a.reps}")
    out = {}
    for step, duration in zip(a.steps, a.durations, strict=True):
        m = measure(step, duration, a.reps)
        print(f"plant step {step * 1e3:.1f} ms, {duration:g} s simulated; CPU s of AdvanceTo")
        harness.print_table(m, label=f"{step * 1e3:.1f} ms", column="plant step")
        mins = {k: v["estimate"] for k, v in m["variants"].items()}
        all_cpu = {k: v["cpu_samples"] for k, v in m["variants"].items()}
        out[f"{step:.6f}"] = {"duration": duration, "min": mins, "all": all_cpu, "timing": m}
    folder = Path(a.out)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "cpg_rbf_cost.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
