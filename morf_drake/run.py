"""The application that runs a scenario and writes its outputs (``morf-drake run``).

``run_scenario`` builds (``morf_drake.build``), simulates
(:func:`morf_drake.simulation.simulate`), summarises (``morf_drake.metrics``)
and writes ``summary.json``, ``timeseries.csv``, ``scenario.yaml``,
``overview.png`` and, when asked, a Meshcat HTML replay
(:func:`write_run_outputs`, which the interactive session uses too).

Outputs are written only once the simulation has finished, into a hidden
staging folder beside the output folder, and then moved into place: a run
that fails, is skipped or is interrupted leaves no folder and no partial
file, and a re-run into a used folder replaces every file of
:data:`OUTPUT_FILES` (removing those the new run does not write, such as an
old ``replay.html``) while leaving other files alone.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.geometry import MeshcatParams

from morf_drake.build import BuiltScenario, build_scenario
from morf_drake.context_values import learner_bias, mechanism
from morf_drake.metrics import display_unit, summarize
from morf_drake.monitor import RunAborted, RunStatus
from morf_drake.paths import BUNDLED_SUFFIX
from morf_drake.scenario import Scenario, dump_scenario
from morf_drake.simulation import simulate
from morf_drake.timing import phi_to_hz
from morf_drake.viz.figures import overview_figure
from morf_drake.viz.meshcat import start_meshcat

#: The files a run writes into its output folder. A re-run into the same
#: folder replaces all of them: those it does not write are removed.
OUTPUT_FILES = ("summary.json", "timeseries.csv", "scenario.yaml", "overview.png", "replay.html")

#: Summary metrics that describe a robot moving over the ground; left out for
#: robots that cannot move (on the stand, a fixed base), where they are 0.
WALKING_METRICS = (
    "distance",
    "mean_speed",
    "heading_error",
    "mean_abs_roll",
    "mean_abs_pitch",
    "mean_body_height",
    "cost_of_transport",
)


class OutputPathError(ValueError):
    """An output path that cannot be written (names the option or argument)."""


# --------------------------------------------------------------------------- output paths


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _probe_writable(folder: Path, path: Path, label: str) -> None:
    """Create and remove a file in ``folder`` (permissions alone miss read-only file systems)."""
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as e:
        reason = e.strerror or str(e)
        raise OutputPathError(f"{label} {path}: cannot write in {folder} ({reason})") from None


def _check_creatable(path: Path, label: str) -> None:
    """``path`` (not there yet) can be made: its nearest existing ancestor is a writable folder."""
    base = _nearest_existing(path.parent)
    if not base.is_dir():
        raise OutputPathError(f"{label} {path}: {base} is a file, not a folder")
    _probe_writable(base, path, label)


def check_output_file(path: Path, label: str = "file") -> Path:
    """Check that ``path`` can be written as a file; :class:`OutputPathError` names ``label``."""
    path = Path(path)
    if path.is_dir():
        raise OutputPathError(f"{label} {path}: is a folder, expected a file name")
    if path.exists():
        if not os.access(path, os.W_OK):
            raise OutputPathError(f"{label} {path}: cannot be overwritten (not writable)")
        _probe_writable(path.parent, path, label)
    else:
        _check_creatable(path, label)
    return path


def check_output_folder(path: Path, label: str = "out_dir") -> Path:
    """Check that ``path`` is, or can be created as, a writable folder."""
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise OutputPathError(f"{label} {path}: exists and is not a folder")
        _probe_writable(path, path, label)
    else:
        _check_creatable(path, label)
    return path


def check_output_paths(
    out_dir: Path, html: Path | None = None, *, out_label="out_dir", html_label="html"
) -> None:
    """Check every output path of a run before anything is simulated."""
    check_output_folder(Path(out_dir), out_label)
    if html is not None:
        check_output_file(Path(html), html_label)


@dataclass
class _Staging:
    """Where a run's files are written before they are moved into place."""

    folder: Path
    out_dir: Path
    html: Path | None
    removed: list[str] = field(default_factory=list)

    @property
    def html_staged(self) -> Path | None:
        return None if self.html is None else self.folder / "html" / self.html.name


