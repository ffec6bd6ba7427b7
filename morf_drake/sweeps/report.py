"""``report.md`` of a study folder: counts, failures, tables and figures (PNG + SVG).

The study's ``report`` section lists the figures and tables; without one,
the report shows one curve table per swept axis and, with several
conditions, a comparison of the mean tracking error.
"""

from __future__ import annotations

import gzip
import json
import math
from pathlib import Path

import numpy as np

from morf_drake.sweeps import analysis
from morf_drake.sweeps.store import read_results
from morf_drake.sweeps.study import FigureSpec, Study, TableSpec

_DEFAULT_METRICS = (
    "mean_tracking_error",
    "final_phi",
    "sensor_amplitude",
    "amplitude_error",
    "forward_model_error",
)


def _fmt(v: float) -> str:
    return f"{v:.4g}" if math.isfinite(v) else "n/a"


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
            lines.append(
                "| " + " | ".join([*g, f"{xv:.4g}", f"{_fmt(m)} ± {_fmt(sd)}", str(n)]) + " |"
            )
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


def _group_label(group: dict) -> str:
    return ", ".join(f"{v}" for v in group.values())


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
                cells.append(f"{_fmt(s.mean)} ± {_fmt(s.sd)}")
            lines.append("| " + " | ".join([*cells, str(st.n)]) + " |")
    return "\n".join(lines)


def _published_table(cols, spec: TableSpec, units: dict) -> str:
    """``spec.metric`` per ``by`` value and group: published against ours (computed)."""
    u = units.get(spec.metric, "")
    lines = []
    for cmp in analysis.compare(cols, spec.metric, spec.by, spec.group_by):
        where = _group_label(cmp.group)
        title = f"**{spec.metric}**" + (f" ({u})" if u else "") + (f", {where}" if where else "")
        lines += [title, ""]
        pub = {p.condition: p for p in spec.published if not p.group or p.group == where}
        lines += ["| condition | published | ours (mean ± SD) | n | ours − published |"]
        lines += ["|---|---|---|---|---|"]
        for s in cmp.stats:
            p = pub.get(s.name)
            ptxt = f"{p.value:g}" + (f" ({p.source})" if p.source else "") if p else "—"
            diff = (
                f"{s.mean - p.value:+.3g} ({100 * (s.mean - p.value) / p.value:+.0f} %)"
                if p and p.value
                else "—"
            )
            lines.append(f"| {s.name} | {ptxt} | {_fmt(s.mean)} ± {_fmt(s.sd)} | {s.n} | {diff} |")
        lines.append("")
        if spec.order:
            ours = [n for n in reversed(cmp.ordering) if n in spec.order]
            desc = _descending(cmp)
            agrees = ours == [n for n in spec.order if n in ours]
            lines.append(
                f"* published ordering: {' > '.join(spec.order)}; ours: {desc} "
                f"(≈: Welch p ≥ 0.05; >?: by the means, untested); "
                f"same order: **{'yes' if agrees else 'no'}**"
            )
            lines.append("")
    return "\n".join(lines)


def _where(cols, conditions: list[str]):
    """The rows of ``cols`` for which every ``column=value`` of ``conditions`` holds."""
    if not conditions:
        return cols
    n = len(next(iter(cols.values())))
    keep = np.ones(n, dtype=bool)
    for item in conditions:
        key, _, value = item.partition("=")
        if key.strip() not in cols:
            raise KeyError(f"no column {key.strip()!r} in the table")
        keep &= np.asarray(cols[key.strip()]).astype(str) == value.strip()
    return {k: np.asarray(v)[keep] for k, v in cols.items()}


def _figure(cols, spec: FigureSpec, out_dir: Path, study: Study, units: dict) -> str:
    import matplotlib

    cols = _where(cols, spec.where)
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    name = spec.file or f"{spec.kind}_{spec.y}".replace(".", "_")
    u = units.get(spec.y, "")
    if spec.kind == "curve":
        group = [spec.group] if spec.group else []
        for c in analysis.curves(cols, spec.x, [spec.y], group):
            m, sd = c.mean[spec.y], c.sd[spec.y]
            label = ", ".join(f"{v}" for v in c.group.values()) or spec.y
            ax.plot(c.x, m, marker="o", ms=3, label=label)
            ax.fill_between(c.x, m - sd, m + sd, alpha=0.25)
        ax.set_xlabel(spec.x)
        ax.set_ylabel(f"{spec.y} ({u})" if u else spec.y)
        if group:
            ax.legend(fontsize=8)
    elif spec.kind == "bars":
        by = spec.group or "condition"
        (cmp,) = analysis.compare(cols, spec.y, by)[:1]
        names = [s.name for s in cmp.stats]
        ax.bar(names, [s.mean for s in cmp.stats], yerr=[s.sd for s in cmp.stats], capsize=4)
        ax.set_ylabel(f"{spec.y} ({u})" if u else spec.y)
    else:
        _timeseries_axes(ax, cols, spec, out_dir, study)
    ax.set_title(spec.title or f"{spec.y}")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    folder = out_dir / "figures"
    folder.mkdir(exist_ok=True)
    for ext in ("png", "svg"):
        fig.savefig(folder / f"{name}.{ext}", dpi=120)
    plt.close(fig)
    return f"![{spec.title or spec.y}](figures/{name}.png) ([SVG](figures/{name}.svg))"


def _read_ts(path: Path) -> dict[str, np.ndarray]:
    with gzip.open(path, "rt") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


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
        m, sd = ys.mean(axis=0), ys.std(axis=0, ddof=1) if len(ys) > 1 else np.zeros(len(t))
        ax.plot(t, m, label=f"{name} (n={len(ys)})")
        ax.fill_between(t, m - sd, m + sd, alpha=0.25)
    # Perturbation zones: where the logged supply or current limit leaves its initial value.
    for col in ("supply_voltage", "current_limit"):
        if col in ts_first:
            t, v = ts_first["time"], ts_first[col]
            off = np.abs(v - v[0]) > 1e-9
            edges = np.flatnonzero(np.diff(off.astype(int)))
            bounds = [t[0]] + [t[i + 1] for i in edges] + [t[-1]]
            for a, b, on in zip(bounds[:-1], bounds[1:], [off[0], *off[edges + 1]], strict=False):
                if on:
                    ax.axvspan(a, b, color="0.85", zorder=0)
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
                elif spec.kind == "published":
                    lines += [_published_table(cols, spec, units), ""]
                elif spec.kind == "knee":
                    lines += [_knee_table(cols, spec), ""]
                else:
                    lines += [_curve_table(cols, spec, units), ""]
            except KeyError as e:
                lines += [f"*table {spec.kind} {spec.metric}: {e}*", ""]
        if study.report.figures:
            lines += ["## Figures", ""]
        for spec in study.report.figures:
            try:
                lines += [_figure(cols, spec, out_dir, study, units), ""]
            except (KeyError, ValueError) as e:
                lines += [f"*figure {spec.y}: {e}*", ""]
    if study.report.notes:
        lines += [study.report.notes.strip(), ""]
    path = out_dir / "report.md"
    path.write_text("\n".join(lines))
    return path
