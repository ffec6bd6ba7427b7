"""Run one study point: scenario from overrides, Diagram (built or reused), metrics.

A task is a plain dict (picklable, also for Dask); :func:`run_task` returns a
row (dict of column → value) and, when asked, the trial's time series as
gzip-compressed CSV bytes. Every exception, validation refusal or
non-finite signal becomes a ``failed`` row with its message; nothing escapes.

**Diagram reuse.** Each worker process keeps the last few Runners
(:data:`runners`, a :class:`~morf_drake.runner.RunnerCache`), keyed by the
scenario with its Context-settable values blanked out
(:func:`morf_drake.context_values.structure_key`). A point whose key
matches reuses that Diagram and its Simulator, from the pristine Context
with *every* Context-settable value set from the point
(:func:`~morf_drake.context_values.set_context_values`: a result never
depends on which point built the Diagram); any other difference rebuilds.
"""

from __future__ import annotations

import dataclasses
import gzip
import hashlib
import io
import os
import re
import tempfile
import time
import traceback
import warnings
from pathlib import Path

import numpy as np

from morf_drake.build import build_scenario, forward_model_delay_steps
from morf_drake.context_values import mechanism, set_context_values, structure_key
from morf_drake.measures import cycle_amplitude, measure_frequency, upward_crossings
from morf_drake.metrics import summarize, time_to_adapt
from morf_drake.runner import RunnerCache
from morf_drake.scenario import ScenarioError, ScenarioWarning, load_scenario
from morf_drake.simulation import electrical_power, simulate
from morf_drake.timing import CONTROL_PERIOD

#: Derived per-point quantities and their units (see :func:`derived_quantities`).
DERIVED = {
    "sensor_amplitude": "rad",
    "target_amplitude": "rad",
    "amplitude_error": "rad",
    "forward_model_error": "rad",
    "phi_mean": "rad/step",
    "phi_ripple": "rad/step",
    "phi_converge_time": "s",
    "cpg_frequency": "Hz",
    "phi_stopped": "1",
}
#: Derived quantities a trial records (when the study asks for all) only where they apply.
APPLICABLE_ONLY = frozenset({"phi_stopped"})


def tracking_settings(scenario) -> tuple[list[str], float]:
    """(fed-back joints, forward-model gain) wherever the schema keeps them."""
    ctrl = scenario.controller
    te = getattr(ctrl, "tracking_error", None)
    if te is not None and hasattr(te, "joints"):
        return list(te.joints), float(te.forward_model_gain)
    return list(ctrl.adaptation.feedback_joints), float(ctrl.adaptation.forward_model_gain)


# --------------------------------------------------------------------------- Diagram reuse

#: This process's Runners of recent study points, by structure (module docstring).
runners = RunnerCache(4)
#: Builds and reuses in this process (for tests and benchmarks).
stats = runners.stats


def simulate_point(scenario, reuse: bool = True) -> tuple[dict, object]:
    """Simulate ``scenario`` (reusing a kept Diagram when possible); (table, built)."""
    if not reuse:
        stats["builds"] += 1
        built = build_scenario(scenario)
        return simulate(built), built
    runner, reused = runners.get(structure_key(scenario), lambda: build_scenario(scenario))
    context = runner.restore()
    if not reused:
        return runner.simulate(), runner.built
    set_context_values(runner.built, scenario, context)
    return runner.simulate(scenario), dataclasses.replace(runner.built, scenario=scenario)


# --------------------------------------------------------------------------- derived


