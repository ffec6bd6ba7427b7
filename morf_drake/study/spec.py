"""Study files of both kinds, read by one loader: simulation studies and learning studies.

A *simulation study* (:class:`Study`, :func:`load_study`) is a base scenario,
axes over dotted scenario keys, seeds and conditions; a *learning study*
(:class:`LearningStudy`, :func:`load_learning_study`) is a learning task,
conditions and a list of seeds (see :mod:`morf_drake.study.learning`).
:func:`study_kind` tells them apart; both are checked key by key by
:func:`typed_from_raw`. The rest of this docstring is about simulation studies.

A study file is YAML read into the typed dataclasses below with
``pydrake.common.yaml.yaml_load_typed``; every key is checked first, so an
unknown key or a value of the wrong type is a :class:`StudyError` naming the
dotted key and the file. Example::

    description: "phi sweep on the stand"
    base:
      scenario: morf_stand_dil_high_phi   # a file, or a bundled scenario's name
      duration: 20.0                      # any scenario key, applied over the file
      set: [controller.phi0=0.2]          # more overrides, as on the command line
    axes:
      - {key: controller.phi0, values: "linspace(0.05, 0.5, 10)"}
      - {key: robot.supply_voltage, values: [15.5, 12.8]}
    seeds: 3                              # trials per point
    seed: 7                               # the study seed every trial seed derives from
    conditions:                           # named override sets (default: one, "base")
      - {name: NA, scenario: sled_light_none}    # a condition may start from its own file
      - {name: DIL, scenario: sled_light_dil, set: [controller.adaptation.bias=0.05]}
    record: {timeseries: false}
    report: {figures: [{kind: curve, x: controller.phi0, y: sensor_amplitude}]}

Axes combine as a grid (cartesian product) except those sharing a ``zip``
name, which vary together (equal lengths). An axis with ``conditions``
applies to those conditions only (e.g. the DIL's bias, which AFDC has not):
the other conditions' points do not vary it and leave its column empty.
An axis's ``values`` is a list or a SPEC string: ``a,b,c``,
``start:stop:step`` (stop included when it falls on the grid) or
``linspace(a, b, n)``.

The study's points are (condition, axis values) × seed index; the scenario
seed of trial *k* is derived from the study seed and *k* only, so the trials
of every point and condition share their noise realisations (paired trials),
and the same study gives the same seeds under any executor.
"""

import copy
import dataclasses
import hashlib
import itertools
import json
import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from morf_drake import typed_yaml
from morf_drake.paths import bundled_yaml, display_name, studies_dir
from morf_drake.scenario import (
    ScenarioWarning,
    apply_overrides,
    dump_scenario,
    resolve_scenario_path,
    scenario_from_yaml,
)
from morf_drake.study import setpoint
from morf_drake.study.worker import load_point_scenario, scenario_file


class StudyError(ValueError):
    """A study file or value a user can fix; the message names the key and the file."""


# --------------------------------------------------------------------------- schema


@dataclass
class Axis:
    """One swept scenario key: ``key`` (dotted, list items as ``[i]``) over ``values``.

    ``values``: a list, or a SPEC string (``a,b``, ``start:stop:step``,
    ``linspace(a,b,n)``). ``zip``: axes with the same non-empty name vary together.
    ``conditions``: the condition names the axis applies to (empty: all); the
    axes of one zip group name the same conditions.
    """

    key: str = ""
    values: list[str] = field(default_factory=list)
    zip: str = ""
    conditions: list[str] = field(default_factory=list)


@dataclass
class Condition:
    """A named override set (``dotted.key=value`` strings, YAML values).

    ``scenario``: a scenario file or bundled name this condition starts from
    instead of the base's (the base's inline keys still apply), e.g. one
    bundled file per mechanism. ``scenario_yaml``: that scenario resolved
    (written into the resolved ``study.yaml``).
    """

    name: str = ""
    set: list[str] = field(default_factory=list)
    scenario: str = ""
    scenario_yaml: str = ""


@dataclass
class RecordConfig:
    """What each trial records.

    ``metrics``: summary metrics to keep (empty: all of them).
    ``derived``: per-point quantities from the time series (see
    :data:`morf_drake.study.worker.DERIVED`); empty: all.
    ``joint``: the joint the derived amplitudes are taken from (empty: the
    first fed-back joint). ``window``: seconds at the end of the run the
    derived quantities average over (0: the last half).
    ``timeseries``: keep each trial's time series as compressed CSV.
    ``columns``: the time-series columns kept (``time`` always; empty: all),
    e.g. ``[phi, current_limit]`` to keep long runs small.
    """

    metrics: list[str] = field(default_factory=list)
    derived: list[str] = field(default_factory=list)
    joint: str = ""
    window: float = 0.0
    timeseries: bool = False
    columns: list[str] = field(default_factory=list)


@dataclass
class FigureSpec:
    """A report figure.

    ``kind``: ``curve`` (``y`` against axis ``x``, mean ± SD over seeds, one
    line per ``group``), ``bars`` (``y`` per ``group``, mean ± SD) or
    ``timeseries`` (column ``y`` against time per condition, from the kept time
    series, mean ± SD band; supply or current changes shaded yellow, held
    bodies red, the learner's start delay grey). ``file``: name without
    extension (PNG and SVG). ``where``: plot only the rows meeting these
    filters (as in :class:`PublishedRow`).
    """

    kind: str = "curve"
    x: str = ""
    y: str = ""
    group: str = ""
    file: str = ""
    title: str = ""
    #: Filters ``column=value`` / ``column=a,b`` on the rows plotted (e.g. one condition).
    where: list[str] = field(default_factory=list)