def _html_inside(out_dir: Path, html: Path | None) -> bool:
    return html is not None and html.resolve().parent == out_dir.resolve()


@contextmanager
def _staged_outputs(out_dir: Path, html: Path | None) -> Iterator[_Staging]:
    """A hidden staging folder; its files are moved into place when the block ends cleanly.

    The staging folder sits inside ``out_dir`` when that exists (the one
    folder known to be writable), else in its nearest existing ancestor, so
    that the moves stay on one file system. On any exception (Ctrl-C
    included) it is removed and nothing at ``out_dir`` or ``html`` changes.
    """
    out_dir = out_dir.resolve()
    base = out_dir if out_dir.is_dir() else _nearest_existing(out_dir.parent)
    folder = Path(tempfile.mkdtemp(prefix=".morf-drake-", suffix=".partial", dir=base))
    stage = _Staging(folder, out_dir, html)
    try:
        (folder / "out").mkdir()
        if html is not None:
            (folder / "html").mkdir()
        yield stage
        _commit(stage)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def _move(src: Path, dst: Path) -> None:
    try:
        os.replace(src, dst)
    except OSError:  # another file system
        shutil.move(str(src), str(dst))


def _commit(stage: _Staging) -> None:
    out, staged = stage.out_dir, stage.folder / "out"
    if stage.html is not None and _html_inside(out, stage.html):
        _move(stage.html_staged, staged / stage.html.name)
    if not out.exists():
        out.parent.mkdir(parents=True, exist_ok=True)
        _move(staged, out)
    else:
        written = {p.name for p in staged.iterdir()}
        for name in sorted(written):
            _move(staged / name, out / name)
        for name in OUTPUT_FILES:
            if name not in written and (out / name).is_file():
                (out / name).unlink()
                stage.removed.append(name)
    if stage.html is not None and not _html_inside(out, stage.html):
        stage.html.parent.mkdir(parents=True, exist_ok=True)
        _move(stage.html_staged, stage.html)


# --------------------------------------------------------------------------- outputs


@dataclass
class RunResult:
    """What a run wrote: its folder, summary, table, replay and live Meshcat server."""

    out_dir: Path
    summary: dict
    table: dict
    html: Path | None = None
    meshcat: object = None
    #: Files of a previous run removed from ``out_dir`` (the new run does not write them).
    removed: list[str] = field(default_factory=list)
    #: What the overview figure was drawn with (:func:`overview_options`).
    figure_options: dict = field(default_factory=dict)
    #: Why the run ended early (fallen, left_terrain, diverged), or None (status ok).
    aborted: RunAborted | None = None

    def report(self) -> str:
        """The lines ``morf-drake run`` prints: the files written, the status, key metrics."""
        lines = [f"wrote {self.out_dir}/summary.json, timeseries.csv, scenario.yaml, overview.png"]
        if self.aborted is not None:
            lines.append(
                f"  status: {self.aborted.status.value} (outputs and metrics cover "
                f"t = 0 to {self.aborted.last_ok_time:.2f} s)"
            )
        if self.html:
            lines.append(f"wrote {self.html}")
        if self.removed:
            lines.append(
                f"removed the previous run's {', '.join(self.removed)} from {self.out_dir}"
            )
        for key in (
            "mean_tracking_error",
            "final_phi",
            "final_frequency",
            "distance",
            "mean_speed",
            "cost_of_transport",
        ):
            if key in self.summary and self.summary[key]["value"] is not None:
                e = self.summary[key]
                lines.append(f"  {key}: {e['value']:.4g} {display_unit(e['unit'])}")
        return "\n".join(lines)