def derived_quantities(table: dict, scenario, joint: str = "", window: float = 0.0) -> dict:
    """Per-point quantities over the last ``window`` s (0: last half) of the run.

    Amplitudes are half the peak-to-peak value per CPG cycle (cycles from
    upward crossings of ``cpg_o0``), averaged; the amplitude error is
    G·A_target − A_sensor (SPEC 2.3); the forward-model error is the mean of
    |G·target(n − d) − sensor(n)| with the scenario's delay d (SPEC 2.2).
    φ's ripple is half its peak-to-peak value in the window; φ's converge
    time is the first time after which φ stays in the window's band
    [min, max] widened by 5 % of the window's mean φ on each side.
    ``phi_stopped`` is 1 when the run's final φ sits at the adaptation's φ
    clamp (``phi_min`` or ``phi_max``, within 1e-6 rad/step): the mechanism
    stopped the gait or ran away instead of adapting; 0 otherwise; NaN for a
    mechanism without a clamp (NA).
    """
    t = np.asarray(table["time"], dtype=float)
    span = t[-1] - t[0] if t.size else 0.0
    w = window if window > 0 else 0.5 * span
    m = t >= t[-1] - w
    out = {k: float("nan") for k in DERIVED}
    joints, g = tracking_settings(scenario)
    joint = joint or joints[0]
    if "cpg_o0" in table and m.sum() >= 3:
        o0 = np.asarray(table["cpg_o0"])[m]
        starts = upward_crossings(t[m], o0, 0.0)
        out["cpg_frequency"] = measure_frequency(t[m], o0, 0.0)
    else:
        starts = np.array([])
    pos, tgt = table.get(f"position_{joint}"), table.get(f"target_{joint}")
    if pos is not None and tgt is not None and m.sum() >= 3:
        pos, tgt = np.asarray(pos), np.asarray(tgt)
        a_s = cycle_amplitude(t[m], pos[m], starts)
        a_t = cycle_amplitude(t[m], tgt[m], starts)
        out["sensor_amplitude"], out["target_amplitude"] = a_s, a_t
        out["amplitude_error"] = g * a_t - a_s
        period = float(np.median(np.diff(t))) if t.size > 1 else CONTROL_PERIOD
        d = int(round(forward_model_delay_steps(scenario) * CONTROL_PERIOD / period))
        shifted = np.concatenate([np.full(d, tgt[0]), tgt[: len(tgt) - d]]) if d else tgt
        out["forward_model_error"] = float(np.mean(np.abs(g * shifted[m] - pos[m])))
    if "phi" in table and m.sum() >= 1:
        phi = np.asarray(table["phi"])[m]
        out["phi_mean"] = float(np.mean(phi))
        out["phi_ripple"] = 0.5 * float(np.max(phi) - np.min(phi))
        pad = 0.05 * abs(out["phi_mean"])
        full = np.asarray(table["phi"], dtype=float)
        outside = np.flatnonzero((full < phi.min() - pad) | (full > phi.max() + pad))
        out["phi_converge_time"] = float(t[outside[-1] + 1] - t[0]) if outside.size else 0.0
    adapt = scenario.controller.adaptation
    if "phi" in table and hasattr(adapt, "phi_min") and len(table["phi"]):
        final = float(np.asarray(table["phi"])[-1])
        clamps = (float(adapt.phi_min), float(adapt.phi_max))
        out["phi_stopped"] = float(any(abs(final - c) <= 1e-6 for c in clamps))
    return out


def event_quantities(table: dict, scenario, perturbation_times) -> dict[str, tuple[float, str]]:
    """φ around each event of the run: {column: (value, unit)}.

    Events are the perturbation times inside the run, numbered 1, 2, … as in
    the summary's ``event_time_i`` / ``time_to_adapt_i``; interval *i* runs
    from event *i* to the next (or the end); interval 0 runs from the start
    to the first event. Per interval: ``phi_min_i`` (its lowest φ),
    ``phi_end_i`` (mean φ over its last second, the value it adapted to) and,
    for *i* ≥ 1, ``phi_drop_i`` = ``phi_min_i / phi_end_{i−1}`` (how far φ fell
    from its value before the event: near 0 when the learner all but stops
    the CPG). A learner (DL, DIL) adds ``learner_start`` (s) and
    ``learner_time_to_adapt``: seconds after the learner starts until φ stays
    within 5 % of interval 0's end value (:func:`morf_drake.metrics.time_to_adapt`).
    """
    if "phi" not in table:
        return {}
    t = np.asarray(table["time"], dtype=float)
    phi = np.asarray(table["phi"], dtype=float)
    if t.size < 3:
        return {}
    events = sorted(x for x in perturbation_times if t[0] < x < t[-1])
    bounds = [float(t[0]), *events, float(t[-1]) + 1e-9]
    out: dict[str, tuple[float, str]] = {}
    ends = []
    for i, (a, b) in enumerate(zip(bounds[:-1], bounds[1:], strict=True)):
        m = (t >= a) & (t < b)
        if not m.any():
            ends.append(float("nan"))
            continue
        last = m & (t >= b - 1.0)
        end = float(np.mean(phi[last if last.any() else m]))
        ends.append(end)
        out[f"phi_min_{i}"] = (float(np.min(phi[m])), "rad/step")
        out[f"phi_end_{i}"] = (end, "rad/step")
        if i and ends[i - 1]:
            out[f"phi_drop_{i}"] = (float(np.min(phi[m])) / ends[i - 1], "1")
    if mechanism(scenario) in ("dl", "dil"):
        start = scenario.controller.adaptation.start_delay_steps * CONTROL_PERIOD
        end = bounds[1] if len(bounds) > 2 else float(t[-1])
        out["learner_start"] = (start, "s")
        out["learner_time_to_adapt"] = (time_to_adapt(t, phi, start, end), "s")
    return out


def flatten_summary(summary: dict) -> dict[str, tuple[float, str]]:
    """``summarize`` output → {column: (value, unit)}; lists become numbered columns."""
    out: dict[str, tuple[float, str]] = {}
    for key, entry in summary.items():
        if isinstance(entry, dict) and "value" in entry:
            v = entry["value"]
            out[key] = (float("nan") if v is None else float(v), entry.get("unit", ""))
        elif isinstance(entry, list):
            for i, item in enumerate(entry, start=1):
                for k, sub in item.items():
                    if isinstance(sub, dict) and "value" in sub:
                        v = sub["value"]
                        out[f"{k}_{i}"] = (float("nan") if v is None else float(v), sub["unit"])
                    elif k == "time":
                        out[f"event_time_{i}"] = (float(sub), "s")
    return out