@dataclass
class TableSpec:
    """A report table.

    ``kind``: ``comparison`` (``metric`` per ``by``: mean ± SD, the ordering,
    Welch and Mann–Whitney tests), ``curve`` (``metric`` per value of axis
    ``x``, mean ± SD, per ``by``) or ``knee`` (per ``by``: the knee of
    ``metric`` — default ``sensor_amplitude`` — against ``x``, and, for each
    of ``biases``, where ``error`` first reaches it: the DIL's predicted
    set point φ*(β)) or ``summary`` (each of ``metrics``, mean ± SD, one row
    per ``by`` value and ``group_by`` group). ``group_by``: columns (e.g. an
    axis key) that split a ``comparison`` or ``summary`` table into groups.
    Published values and orderings are rows of ``report.published``
    (:class:`PublishedRow`), not tables.
    """

    kind: str = "comparison"
    metric: str = ""
    by: str = "condition"
    x: str = ""
    error: str = "amplitude_error"
    biases: list[float] = field(default_factory=list)
    group_by: list[str] = field(default_factory=list)
    metrics: list[str] = field(default_factory=list)


#: Statistics a "published vs ours" row computes over the rows it selects.
PUBLISHED_STATS = (
    "mean",
    "mean_sd",
    "sd",
    "min",
    "max",
    "range",
    "range_pct",
    "sd_pct",
    "median",
    "count",
    "set_point",
    "knee",
    "order",
    "fit",
    "threshold",
)


@dataclass
class PublishedRow:
    """One row of the report's "published vs ours" table; "ours" is computed from results.csv.

    ``quantity``: what the row compares (text). ``published``: the published
    outcome as the paper states it (text, SPEC 4). ``value``: the published
    number, when there is one (then the row also gives ours − published).
    ``metric``: the results column. ``where``: filters ``column=value`` or
    ``column=a,b,c`` (one of; numbers compared as numbers) that the selected
    rows meet, all of them (failed rows are never selected). ``stat``: one
    of :data:`PUBLISHED_STATS` over the selected rows: ``range`` is max − min,
    ``range_pct`` and ``sd_pct`` are in % of the mean, ``mean_sd`` is
    "mean ± SD"; ``set_point`` and ``knee`` read the curve of ``metric``
    against axis ``x`` (mean over seeds): where ``error`` first reaches
    ``bias`` (the DIL's predicted φ*(β)), or the knee of ``metric``.
    ``order``: the mean of ``metric`` per value of column ``by`` (default
    ``condition``), ordered highest first, against the published ordering
    ``order`` (highest first): ours is shown with Welch's test between
    neighbours, and whether the two orders agree. ``group_by``: columns
    (e.g. ``robot.name``) that split the row into one row per value found
    among the selected rows (any stat). ``digits``: significant digits
    shown. ``note``: a short remark shown in the row (e.g. the reason a
    number differs). ``fit`` (with ``stat: fit``, a calibration): the
    numeric column (an axis, e.g. ``robot.bc_amplitude``) whose value puts
    the set point φ*(``bias``) of ``metric`` against ``x`` at the published
    ``value``: φ* per value of ``fit``, then linear interpolation between
    the two that bracket ``value`` (``statistics.fit_set_point``).
    ``exclude``: filters (as ``where``) whose rows are left
    out after ``where`` selected them, each counted in the row (e.g.
    ``phi_stopped=1``: runs that ended at a φ clamp); a filter on a column
    the results lack leaves nothing out. ``threshold``: the largest value of
    axis ``x`` at which the mean of ``metric`` over the rows of each ``x`` is
    below its mean over the rows whose ``by`` is ``reference`` (e.g. the
    largest DIL bias with an error below AFDC's).
    """

    quantity: str = ""
    published: str = ""
    value: float = float("nan")
    metric: str = ""
    where: list[str] = field(default_factory=list)
    stat: str = "mean"
    x: str = ""
    error: str = "amplitude_error"
    bias: float = float("nan")
    digits: int = 3
    note: str = ""
    by: str = "condition"
    order: list[str] = field(default_factory=list)
    group_by: list[str] = field(default_factory=list)
    fit: str = ""
    exclude: list[str] = field(default_factory=list)
    reference: str = ""


#: The verdicts of the reproduction scoreboard (``docs/reproduction.md``).
VERDICTS = ("reproduced", "reproduced in kind", "calibration", "not reproduced", "not yet built")
#: The thesis experiments the scoreboard has a row for (SPEC 4).
EXPERIMENTS = tuple(f"E{i}" for i in range(1, 15))


def check_scoreboard_entry(entry, source: str) -> None:
    """A :class:`StudyError` naming ``source`` for an unknown scoreboard id or verdict.

    An entry without an id is not on the scoreboard and is not checked.
    """
    if not entry.id:
        return
    if entry.id not in EXPERIMENTS:
        raise StudyError(f"{source}: scoreboard.id must be one of E1 … E14, got {entry.id!r}")
    if entry.verdict not in VERDICTS:
        raise StudyError(
            f"{source}: scoreboard.verdict must be one of {list(VERDICTS)}, got {entry.verdict!r}"
        )


@dataclass
class ScoreboardEntry:
    """What a study contributes to the reproduction scoreboard (``morf-drake scoreboard``).

    ``id``: the thesis experiment (SPEC 4: ``E1`` … ``E14``); empty: the study
    is not on the scoreboard. ``title``: the experiment in a few words.
    ``verdict``: one of :data:`VERDICTS`
    (``calibration``: the study fits a robot number to a published
    measurement, so it reproduces nothing by construction). ``reason``: one
    line saying why. ``published``: the published outcome in one line.
    ``rows``: the quantities of the study's "published vs ours" table whose
    ours the scoreboard shows (prefixes; empty: every row). ``results``: the
    results folder's name under the scoreboard's results root (default: the
    id in lower case, e.g. ``e4``). ``command``: the command that writes it.
    """

    id: str = ""
    title: str = ""
    verdict: str = ""
    reason: str = ""
    published: str = ""
    rows: list[str] = field(default_factory=list)
    results: str = ""
    command: str = ""


