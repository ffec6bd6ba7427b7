"""CPU time of building a scenario's Diagram, and of loading scenario text, in one process.

Each bundled scenario (and MORF's CPG-RBF pattern without a policy file,
which fits the designed base gait) is built once to warm the process's
caches (model text, SO(2) orbits, RBF centres, the designed gait), then
``--repeats`` more times; the mean CPU time per build is printed. Then
``scenario_from_yaml`` on ``--texts`` different texts (no text cache can
help), per call::

    python benchmarks/build_cost.py [--repeats 5] [--texts 200]

Prints one line per scenario and one for the text loads.
"""

from __future__ import annotations

import argparse
import time

from morf_drake.build import build_scenario
from morf_drake.paths import scenarios_dir
from morf_drake.scenario import load_scenario, scenario_from_yaml

CPG_RBF = "duration: 1\ncontroller: {pattern: cpg_rbf}\n"


def cpu_per_call(fn, repeats: int) -> float:
    """Mean CPU seconds of ``fn()`` over ``repeats`` calls (after one warm-up call)."""
    fn()
    t = time.process_time()
    for _ in range(repeats):
        fn()
    return (time.process_time() - t) / repeats


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--texts", type=int, default=200)
    args = p.parse_args(argv)
    if args.repeats < 1 or args.texts < 1:
        p.error("--repeats and --texts must be >= 1")
    cases = [("morf, cpg_rbf pattern, no policy file", scenario_from_yaml(CPG_RBF))]
    cases += [(f.stem, load_scenario(f)) for f in sorted(scenarios_dir().glob("*.yaml"))]
    for name, scenario in cases:
        cpu = cpu_per_call(lambda s=scenario: build_scenario(s), args.repeats)
        print(f"build {name:40s} {cpu * 1e3:8.1f} ms CPU")
    texts = [f"duration: {k}\nrobot: {{supply_voltage: 12}}\n" for k in range(1, args.texts + 1)]
    t = time.process_time()
    for text in texts:
        scenario_from_yaml(text)
    per = (time.process_time() - t) / len(texts)
    print(f"scenario_from_yaml, {len(texts)} different texts: {per * 1e3:.3f} ms CPU per call")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