def _non_finite(table: dict) -> str | None:
    for name, col in table.items():
        a = np.asarray(col, dtype=float)
        bad = ~np.isfinite(a)
        if bad.any():
            i = int(np.argmax(bad))
            at = float(np.asarray(table["time"])[i]) if "time" in table else float("nan")
            return f"diverged: logged signal '{name}' is not finite from t = {at:.3f} s"
    return None


def failure_message(e: Exception) -> str:
    """A failed row's ``error``: one line, the exception's type named unless it is a
    value, floating-point or runtime error (whose messages say what failed)."""
    msg = str(e).strip() or type(e).__name__
    if not isinstance(e, ValueError | FloatingPointError | RuntimeError):
        msg = f"{type(e).__name__}: {msg}"
    # The base scenario's temporary file is no place a user knows.
    return " ".join(_TEMP_SOURCE.sub("", msg).split())


def kept_timeseries(table: dict, columns) -> bytes:
    """The trial's time series as :func:`timeseries_bytes`, only ``time`` and ``columns``
    when ``columns`` names any (``record.columns``)."""
    if columns:
        table = {k: v for k, v in table.items() if k == "time" or k in columns}
    return timeseries_bytes(table)


def timeseries_bytes(table: dict) -> bytes:
    """The table as gzip-compressed CSV (header row; ``pandas.read_csv`` reads it)."""
    cols = list(table)
    data = np.column_stack([np.asarray(table[c], dtype=float) for c in cols])
    buf = io.StringIO()
    np.savetxt(buf, data, delimiter=",", header=",".join(cols), comments="", fmt="%.17g")
    return gzip.compress(buf.getvalue().encode(), mtime=0)


# --------------------------------------------------------------------------- task


def scenario_file(text: str) -> Path:
    """A file holding scenario ``text`` (in the temp folder, named by its hash)."""
    digest = hashlib.sha1(text.encode()).hexdigest()[:16]
    path = Path(tempfile.gettempdir()) / f"morf-drake-study-{digest}.yaml"
    if not path.is_file() or path.read_text() != text:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    return path


_TEMP_SOURCE = re.compile(r"\S*morf-drake-study-[0-9a-f]+\.yaml(?: \(with --set\))?: ")


def load_point_scenario(path: Path, overrides: list[str], overrides_dir: Path | None = None):
    """``load_scenario(path, overrides)``; errors without the temp file's name.

    ``overrides_dir``: the folder relative policy paths in ``overrides`` are
    taken from (a study file's folder; default: the working directory).
    """
    try:
        return load_scenario(path, list(overrides), overrides_dir=overrides_dir)
    except ScenarioError as e:
        raise ScenarioError(_TEMP_SOURCE.sub("", str(e))) from None


def make_scenario(base_yaml: str, overrides: list[str], label: str = ""):
    """The point's validated Scenario: the resolved base plus the point's overrides."""
    return load_point_scenario(scenario_file(base_yaml), overrides)


def run_task(task: dict) -> dict:
    """Run one point; returns {"row": {...}, "units": {...}, "timeseries": bytes | None,
    "warnings": [...]} (the point scenario's values without effect, e.g. an event after
    its end: the engine shows each once per condition)."""
    t0 = time.perf_counter()
    notes: list[str] = []
    row: dict = {"status": "ok", "error": ""}
    units: dict[str, str] = {}
    ts = None
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ScenarioWarning)
            scenario = make_scenario(task["base"], task["overrides"], task["label"])
        notes = list(dict.fromkeys(str(w.message) for w in caught))
        table, built = simulate_point(scenario, reuse=task.get("reuse", True))
        bad = _non_finite(table)
        if bad:
            raise FloatingPointError(bad)
        summary = summarize(
            table,
            total_mass=built.robot.total_mass,
            perturbation_times=built.perturbation_times,
            skip_time=scenario.controller.hold_time,
            electrical_power=electrical_power(table, built),
        )
        wanted = set(task.get("metrics") or [])
        for k, (v, u) in flatten_summary(summary).items():
            if not wanted or k in wanted:
                row[k], units[k] = v, u
        events = event_quantities(table, scenario, built.perturbation_times)
        for k, (v, u) in events.items():
            if not wanted or k in wanted:
                row[k], units[k] = v, u
        wanted_d = task.get("derived") or list(DERIVED)
        dq = derived_quantities(table, scenario, task.get("joint", ""), task.get("window", 0.0))
        for k in wanted_d:
            if k in APPLICABLE_ONLY and not task.get("derived") and not np.isfinite(dq[k]):
                continue  # not asked for by name and not defined for this mechanism
            row[k], units[k] = dq[k], DERIVED[k]
        if task.get("timeseries"):
            ts = kept_timeseries(table, task.get("columns"))
    except KeyboardInterrupt:
        raise
    except Exception as e:  # noqa: BLE001 - every failure becomes a failed row
        row["status"] = "failed"
        row["error"] = failure_message(e)
        if task.get("debug"):
            row["error"] += " | " + " ".join(traceback.format_exc().split())
    row["wall_time"] = time.perf_counter() - t0
    return {"row": row, "units": units, "timeseries": ts, "warnings": notes}