@dataclass
class ReportConfig:
    title: str = ""
    figures: list[FigureSpec] = field(default_factory=list)
    tables: list[TableSpec] = field(default_factory=list)
    #: The "published vs ours" table, computed from the results (see :class:`PublishedRow`).
    published: list[PublishedRow] = field(default_factory=list)
    #: Free text appended to the report (e.g. why ours differs from the published outcome).
    notes: str = ""
    #: The study's row of the reproduction scoreboard (see :class:`ScoreboardEntry`).
    scoreboard: ScoreboardEntry = field(default_factory=ScoreboardEntry)


@dataclass
class StudyFile:
    """The typed part of a study file (everything but ``base``)."""

    description: str = ""
    seeds: int = 1
    seed: int = 0
    axes: list[Axis] = field(default_factory=list)
    conditions: list[Condition] = field(default_factory=list)
    record: RecordConfig = field(default_factory=RecordConfig)
    report: ReportConfig = field(default_factory=ReportConfig)


@dataclass
class Study(StudyFile):
    """A parametric study (see the module docstring).

    ``base_yaml`` is the base scenario resolved by the scenario layer (file,
    inline keys and ``set`` applied, every default filled in): the text of
    ``morf_drake.scenario.dump_scenario``. Points are that scenario plus
    their overrides, read with ``morf_drake.scenario.load_scenario``.
    """

    base_yaml: str = ""

    def condition_yaml(self, name: str) -> str:
        """The resolved scenario a condition's points start from."""
        for c in self.conditions:
            if c.name == name and c.scenario_yaml:
                return c.scenario_yaml
        return self.base_yaml


FIGURE_KINDS = ("curve", "bars", "timeseries")
TABLE_KINDS = ("comparison", "curve", "knee", "summary")


# --------------------------------------------------------------------------- typed reading


def parse_study_text(text: str, source: str):
    """The raw data of a study file's text (None if empty); duplicate keys are refused."""
    return typed_yaml.parse_yaml(text, source, error=StudyError)


def typed_from_raw(raw, schema, source: str, defaults=None):
    """Raw study data read into ``schema`` (a dataclass) on top of ``defaults``.

    Every key is checked first (unknown keys, wrong types: a
    :class:`StudyError` naming the dotted key and ``source``); both kinds of
    study file, and nothing else, are read through here.
    """
    raw = typed_yaml.check_keys(raw, schema, "", source, defaults, error=StudyError)
    return typed_yaml.load_typed(raw, schema, source, defaults, error=StudyError)


# --------------------------------------------------------------------------- dotted keys


def _split_key(key: str, source: str) -> list:
    """``a.b[2].c`` → ``['a', 'b', 2, 'c']`` (the scenario loader's dotted keys)."""
    try:
        return typed_yaml.split_dotted_key(key.strip())
    except typed_yaml.TypedYamlError:
        raise StudyError(f"{source}: '{key}' is not a dotted key (e.g. controller.phi0)") from None


# --------------------------------------------------------------------------- value specs

_LINSPACE = re.compile(r"^\s*linspace\s*\(\s*([^,]+),([^,]+),([^,)]+)\)\s*$")
#: Significant digits axis values are stored with: ``linspace(0.1, 0.5, 9)``
#: gives 0.35, not 0.35000000000000003, so that a table filter finds it.
VALUE_DIGITS = 12


def _as_written(x: float) -> float:
    """``x`` rounded to :data:`VALUE_DIGITS` significant digits (the value as one writes it)."""
    return float(f"{x:.{VALUE_DIGITS}g}")


def _number(text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise StudyError(f"{what}: {text.strip()!r} is not a number") from None


def parse_values(spec, what: str) -> list:
    """Axis values from a list or a SPEC string (see the module docstring).

    Numbers come out as ``float`` (``int`` when the text is an integer) and
    other items as their YAML value (strings, booleans).
    """
    out = _parse_values(spec, what)
    if not out:
        raise StudyError(f"{what}: no values")
    return out


def _first_repeat(values: list):
    """The first item of ``values`` that repeats an earlier one (None: all differ)."""
    seen: list = []
    for v in values:
        if v in seen:
            return v
        seen.append(v)
    return None


def _parse_values(spec, what: str) -> list:
    if isinstance(spec, list):
        items = spec
    else:
        text = str(spec)
        m = _LINSPACE.match(text)
        if m:
            a, b = _number(m.group(1), what), _number(m.group(2), what)
            n = _number(m.group(3), what)
            if not n.is_integer() or n < 1:
                raise StudyError(f"{what}: linspace needs n >= 1 points, got {m.group(3).strip()}")
            return [_as_written(float(v)) for v in np.linspace(a, b, int(n))]
        if "(" in text or ")" in text:
            raise StudyError(
                f"{what}: {text.strip()!r} is not a SPEC; write linspace(a, b, n), "
                "start:stop:step or a comma-separated list"
            )
        if text.count(":") == 2 and "," not in text:
            start, stop, step = (_number(p, what) for p in text.split(":"))
            if step == 0 or (stop - start) / step < 0:
                raise StudyError(
                    f"{what}: range {text!r} is empty (step must be non-zero and point "
                    "from start to stop)"
                )
            n = int(np.floor((stop - start) / step + 1e-9)) + 1
            return [_as_written(round(start + i * step, 12)) for i in range(n)]
        items = [p for p in (s.strip() for s in text.split(",")) if p != ""]
    out = []
    for item in items:
        value = typed_yaml.safe_load(item) if isinstance(item, str) else item
        if isinstance(value, float) and math.isfinite(value):
            value = _as_written(value)
        out.append(value)
    return out


# --------------------------------------------------------------------------- loading


def resolve_scenario_file(name: str, relative_to: Path | None = None) -> Path:
    """A scenario file relative to the study file, else as the command line takes it
    (a path, or a bundled scenario's name)."""
    if relative_to is not None and not Path(name).is_absolute() and (relative_to / name).is_file():
        return relative_to / name
    return resolve_scenario_path(name)


def _flatten(raw: dict, prefix: str = "") -> list[str]:
    """Nested scenario keys → ``dotted.key=value`` overrides (values as JSON, valid YAML)."""
    out = []
    for k, v in raw.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and v:
            out += _flatten(v, f"{key}.")
        else:
            out.append(f"{key}={json.dumps(v)}")
    return out


def resolve_scenario_text(
    name: str, text: str, overrides: list[str], source: str, folder: Path | None
) -> str:
    """Load a scenario (a file or bundled ``name``, or YAML ``text``) with ``overrides``
    through the scenario layer; return its resolved dump."""
    if not name and not text:
        text = "{}\n"  # the schema's defaults, with the inline keys
    try:
        path = scenario_file(text) if text else resolve_scenario_file(name, folder)
        # Values without effect (an event after the end) are not judged here:
        # a condition's set or an axis may still move the event or the end.
        # Each point's own scenario is checked when it runs (see the engine).
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ScenarioWarning)
            scenario = load_point_scenario(path, overrides, folder)
    except ValueError as e:
        raise StudyError(f"{source}: {e}") from None
    return dump_scenario(scenario)