def write_timeseries_csv(table: dict, path: Path) -> None:
    """``timeseries.csv``: a header of column names, one row per sample (17 digits)."""
    cols = list(table)
    data = np.column_stack([table[c] for c in cols])
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.17g")


def run_scenario(
    scenario: Scenario,
    out_dir: Path,
    html: Path | None = None,
    meshcat: bool = False,
    progress: bool = True,
) -> RunResult:
    """Build, simulate and write the outputs of one scenario (see ``morf-drake run``).

    ``html``: also write a Meshcat HTML replay there; ``meshcat``: keep a live
    Meshcat server (:attr:`RunResult.meshcat`) showing the recorded run. An
    interactive session is :func:`morf_drake.interactive.app.run_interactive`.
    """
    out_dir = Path(out_dir)
    html = Path(html) if html is not None else None
    check_output_paths(out_dir, html)
    mc = output_meshcat(html, meshcat)
    built = build_scenario(scenario, meshcat=mc)
    aborted = None
    try:
        table = simulate(built, progress=progress)
    except RunAborted as e:
        # Outputs cover the run up to its last healthy check; the summary says so.
        aborted, table = e, e.table
    return write_run_outputs(built, table, out_dir, html, mc, aborted, serve=meshcat)


def output_meshcat(html: Path | None, meshcat: bool):
    """The Meshcat server a run records into (an HTML replay, a live viewer), or None."""
    if html is None and not meshcat:
        return None
    # Drake logs "Meshcat listening for connections at URL" only for a
    # server meant to be visited, not for one that only writes the HTML.
    return start_meshcat(MeshcatParams(host="localhost", port=0), quiet=not meshcat)


def run_summary(built: BuiltScenario, table: dict, aborted: RunAborted | None = None) -> dict:
    """``summary.json`` of a run: the scenario, the status and the metrics with units."""
    scenario = built.scenario
    walks = built.walks
    summary = {}
    # Metrics average over the samples from the end of the hold phase on: a run
    # (or a session stopped) before it has none, and no metrics.
    after_hold = np.any(table["time"] >= scenario.controller.hold_time)
    if len(table["time"]) >= 3 and after_hold:
        summary = summarize(
            table,
            total_mass=built.robot.total_mass,
            perturbation_times=built.perturbation_times,
            skip_time=scenario.controller.hold_time,
        )
    if not walks:
        summary = {k: v for k, v in summary.items() if k not in WALKING_METRICS}
    return {
        "scenario": scenario.description,
        "robot": scenario.robot.name,
        "seed": scenario.seed,
        "walks": walks,
        "status": aborted.status.value if aborted else RunStatus.OK.value,
        "status_message": str(aborted) if aborted else "",
        **summary,
    }


def write_run_outputs(
    built: BuiltScenario,
    table: dict,
    out_dir: Path,
    html: Path | None = None,
    meshcat=None,
    aborted: RunAborted | None = None,
    extra: Callable[[Path], None] | None = None,
    *,
    serve: bool = True,
) -> RunResult:
    """Write a simulated run's outputs into ``out_dir`` (staged, then moved into place).

    ``built.scenario`` is the scenario written (and summarised); ``html``:
    the replay of ``meshcat``'s recording is written there; ``aborted``: why
    the run ended early; ``extra(folder)``, if given, writes more files into
    the staged output folder; ``serve``: the result keeps ``meshcat`` (a
    live viewer) rather than None (a server that only wrote the replay).
    """
    out_dir = Path(out_dir)
    html = Path(html) if html is not None else None
    scenario = built.scenario
    summary = run_summary(built, table, aborted)
    options = overview_options(built)
    with _staged_outputs(out_dir, html) as stage:
        staged = stage.folder / "out"
        (staged / "summary.json").write_text(json.dumps(summary, indent=2))
        write_timeseries_csv(table, staged / "timeseries.csv")
        dump_scenario(scenario, staged / "scenario.yaml")
        overview_figure(table, staged / "overview.png", **options)
        if html is not None:
            stage.html_staged.write_text(meshcat.StaticHtml(), encoding="utf-8")
        if extra is not None:
            extra(staged)
    live = meshcat if serve else None
    return RunResult(out_dir, summary, table, html, live, stage.removed, options, aborted)


