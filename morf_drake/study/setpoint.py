"""Simulation trials of a learner alone: the stand-alone setpoint loop of E1.

E1 (Papers I/II Figs. 2–3) runs the Dual Learner and the Dual Integral
Learner without a body: the learner's output x feeds back as the error
e(n) = f(n) − x(n−1) against a square-wave setpoint f
(:class:`~morf_drake.systems.learners.SetpointDemo`), simulated by Drake's
Simulator at 60 Hz. A study whose base is a ``setpoint_loop`` mapping runs
such trials instead of scenarios; everything else (conditions, axes, seeds,
the store, the report and its "published vs ours" rows) is the engine's
own. Example::

    base:
      setpoint_loop: {learner: dil, parameters: paper1, plateaus: [2, 20, 1, 20]}
    conditions:
      - {name: DL_paper1, set: [setpoint_loop.learner=dl]}
      - {name: DIL_paper1, set: [setpoint_loop.learner=dil]}

Conditions and axes use the dotted keys ``setpoint_loop.<field>``; a
condition cannot start from a scenario file. The loop is deterministic:
seeds repeat the same trial.

Each trial's row (all unit-less but the times, in s):

* ``end_error_<k>``: the error at the last step of plateau *k* (1-based);
* ``rise_time_first``, ``rise_time_second``: the rise time of the first and
  second +1 plateaus, from the plateau's onset until x first reaches 90 %
  of the value x settled to at the end of the first +1 plateau (NaN when it
  never does); ``savings``: first − second (> 0: relearning is faster);
* ``x_before_relearning``: x at the end of the plateau before the second +1.

The time series (``record.timeseries``) has the columns ``time``,
``setpoint``, ``x``, ``fast``, ``slow`` and ``error``, one sample per
controller step.
"""

import time
from dataclasses import dataclass, field

import numpy as np
import yaml
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from morf_drake import typed_yaml
from morf_drake.simulation import run_and_collect
from morf_drake.study.worker import failure_message, kept_timeseries
from morf_drake.systems.learners import LEARNER_PARAMETER_SETS, SetpointDemo
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_choice, check_range

#: The top-level key of a study base (and of a trial's base YAML) that makes it a setpoint loop.
SETPOINT_KEY = "setpoint_loop"
#: The learners the loop runs (:class:`~morf_drake.systems.learners.SetpointDemo`).
LEARNERS = ("dl", "dil")
#: The logged signals of a trial's time series, besides ``time``.
COLUMNS = ("setpoint", "x", "fast", "slow", "error")


@dataclass
class SetpointLoop:
    """One learner against a square-wave setpoint.

    ``learner``: ``dl`` or ``dil``. ``parameters``: a named set of
    :data:`~morf_drake.systems.learners.LEARNER_PARAMETER_SETS`.
    ``levels``: the setpoint of each plateau; ``plateaus``: their lengths (s),
    each at least one 60 Hz step. The defaults are E1's: 2 s at 0, 20 s at
    +1 (long enough for the DIL to settle below 1e-3), a brief 1 s at −1
    (long enough to drive x below its initial value, short enough for the
    slow memory to survive), 20 s at +1.
    """

    learner: str = "dil"
    parameters: str = "paper1"
    levels: list[float] = field(default_factory=lambda: [0.0, 1.0, -1.0, 1.0])
    plateaus: list[float] = field(default_factory=lambda: [2.0, 20.0, 1.0, 20.0])

    def check(self) -> "SetpointLoop":
        """Range checks; the messages name the field."""
        check_choice(f"{SETPOINT_KEY}.learner", self.learner, LEARNERS)
        check_choice(f"{SETPOINT_KEY}.parameters", self.parameters, tuple(LEARNER_PARAMETER_SETS))
        if len(self.levels) != len(self.plateaus) or not self.levels:
            raise ValueError(
                f"{SETPOINT_KEY}.plateaus must give one length per level "
                f"({len(self.levels)} levels), got {len(self.plateaus)}"
            )
        for i, p in enumerate(self.plateaus):
            check_range(f"{SETPOINT_KEY}.plateaus[{i}]", p, CONTROL_PERIOD, 3600.0, note="s")
        for i, v in enumerate(self.levels):
            check_range(f"{SETPOINT_KEY}.levels[{i}]", v, -1e6, 1e6)
        return self

    def steps(self) -> tuple[int, ...]:
        """Controller steps of each plateau."""
        return tuple(int(round(p / CONTROL_PERIOD)) for p in self.plateaus)


@dataclass
class SetpointBase:
    """The schema of a setpoint study's base (one key, :data:`SETPOINT_KEY`)."""

    setpoint_loop: SetpointLoop = field(default_factory=SetpointLoop)


def is_setpoint_base(raw_or_text) -> bool:
    """Whether a study base (raw mapping) or a trial's base YAML is a setpoint loop."""
    if isinstance(raw_or_text, str):
        return raw_or_text.lstrip().startswith(f"{SETPOINT_KEY}:")
    return isinstance(raw_or_text, dict) and SETPOINT_KEY in raw_or_text