def _resolve_base(base, source: str, folder: Path | None) -> tuple[str, list[str]]:
    """The base scenario's file or text, and its inline keys and ``set`` as overrides."""
    if base is None:
        base = {}
    if isinstance(base, str):
        base = {"scenario": base}
    if not isinstance(base, dict):
        raise StudyError(f"{source}: 'base' must be a scenario name or a mapping")
    base = copy.deepcopy(base)
    name, text, sets = base.pop("scenario", ""), base.pop("yaml", ""), base.pop("set", [])
    for key, v in (("scenario", name), ("yaml", text)):
        if not isinstance(v, str):
            raise StudyError(f"{source}: 'base.{key}' must be a string, got {v!r}")
    if not isinstance(sets, list) or not all(isinstance(x, str) for x in sets):
        raise StudyError(f"{source}: 'base.set' must be a list of dotted.key=value strings")
    if name and text:
        raise StudyError(f"{source}: 'base' takes either 'scenario' or 'yaml', not both")
    return (name, text), _flatten(base) + list(sets)


def _normalise(raw: dict) -> dict:
    """Axis value lists as YAML scalar strings (the typed schema holds strings)."""
    for i, ax in enumerate(raw.get("axes") or []):
        if isinstance(ax, dict) and "values" in ax:
            v = ax["values"]
            if isinstance(v, list):
                ax["values"] = [x if isinstance(x, str) else yaml.safe_dump(x).strip() for x in v]
                ax["values"] = [s.removesuffix("\n...") for s in ax["values"]]
            elif isinstance(v, str | int | float):
                ax["values"] = [str(v)] if not isinstance(v, str) else [v]
            else:
                raise StudyError(f"axes[{i}].values must be a list or a string, got {v!r}")
    return raw


def study_from_raw(raw: dict, source: str, folder: Path | None = None) -> Study:
    """Check and read raw study data (see :func:`load_study`)."""
    if not isinstance(raw, dict):
        raise StudyError(f"{source}: the document root must be a mapping")
    raw = copy.deepcopy(raw)
    base = raw.pop("base", None)
    try:
        _normalise(raw)
        typed = typed_from_raw(raw, StudyFile, source)
    except StudyError as e:
        msg = str(e).replace(
            "allowed keys here: description", "allowed keys here: base, description"
        )
        raise StudyError(msg if msg.startswith(source) else f"{source}: {msg}") from None
    study = Study(**{f.name: getattr(typed, f.name) for f in dataclasses.fields(StudyFile)})
    validate_study(study, source)
    if setpoint.is_setpoint_base(base):
        return _setpoint_study(study, base, source)
    (name, text), overrides = _resolve_base(base, source, folder)
    study.base_yaml = resolve_scenario_text(name, text, overrides, f"{source}: base", folder)
    for i, c in enumerate(study.conditions):
        where = f"{source}: conditions[{i}].scenario"
        if c.scenario:
            c.scenario_yaml = resolve_scenario_text(c.scenario, "", overrides, where, folder)
            c.scenario = ""
        elif c.scenario_yaml:
            c.scenario_yaml = resolve_scenario_text("", c.scenario_yaml, [], where, folder)
    check_axis_keys(study, source)
    return study


def check_axis_keys(study: Study, source: str) -> None:
    """Every axis value applies to the scenario of every condition it is for, or a
    :class:`StudyError`.

    Each value is loaded onto each condition's start scenario (its file and
    ``set``) as its points will be: an unknown key or a value of the wrong
    type (``abc`` for a number) is refused here, before anything runs or is
    written. Ranges are not judged here: a value out of its range fails its
    own points, with the message, and the rest of the study runs. So the
    finite numbers of one Python type (bool, int, float) at one key pass or
    fail together, and one of them is loaded per condition for all.
    """
    if not study.axes:
        return
    conditions = study.conditions or [Condition(name="base")]
    for c in conditions:
        checked: set[tuple[str, type]] = set()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ScenarioWarning)
            start = scenario_from_yaml(study.condition_yaml(c.name))
        try:
            start = apply_overrides(start, list(c.set), f"conditions {c.name} set")
        except ValueError:
            continue  # the condition's own set fails every point with its message
        for i, ax in enumerate(study.axes):
            if ax.conditions and c.name not in ax.conditions:
                continue  # the axis does not apply to this condition
            for v in axis_values(ax, f"{source}: axes[{i}].values"):
                if isinstance(v, (bool, int, float)) and math.isfinite(v):
                    if (ax.key, type(v)) in checked:
                        continue
                    checked.add((ax.key, type(v)))
                where = f" (condition {c.name})" if study.conditions else ""
                try:
                    apply_overrides(start, [f"{ax.key}={json.dumps(v)}"], f"axes[{i}]{where}")
                except ValueError as e:
                    raise StudyError(f"{source}: {' '.join(str(e).split())}") from None