def overview_options(built: BuiltScenario) -> dict:
    """The overview figure's choices for this robot and perturbation schedule.

    Everything comes from the resolved scenario (after ``--duration`` and
    ``--set``), not from the file's description: the title
    (:func:`overview_title`), the block windows, the events of the schedule
    within the run (:func:`overview_events`) and the learner's bias β.
    """
    sc = built.scenario
    learner = mechanism(sc) in ("dl", "dil")
    return {
        "title": overview_title(sc),
        "error": sc.controller.tracking_error.form,
        "walking": built.walks,
        "blocks": [(b.body, b.start, b.end) for b in sc.perturbations.blocks],
        "events": overview_events(sc),
        "bias": learner_bias(sc) if learner else None,
    }


#: How the overview title names each mechanism.
MECHANISM_LABELS = {
    "none": "NA (fixed φ)",
    "dl": "DL",
    "dil": "DIL",
    "afdc": "AFDC",
    "hopf": "Hopf AFO",
}


def overview_title(sc: Scenario) -> str:
    """What ran, from the resolved scenario: name, robot, mechanism, φ0, duration, seed.

    E.g. ``quickstart: morf walking, DIL (paper5 set, β = 0.03 rad), φ0 =
    0.45 rad/step (4.3 Hz), 5 s, seed 0``. The name is the scenario file's
    (its stem); the run's own values, so a ``--duration`` or ``--set`` shows.
    """
    # A bundled file's source reads "NAME (bundled)": the title names it NAME.
    name = Path(sc.source.removesuffix(BUNDLED_SUFFIX)).stem if sc.source else "scenario"
    robot = sc.robot.name + (" on the stand" if sc.robot.on_stand else "")
    mech = mechanism(sc)
    label = MECHANISM_LABELS.get(mech, mech)
    adapt = sc.controller.adaptation
    if mech in ("dl", "dil"):
        label += f" ({adapt.parameter_set} set, β = {learner_bias(sc):.3g} rad)"
    elif mech == "afdc":
        label += f" (Δφ = {adapt.phase_shift:.3g} rad)"
    phi0 = sc.controller.phi0
    # No-break spaces keep a number with its unit when the title is wrapped.
    text = (
        f"{name}: {robot}, {label}, φ0 = {phi0:.3g} rad/step ({phi_to_hz(phi0):.2g} Hz), "
        f"{sc.duration:g} s, seed {sc.seed}"
    )
    for unit in (" rad", " Hz", " s,", " rad/step"):
        text = text.replace(unit, "\u00a0" + unit[1:])
    return text.replace("= ", "=\u00a0")


def overview_events(sc: Scenario) -> list[tuple[float, str]]:
    """(time, label) of the schedule's events inside the run (0 < t < duration), in order.

    Supply and current steps, module windows (start and end) and policy
    swaps; block windows are shaded instead. Events at or after the end
    are left out (they did not happen in this run).
    """
    p = sc.perturbations
    out = [(s.time, f"supply {s.voltage:g} V") for s in p.supply]
    out += [
        (c.time, f"current −{c.reduction:g} A" if c.reduction else "current nominal")
        for c in p.current
    ]
    for m in p.modules:
        state = "on" if m.enabled else "off"
        out += [(m.start, f"{m.module} {state}"), (m.end, f"{m.module} back")]
    out += [(w.time, f"policy {Path(w.file).name}") for w in p.policy_swaps]
    return sorted((t, label) for t, label in out if 0.0 < t < sc.duration)