def dump_base(base: SetpointBase) -> str:
    """The resolved base as YAML (the study's ``base_yaml``)."""
    return yaml.safe_dump({SETPOINT_KEY: typed_yaml.raw_of(base.setpoint_loop)}, sort_keys=False)


def load_loop(base_yaml: str, overrides: list[str], source: str, error=ValueError) -> SetpointLoop:
    """The loop of ``base_yaml`` with ``setpoint_loop.<field>=value`` overrides, checked."""
    raw = typed_yaml.parse_yaml(base_yaml, source, error=error) or {}
    raw = typed_yaml.check_keys(raw, SetpointBase, "", source, error=error)
    base = typed_yaml.load_typed(raw, SetpointBase, source, error=error)
    base = typed_yaml.apply_dotted_overrides(
        base, overrides, source, error=error, example=f"{SETPOINT_KEY}.learner"
    )
    try:
        base.setpoint_loop.check()
    except ValueError as e:
        raise error(f"{source}: {e}") from None
    return base.setpoint_loop


def resolve_base(raw: dict, sets: list[str], source: str, error=ValueError) -> str:
    """A study's raw ``base`` (the ``setpoint_loop`` mapping, and ``set``) resolved as YAML."""
    unknown = sorted(set(raw) - {SETPOINT_KEY})
    if unknown:
        raise error(
            f"{source}: a setpoint-loop base takes only '{SETPOINT_KEY}' and 'set', got {unknown}"
        )
    text = yaml.safe_dump({SETPOINT_KEY: raw[SETPOINT_KEY]}, sort_keys=False)
    loop = load_loop(text, sets, source, error=error)
    return dump_base(SetpointBase(loop))


# --------------------------------------------------------------------------- one trial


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
        """Rise times (s) of the first and second +1 plateaus (see the module docstring).

        The +1 plateaus are the plateaus at the level of the second one
        (index 1) and the first later plateau at that level.
        """
        b = self.plateau_bounds()
        if len(b) < 2:
            return float("nan"), float("nan")
        first = b[1]
        level_of = self.setpoint[first[0]]
        later = [pb for pb in b[2:] if self.setpoint[pb[0]] == level_of]
        level = 0.9 * self.x[first[1]]
        out = []
        for bounds in (first, later[0] if later else None):
            if bounds is None:
                out.append(float("nan"))
                continue
            a, z = bounds
            above = np.nonzero(self.x[a : z + 1] >= level)[0]
            out.append(float(above[0]) * CONTROL_PERIOD if above.size else float("nan"))
        return out[0], out[1]


def simulate_loop(loop: SetpointLoop) -> SetpointRun:
    """Run the learner of ``loop`` against its square-wave setpoint (Drake's Simulator)."""
    loop.check()
    steps = loop.steps()
    n = sum(steps)
    levels = list(loop.levels)
    # Breaks half a step before each change: the setpoint of step k is exact.
    breaks = np.concatenate([[0.0], (np.cumsum(steps) - 0.5) * CONTROL_PERIOD])
    values = np.array([levels + [levels[-1]]])
    builder = DiagramBuilder()
    demo = builder.AddSystem(SetpointDemo(loop.learner, loop.parameters))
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


def trial_metrics(run: SetpointRun) -> dict[str, tuple[float, str]]:
    """A run's row: metric → (value, unit) (see the module docstring)."""
    out: dict[str, tuple[float, str]] = {}
    for k, e in enumerate(run.end_errors(), start=1):
        out[f"end_error_{k}"] = (e, "1")
    r1, r2 = run.rise_times()
    out["rise_time_first"] = (r1, "s")
    out["rise_time_second"] = (r2, "s")
    out["savings"] = (r1 - r2, "s")
    b = run.plateau_bounds()
    out["x_before_relearning"] = (float(run.x[b[2][1]]) if len(b) > 2 else float("nan"), "1")
    return out


def run_setpoint_task(task: dict) -> dict:
    """Run one point of a setpoint study; the same result shape as a scenario trial's
    (:func:`morf_drake.study.worker.run_task`): a failure is a ``failed`` row."""
    t0 = time.perf_counter()
    row: dict = {"status": "ok", "error": ""}
    units: dict[str, str] = {}
    ts = None
    try:
        loop = load_loop(task["base"], task["overrides"], task.get("label") or "point")
        run = simulate_loop(loop)
        wanted = set(task.get("metrics") or [])
        for k, (v, u) in trial_metrics(run).items():
            if not wanted or k in wanted:
                row[k], units[k] = v, u
        if task.get("timeseries"):
            table = {"time": run.t} | {c: getattr(run, c) for c in COLUMNS}
            ts = kept_timeseries(table, task.get("columns"))
    except KeyboardInterrupt:
        raise
    except Exception as e:  # noqa: BLE001 - every failure becomes a failed row
        row["status"] = "failed"
        row["error"] = failure_message(e)
    row["wall_time"] = time.perf_counter() - t0
    return {"row": row, "units": units, "timeseries": ts, "warnings": []}