def _setpoint_study(study: Study, base: dict, source: str) -> Study:
    """A study of the stand-alone setpoint loop (:mod:`morf_drake.study.setpoint`).

    The base, each condition's ``set`` and each axis value are checked here,
    before anything runs.
    """
    base = copy.deepcopy(base)
    sets = base.pop("set", [])
    if not isinstance(sets, list) or not all(isinstance(x, str) for x in sets):
        raise StudyError(f"{source}: 'base.set' must be a list of dotted.key=value strings")
    study.base_yaml = setpoint.resolve_base(base, sets, f"{source}: base", error=StudyError)
    for i, c in enumerate(study.conditions):
        if c.scenario or c.scenario_yaml:
            raise StudyError(
                f"{source}: conditions[{i}].scenario: a setpoint-loop study's conditions "
                "start from its base (give them 'set' only)"
            )
        setpoint.load_loop(study.base_yaml, c.set, f"{source}: conditions[{i}].set", StudyError)
    for i, ax in enumerate(study.axes):
        for v in axis_values(ax, f"{source}: axes[{i}].values"):
            item = f"{ax.key}={v}"
            setpoint.load_loop(study.base_yaml, [item], f"{source}: axes[{i}]", StudyError)
    return study


def validate_study(study: Study, source: str) -> Study:
    """Range checks; errors name the dotted key."""

    def err(msg: str):
        raise StudyError(f"{source}: {msg}")

    if study.seeds < 1:
        err(f"'seeds' must be an integer >= 1, got {study.seeds}")
    if not 0 <= study.seed < 2**31:
        err(f"'seed' must be an integer in [0, 2147483647], got {study.seed}")
    keys = set()
    for i, ax in enumerate(study.axes):
        if not ax.key:
            err(f"'axes[{i}].key' must name a dotted scenario key")
        _split_key(ax.key, f"{source}: axes[{i}].key")
        if ax.key in keys:
            err(f"'axes[{i}].key': {ax.key} is swept twice")
        keys.add(ax.key)
        if not ax.values:
            err(f"'axes[{i}].values' must give at least one value")
    zips: dict[str, int] = {}
    zipped: dict[str, list] = {}
    for i, ax in enumerate(study.axes):
        vals = axis_values(ax, f"{source}: axes[{i}].values ({ax.key})")
        n = len(vals)
        if ax.zip:
            group = zipped.setdefault(ax.zip, [() for _ in vals])
            zipped[ax.zip] = [(*g, v) for g, v in zip(group, vals, strict=False)]
        elif (twice := _first_repeat(vals)) is not None:
            err(
                f"'axes[{i}].values' ({ax.key}): the value {twice!r} is given twice "
                "(each value of an axis is one point)"
            )
        if ax.zip:
            if zips.setdefault(ax.zip, n) != n:
                err(f"'axes[{i}].values': zipped axes '{ax.zip}' must have equal lengths")
    for name, combos in zipped.items():
        if (twice := _first_repeat(combos)) is not None:
            err(f"'axes' zipped '{name}': the combination {list(twice)!r} is given twice")
    names = [c.name for c in study.conditions]
    for i, c in enumerate(study.conditions):
        if not c.name or not re.match(r"^[A-Za-z0-9_.+-]+$", c.name):
            err(f"'conditions[{i}].name' must be a non-empty name of letters, digits, _.+-")
        for item in c.set:
            if "=" not in item:
                err(f"'conditions[{i}].set': expected dotted.key=value, got {item!r}")
    if len(set(names)) != len(names):
        err("'conditions': names must be unique")
    check_scoreboard_entry(study.report.scoreboard, f"{source}: report")
    zip_conditions: dict[str, list[str]] = {}
    for i, ax in enumerate(study.axes):
        for name in ax.conditions:
            if name not in names:
                err(f"'axes[{i}].conditions': no condition named {name!r} (have {names})")
        if ax.zip and zip_conditions.setdefault(ax.zip, ax.conditions) != ax.conditions:
            err(f"'axes[{i}].conditions': zipped axes '{ax.zip}' must name the same conditions")
    for i, f in enumerate(study.report.figures):
        if f.kind not in FIGURE_KINDS:
            err(f"'report.figures[{i}].kind' must be one of {list(FIGURE_KINDS)}, got {f.kind!r}")
        if not f.y:
            err(f"'report.figures[{i}].y' must name a metric or column")
        if f.kind == "curve" and not f.x:
            err(f"'report.figures[{i}].x' must name an axis key")
        for item in f.where:
            if "=" not in item:
                err(f"'report.figures[{i}].where': expected column=value, got {item!r}")
    for i, t in enumerate(study.report.tables):
        if t.kind not in TABLE_KINDS:
            err(f"'report.tables[{i}].kind' must be one of {list(TABLE_KINDS)}, got {t.kind!r}")
        if t.kind == "summary":
            if not t.metrics:
                err(f"'report.tables[{i}].metrics' must name at least one metric")
        elif not t.metric and t.kind != "knee":
            err(f"'report.tables[{i}].metric' must name a metric")
        if t.kind in ("curve", "knee") and not t.x:
            err(f"'report.tables[{i}].x' must name an axis key")
    for i, r in enumerate(study.report.published):
        key = f"report.published[{i}]"
        if not r.quantity:
            err(f"'{key}.quantity' must say what the row compares")
        if r.stat not in PUBLISHED_STATS:
            err(f"'{key}.stat' must be one of {list(PUBLISHED_STATS)}, got {r.stat!r}")
        if not r.metric:
            err(f"'{key}.metric' must name a results column")
        for item in [*r.where, *r.exclude]:
            if "=" not in item:
                err(f"'{key}.where': expected column=value or column=a,b, got {item!r}")
        if r.stat == "threshold" and not (r.x and r.reference):
            err(f"'{key}': stat threshold needs x (an axis) and reference (a {r.by} value)")
        problem = order_problem(r, key)
        if problem:
            err(problem)
        if r.stat in ("set_point", "knee") and not r.x:
            err(f"'{key}.x' must name an axis key for stat {r.stat}")
        if r.stat == "set_point" and not math.isfinite(r.bias):
            err(f"'{key}.bias' must be a number for stat set_point")
        if r.stat == "fit" and not (r.fit and r.x and math.isfinite(r.bias)):
            err(f"'{key}': stat fit needs fit (the fitted column), x and bias")
        if r.stat == "fit" and not math.isfinite(r.value):
            err(f"'{key}.value' must be the published number the fit aims at (stat fit)")
        if r.fit and r.stat != "fit":
            err(f"'{key}.fit' needs stat fit, got stat {r.stat!r}")
        if not 1 <= r.digits <= 12:
            err(f"'{key}.digits' must be an integer in [1, 12], got {r.digits}")
    if study.record.window < 0:
        err(f"'record.window' must be >= 0 s, got {study.record.window}")
    return study


