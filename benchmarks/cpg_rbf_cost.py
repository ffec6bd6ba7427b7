"""The CPG-RBF network's cost: ``morf_reference_policy`` with each implementation vs its replay.

For each plant step, builds the reference policy with the Python layers, the
C++ layers and the fused network (``add_cpg_rbf(implementation=...)``) and
the scenario's own replay (``plant_floor.build_replay``: its recorded
targets through a ``TrajectorySource``, no controller, no logs), then runs
them interleaved ``--reps`` times and prints the minimum CPU time of
``AdvanceTo`` of each (the noise of a shared machine only slows a run) and
its ratio to the replay. A second replay Diagram (``replay_b``) gives the
A/A ratio, the resolution of the measurement. Writes ``cpg_rbf_cost.json``.

Usage::

    python benchmarks/cpg_rbf_cost.py [--reps 7] [--steps 0.004 0.016666666666666666]
        [--durations 5 10] [--out results/bench]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import plant_floor  # noqa: E402

IMPLEMENTATIONS = ("python", "cxx", "fused")


def measure(step: float, duration: float, reps: int) -> dict:
    """{variant: [CPU s of AdvanceTo per repetition]} for one plant step."""
    variants = {}
    for layers in IMPLEMENTATIONS:
        run, why = plant_floor.build_controller("morf_reference_policy", step, duration, layers)
        if run is None:
            raise SystemExit(f"cpg_rbf_cost: {why}")
        variants[layers] = run
    (sc, table), _ = plant_floor.record_controller("morf_reference_policy", step, duration)
    for name in ("replay", "replay_b"):
        diagram, init, _ = plant_floor.build_replay(sc, table)
        variants[name] = plant_floor.plant_run(diagram, init, duration)
    cpu = {k: [] for k in variants}
    for _ in range(reps):
        for k, run in variants.items():
            timings: dict = {}
            run(timings)
            cpu[k].append(timings["advance"][1])
    return cpu


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--reps", type=int, default=7)
    p.add_argument("--steps", type=float, nargs="+", default=[0.004, 1 / 60])
    p.add_argument("--durations", type=float, nargs="+", default=[5.0, 10.0])
    p.add_argument("--out", default="results/bench")
    a = p.parse_args(argv)
    if len(a.durations) != len(a.steps):
        p.error("--durations needs one value per --steps value")
    out = {}
    for step, duration in zip(a.steps, a.durations, strict=True):
        cpu = measure(step, duration, a.reps)
        mins = {k: min(v) for k, v in cpu.items()}
        print(f"plant step {step * 1e3:.1f} ms, {duration:g} s simulated, min of {a.reps}:")
        print("  variant    CPU s   / replay")
        for k, v in mins.items():
            print(f"  {k:9s} {v:6.3f}   {v / mins['replay']:.3f}")
        out[f"{step:.6f}"] = {"duration": duration, "min": mins, "all": cpu}
    folder = Path(a.out)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "cpg_rbf_cost.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
