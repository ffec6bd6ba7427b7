"""E1 — DL and DIL against a square-wave setpoint (SPEC 4, E1; Papers I/II Figs. 2–3).

The setpoint steps 0 → +1 → −1 (brief) → +1. Each learner runs in the
stand-alone :class:`~morf_drake.systems.learners.SetpointDemo`
(e(n) = f(n) − x(n−1)), simulated with Drake's Simulator at 60 Hz.

Reported per run:
* the error at the end of every plateau (DIL → 0; the DL keeps
  e = f / (1 + B_f/(1−A_f) + B_s/(1−A_s)));
* the rise time of each +1 plateau: time from its onset until x first reaches
  90 % of the value x settled to at the end of the first +1 plateau. A
  shorter second rise, although it starts from below the initial output, is
  savings in relearning.

Usage::

    python studies/e1_dual_learners/run.py --out results/e1
    python studies/e1_dual_learners/run.py --out /tmp/e1 --plateaus 2,20,1,20
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from morf_drake.simulation import run_and_collect
from morf_drake.systems.learners import LearnerParameters, SetpointDemo
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.viz.plotting import new_figure, save

#: Setpoint levels of the square wave and default plateau lengths (s):
#: 2 s at 0, 20 s at +1 (long enough for the DIL to settle below 1e-3),
#: a brief 1 s at −1 (long enough to drive x below its initial value,
#: short enough for the slow memory to survive), 20 s at +1.
LEVELS = (0.0, 1.0, -1.0, 1.0)
DEFAULT_PLATEAUS = (2.0, 20.0, 1.0, 20.0)

#: Runs of the default study: (label, learner kind, parameter set).
RUNS = (
    ("DL, Paper I set", "dl", "paper1"),
    ("DIL, Paper I set", "dil", "paper1"),
    ("DL, Smith et al. 2006 set", "dl", "smith2006"),
)


@dataclass
class SetpointRun:
    """Logs of one run, one sample per controller step (before its update)."""

    t: np.ndarray
    setpoint: np.ndarray
    x: np.ndarray
    fast: np.ndarray
    slow: np.ndarray
    error: np.ndarray  # e(n) = f(n) − x(n−1), the error the learner used
    plateau_steps: tuple[int, ...]

    def plateau_bounds(self) -> list[tuple[int, int]]:
        """(first, last) sample index of each plateau."""
        ends = np.cumsum(self.plateau_steps)
        starts = np.concatenate([[0], ends[:-1]])
        return [(int(a), int(b) - 1) for a, b in zip(starts, ends, strict=True)]

    def end_errors(self) -> list[float]:
        """Error at the last step of each plateau."""
        return [float(self.error[last]) for _, last in self.plateau_bounds()]

    def rise_times(self) -> tuple[float, float]:
        """Rise times (s) of the first and second +1 plateaus (see module docstring)."""
        b = self.plateau_bounds()
        level = 0.9 * self.x[b[1][1]]
        out = []
        for first, last in (b[1], b[3]):
            above = np.nonzero(self.x[first : last + 1] >= level)[0]
            out.append(float(above[0]) * CONTROL_PERIOD if above.size else float("nan"))
        return out[0], out[1]


def simulate(
    kind: str,
    parameters: str | LearnerParameters,
    plateaus=DEFAULT_PLATEAUS,
    levels=LEVELS,
) -> SetpointRun:
    """Run one learner against the square-wave setpoint."""
    steps = tuple(int(round(p / CONTROL_PERIOD)) for p in plateaus)
    if len(steps) != len(levels) or min(steps) < 1:
        raise ValueError(f"need {len(levels)} plateaus of at least one step, got {plateaus}")
    n = sum(steps)
    # Breaks half a step before each change: the setpoint of step k is exact.
    breaks = np.concatenate([[0.0], (np.cumsum(steps) - 0.5) * CONTROL_PERIOD])
    values = np.array([list(levels) + [levels[-1]]])
    builder = DiagramBuilder()
    demo = builder.AddSystem(SetpointDemo(kind, parameters))
    source = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, values)))
    builder.Connect(source.get_output_port(), demo.setpoint_input_port)
    ports = {name: demo.GetOutputPort(name) for name in ("x", "fast", "slow", "error")} | {
        "setpoint": source.get_output_port()
    }
    logs = {name: LogVectorOutput(p, builder, CONTROL_PERIOD) for name, p in ports.items()}
    diagram = builder.Build()
    r = run_and_collect(diagram, logs, (n - 1) * CONTROL_PERIOD)
    data = {name: r[name][0][:n] for name in logs}
    return SetpointRun(t=r["t"][:n], plateau_steps=steps, **data)


def summarize(label: str, run: SetpointRun) -> dict:
    r1, r2 = run.rise_times()
    return {
        "run": label,
        "end_errors": run.end_errors(),
        "rise_time_first_s": r1,
        "rise_time_second_s": r2,
        "x_at_end_of_minus1": float(run.x[run.plateau_bounds()[2][1]]),
    }


def plot(runs: list[tuple[str, SetpointRun]], path: Path) -> None:
    fig, axes = new_figure((9, 2.6 * len(runs)), len(runs), dpi=120, sharex=True)
    zone = {0.0: "#fff3b0", 1.0: "white", -1.0: "#f7c6c6"}
    for ax, (label, run) in zip(axes, runs, strict=True):
        for (first, last), level in zip(run.plateau_bounds(), LEVELS, strict=True):
            ax.axvspan(run.t[first], run.t[last] + CONTROL_PERIOD, color=zone[level], zorder=0)
        ax.plot(run.t, run.setpoint, color="0.4", lw=1.0, label="setpoint f")
        ax.plot(run.t, run.fast, color="tab:red", lw=1.2, label="fast $x_f$")
        ax.plot(run.t, run.slow, color="tab:green", lw=1.2, label="slow $x_s$")
        ax.plot(run.t, run.x, color="tab:blue", lw=1.6, label="output $x$")
        ax.plot(run.t, run.error, "k--", lw=1.0, label="error e")
        r1, r2 = run.rise_times()
        ax.set_title(
            f"{label}: final error {run.end_errors()[-1]:.2g}, 90 % rise {r1:.2f} s → {r2:.2f} s",
            fontsize=10,
        )
        ax.set_ylim(-1.6, 1.6)
        ax.set_ylabel("value")
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", fontsize=8, ncol=5, frameon=False)
    axes[-1].set_xlabel("time (s) at 60 Hz")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    save(fig, path)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument(
        "--plateaus",
        default=",".join(f"{p:g}" for p in DEFAULT_PLATEAUS),
        help="plateau lengths in s for the levels 0,+1,-1,+1 (default: %(default)s)",
    )
    args = parser.parse_args(argv)
    plateaus = tuple(float(p) for p in args.plateaus.split(","))
    args.out.mkdir(parents=True, exist_ok=True)
    runs = [(label, simulate(kind, params, plateaus)) for label, kind, params in RUNS]
    summary = [summarize(label, run) for label, run in runs]
    png = args.out / "e1_dual_learners.png"
    plot(runs, png)
    (args.out / "e1_summary.json").write_text(json.dumps(summary, indent=2))
    print(f"plateaus (s) at levels {LEVELS}: {plateaus}")
    for s in summary:
        errs = ", ".join(f"{e:+.2e}" for e in s["end_errors"])
        print(
            f"{s['run']:<28} end errors [{errs}]  rise {s['rise_time_first_s']:.3f} s → "
            f"{s['rise_time_second_s']:.3f} s"
        )
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