def order_problem(row: PublishedRow, key: str) -> str:
    """What is wrong with the ordering of the published row ``row`` (at ``key``), or "".

    ``stat: order`` needs the published ordering (two names or more), and an
    ordering needs ``stat: order``; both kinds of study file check their rows so.
    """
    if row.stat == "order" and len(row.order) < 2:
        return f"'{key}.order' must list the published ordering (two names or more, highest first)"
    if row.order and row.stat != "order":
        return f"'{key}.order' needs stat order, got stat {row.stat!r}"
    return ""


def resolve_study_path(name: str | Path) -> Path:
    """A study file as given, or the name of a bundled study (with or without .yaml)."""
    path = Path(name)
    bundled = None if path.is_file() else bundled_yaml(name, studies_dir())
    if bundled is not None:
        return bundled
    if not path.is_file():
        names = [
            p.stem for p in sorted(studies_dir().glob("*.yaml")) if not p.stem.startswith("_")
        ]
        raise StudyError(
            f"study file not found: {path} (not a file, nor a bundled study: {', '.join(names)})"
        )
    return path


def read_study_raw(path: str | Path) -> dict:
    """A study file's raw data (either kind; an empty file is an empty mapping)."""
    path = resolve_study_path(path)
    raw = parse_study_text(path.read_text(), display_name(path)) or {}
    if not isinstance(raw, dict):
        raise StudyError(f"{path}: the document root must be a mapping")
    return raw


def load_study(path: str | Path, overrides: list[str] | None = None) -> Study:
    """Read a study file; ``overrides`` (``--set``) change the study file itself,
    e.g. ``seeds=2`` or ``base.duration=20``."""
    path = resolve_study_path(path)
    raw = read_study_raw(path)
    source = display_name(path)
    if overrides:
        for item in overrides:
            typed_yaml.apply_dotted_override(
                raw, item, f"{path} (--set)", error=StudyError, example="controller.phi0"
            )
        source = f"{path} (with --set)"
    return study_from_raw(raw, source, path.resolve().parent)


def study_to_raw(study: Study) -> dict:
    """The resolved study as plain data (scenarios inline, so it re-runs as is)."""
    raw = dataclasses.asdict(study)
    raw.pop("base_yaml")
    raw = {"base": {"yaml": study.base_yaml}, **raw}
    for c in raw["conditions"]:
        if not c["scenario_yaml"]:
            c.pop("scenario_yaml")
        c.pop("scenario")
    return raw


class _BlockDumper(yaml.SafeDumper):
    """Multi-line strings (the inline scenarios) as literal blocks."""


_BlockDumper.add_representer(
    str,
    lambda d, v: d.represent_scalar("tag:yaml.org,2002:str", v, style="|" if "\n" in v else None),
)


def dump_study(study: Study) -> str:
    return yaml.dump(study_to_raw(study), Dumper=_BlockDumper, sort_keys=False, allow_unicode=True)


# --------------------------------------------------------------------------- learning studies


class LearningStudyError(StudyError):
    """A learning-study file or value a user can fix (names the key and the file)."""


@dataclass
class LearningCondition:
    """A named set of task overrides (``dotted.key=value``) of a learning study.

    ``task``: a task file or bundled task this condition learns instead of the
    study's (the study's ``set`` still applies), e.g. one module task per
    condition.
    """

    name: str = ""
    set: list[str] = field(default_factory=list)
    task: str = ""


