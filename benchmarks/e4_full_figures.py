"""E4: tables and φ figures for docs/studies.md from a finished (or partial) E4 study folder.

    python benchmarks/e4_full_figures.py RESULTS_DIR [--extra DIR ...] [--images docs/images]

RESULTS_DIR is the ``--out`` folder of
``morf-drake study studies/e4_mechanism_comparison.yaml --out RESULTS_DIR``
(``results.csv`` and ``timeseries/``). ``--extra`` folders (the same study
restricted by ``--set``, e.g. one NA trial per robot) are read as more rows
of the same study; a point present twice counts once.

Prints, per robot and mechanism, mean ± SD over the trials of the amplitude
error, the sample-wise BC error, CoT, final φ, mean φ, distance and mean
speed, how many trials ended at the φ floor (0.03) or ceiling (0.6), and per
robot the ordering of each error and the CoT with Welch's and Mann–Whitney's
p between neighbours (``morf_drake.study.statistics.compare``). Writes
``e4_phi_<robot>.png`` into ``--images``: φ against time per mechanism,
mean ± SD band and every trial as a thin line, the power cut shaded.
"""

from __future__ import annotations

import argparse
import gzip
import math
from pathlib import Path

import numpy as np

from morf_drake.study import statistics as analysis
from morf_drake.study.store import read_results

METRICS = (
    ("amplitude_error", "amplitude error (rad)", ".4f"),
    ("forward_model_error", "BC sample-wise error (rad)", ".4f"),
    ("cost_of_transport", "CoT", ".3f"),
    ("final_phi", "final φ", ".3f"),
    ("phi_mean", "mean φ", ".3f"),
    ("distance", "distance (m)", ".1f"),
    ("mean_speed", "speed (m/s)", ".3f"),
)
ORDER = ("NA", "DL", "AFDC", "DIL")
ROBOTS = ("sled_light", "sled_heavy", "morf")
FLOOR, CEILING = 0.03, 0.6


def _merge(folders: list[Path]) -> dict[str, np.ndarray]:
    """The ok rows of every folder, one row per point_id (the first folder's first)."""
    seen: set[str] = set()
    parts = []
    for folder in folders:
        cols = analysis.ok_rows(read_results(folder))
        if not cols:
            continue
        ids = np.asarray(cols["point_id"]).astype(str)
        keep = np.array([i not in seen for i in ids], dtype=bool)
        seen.update(ids.tolist())
        cols["_folder"] = np.array([str(folder)] * len(ids), dtype=object)
        parts.append({k: np.asarray(v)[keep] for k, v in cols.items()})
    keys = set.intersection(*(set(p) for p in parts))
    return {k: np.concatenate([np.asarray(p[k], dtype=object) for p in parts]) for k in keys}


def _f(cols, name) -> np.ndarray:
    return np.asarray(cols[name], dtype=float)


