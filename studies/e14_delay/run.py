"""MORF's forward-model delay d, identified from walking runs (SPEC 2.2; Paper V; E14).

Paper V's forward model is the command delayed by the system delay,
f(n) = c(n − d), so that the DIL's error is taken sample by sample on any
learned pattern. d is identified here, not assumed: MORF walks open loop
(no frequency adaptation) with a pattern at a fixed φ; for every lag d =
0 … 10 controller steps the mean |target(n − d) − q(n)| over the 18 joints
(and over BC0, the joint the DIL feeds back) is taken after the 1 s hold and
1 s of settling (``morf_drake.measures.lag_errors``); the identified d is
the lag of the smallest error. Patterns: the bundled learned CPG-RBF base
gait (``base_walking_s1``) and the robot's CPG gait; φ from the learning
frequency 0.30 Hz (0.0314) up to 0.30 (2.9 Hz).

The value used by every scenario whose ``forward_model_delay`` is null
(the E14 scenarios too) is ``morf_drake.robots.registry.IDENTIFIED_DELAY_STEPS``;
this script reports whether the measurement agrees with it.

Usage::

    python studies/e14_delay/run.py --out results/e14_delay
    python studies/e14_delay/run.py --out /tmp/d --phis 0.1 --duration 3 --patterns cpg_rbf
    python studies/e14_delay/run.py --out results/e14_delay_learned --patterns cpg_rbf \
      --policy results/e14_policy.json   # another CPG-RBF pattern (its base weights)
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from morf_drake.build import build_scenario
from morf_drake.measures import lag_errors
from morf_drake.paths import policies_dir
from morf_drake.robots.registry import IDENTIFIED_DELAY_STEPS
from morf_drake.scenario import scenario_from_yaml
from morf_drake.simulation import simulate
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.viz.plotting import new_figure, save

#: φ values (rad per controller step): 0.30 Hz (Paper V's learning frequency) … 2.9 Hz.
PHIS = (0.0314, 0.06, 0.1, 0.15, 0.2, 0.25, 0.3)
#: Lags tried (controller steps).
MAX_LAG = 10
#: Samples before this time are left out (s): the 1 s hold and 1 s of settling.
SKIP = 2.0


def run_one(pattern: str, phi: float, duration: float, policy_file: str = "") -> dict:
    """One open-loop walking run; the lag errors (all joints, BC0) and the identified d.

    ``policy_file``: the CPG-RBF pattern's policy (default the bundled ``base_walking_s1``).
    """
    default = str(policies_dir() / "base_walking_s1.json")
    policy = (
        (str(Path(policy_file).resolve()) if policy_file else default)
        if pattern == "cpg_rbf"
        else ""
    )
    text = (
        f"duration: {duration}\n"
        f"controller: {{pattern: {pattern}, phi0: {phi}, hold_time: 1.0, "
        f"policy: {{file: {json.dumps(policy)}}}}}\n"
        "logging: {torques: false}\n"
    )
    table = simulate(build_scenario(scenario_from_yaml(text)))
    keep = np.asarray(table["time"]) >= SKIP
    joints = [k[len("target_") :] for k in table if k.startswith("target_")]
    c = np.column_stack([table[f"target_{j}"][keep] for j in joints])
    a = np.column_stack([table[f"position_{j}"][keep] for j in joints])
    e_all = lag_errors(c, a, MAX_LAG)
    e_bc0 = lag_errors(table["target_BC0"][keep], table["position_BC0"][keep], MAX_LAG)
    return {
        "pattern": pattern,
        "phi": phi,
        "frequency_hz": phi / (2 * np.pi * CONTROL_PERIOD),
        "errors_all": e_all.tolist(),
        "errors_bc0": e_bc0.tolist(),
        "d_all": int(np.argmin(e_all)),
        "d_bc0": int(np.argmin(e_bc0)),
    }


def report(rows: list[dict], out: Path, command: str) -> str:
    """report.md: the identified d per run, the value used, and how it was found."""
    ds = sorted({r["d_all"] for r in rows} | {r["d_bc0"] for r in rows})
    used = IDENTIFIED_DELAY_STEPS["morf"]
    lines = [
        "# MORF's forward-model delay (E14, Paper V's forward model with delay)",
        "",
        f"Command: `{command}`",
        "",
        "Method: MORF walking open loop at a fixed φ; for each lag d the mean",
        "|target(n − d) − q(n)| after t = 2 s (all 18 joints, and BC0 alone); the",
        "identified d minimises it. The reference code used d = 5 (SPEC 2.2).",
        "",
        "| pattern | φ | f (Hz) | d (18 joints) | d (BC0) | error at d (rad) | error at d = 0 |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        e = r["errors_all"]
        lines.append(
            f"| {r['pattern']} | {r['phi']:.4f} | {r['frequency_hz']:.2f} | {r['d_all']} | "
            f"{r['d_bc0']} | {e[r['d_all']]:.4f} | {e[0]:.4f} |"
        )
    verdict = (
        f"every run identifies d = {ds[0]}" if len(ds) == 1 else f"the runs identify d in {ds}"
    )
    lines += [
        "",
        f"**Result:** {verdict} controller steps ({1000 * ds[0] * CONTROL_PERIOD:.0f} ms at 60 Hz"
        f" for d = {ds[0]}). The value scenarios use (``IDENTIFIED_DELAY_STEPS['morf']``) is "
        f"{used}: {'the same' if ds == [used] else 'DIFFERENT'}.",
        "",
        "![error against lag](delay_errors.png)",
        "",
    ]
    text = "\n".join(lines)
    (out / "report.md").write_text(text, encoding="utf-8")
    return text


def figure(rows: list[dict], out: Path) -> None:
    fig, (ax,) = new_figure(figsize=(7, 4))
    for r in rows:
        style = "-" if r["pattern"] == "cpg_rbf" else "--"
        ax.plot(r["errors_all"], style, marker="o", ms=3, label=f"{r['pattern']} φ={r['phi']:g}")
    ax.set_xlabel("lag d (controller steps)")
    ax.set_ylabel("mean |target(n−d) − q(n)| (rad)")
    ax.legend(fontsize=6, ncol=2)
    save(fig, out / "delay_errors.png")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--phis", default=",".join(str(p) for p in PHIS), help="φ list")
    parser.add_argument("--duration", type=float, default=8.0, help="s per run")
    parser.add_argument("--patterns", default="cpg_rbf,cpg", help="cpg_rbf and/or cpg")
    parser.add_argument(
        "--policy", default="", help="the CPG-RBF pattern's policy file (default base_walking_s1)"
    )
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    wall, cpu = time.perf_counter(), time.process_time()
    rows = [
        run_one(p, float(phi), args.duration, args.policy)
        for p in args.patterns.split(",")
        for phi in args.phis.split(",")
    ]
    (out / "delay.json").write_text(json.dumps(rows, indent=1), encoding="utf-8")
    figure(rows, out)
    command = "python studies/e14_delay/run.py " + " ".join(argv or sys.argv[1:])
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    command += f"  # {wall:.0f} s wall, {cpu:.0f} s CPU"
    print(report(rows, out, command))
    return 0


if __name__ == "__main__":
    sys.exit(main())
