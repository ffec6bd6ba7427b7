"""``report.md`` of a study folder: counts, failures, tables and figures (PNG + SVG).

The study's ``report`` section lists the figures and tables; without one,
the report shows one curve table per swept axis and, with several
conditions, a comparison of the mean tracking error.
"""

from __future__ import annotations

import functools
import gzip
import json
import math
import subprocess
import textwrap
import warnings
from pathlib import Path

import numpy as np
import yaml

from morf_drake import __version__
from morf_drake.learning.figures import learning_figures, study_figure
from morf_drake.learning.module_eval import BEHAVIOUR_MEASURES
from morf_drake.sample_stats import format_mean_sd, mean_sd, mean_sd_over
from morf_drake.scenario import ScenarioWarning
from morf_drake.study import statistics as analysis
from morf_drake.study.setpoint import is_setpoint_base
from morf_drake.study.spec import (
    FigureSpec,
    LearningStudy,
    PublishedRow,
    Study,
    TableSpec,
    study_points,
)
from morf_drake.study.store import read_results
from morf_drake.study.worker import make_scenario, mechanism
from morf_drake.timing import CONTROL_PERIOD, hz_to_phi, phi_to_hz
from morf_drake.viz.plotting import decimate, new_figure, save, set_title, tight

#: Resolution of the report's PNG figures (6.4 in wide: 768 px).
FIGURE_DPI = 120

_DEFAULT_METRICS = (
    "mean_tracking_error",
    "final_phi",
    "sensor_amplitude",
    "amplitude_error",
    "forward_model_error",
)


def _fmt_mean_sd(mean: float, sd: float) -> str:
    """A table cell: mean ± SD to 4 significant digits, ``n/a`` for a missing number."""
    return format_mean_sd(mean, sd, fmt=".4g", missing="n/a")


def _curve_table(cols, spec: TableSpec, units: dict) -> str:
    group = [spec.by] if spec.by and spec.by in cols and spec.by != spec.x else []
    cs = analysis.curves(cols, spec.x, [spec.metric], group)
    u = units.get(spec.metric, "")
    lines = [f"**{spec.metric}** ({u}) against `{spec.x}`, mean ± SD over seeds", ""]
    head = "| " + " | ".join([*group, spec.x, "mean ± SD", "n"]) + " |"
    lines += [head, "|" + "---|" * (len(group) + 3)]
    for c in cs:
        for i, xv in enumerate(c.x):
            g = [str(c.group[k]) for k in group]
            m, sd, n = c.mean[spec.metric][i], c.sd[spec.metric][i], c.n[spec.metric][i]
            lines.append("| " + " | ".join([*g, f"{xv:.4g}", _fmt_mean_sd(m, sd), str(n)]) + " |")
    if spec.metric == "sensor_amplitude":
        lines.append("")
        for c in cs:
            k = analysis.curve_knee(c, "sensor_amplitude")
            where = ", ".join(f"{a}={b}" for a, b in c.group.items()) or "all"
            lines.append(f"* knee of the sensor amplitude ({where}): φ = {k}")
    return "\n".join(lines)