def summary(cols) -> str:
    robot = np.asarray(cols["robot.name"]).astype(str)
    cond = np.asarray(cols["condition"]).astype(str)
    head = ["robot", "mechanism", "n"] + [m[1] for m in METRICS] + ["at floor / ceiling"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in ROBOTS:
        for c in ORDER:
            rows = (robot == r) & (cond == c)
            if not rows.any():
                continue
            cells = [r, c, str(int(rows.sum()))]
            for name, _label, fmt in METRICS:
                v = _f(cols, name)[rows]
                sd = np.std(v, ddof=1) if v.size > 1 else 0.0
                cells.append(f"{np.mean(v):{fmt}} ± {sd:{fmt}}")
            phi = _f(cols, "final_phi")[rows]
            cells.append(
                f"{int(np.sum(phi <= FLOOR + 1e-6))} / {int(np.sum(phi >= CEILING - 1e-6))}"
            )
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def orderings(cols) -> str:
    lines = []
    for metric in ("amplitude_error", "forward_model_error", "cost_of_transport", "final_phi"):
        for cmp in analysis.compare(cols, metric, "condition", ["robot.name"]):
            desc = list(reversed(cmp.ordering))
            tests = []
            n = {st.name: st.n for st in cmp.stats}
            for a, b, w, mw in reversed(cmp.tests):
                if min(n[a], n[b]) < 2:
                    continue  # one trial: see the one-sample test below
                p = f"{w.p_value:.2g}" if math.isfinite(w.p_value) else "n/a"
                tests.append(f"{b} vs {a}: Welch p {p}, Mann–Whitney p {mw.p_value:.2g}")
            # NA never reads the (noisy) sensor, so its trials are one run repeated
            # (tests/studies/test_e4.py checks it): test the others against its value.
            na = next((st for st in cmp.stats if st.name == "NA"), None)
            if na is not None and na.n >= 1 and (na.n == 1 or na.sd == 0):
                for st in cmp.stats:
                    if st.name == "NA" or st.n < 2:
                        continue
                    if st.sd == 0:
                        tests.append(f"{st.name} vs NA: no spread")
                        continue
                    t = (st.mean - na.mean) / (st.sd / math.sqrt(st.n))
                    p = analysis.t_sf_two_sided(abs(t), st.n - 1)
                    tests.append(f"{st.name} vs NA's value: one-sample t p {p:.2g}")
            lines.append(
                f"* {cmp.group['robot.name']}, {metric}: {' > '.join(desc)} "
                f"({'; '.join(tests) or 'one mechanism'})"
            )
    return "\n".join(lines)


def _read_ts(path: Path) -> dict[str, np.ndarray]:
    with gzip.open(path, "rt") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


def phi_figures(cols, images: Path, step: int = 30) -> list[Path]:
    """φ against time per robot: mean ± SD band and each trial, power cut shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    robot = np.asarray(cols["robot.name"]).astype(str)
    cond = np.asarray(cols["condition"]).astype(str)
    colours = {"NA": "tab:gray", "DL": "tab:blue", "AFDC": "tab:green", "DIL": "tab:red"}
    out = []
    for r in ROBOTS:
        if not (robot == r).any():
            continue
        fig, ax = plt.subplots(figsize=(6.4, 3.6))
        cut = None
        for c in ORDER:
            rows = np.flatnonzero((robot == r) & (cond == c))
            traces = []
            for i in rows:
                p = Path(cols["_folder"][i]) / "timeseries" / f"{cols['point_id'][i]}.csv.gz"
                if p.is_file():
                    ts = _read_ts(p)
                    traces.append((ts["time"][::step], ts["phi"][::step]))
                    if cut is None and "current_limit" in ts:
                        low = ts["current_limit"] < ts["current_limit"][0] - 1e-9
                        if low.any():
                            cut = (ts["time"][low][0], ts["time"][low][-1])
            if not traces:
                continue
            t = traces[0][0]
            ys = np.array([np.interp(t, tt, yy) for tt, yy in traces])
            for y in ys:
                ax.plot(t, y, color=colours[c], lw=0.4, alpha=0.5)
            m = ys.mean(axis=0)
            sd = ys.std(axis=0, ddof=1) if len(ys) > 1 else np.zeros_like(m)
            ax.plot(t, m, color=colours[c], lw=1.6, label=f"{c} (n={len(ys)})")
            ax.fill_between(t, m - sd, m + sd, color=colours[c], alpha=0.15)
        if cut is not None:
            ax.axvspan(*cut, color="gold", alpha=0.3, zorder=0, label="current cut")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("φ (rad/step)")
        ax.set_ylim(0, 0.62)
        ax.set_title(f"E4, {r}: φ, mean ± SD over trials (thin: each trial)", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2, loc="center right")
        fig.tight_layout()
        images.mkdir(parents=True, exist_ok=True)
        path = images / f"e4_phi_{r}.png"
        fig.savefig(path, dpi=80)
        plt.close(fig)
        out.append(path)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", type=Path)
    ap.add_argument("--extra", type=Path, nargs="*", default=[])
    ap.add_argument("--images", type=Path, default=None, help="write e4_phi_*.png here")
    args = ap.parse_args()
    cols = _merge([args.results, *args.extra])
    print(summary(cols))
    print()
    print(orderings(cols))
    if args.images is not None:
        for p in phi_figures(cols, args.images):
            print(f"wrote {p}")


if __name__ == "__main__":
    main()
