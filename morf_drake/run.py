"""Simulate a built scenario, derive the table's columns and write the run's outputs.

``run_scenario`` is what ``morf-drake run`` does: build (``morf_drake.build``),
simulate, summarise (``morf_drake.metrics``) and write ``summary.json``,
``timeseries.csv``, ``scenario.yaml``, ``overview.png`` and, when asked, a
Meshcat HTML replay.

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
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from morf_drake.build import (
    BuiltScenario,
    add_computed_columns,
    apply_policy_weights,
    build_scenario,
)
from morf_drake.monitor import RunAborted, RunMonitor, RunStatus, is_solver_failure
from morf_drake.robots import registry as robots_registry
from morf_drake.rotations import normalized_wxyz, roll_pitch_yaw
from morf_drake.scenario import Scenario, dump_scenario
from morf_drake.systems.cpg_rbf import refresh_networks
from morf_drake.timing import phi_to_hz

#: Horizontal foot speed above which a foot in contact counts as slipping (m/s, SPEC 2.10).
SLIP_SPEED = 0.025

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


# --------------------------------------------------------------------------- simulation


def _robot_extent(built: BuiltScenario, context) -> tuple[np.ndarray, float, np.ndarray]:
    """Centre (m, world), radius (m) and a camera direction for the robot in ``context``.

    From the robot's body origins. The camera looks from the side the robot's
    links reach out to (a sled leg's leg, not its sled); −y when symmetric.
    """
    from morf_drake.viz.meshcat import CAMERA_DIRECTION

    plant = built.robot.plant
    pc = plant.GetMyContextFromRoot(context)
    pts = np.array(
        [
            plant.EvalBodyPoseInWorld(pc, plant.get_body(i)).translation()
            for i in plant.GetBodyIndices(built.robot.model_instance)
        ]
    )
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    # Body origins sit inside the links: add a margin for the geometry around them.
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.1) + 0.06
    direction = np.array(CAMERA_DIRECTION, dtype=float)
    if pts[:, 1].mean() - pts[0, 1] > 0.02:
        direction[1] = -direction[1]
    return (lo + hi) / 2, radius, direction


def _set_initial_conditions(built: BuiltScenario, context) -> None:
    sc = built.scenario
    robots_registry.set_initial_state(sc.robot, built.robot, context)
    warm = sc.controller.warmup_steps
    if warm:
        # Run the SO(2) map ahead (the reference warmed the CPG up before a
        # roll-out); build_scenario allows warm-up with the SO(2) CPG only.
        from morf_drake.systems.so2 import so2_step

        cpg = built.cpg
        cctx = cpg.GetMyMutableContextFromRoot(context)
        o = np.array(cpg.cpg_output_port.Eval(cctx))
        for _ in range(warm):
            o = so2_step(o, sc.controller.phi0, sc.controller.alpha)
        cpg.set_state(cctx, o)


def simulate(
    built: BuiltScenario,
    progress: bool = False,
    context=None,
    run_loop=None,
    simulator=None,
    timings: dict | None = None,
) -> dict[str, np.ndarray]:
    """Run the built scenario for its duration; return the logged table.

    ``run_loop(simulator, monitor)``, if given, advances the initialized
    Simulator instead of the fixed-duration loop (an interactive session runs
    until its user stops it); the table, the replay and the status checks
    are the same.

    Raises :class:`~morf_drake.monitor.RunAborted` (status ``fallen``,
    ``left_terrain`` or ``diverged``, a message, the time, and the table
    logged up to the last healthy step) when the robot falls, leaves the
    terrain or the state blows up, including when Drake's solver fails.

    ``timings`` (a dict, optional) receives the (wall s, CPU s) of each
    phase: ``setup`` (initial conditions and ``Initialize``), ``advance``
    (the ``AdvanceTo`` loop) and ``post`` (the table, the columns computed
    from it, the replay's framing).
    """
    clock = _PhaseClock(timings)
    sc = built.scenario
    # context: a Context of built.diagram to run in (a study sets parameters
    # in it to reuse the Diagram for another point); by default a new one.
    # simulator: a Simulator of built.diagram to run in, its Context at t = 0
    # (morf_drake.runner.Runner keeps one across runs).
    if simulator is not None:
        sim = simulator
    else:
        sim = Simulator(built.diagram) if context is None else Simulator(built.diagram, context)
    context = sim.get_mutable_context()
    _set_initial_conditions(built, context)
    system = built.run_monitor
    if system is not None:
        system.reset()
        monitor = system.monitor
    else:
        monitor = RunMonitor.for_robot(built.robot, sc.robot.name, sc.robot.on_stand)
        monitor.install(sim)
    # Policy swaps (perturbations.policy_swaps; not in an interactive loop):
    # the simulation stops at each swap time and the motor layer's weight
    # parameters are replaced in the Context; the weights the run started
    # with are restored when it ends (a Runner reuses the Context).
    swaps = built.policy_swaps if run_loop is None else []
    start_weights = _motor_weights(built, context) if swaps else None
    for t, base, modules in swaps:
        if t <= 0.0:
            apply_policy_weights(built, context, base, modules)
    # Timed holds made of the plant's bushings (perturbations.BushingHold):
    # released at the start, switched at their event times between segments.
    events = sorted(
        (e for hold in built.timed_holds for e in hold.events()),
        key=lambda e: e[0],
    )
    for hold in built.timed_holds:
        hold.reset(context)
    for t, apply in events:
        if t <= 0.0:
            apply(context)
    # A fused CPG-RBF network registers its outputs: recompute them for the
    # Context's initial CPG state (a warm-up sets it) and parameters.
    refresh_networks((built.rbf, built.motor), context)
    sim.Initialize()
    clock.lap("setup")
    viz = built.visualizer
    if viz is not None:
        framed = _robot_extent(built, context)
        viz.StartRecording()
    # Frames only on a terminal: a redirected log gets one line instead.
    on_terminal = sys.stderr.isatty()
    show = progress and on_terminal and sc.duration >= 3.0
    if progress and not on_terminal:
        print(f"morf-drake: simulating {sc.duration:g} s", file=sys.stderr, flush=True)
    chunks = max(1, min(100, int(sc.duration)))
    stops = sorted(
        {sc.duration * i / chunks for i in range(1, chunks + 1)}
        | {t for t, _, _ in swaps if 0.0 < t < sc.duration}
        | {t for t, _ in events if 0.0 < t < sc.duration}
    )
    t0 = time.monotonic()
    try:
        if run_loop is not None:
            run_loop(sim, monitor)
            stops = []
        for stop in stops:
            sim.AdvanceTo(stop)
            if monitor.status is not RunStatus.OK:
                break
            for t, base, modules in swaps:
                if t == stop:
                    apply_policy_weights(built, context, base, modules)
            for t, apply in events:
                if t == stop:
                    apply(context)
            if show:
                _progress_bar(stop / sc.duration, time.monotonic() - t0, stop)
    except RuntimeError as e:
        if not is_solver_failure(e):
            raise
        monitor.status, monitor.time = RunStatus.DIVERGED, context.get_time()
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        monitor.message = f"Drake's solver failed: {first[:300]}"
    finally:
        if start_weights is not None:
            apply_policy_weights(built, context, *start_weights)
    clock.lap("advance")
    if show:
        sys.stderr.write("\n")
    table = built.logged_table(context)
    aborted = None
    if monitor.status is not RunStatus.OK:
        keep = table["time"] <= monitor.last_ok_time
        table = {k: v[keep] for k, v in table.items()}
        aborted = RunAborted(monitor.status, monitor.message, monitor.time, monitor.last_ok_time)
    add_computed_columns(built, table)
    if len(table["time"]) >= 2:
        _derive_columns(table, built)
    if viz is not None:
        viz.StopRecording()
        if len(table["time"]) >= 2:
            _frame_replay(built, viz, table, *framed)
        viz.PublishRecording()
    clock.lap("post")
    if aborted is not None:
        aborted.table = table
        raise aborted
    return table


class _PhaseClock:
    """(wall s, CPU s) since the previous lap, written into ``timings[name]`` (if a dict)."""

    def __init__(self, timings: dict | None):
        self.timings = timings
        self._last = (time.perf_counter(), time.process_time())

    def lap(self, name: str) -> None:
        if self.timings is None:
            return
        now = (time.perf_counter(), time.process_time())
        self.timings[name] = (now[0] - self._last[0], now[1] - self._last[1])
        self._last = now


def _motor_weights(built: BuiltScenario, context) -> tuple[np.ndarray, dict]:
    """(base weights, {module: weights}) of the motor layer in ``context``."""
    motor = built.motor
    mctx = motor.GetMyContextFromRoot(context)
    modules = {m: motor.get_module_weights(mctx, m) for m in motor.modules}
    return motor.get_base_weights(mctx), modules


def _frame_replay(built: BuiltScenario, viz, table: dict, centre, radius, direction) -> None:
    """Aim the replay's camera at the robot and, for a robot that walks, follow its body."""
    from morf_drake.viz.meshcat import follow_in_recording, frame_camera

    frame_camera(viz.meshcat, centre, radius, direction)
    if built.walks and {"body_x", "body_y"} <= table.keys():
        xy = np.column_stack([table["body_x"], table["body_y"]])
        follow_in_recording(viz.get_mutable_recording(), table["time"], xy, xy[0])


def _progress_bar(frac: float, wall: float, t_sim: float) -> None:
    width = 30
    done = int(round(frac * width))
    sys.stderr.write(
        f"\r[{'#' * done}{'.' * (width - done)}] {frac * 100:5.1f}%  "
        f"t = {t_sim:7.2f} s  wall {wall:6.1f} s"
    )
    sys.stderr.flush()


def _derive_columns(table: dict, built: BuiltScenario) -> None:
    """Frequency in Hz, foot contact and slip, body Euler angles."""
    if "phi" in table:
        table["frequency_hz"] = phi_to_hz(table["phi"])
    radius = robots_registry.foot_radius(built.robot)
    leg = 0
    while f"foot{leg}_z" in table and radius is not None:
        # A foot is in contact when its sphere centre is within 1 mm of touching
        # the ground; it slips when it then moves faster than 0.025 m/s
        # horizontally (SPEC 2.10).
        contact = table[f"foot{leg}_z"] < radius + 1e-3
        t = table["time"]
        vx = np.gradient(table[f"foot{leg}_x"], t)
        vy = np.gradient(table[f"foot{leg}_y"], t)
        table[f"foot_contact_{leg}"] = contact.astype(float)
        table[f"foot_slip_{leg}"] = (contact & (np.hypot(vx, vy) > SLIP_SPEED)).astype(float)
        leg += 1
    if "body_qw" in table:
        # The plant's quaternion drifts off unit norm (morf_drake.rotations):
        # log it normalised, and derive the angles from the unit quaternion.
        cols = [f"body_q{c}" for c in "wxyz"]
        q = normalized_wxyz(np.column_stack([table[c] for c in cols]))
        for k, c in enumerate(cols):
            table[c] = q[:, k]
        table["body_roll"], table["body_pitch"], table["body_yaw"] = roll_pitch_yaw(q).T


@dataclass
class RunResult:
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
                lines.append(f"  {key}: {e['value']:.4g} {e['unit']}")
        return "\n".join(lines)


def write_timeseries_csv(table: dict, path: Path) -> None:
    cols = list(table)
    data = np.column_stack([table[c] for c in cols])
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.17g")


def run_scenario(
    scenario: Scenario,
    out_dir: Path,
    html: Path | None = None,
    meshcat: bool = False,
    progress: bool = True,
    interactive=False,
) -> RunResult:
    """Build, simulate and write the outputs of one scenario (see ``morf-drake run``).

    ``interactive``: True or an :class:`~morf_drake.interactive.session.InteractiveOptions`
    runs an interactive Meshcat session (implies ``meshcat``) instead of a
    fixed-duration run; the outputs then describe the session.
    """
    from morf_drake.metrics import summarize
    from morf_drake.viz.figures import overview_figure

    out_dir = Path(out_dir)
    html = Path(html) if html is not None else None
    check_output_paths(out_dir, html)
    mc = None
    meshcat = meshcat or bool(interactive)
    if html is not None or meshcat:
        from pydrake.geometry import MeshcatParams

        from morf_drake.viz.meshcat import start_meshcat

        # Drake logs "Meshcat listening for connections at URL" only for a
        # server meant to be visited, not for one that only writes the HTML.
        mc = start_meshcat(MeshcatParams(host="localhost", port=0), quiet=not meshcat)
    session = _interactive_session(scenario, mc, out_dir, interactive)
    built = session.build() if session else build_scenario(scenario, meshcat=mc)
    aborted = None
    try:
        loop = session.loop if session else None
        table = simulate(built, progress=progress and not session, run_loop=loop)
    except RunAborted as e:
        # Outputs cover the run up to its last healthy check; the summary says so.
        aborted, table = e, e.table
    if session:
        # The outputs describe what happened: the session's changes as schedules.
        scenario = built.scenario = session.recorded_scenario(float(table["time"][-1]))
        built.perturbation_times = sorted({t for t, _, _ in session.events})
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
    summary = {
        "scenario": scenario.description,
        "robot": scenario.robot.name,
        "seed": scenario.seed,
        "walks": walks,
        "status": aborted.status.value if aborted else RunStatus.OK.value,
        "status_message": str(aborted) if aborted else "",
        **summary,
    }
    options = overview_options(built)
    with _staged_outputs(out_dir, html) as stage:
        staged = stage.folder / "out"
        (staged / "summary.json").write_text(json.dumps(summary, indent=2))
        write_timeseries_csv(table, staged / "timeseries.csv")
        dump_scenario(scenario, staged / "scenario.yaml")
        overview_figure(table, staged / "overview.png", title=scenario.description, **options)
        if html is not None:
            stage.html_staged.write_text(mc.StaticHtml(), encoding="utf-8")
        if session:
            session.write_events(staged / "interactive_events.csv")
    return RunResult(
        out_dir, summary, table, html, mc if meshcat else None, stage.removed, options, aborted
    )


def _interactive_session(scenario, mc, out_dir: Path, interactive):
    """The interactive session ``run_scenario`` was asked for, or None."""
    if not interactive:
        return None
    from morf_drake.interactive.session import InteractiveOptions, InteractiveSession

    options = interactive if isinstance(interactive, InteractiveOptions) else InteractiveOptions()
    if options.replay_dir is None:
        options = replace(options, replay_dir=out_dir)
    return InteractiveSession(scenario, mc, options)


def overview_options(built: BuiltScenario) -> dict:
    """The overview figure's choices for this robot and perturbation schedule."""
    sc = built.scenario
    return {
        "error": sc.controller.tracking_error.form,
        "walking": built.walks,
        "blocks": [(b.body, b.start, b.end) for b in sc.perturbations.blocks],
    }