@dataclass
class LearningStudy:
    """A learning study: one learning task under named conditions × seeds.

    ``task``: a task file (relative to the study file) or a bundled task;
    ``set``: task overrides for every condition; ``seeds``: the task seed of
    each repetition; ``evaluate_time_step``: the plant step (s) of the
    evaluation roll-out of each run's best policy; ``reach_condition``: the
    condition whose final reward every condition is timed to reach;
    ``reach_own_fraction``: (NaN: off) each condition timed to reach
    r0 + f·(r_final − r0) of its own seed-mean reward curve (conditions
    with different rewards, E13); ``reach_own_quantities``: the curves
    timed so (default ``[reward]``; e.g. ``distance`` too, E8, whose
    published "learns walking in 13 min" is about the gait, not the return);
    ``final_window``: iterations the "final" values average over;
    ``reference_policy``: a policy evaluated beside the runs;
    ``reference_logs``: draw the original learning logs' curves;
    ``published``: the published outcome, quoted in the report;
    ``published_rows``: "published vs ours" rows over ``summary.csv``
    (:class:`PublishedRow`: ``metric`` a summary column, ``where`` e.g.
    ``condition=tilt_module``).
    ``scoreboard``: the study's row of the reproduction scoreboard
    (:class:`ScoreboardEntry`).
    ``base_dir``, ``source``: the study file's folder and name (set on loading).

    A condition whose task learns a module (``module.name``) is evaluated by
    the module protocol (:mod:`morf_drake.study.module_trials`) instead of
    one roll-out: ``evaluate_trials`` trials (seeds 0..N−1) of the base alone
    and of base + module, at ``evaluate_time_step``, of the run's
    ``evaluate_policy_file``; ``evaluate_random_heights``: each trial's
    platform or plate height drawn from its seed (E11);
    ``evaluate_height``: the height (m) the environment is built with (NaN:
    the task's); ``evaluate_duration``: each trial's length (s; NaN: the
    task's roll-out; E13's passages need longer than the 6 s roll-outs);
    ``evaluate_heights``: a sweep (m): the trials are run at each
    height in turn (the plate or platform set in the Context), every trial in
    ``trials.csv`` with its height and the report's table by height;
    ``summary.csv`` keeps the first height's figures (E10's 0.07 m plate and
    posture-limit sweep).
    """

    id: str = ""
    description: str = ""
    task: str = "base_walking"
    set: list[str] = field(default_factory=list)
    seeds: list[int] = field(default_factory=lambda: [1])
    conditions: list[LearningCondition] = field(default_factory=list)
    evaluate_time_step: float = 0.004
    reach_condition: str = ""
    reach_own_fraction: float = float("nan")
    reach_own_quantities: list[str] = field(default_factory=lambda: ["reward"])
    reference_policy: str = ""
    reference_logs: bool = False
    final_window: int = 10
    published: str = ""
    published_rows: list[PublishedRow] = field(default_factory=list)
    evaluate_trials: int = 10
    evaluate_policy_file: str = "policy.json"
    evaluate_random_heights: bool = False
    evaluate_height: float = float("nan")
    evaluate_duration: float = float("nan")
    evaluate_heights: list[float] = field(default_factory=list)
    scoreboard: ScoreboardEntry = field(default_factory=ScoreboardEntry)
    base_dir: str = ""
    source: str = field(default="", compare=False)


#: Top-level keys only a learning study has (``study_kind``).
LEARNING_KEYS = frozenset(f.name for f in dataclasses.fields(LearningStudy)) - frozenset(
    f.name for f in dataclasses.fields(StudyFile)
)
#: Top-level keys only a simulation study has.
SIMULATION_KEYS = frozenset(f.name for f in dataclasses.fields(StudyFile)) - frozenset(
    f.name for f in dataclasses.fields(LearningStudy)
) | {"base"}


def study_kind(raw) -> str:
    """``learning`` or ``simulation``: which kind of study the raw data describes.

    A learning study has a key only learning studies have (``task``, ``id``,
    ``set``, ...) or a list of ``seeds``, and none of a simulation study's own
    (``base``, ``axes``, ``record``, ``report``, ``seed``).
    """
    if not isinstance(raw, dict) or raw.keys() & SIMULATION_KEYS:
        return "simulation"
    if raw.keys() & LEARNING_KEYS or isinstance(raw.get("seeds"), list):
        return "learning"
    return "simulation"


def is_learning_study(path) -> bool:
    """Whether ``path`` is a YAML file whose top level has ``conditions`` (not a task file)."""
    p = Path(path)
    if not p.is_file():
        return False
    try:
        raw = typed_yaml.safe_load(p.read_text())
    except yaml.YAMLError:
        return False
    return isinstance(raw, dict) and "conditions" in raw


def load_learning_study(path) -> LearningStudy:
    """Read and check a learning-study file."""
    path = Path(path)
    source = display_name(path)
    try:
        raw = parse_study_text(path.read_text(), source)
        study = typed_from_raw(raw, LearningStudy, source, LearningStudy())
    except StudyError as e:
        raise LearningStudyError(str(e)) from None
    study.base_dir, study.source = str(path.resolve().parent), source
    names = [c.name for c in study.conditions]
    if not names or any(not n for n in names) or len(set(names)) != len(names):
        raise LearningStudyError(f"{source}: conditions must have unique, non-empty names")
    if not study.seeds:
        raise LearningStudyError(f"{source}: seeds must list at least one seed")
    try:
        check_scoreboard_entry(study.scoreboard, source)
    except StudyError as e:
        raise LearningStudyError(str(e)) from None
    if study.reach_condition and study.reach_condition not in names:
        raise LearningStudyError(
            f"{source}: reach_condition must be one of {names}, got {study.reach_condition!r}"
        )
    if not 1 <= study.final_window <= 10000:
        raise LearningStudyError(
            f"{source}: final_window must be in [1, 10000] iterations, got {study.final_window!r}"
        )
    if not 1 <= study.evaluate_trials <= 10000:
        raise LearningStudyError(
            f"{source}: evaluate_trials must be in [1, 10000], got {study.evaluate_trials!r}"
        )
    if not study.evaluate_policy_file or "/" in study.evaluate_policy_file:
        raise LearningStudyError(
            f"{source}: evaluate_policy_file must name a file of the run folder "
            f"(e.g. policy_final.json), got {study.evaluate_policy_file!r}"
        )
    if not (math.isnan(study.evaluate_height) or 0 < study.evaluate_height <= 0.1):
        raise LearningStudyError(
            f"{source}: evaluate_height must be in (0, 0.1] m (or .nan: the task's), "
            f"got {study.evaluate_height!r}"
        )
    if not study.reach_own_quantities or not all(
        isinstance(q, str) and q for q in study.reach_own_quantities
    ):
        raise LearningStudyError(
            f"{source}: reach_own_quantities must list curve names (e.g. reward, distance), "
            f"got {study.reach_own_quantities!r}"
        )
    if not (math.isnan(study.reach_own_fraction) or 0 < study.reach_own_fraction <= 1):
        raise LearningStudyError(
            f"{source}: reach_own_fraction must be in (0, 1] (or .nan: off), "
            f"got {study.reach_own_fraction!r}"
        )
    if not (math.isnan(study.evaluate_duration) or 0 < study.evaluate_duration <= 600):
        raise LearningStudyError(
            f"{source}: evaluate_duration must be in (0, 600] s (or .nan: the task's), "
            f"got {study.evaluate_duration!r}"
        )
    for h in study.evaluate_heights:
        if not 0 < h <= 0.1:
            raise LearningStudyError(
                f"{source}: evaluate_heights must be in (0, 0.1] m, got {h!r}"
            )
    if study.evaluate_heights and study.evaluate_random_heights:
        raise LearningStudyError(
            f"{source}: evaluate_heights and evaluate_random_heights exclude each other"
        )
    for i, r in enumerate(study.published_rows):
        key = f"published_rows[{i}]"
        if not r.quantity or not r.metric:
            raise LearningStudyError(f"{source}: '{key}' needs a quantity and a metric")
        if r.stat not in PUBLISHED_STATS or r.stat in ("set_point", "knee"):
            raise LearningStudyError(
                f"{source}: '{key}.stat' must be one of "
                f"{[s for s in PUBLISHED_STATS if s not in ('set_point', 'knee')]}, "
                f"got {r.stat!r}"
            )
        for item in r.where:
            if "=" not in item:
                raise LearningStudyError(
                    f"{source}: '{key}.where': expected column=value, got {item!r}"
                )
        problem = order_problem(r, key)
        if problem:
            raise LearningStudyError(f"{source}: {problem}")
    if not 1e-5 <= study.evaluate_time_step <= 1 / 60:
        raise LearningStudyError(
            f"{source}: evaluate_time_step must be in [1e-05, 1/60] s, "
            f"got {study.evaluate_time_step!r}"
        )
    return study