def _knee_table(cols, spec: TableSpec) -> str:
    """The knee of a curve per group and where the error reaches each bias (φ*(β))."""
    metric = spec.metric or "sensor_amplitude"
    group = [spec.by] if spec.by and spec.by in cols and spec.by != spec.x else []
    qs = [metric] + ([spec.error] if spec.biases else [])
    head = [*group, f"knee of {metric}"] + [f"φ*({spec.error} = {b:g})" for b in spec.biases]
    lines = [
        f"Knee of **{metric}** against `{spec.x}` (plateau-then-fall fit; ± the larger of "
        "the bootstrap SD over seeds and half the grid step)"
        + (f" and where **{spec.error}** first reaches each bias" if spec.biases else ""),
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for c in analysis.curves(cols, spec.x, qs, group):
        cells = [str(c.group[k]) for k in group] + [str(analysis.curve_knee(c, metric))]
        cells += [str(analysis.predicted_set_point(c, b, spec.error)) for b in spec.biases]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _matches(rows: dict, item: str, n: int) -> np.ndarray:
    """Which of ``rows`` meet one ``column=value`` / ``column=a,b`` filter."""
    key, text = (p.strip() for p in item.split("=", 1))
    if key not in rows:
        raise KeyError(f"no column {key!r} in the table")
    wanted = [yaml.safe_load(v.strip()) for v in text.split(",")]
    col = rows[key]
    hit = np.zeros(n, dtype=bool)
    for w in wanted:
        if isinstance(w, int | float) and not isinstance(w, bool):
            vals = analysis.as_float(col)
            hit |= np.isclose(vals, float(w), rtol=0, atol=1e-9)
        else:
            hit |= np.asarray(col).astype(str) == str(w)
    return hit


def _selected(cols, where: list[str]) -> dict:
    """The ok rows meeting every ``column=value`` / ``column=a,b`` filter."""
    ok = analysis.ok_rows(cols)
    n = len(next(iter(ok.values()))) if ok else 0
    keep = np.ones(n, dtype=bool)
    for item in where:
        keep &= _matches(ok, item, n)
    return {k: v[keep] for k, v in ok.items()}


def _excluded(sel: dict, exclude: list[str]) -> tuple[dict, list[str]]:
    """``sel`` without the rows meeting any ``exclude`` filter, and what each left out.

    A filter on a column the rows lack leaves nothing out.
    """
    n = len(next(iter(sel.values()))) if sel else 0
    drop = np.zeros(n, dtype=bool)
    notes = []
    for item in exclude:
        key = item.split("=", 1)[0].strip()
        if key not in sel:
            continue
        hit = _matches(sel, item, n) & ~drop
        if hit.any():
            notes.append(f"{int(hit.sum())} with `{item}`")
        drop |= hit
    return {k: v[~drop] for k, v in sel.items()}, notes


def _threshold_value(sel: dict, row: PublishedRow) -> tuple[float, str, int]:
    """Ours for a ``stat: threshold`` row: the largest ``x`` with a mean below the reference."""
    for c in (row.by, row.x, row.metric):
        if c not in sel:
            raise KeyError(f"no column {c!r} in the table")
    by = np.asarray(sel[row.by]).astype(str)
    y = analysis.as_float(sel[row.metric])
    ref = y[(by == row.reference) & np.isfinite(y)]
    if ref.size == 0:
        return float("nan"), f"n/a (no {row.reference} rows)", 0
    ref_mean = float(np.mean(ref))
    x = analysis.as_float(sel[row.x])
    use = (by != row.reference) & np.isfinite(x) & np.isfinite(y)
    levels = sorted(set(x[use].tolist()))
    if not levels:
        return float("nan"), f"n/a (no rows besides {row.reference} with a {row.x})", int(ref.size)
    d = row.digits
    means = {v: float(np.mean(y[use & np.isclose(x, v, rtol=0, atol=1e-12)])) for v in levels}
    below = [v for v in levels if means[v] < ref_mean]
    curve = ", ".join(f"{v:g}: {means[v]:.{d}g}" for v in levels)
    text = f"{row.reference} {ref_mean:.{d}g}; by {row.x}: {curve}"
    n = int(ref.size + use.sum())
    if not below:
        return float("nan"), f"none of the swept values ({text})", n
    return max(below), f"{max(below):g} ({text})", n


def _groups(sel: dict, columns: list[str]) -> list[tuple[str, dict]]:
    """(label, rows) per combination of ``columns``' values, in order of appearance."""
    if not columns:
        return [("", sel)]
    for c in columns:
        if c not in sel:
            raise KeyError(f"no column {c!r} in the table")
    n = len(next(iter(sel.values()))) if sel else 0
    keys = [tuple(str(analysis.key_value(sel[c][i])) for c in columns) for i in range(n)]
    out = []
    for k in dict.fromkeys(keys):
        mask = np.array([kk == k for kk in keys], dtype=bool)
        out.append((", ".join(k), {c: v[mask] for c, v in sel.items()}))
    return out


def _descending(cmp: analysis.Comparison, alpha: float = 0.05) -> str:
    """The ordering highest first, e.g. ``NA > DL ≈ DIL`` (≈: Welch's p ≥ ``alpha``)."""
    if not cmp.ordering:
        return ""
    out = cmp.ordering[-1]
    for a, _b, welch, _ in reversed(cmp.tests):
        if not math.isfinite(welch.p_value):
            out += " >? " + a  # no test (fewer than two trials or no spread): by the means
        else:
            out += (" > " if welch.p_value < alpha else " ≈ ") + a
    return out


def _order_value(sel: dict, row: PublishedRow) -> tuple[float, str, int, str]:
    """Ours for a ``stat: order`` row: (1 same order / 0 not / nan, text, rows, verdict)."""
    if row.by not in sel:
        raise KeyError(f"no column {row.by!r} in the table")
    (cmp, *_rest) = analysis.compare(sel, row.metric, row.by)
    desc = _descending(cmp)
    n = int(sum(st.n for st in cmp.stats))
    ours = [name for name in reversed(cmp.ordering) if name in row.order]
    missing = [name for name in row.order if name not in ours]
    note = f"; missing: {', '.join(missing)}" if missing else ""
    if len(ours) < 2:
        return float("nan"), desc + note, n, "n/a (fewer than two of the published names)"
    same = ours == [name for name in row.order if name in ours]
    verdict = f"same order: **{'yes' if same else 'no'}**" + (
        f" (of {', '.join(ours)})" if missing else ""
    )
    return float(same), desc + note, n, verdict


def _row_value(sel: dict, row: PublishedRow) -> tuple[float, str, int]:
    """Ours for one "published vs ours" row over already selected rows."""
    if row.metric not in sel:
        raise KeyError(f"no column {row.metric!r} in the table")
    d = row.digits
    if row.stat == "order":
        v, text, n, _verdict = _order_value(sel, row)
        return v, text, n
    if row.stat == "fit":
        f = analysis.fit_set_point(sel, row.fit, row.x, row.bias, row.value, row.error)
        pairs = zip(f.parameters, f.set_points, strict=True)
        per = ", ".join(f"{p:.{d}g}: {v:.{d}g}" for p, v in pairs)
        if not math.isfinite(f.value):
            return f.value, f"n/a (no two values of {row.fit} bracket it; φ* {per})", 0
        text = (
            f"{row.fit} = {f.value:.{d}g} (between {f.bracket[0]:.{d}g} and "
            f"{f.bracket[1]:.{d}g}; φ*({row.bias:g}) per {row.fit}: {per})"
        )
        return f.value, text, len(f.parameters)
    if row.stat == "threshold":
        return _threshold_value(sel, row)
    if row.stat in ("set_point", "knee"):
        (curve, *rest) = analysis.curves(
            sel, row.x, [row.metric, row.error][: 1 + (row.stat == "set_point")]
        )
        if rest:
            raise ValueError(f"{row.where} selects more than one curve")
        est = (
            analysis.predicted_set_point(curve, row.bias, row.error)
            if row.stat == "set_point"
            else analysis.curve_knee(curve, row.metric)
        )
        return est.value, f"{est.value:.{d}g} ± {est.uncertainty:.2g}", len(curve.x)
    v = analysis.as_float(sel[row.metric])
    v = v[np.isfinite(v)]
    if v.size == 0:
        return float("nan"), "n/a (no finite value)", 0
    mean, sd, _ = mean_sd(v, single_sd=0.0)
    sd = 0.0 if sd <= 1e-12 * abs(mean) else sd  # equal values: no rounding-error spread
    stats = {
        "mean": mean,
        "sd": sd,
        "min": float(v.min()),
        "max": float(v.max()),
        "range": float(v.max() - v.min()),
        "range_pct": 100 * float(v.max() - v.min()) / abs(mean) if mean else float("nan"),
        "sd_pct": 100 * sd / abs(mean) if mean else float("nan"),
        "median": float(np.median(v)),
        "count": float(v.size),
    }
    if row.stat == "mean_sd":
        return mean, format_mean_sd(mean, sd, fmt=f".{d}g", sd_fmt=".2g"), int(v.size)
    x = stats[row.stat]
    text = f"{x:.{d}g}" + (" %" if row.stat.endswith("_pct") else "")
    if row.stat in ("mean", "median") and v.size > 1:
        text += f" (range {v.min():.{d}g}–{v.max():.{d}g})"
    return x, text, int(v.size)


def published_value(cols, row: PublishedRow) -> tuple[float, str, int]:
    """Ours for one "published vs ours" row: (number, text, rows used).

    Over every selected row, less ``row.exclude`` (``row.group_by`` is not
    applied here; see :func:`published_rows`). For ``stat: order`` the number
    is 1 when our ordering of the published names is the published one, 0
    when not.
    """
    return _row_value(_excluded(_selected(cols, row.where), row.exclude)[0], row)


def published_rows(cols, row: PublishedRow) -> list[tuple[str, dict]]:
    """The selected rows of ``row`` split by ``row.group_by``: (group label, rows)."""
    return _groups(_selected(cols, row.where), row.group_by)


def published_table(
    cols, rows: list[PublishedRow], units: dict, table_name: str = "results.csv"
) -> str:
    """ "Published vs ours": the paper's outcome beside ours, computed from this table
    (``table_name``: the file it is, named in the text)."""
    lines = [
        "## Published vs ours",
        "",
        f"Ours is computed from this run's `{table_name}` (ok rows meeting the row's filter). "
        "Orderings are highest first; between neighbours `>` means Welch's test over the "
        "trials gives p < 0.05, `≈` p ≥ 0.05, `>?` untested (one trial or no spread).",
        "",
        "| quantity | published | ours | ours − published | rows | from |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        try:
            parts = published_rows(cols, r)
        except KeyError as e:
            parts = [("", {"_error": e})]
        for label, sel in parts:
            quantity = f"{r.quantity}, {label}" if label else r.quantity
            lines.append(_published_line(sel, r, quantity, units))
    return "\n".join(lines)


def _published_line(sel: dict, r: PublishedRow, quantity: str, units: dict) -> str:
    """One table line: ours over the rows ``sel`` (or the error that kept them from us)."""
    verdict = ""
    left_out: list[str] = []
    try:
        if "_error" in sel:
            raise sel["_error"]
        sel, left_out = _excluded(sel, r.exclude)
        if r.stat == "order":
            v, text, n, verdict = _order_value(sel, r)
        else:
            v, text, n = _row_value(sel, r)
    except (KeyError, ValueError) as e:
        v, text, n = float("nan"), f"n/a ({e})", 0
    u = units.get(r.metric, "") if r.stat not in ("range_pct", "sd_pct", "count", "order") else ""
    if r.stat in ("set_point", "knee"):
        u = units.get(r.x, "")  # a value of the axis, not of the metric
    if r.stat == "fit":
        u = ""  # the fitted column's value; the text names it
    u = "" if u == "1" else u
    if u and not text.startswith("n/a"):
        text += f" {u}"
    diff = verdict
    if r.stat == "fit":
        diff = "calibration (fitted to the published value)"
    elif r.stat != "order" and math.isfinite(r.value) and math.isfinite(v):
        diff = f"{v - r.value:+.2g}"
        if r.value:
            diff += f" ({100 * (v - r.value) / abs(r.value):+.0f} %)"
    what = f"order of the mean `{r.metric}` by `{r.by}`" if r.stat == "order" else None
    src = (what or f"{r.stat} of `{r.metric}`") + (
        f" where {', '.join(f'`{w}`' for w in r.where)}" if r.where else ""
    )
    if r.group_by:
        src += f", per {', '.join(f'`{g}`' for g in r.group_by)}"
    published = r.published or (" > ".join(r.order) if r.stat == "order" else "")
    if left_out:
        text += f"; left out: {', '.join(left_out)}"
    if r.note:
        text += f"; {r.note}"
    return f"| {quantity} | {published} | {text} | {diff} | {n} | {src} |"


def _group_label(group: dict) -> str:
    return ", ".join(f"{v}" for v in group.values())


def _summary_table(cols, spec: TableSpec, units: dict) -> str:
    """Each of ``spec.metrics``, mean ± SD over trials, per group and ``by`` value."""
    per_metric = [analysis.compare(cols, m, spec.by, spec.group_by) for m in spec.metrics]
    head = [*spec.group_by, spec.by]
    head += [f"{m} ({units[m]})" if units.get(m) else m for m in spec.metrics] + ["n"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for g, first in enumerate(per_metric[0]):
        for k, st in enumerate(first.stats):
            cells = [str(first.group[c]) for c in spec.group_by] + [st.name]
            for comps in per_metric:
                s = comps[g].stats[k]
                cells.append(_fmt_mean_sd(s.mean, s.sd))
            lines.append("| " + " | ".join([*cells, str(st.n)]) + " |")
    return "\n".join(lines)


#: Readable names of the quantities figures plot (a dotted key's last part otherwise).
QUANTITY_NAMES = {
    "phi": "φ",
    "phi0": "φ0",
    "final_phi": "final φ",
    "phi_min": "φ_min",
    "phi_max": "φ_max",
    "bias": "bias β",
    "alpha": "SO(2) α",
    "final_frequency": "final frequency",
}
#: Characters per line of a figure title (longer titles are wrapped).
FIGURE_TITLE_WIDTH = 60
#: At most this many metric-against-axis figures for a one-axis study naming none.
DEFAULT_FIGURES = 3


@functools.lru_cache(maxsize=1)
def _field_units() -> dict[str, str]:
    """Unit of every scenario field by dotted key (``scenario_fields.yaml``)."""
    path = Path(__file__).resolve().parents[1] / "scenario_fields.yaml"
    raw = yaml.safe_load(path.read_text("utf-8")) or {}
    return {k: str(v.get("unit") or "") for k, v in raw.items() if isinstance(v, dict)}


def quantity_unit(name: str, units: dict) -> str:
    """The unit of a metric (``units.json``), a scenario field (its dotted key) or a column."""
    if units.get(name):
        return units[name]
    fields = _field_units()
    if name in fields:
        return fields[name]
    # An adaptation field (controller.adaptation.phi_max): any variant's entry.
    tail = name.rsplit(".", 1)[-1]
    prefix = name.rsplit(".", 1)[0] + "!"
    for key, unit in fields.items():
        if key.startswith(prefix) and key.endswith("." + tail):
            return unit
    return {"phi": "rad/step", "time": "s"}.get(name, "")


def is_phi(name: str) -> bool:
    """Whether ``name`` is a φ quantity (rad per controller step; a frequency axis fits)."""
    tail = name.rsplit(".", 1)[-1]
    return tail in ("phi", "phi0", "final_phi", "phi_min", "phi_max")


def axis_label(name: str, units: dict) -> str:
    """``readable name (unit)``, e.g. "final φ (rad/step)", "supply voltage (V)"."""
    tail = name.rsplit(".", 1)[-1]
    text = QUANTITY_NAMES.get(tail, tail.replace("_", " "))
    unit = quantity_unit(name, units)
    if unit == "1":
        return f"{text} (dimensionless)"
    return f"{text} ({unit})" if unit else text


def _frequency_axis(ax, which: str) -> None:
    """A second axis in Hz beside a φ axis: f = φ / (2π) · 60 Hz."""
    if which == "y":
        ax.secondary_yaxis("right", functions=(phi_to_hz, hz_to_phi)).set_ylabel("f (Hz)")
    else:
        ax.secondary_xaxis("top", functions=(phi_to_hz, hz_to_phi)).set_xlabel("f (Hz)")


def figure_title(spec: FigureSpec, units: dict) -> str:
    """The figure's title: the study's ``title``, else what is plotted against what."""
    if spec.title:
        return spec.title
    y = axis_label(spec.y, units).split(" (")[0]
    if spec.kind == "curve":
        x = axis_label(spec.x, units).split(" (")[0]
        by = f", per {spec.group}" if spec.group else ""
        return f"{y} against {x}{by} (mean ± SD over trials)"
    if spec.kind == "bars":
        return f"{y} per {spec.group or 'condition'} (mean ± SD over trials)"
    return f"{y} over time, per {spec.group or 'condition'} (mean ± SD over trials)"


def _figure(cols, spec: FigureSpec, out_dir: Path, study: Study, units: dict) -> str:
    """Draw one report figure (PNG and SVG under ``figures/``); returns its Markdown line.

    Axes are labelled with readable names and units (``units.json``, the
    scenario fields' units); a φ axis (rad/step) gets the frequency in Hz
    on a second axis.
    """
    if spec.where:
        cols = _selected(cols, spec.where)
    fig, (ax,) = new_figure((6.4, 4.0), dpi=FIGURE_DPI)
    name = spec.file or f"{spec.kind}_{spec.y}".replace(".", "_")
    if spec.kind == "curve":
        group = [spec.group] if spec.group else []
        for c in analysis.curves(cols, spec.x, [spec.y], group):
            m, sd = c.mean[spec.y], c.sd[spec.y]
            label = ", ".join(f"{v}" for v in c.group.values()) or spec.y
            ax.plot(c.x, m, marker="o", ms=3, label=label)
            ax.fill_between(c.x, m - sd, m + sd, alpha=0.25)
        ax.set_xlabel(axis_label(spec.x, units))
        ax.set_ylabel(axis_label(spec.y, units))
        if is_phi(spec.x):
            _frequency_axis(ax, "x")
        if group:
            ax.legend(fontsize=8)
    elif spec.kind == "bars":
        by = spec.group or "condition"
        (cmp,) = analysis.compare(cols, spec.y, by)[:1]
        names = [s.name for s in cmp.stats]
        ax.bar(names, [s.mean for s in cmp.stats], yerr=[s.sd for s in cmp.stats], capsize=4)
        ax.set_xlabel(by)
        ax.set_ylabel(axis_label(spec.y, units))
    else:
        _timeseries_axes(ax, cols, spec, out_dir, study)
        ax.set_ylabel(axis_label(spec.y, units))
    if is_phi(spec.y):
        _frequency_axis(ax, "y")
    top_axis = spec.kind == "curve" and is_phi(spec.x)
    text = textwrap.fill(figure_title(spec, units), FIGURE_TITLE_WIDTH)
    if top_axis:  # placed by matplotlib, above the frequency axis
        ax.set_title(text, fontsize=10, pad=16)
    else:
        set_title(ax, text, fontsize=10, pad=6)
    ax.grid(alpha=0.3)
    tight(fig)
    folder = out_dir / "figures"
    folder.mkdir(exist_ok=True)
    for ext in ("png", "svg"):
        save(fig, folder / f"{name}.{ext}")
    alt = figure_title(spec, units)
    return f"![{alt}](figures/{name}.png) ([SVG](figures/{name}.svg))"


def _read_ts(path: Path) -> dict[str, np.ndarray]:
    with gzip.open(path, "rt") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


@functools.lru_cache(maxsize=32)
def _event_windows(base_yaml: str, overrides: tuple[str, ...]) -> tuple:
    """``(start, end, colour, alpha)`` of a point's held-body windows and learner start delay.

    Cached: a report's figures of the same points build each scenario once.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ScenarioWarning)
        sc = make_scenario(base_yaml, list(overrides))
    out = [(w.start, min(w.end, sc.duration), "tab:red", 0.2) for w in sc.perturbations.blocks]
    if mechanism(sc) in ("dl", "dil"):
        delay = sc.controller.adaptation.start_delay_steps * CONTROL_PERIOD
        if delay > 0:
            out.append((0.0, delay, "0.6", 0.3))
    return tuple(out)


def _shade_events(ax, ok, study: Study) -> None:
    """Shade the plotted points' held-body windows (red) and learner start delay (grey)."""
    ids = set(np.asarray(ok["point_id"]).astype(str).tolist()) if "point_id" in ok else set()
    point = next((p for p in study_points(study) if p.point_id in ids), None)
    if point is None or is_setpoint_base(study.base_yaml):
        return
    windows = _event_windows(study.condition_yaml(point.condition), tuple(point.overrides(study)))
    for start, end, colour, alpha in windows:
        ax.axvspan(start, end, color=colour, alpha=alpha, zorder=0)


def _timeseries_axes(ax, cols, spec: FigureSpec, out_dir: Path, study: Study) -> None:
    """Column ``spec.y`` against time, mean ± SD over trials per condition; events shaded."""
    group = spec.group or "condition"
    ok = analysis.ok_rows(cols)
    names = np.asarray(ok[group]).astype(str)
    ts_first: dict = {}
    for name in dict.fromkeys(names.tolist()):
        traces = []
        for pid in np.asarray(ok["point_id"])[names == name]:
            p = out_dir / "timeseries" / f"{pid}.csv.gz"
            if p.is_file():
                ts = _read_ts(p)
                ts_first = ts_first or ts
                if spec.y in ts:
                    traces.append((ts["time"], ts[spec.y]))
        if not traces:
            continue
        t = traces[0][0]
        ys = np.array([np.interp(t, tt, yy) for tt, yy in traces])
        m, sd, _ = mean_sd_over(ys, single_sd=0.0)
        # Thinned (min/max of the mean kept) when longer than the axes is wide.
        t, m, sd = decimate(t, m, sd)
        ax.plot(t, m, label=f"{name} (n={len(ys)})")
        ax.fill_between(t, m - sd, m + sd, alpha=0.25)
    _shade_events(ax, ok, study)
    # Perturbation zones: where the logged supply or current limit leaves its initial value.
    for col in ("supply_voltage", "current_limit"):
        if col in ts_first:
            t, v = ts_first["time"], ts_first[col]
            off = np.abs(v - v[0]) > 1e-9
            edges = np.flatnonzero(np.diff(off.astype(int)))
            bounds = [t[0]] + [t[i + 1] for i in edges] + [t[-1]]
            for a, b, on in zip(bounds[:-1], bounds[1:], [off[0], *off[edges + 1]], strict=False):
                if on:
                    ax.axvspan(a, b, color="gold", alpha=0.3, zorder=0)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(spec.y)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    else:
        ax.text(0.5, 0.5, "no kept time series", ha="center", transform=ax.transAxes)


def _default_tables(study: Study, cols) -> list[TableSpec]:
    specs = []
    # Long axes (> 50 values) are left to figures and results.csv.
    numeric_axes = [
        a.key for a in study.axes if a.key in cols and len(set(cols[a.key].tolist())) <= 50
    ]
    for key in numeric_axes:
        for m in _DEFAULT_METRICS:
            if m in cols:
                specs.append(TableSpec(kind="curve", metric=m, x=key, by="condition"))
    if len(study.conditions) > 1 and "mean_tracking_error" in cols:
        specs.append(TableSpec(kind="comparison", metric="mean_tracking_error"))
    return specs


def default_figures(study: Study, cols) -> list[FigureSpec]:
    """The figures of a study that names none: for one numeric axis, metric against axis.

    A one-axis sweep (``morf-drake sweep ... --axis KEY=SPEC``) gets a
    ``curve`` figure for each of the first :data:`DEFAULT_FIGURES` default
    metrics in the table (mean tracking error, final φ, ...; mean ± SD over seeds,
    one line per condition when there are several); other studies get none
    (their tables stand; a study file names the figures it wants).
    """
    if len(study.axes) != 1:
        return []
    key = study.axes[0].key
    if key not in cols:
        return []
    try:
        np.asarray(cols[key], dtype=float)
    except (TypeError, ValueError):
        return []  # a non-numeric axis (mechanism names): the tables compare them
    group = "condition" if len(study.conditions) > 1 else ""
    return [
        FigureSpec(
            kind="curve", x=key, y=m, group=group, file=f"{m}_against_{key}".replace(".", "_")
        )
        for m in [m for m in _DEFAULT_METRICS if m in cols][:DEFAULT_FIGURES]
    ]


def write_report(study: Study, out_dir: str | Path) -> Path:
    """Write ``out_dir/report.md`` (and its figures) from ``results.csv``."""
    out_dir = Path(out_dir)
    cols = read_results(out_dir)
    units_path = out_dir / "units.json"
    units = json.loads(units_path.read_text()) if units_path.is_file() else {}
    status = np.asarray(cols.get("status", []), dtype=object).astype(str)
    n_ok, n_failed = int(np.sum(status == "ok")), int(np.sum(status == "failed"))
    title = study.report.title or study.description or "Study"
    lines = [f"# {title}", ""]
    if study.description and study.description != title:
        lines += [study.description, ""]
    lines += [
        f"{len(status)} trials: {n_ok} ok, {n_failed} failed. "
        "Table: `results.csv` (units in `units.json`); the resolved study: `study.yaml`; "
        "versions and commands: `provenance.json`.",
        "",
    ]
    if n_failed:
        lines += ["## Failed points", ""]
        errs = np.asarray(cols["error"], dtype=object)[status == "failed"]
        idx = np.asarray(cols["index"])[status == "failed"]
        for i, e in list(zip(idx, errs, strict=True))[:20]:
            lines.append(f"* point {int(float(i))}: {e}")
        if n_failed > 20:
            lines.append(f"* ... and {n_failed - 20} more (see results.csv)")
        lines.append("")
    if n_ok:
        tables = study.report.tables or _default_tables(study, cols)
        if tables:
            lines += ["## Tables", ""]
        for spec in tables:
            try:
                if spec.kind == "comparison":
                    for c in analysis.compare(cols, spec.metric, spec.by, spec.group_by):
                        if c.group:
                            lines += [f"*{_group_label(c.group)}*", ""]
                        lines += [c.markdown(units.get(spec.metric, "")), ""]
                elif spec.kind == "summary":
                    lines += [_summary_table(cols, spec, units), ""]
                elif spec.kind == "knee":
                    lines += [_knee_table(cols, spec), ""]
                else:
                    lines += [_curve_table(cols, spec, units), ""]
            except KeyError as e:
                lines += [f"*table {spec.kind} {spec.metric}: {e}*", ""]
        figures = study.report.figures or default_figures(study, cols)
        if figures:
            lines += ["## Figures", ""]
        for spec in figures:
            try:
                lines += [_figure(cols, spec, out_dir, study, units), ""]
            except (KeyError, ValueError) as e:
                lines += [f"*figure {spec.y}: {e}*", ""]
    if study.report.published:
        lines += [published_table(cols, study.report.published, units), ""]
    if study.report.notes:
        lines += [study.report.notes.strip(), ""]
    path = out_dir / "report.md"
    path.write_text("\n".join(lines))
    return path


# --------------------------------------------------------------------------- learning studies


def _code_version() -> str:
    """The package version, and the git commit of its checkout when it is one."""
    root = Path(__file__).resolve().parents[2]
    text = f"morf-drake {__version__}"

    def git(*args) -> str:
        return subprocess.run(
            ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()

    try:
        commit = git("rev-parse", "--short=12", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return text
    return f"{text}, commit {commit}{' (with uncommitted changes)' if dirty else ''}"


def _fmt_runs(values, digits: int = 3) -> str:
    """Mean ± SD over a condition's runs to ``digits`` decimals (one run: the value)."""
    m, sd, n = mean_sd(values)
    return format_mean_sd(m, sd, n, fmt=f".{digits}f")


def write_learning_report(
    study: LearningStudy,
    out_dir,
    rows: list[dict],
    curves: dict[str, dict[str, list[np.ndarray]]],
    reference: dict | None = None,
    logs: list | None = None,
    trials: list[dict] | None = None,
) -> Path:
    """A learning study's ``report.md`` and figures from its runs' rows and curves.

    ``rows``: one dict per run (``condition``, ``seed``, the run summary,
    optionally ``eval_*``); ``curves``: condition → quantity → one
    per-iteration curve per run; ``reference``: the reference policy's
    evaluation; ``logs``: the original learning logs' (iterations, mean
    reward) curves; ``trials``: the module trials' rows (with ``evaluate_heights``: the
    table by height, :func:`height_sweep_lines`). The figures: ``learning_curves.png``
    (every condition's mean ± SD) and ``<condition>/learning_curve.png``, ``sub_rewards.png``
    (from ``OUT/<condition>/seed_<s>/learning.csv``).
    """
    out_dir = Path(out_dir)
    logs = logs or []
    conds = [c.name for c in study.conditions if any(r["condition"] == c.name for r in rows)]
    by_cond = {c: [r for r in rows if r["condition"] == c] for c in conds}
    run_dirs = {c: [out_dir / c / f"seed_{r['seed']}" for r in rs] for c, rs in by_cond.items()}
    study_figure(curves, out_dir / "learning_curves.png", title=study.id, reference=logs)
    for c in conds:
        learning_figures(
            [d / "learning.csv" for d in run_dirs[c]],
            _fig_dir(out_dir, c),
            title=f"{study.id} {c}",
            reference=logs or None,
        )

    def col(rs, key):
        return [r.get(key, np.nan) for r in rs]

    lines = [f"# {study.id}: {study.description.strip()}", ""]
    if study.published:
        lines += [f"Published: {study.published.strip()}", ""]
    reused = [
        f"{r['condition']}/seed_{r['seed']}" for r in rows if r.get("iterations_run_now") == 0
    ]
    lines += [
        f"Code: {_code_version()}. Seeds: "
        + ", ".join(f"{c} {[r['seed'] for r in rs]}" for c, rs in by_cond.items())
        + ". Mean ± SD (sample SD) over the runs of a condition; a single run has no SD."
        + (
            f" Runs finished before this command (none of their iterations ran now): "
            f"{', '.join(reused)}."
            if reused
            else ""
        ),
    ]
    differ = [
        f"{r['condition']}/seed_{r['seed']}" for r in rows if r.get("task_matches_study") is False
    ]
    if differ:
        lines.append(
            "Runs whose task.yaml is not the task the study file gives them (compare "
            f"task.yaml): {', '.join(differ)}."
        )
    lines += [
        "",
        "Learning (from `learning.csv`; final = mean over the last "
        f"{study.final_window} iterations of the iteration's mean roll-out value):",
        "",
        "| condition | runs | iterations | final reward | last-iteration mean reward | "
        "best roll-out | final distance (m) | final speed (m/s) | final CoT |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c, rs in by_cond.items():
        its = sorted({int(r["iterations"]) for r in rs})
        cells = [c, str(len(rs)), "/".join(map(str, its))]
        cells += [
            _fmt_runs(col(rs, key), digits)
            for key, digits in (
                ("final_reward", 3),
                ("last_mean_reward", 3),
                ("best_reward", 3),
                ("final_distance", 3),
                ("final_speed", 4),
                ("final_cot", 3),
            )
        ]
        lines.append("| " + " | ".join(cells) + " |")
    lengths = {c: min(len(x) for x in curves[c]["reward"]) for c in conds}
    n_common = min(lengths.values())
    if len(set(lengths.values())) > 1:
        w = min(study.final_window, n_common)
        lines += [
            "",
            f"At equal learning time (the runs differ in length): the mean over iterations "
            f"{n_common - w}..{n_common - 1} (the last {w} that every run has) of the "
            "iteration's mean roll-out value:",
            "",
            "| condition | runs | reward | distance (m) | speed (m/s) | CoT |",
            "|---|---|---|---|---|---|",
        ]
        for c in conds:
            cells = [c, str(len(by_cond[c]))]
            for q, digits in (("reward", 3), ("distance", 3), ("speed", 4), ("cot", 3)):
                runs = curves[c].get(q, [])
                per_run = [analysis.nanmean(x[n_common - w : n_common]) for x in runs]
                cells.append(_fmt_runs(per_run, digits))
            lines.append("| " + " | ".join(cells) + " |")
    if any("eval_reward" in r for r in rows):
        lines += [
            "",
            f"Best policy (`policy.json`) evaluated in one roll-out at a plant step of "
            f"{study.evaluate_time_step * 1e3:g} ms (distance after release: from the end of the "
            "body hold to the end of the roll-out; speed and CoT over the reward window):",
            "",
            "| condition | runs | reward | distance after release (m) | speed (m/s) | CoT |",
            "|---|---|---|---|---|---|",
        ]
        for c, rs in by_cond.items():
            lines.append(
                f"| {c} | {len(rs)} | {_fmt_runs(col(rs, 'eval_reward'))} | "
                f"{_fmt_runs(col(rs, 'eval_distance_after_release'))} | "
                f"{_fmt_runs(col(rs, 'eval_speed'), 4)} | {_fmt_runs(col(rs, 'eval_cot'))} |"
            )
    if any("eval_trials" in r for r in rows):
        lines += ["", *_module_evaluation_lines(study, rows)]
    if study.evaluate_heights and trials:
        lines += ["", *height_sweep_lines(trials)]
    if reference is not None:
        lines += [
            "",
            f"Reference policy `{reference['path']}` under the same reward and step: reward "
            f"{reference['reward']:.3f} (80 %: {0.8 * reference['reward']:.3f}), distance after "
            f"release {reference['distance_after_release']:.3f} m, speed "
            f"{reference['speed']:.4f} m/s, CoT {reference['cot']:.3f}.",
        ]
    if logs:
        n_log = min(len(c[1]) for c in logs)
        mean_log = np.mean([c[1][:n_log] for c in logs], axis=0)
        at_09 = analysis.first_reach(mean_log, 0.9)
        lines += [
            "",
            f"Original learning logs ({len(logs)} runs, CoppeliaSim/Vortex, their own reward "
            f"code): mean reward {mean_log[0]:.3f} at iteration 0, {mean_log[-1]:.3f} at "
            f"iteration {n_log - 1}, {np.mean(mean_log[-study.final_window :]):.3f} over the "
            f"last {study.final_window}; the mean first passes 0.9 at iteration "
            f"{at_09 if at_09 is not None else 'never'}.",
        ]
    if study.reach_condition and study.reach_condition in by_cond:
        rs0 = by_cond[study.reach_condition]
        target, _, n_target = mean_sd(col(rs0, "final_reward"))
        minutes = {
            c: rs[0]["rollouts_per_iteration"] * rs[0]["rollout_duration"] / 60.0
            for c, rs in by_cond.items()
        }
        result = analysis.reach(
            {c: curves[c]["reward"] for c in conds}, target, minutes, study.final_window
        )
        lines += [
            "",
            f"Iterations (and simulated minutes: {minutes[study.reach_condition]:.2f} min per "
            f"iteration, iteration 0 included) until the seed-mean of the iteration's mean "
            f"reward first reaches the final reward of `{study.reach_condition}` "
            f"({target:.3f}: the mean over its {n_target} run(s) of the mean over the last "
            f"{study.final_window} iterations); reaching: the mean over that iteration and "
            f"the next {study.final_window - 1} is at least it (one noisy iteration, or a start "
            "above a falling curve, does not count); each seed's own first iteration last:",
            "",
            "| condition | iterations | simulated minutes | per seed (iterations) |",
            "|---|---|---|---|",
        ]
        for c, res in result.items():
            per_seed = ", ".join("—" if i is None else str(i) for i in res["per_seed"])
            if res["iteration"] is None:
                lines.append(
                    f"| {c} | not reached in {res['iterations_compared']} | "
                    f"> {res['minutes_compared']:.1f} | {per_seed} |"
                )
            else:
                lines.append(f"| {c} | {res['iteration']} | {res['minutes']:.1f} | {per_seed} |")
    if not math.isnan(study.reach_own_fraction):
        for quantity in study.reach_own_quantities:
            lines += ["", *_own_reach_lines(study, by_cond, curves, conds, quantity)]
    if study.published_rows:
        keys = dict.fromkeys(k for r in rows for k in r)
        cols = {k: np.array([r.get(k, np.nan) for r in rows], dtype=object) for k in keys}
        lines += ["", published_table(cols, study.published_rows, {}, "summary.csv")]
    lines += [
        "",
        "Figures: `learning_curves.png` (every condition's mean ± SD over seeds of the reward, "
        "distance, speed and CoT per iteration), `<condition>/learning_curve.png` and "
        "`<condition>/sub_rewards.png`; the curves as numbers in `curves.csv`.",
    ]
    path = out_dir / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def _own_reach_lines(
    study: LearningStudy, by_cond: dict, curves: dict, conds, quantity: str = "reward"
) -> list[str]:
    """Each condition timed to reach a fraction of its own rise (``reach_own_fraction``)
    of the curve ``quantity`` (a column of ``learning.csv``: reward, distance, ...)."""
    f, window = study.reach_own_fraction, study.final_window
    what = "reward" if quantity == "reward" else f"`{quantity}`"
    lines = [
        f"Convergence of the {what}: iterations (and simulated minutes, iteration 0 included) "
        f"until the seed-mean of the iteration's mean {what} first reaches "
        f"r0 + {f:g}·(r_final − r0) "
        f"of its own curve (r0: iteration 0, r_final: the mean over the last {window} "
        f"iterations); reaching: the mean over that iteration and the next {window - 1} is "
        "at least it; each seed's own first iteration last:",
        "",
        "| condition | iterations run | r0 | r_final | target | iterations | simulated minutes "
        "| per seed (iterations) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in conds:
        rs = by_cond[c]
        if not curves[c].get(quantity):
            lines.append(f"| {c} | no `{quantity}` column in learning.csv | | | | | | |")
            continue
        minutes = rs[0]["rollouts_per_iteration"] * rs[0]["rollout_duration"] / 60.0
        _, mean, _, _ = analysis.stack_curves(curves[c][quantity])
        r0, rf = float(mean[0]), float(np.mean(mean[-window:]))
        target = r0 + f * (rf - r0)
        res = analysis.reach({c: curves[c][quantity]}, target, {c: minutes}, window)[c]
        per_seed = ", ".join("—" if i is None else str(i) for i in res["per_seed"])
        it = "not reached" if res["iteration"] is None else str(res["iteration"])
        mins = "—" if res["minutes"] is None else f"{res['minutes']:.1f}"
        lines.append(
            f"| {c} | {len(mean)} | {r0:.3f} | {rf:.3f} | {target:.3f} | {it} | {mins} | "
            f"{per_seed} |"
        )
    return lines


def _module_evaluation_lines(study: LearningStudy, rows: list[dict]) -> list[str]:
    """The module runs' trials (base alone, base + module) as a table, one line per run."""
    heights = (
        "each trial's platform height drawn from its seed in [0.035, 0.075] m"
        if study.evaluate_random_heights
        else "the task's environment"
        + (
            ""
            if math.isnan(study.evaluate_height)
            else f" at a height of {study.evaluate_height:g} m"
        )
    )
    dur = study.evaluate_duration
    trial_length = "" if math.isnan(dur) else f"; trials {dur:g} s"
    lines = [
        f"Module evaluation (`{study.evaluate_policy_file}` of each run; trials = seeds "
        f"0..N−1, CPG warm-up 301–600 steps from the seed; {heights}; plant step "
        f"{study.evaluate_time_step * 1e3:g} ms"
        + trial_length
        + "; every trial in `trials.csv`):",
        "",
        "| condition | seed | module | trials | base alone | with the learned module | "
        "failed (base, module) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if "eval_trials" not in r:
            continue
        n = int(r["eval_trials"])
        s = {lab: _arm(r, lab, n) for lab in ("base", "module")}
        if "eval_behaviour" in r and isinstance(r["eval_behaviour"], str):
            module = r["eval_behaviour"]
        elif "eval_base_all_on" in r:
            module = "obstacle"
        elif "eval_base_roll_mean" in r:
            module = "tilt"
        else:
            module = "direction"
        cells = [_module_cell(module, s[lab]) for lab in ("base", "module")]
        if module == "tilt":
            cells[1] += f" (−{r['eval_roll_reduction_percent']:.1f} %)"
        lines.append(
            f"| {r['condition']} | {r['seed']} | {module} | {n} | {cells[0]} | {cells[1]} | "
            f"{r['eval_base_failed']}, {r['eval_module_failed']} |"
        )
    return lines


#: Per module: the trial measure a height sweep reports, its label and format.
_SWEEP_MEASURES = {
    "all_on": ("all feet on the plate (of the trials)", "sum"),
    "mean_abs_roll_deg": ("mean \\|roll\\| (deg)", "mean"),
    "final_abs_heading_error_deg": ("final \\|heading error\\| (deg)", "mean"),
}


def height_sweep_lines(trials: list[dict]) -> list[str]:
    """The module trials by height: per condition, height and arm, the runs' mean ± SD.

    Each run's figure at a height is over its trials there: the number of trials
    with all feet on the plate (obstacle), the mean of the trials' mean \\|roll\\|
    (tilt) or final \\|heading error\\| (direction); the base-alone arm is the same
    base for every run of a condition. Also the mean final body x.
    """
    lines = [
        "Module trials by height (each run's figure over its trials at that height; "
        "mean ± SD over the runs; every trial in `trials.csv`):",
        "",
        "| condition | height (m) | runs | trials per run | measure | base alone | "
        "with the learned module | final body x (m): base / module |",
        "|---|---|---|---|---|---|---|---|",
    ]
    conds = list(dict.fromkeys(t["condition"] for t in trials))
    for c in conds:
        rows_c = [t for t in trials if t["condition"] == c]
        key = next(k for k in _SWEEP_MEASURES if k in rows_c[0])
        label, how = _SWEEP_MEASURES[key]
        for h in sorted({float(t["height"]) for t in rows_c}):
            cells = {}
            xs = {}
            seeds = sorted({t["seed"] for t in rows_c})
            n = 0
            for arm in ("base", "module"):
                per_run, per_x = [], []
                for sd in seeds:
                    v = [
                        t
                        for t in rows_c
                        if t["seed"] == sd and t["label"] == arm and float(t["height"]) == h
                    ]
                    n = len(v)
                    vals = [float(t[key]) for t in v]
                    per_run.append(float(np.sum(vals)) if how == "sum" else float(np.mean(vals)))
                    per_x.append(float(np.mean([float(t["final_x"]) for t in v])))
                cells[arm] = _fmt_runs(per_run, 1 if how == "sum" else 2)
                xs[arm] = _fmt_runs(per_x, 2)
            lines.append(
                f"| {c} | {h:.3f} | {len(seeds)} | {n} | {label} | {cells['base']} | "
                f"{cells['module']} | {xs['base']} / {xs['module']} |"
            )
    return lines


def _arm(row: dict, label: str, n: int) -> dict:
    """One arm's :func:`~morf_drake.learning.module_eval.summarise` figures from a row."""
    prefix = f"eval_{label}_"
    return {"n": n, **{k[len(prefix) :]: v for k, v in row.items() if k.startswith(prefix)}}


def _module_cell(module: str, s: dict) -> str:
    n = s["n"]
    if module == "obstacle":
        return (
            f"all feet on the plate {s['all_on']}/{n}, front and middle feet "
            f"{s['front_middle_on']}/{n}; final body x {s['final_x_mean']:.2f} ± "
            f"{s['final_x_sd']:.2f} m"
        )
    if module == "tilt":
        return f"mean \\|roll\\| {s['roll_mean']:.2f} ± {s['roll_sd']:.2f}°"
    if module in BEHAVIOUR_MEASURES:
        return (
            f"{BEHAVIOUR_MEASURES[module]} {s['measure_mean']:.3f} ± {s['measure_sd']:.3f} "
            f"(sum {s['measure_sum']:.3f}); final body x {s['final_x_mean']:.2f} m"
        )
    return (
        f"final \\|heading error\\| {s['heading_mean']:.1f} ± {s['heading_sd']:.1f}° "
        f"(max {s['heading_max']:.1f}°)"
    )


def _fig_dir(out_dir: Path, name: str) -> Path:
    d = out_dir / name
    d.mkdir(parents=True, exist_ok=True)
    return d


def splice_generated(path, name: str, text: str) -> Path:
    """Replace the block ``<!-- generated:NAME -->`` … ``<!-- /generated:NAME -->`` of the
    Markdown file ``path`` by ``text`` (a study's committed report keeps its prose and takes
    its numbers from a results folder). A missing marker is a ``ValueError`` naming it.
    """
    path = Path(path)
    doc = path.read_text()
    begin, end = f"<!-- generated:{name} -->", f"<!-- /generated:{name} -->"
    i, j = doc.find(begin), doc.find(end)
    if i < 0 or j < i:
        raise ValueError(f"{path}: needs the markers {begin} and {end}, in that order")
    path.write_text(doc[: i + len(begin)] + "\n" + text.strip("\n") + "\n" + doc[j:])
    return path