def select_conditions(study: LearningStudy, names, label: str = "conditions") -> LearningStudy:
    """Keep only the conditions called ``names`` (in the study's order); returns ``study``.

    An empty ``names`` or a name the study does not have is a
    :class:`LearningStudyError` naming ``label`` (e.g. the option ``--conditions``)
    and the study's condition names.
    """
    allowed = [c.name for c in study.conditions]
    names = list(names)
    unknown = [n for n in names if n not in allowed]
    if unknown or not names:
        what = f" (unknown: {', '.join(map(repr, unknown))})" if unknown else ""
        raise LearningStudyError(f"{label}: choose from {allowed}, got {names!r}{what}")
    study.conditions = [c for c in study.conditions if c.name in names]
    return study


# --------------------------------------------------------------------------- points


def axis_values(ax: Axis, what: str = "") -> list:
    what = what or f"axis {ax.key}"
    if len(ax.values) == 1:
        return parse_values(ax.values[0], what)
    return parse_values(list(ax.values), what)


def trial_seed(study_seed: int, seed_index: int) -> int:
    """The scenario seed of trial ``seed_index`` (a 31-bit integer)."""
    state = np.random.SeedSequence([int(study_seed), int(seed_index)]).generate_state(1)
    return int(state[0] & 0x7FFFFFFF)


@dataclass(frozen=True)
class Point:
    """One run of the study: a condition, axis values, a trial."""

    index: int
    condition: str
    values: tuple  # ((key, value), ...) in axis order
    seed_index: int
    seed: int

    @property
    def point_id(self) -> str:
        """Stable identity of the point (independent of its index and of other points)."""
        text = json.dumps([self.condition, list(map(list, self.values)), self.seed_index])
        return hashlib.sha1(text.encode()).hexdigest()[:12]

    def overrides(self, study: Study) -> list[str]:
        """The point's scenario overrides: condition's, then the axis values, then the seed."""
        cond = next((c for c in study.conditions if c.name == self.condition), None)
        out = list(cond.set) if cond is not None else []
        out += [f"{k}={json.dumps(v)}" for k, v in self.values]
        if not setpoint.is_setpoint_base(study.base_yaml):
            # The setpoint loop is deterministic and has no seed.
            out.append(f"seed={self.seed}")
        return out

    def label(self) -> str:
        vals = ", ".join(f"{k}={v}" for k, v in self.values)
        return f"[{self.condition}] {vals} seed#{self.seed_index}".replace("  ", " ")


def axis_grid(study: Study, condition: str | None = None) -> list[tuple]:
    """Every combination of axis values: zipped groups, then the cartesian product.

    ``condition``: leave out the axes that do not apply to it (``Axis.conditions``).
    """
    groups: list[list[tuple]] = []
    zipped: dict[str, int] = {}
    for ax in study.axes:
        if condition is not None and ax.conditions and condition not in ax.conditions:
            continue
        vals = axis_values(ax)
        if ax.zip and ax.zip in zipped:
            g = groups[zipped[ax.zip]]
            for i, v in enumerate(vals):
                g[i] = (*g[i], (ax.key, v))
        else:
            if ax.zip:
                zipped[ax.zip] = len(groups)
            groups.append([((ax.key, v),) for v in vals])
    combos = []
    for prod in itertools.product(*groups):
        combos.append(tuple(kv for part in prod for kv in part))
    return combos


def study_points(study: Study) -> list[Point]:
    """All points in a fixed order: condition, axis grid, seed index."""
    conditions = [c.name for c in study.conditions] or ["base"]
    points = []
    for cond in conditions:
        for values in axis_grid(study, cond):
            for k in range(study.seeds):
                points.append(Point(len(points), cond, values, k, trial_seed(study.seed, k)))
    return points


def axis_keys(study: Study) -> list[str]:
    return [ax.key for ax in study.axes]
