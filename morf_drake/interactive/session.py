"""An interactive Meshcat session: poke a running robot in real time.

``morf-drake run SCENARIO --meshcat --interactive`` builds the scenario with
:class:`MeshcatControls` in place of its schedules and runs it at Drake's
target real-time rate 1.0 until the user stops it. The Meshcat page gets:

* sliders: **Supply voltage (V)** (the servos' supply range), **phi** (runs
  without frequency adaptation) or **Adapter bias** (DL/DIL runs);
* toggle buttons: **Block <body>** (MORF: each foot; a sled leg: its foot;
  GummiArm: the forearm), **Module <name>** (each CPG-RBF module),
  **Pause / resume**;
* buttons: **Save replay** (an HTML replay of the run so far, beside the
  outputs) and **Stop** (ends the run and writes the normal outputs, as
  Ctrl-C does);
* a readout of φ, the CPG frequency and the tracking error: display-only
  sliders in the control panel (Drake's Meshcat draws no text, but it shows
  every slider's number and updates it in every open page) and a strip chart
  of the last seconds drawn with ``Meshcat.SetLine`` beside the robot.

How the inputs reach the Diagram: supply, φ, blocks and module enables come
from small source systems (``MeshcatSliderSource``, ``MeshcatToggleSource``
in :mod:`morf_drake.interactive.controls`) that sample their Meshcat control
in a periodic discrete update every controller period (1/60 s) and output it
from state; ``morf_drake.build.build_scenario(..., controls=MeshcatControls(...))``
connects them where the schedules' sources would be (supply input, SO(2)
``phi`` input, ``SwitchedBodyHold`` ``hold`` inputs, motor-layer
``enable_<module>`` inputs). A control changed while the simulation stands
at a controller tick t acts from t on (supply, φ, enables) or from the next
plant step (blocks): within one controller period. The adapter's bias is a
Context parameter (``FrequencyAdapter.set_bias``), written by the session
between its steps of one controller period.

Ctrl-C (SIGINT) at any moment from the start line on ends the session at
its next controller tick and writes the outputs, as Stop does: while the
session runs, SIGINT only sets a flag (a second one raises KeyboardInterrupt,
which ends it too).

The session is scriptable: :class:`InteractiveOptions` ``on_tick`` is called
before every step with the session (tests click buttons through it).
"""

from __future__ import annotations

import math
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform

from morf_drake.build import build_scenario
from morf_drake.interactive.controls import (
    PHI,
    SUPPLY,
    MeshcatControls,
    MeshcatSliderSource,
    MeshcatToggleSource,
    block_label,
    blockable_bodies,
    module_label,
)
from morf_drake.monitor import RunStatus
from morf_drake.scenario import BlockWindow, ModuleWindow, SupplyStep
from morf_drake.simulation import body_track
from morf_drake.timing import CONTROL_PERIOD, phi_to_hz
from morf_drake.validation import check_nonnegative, check_positive
from morf_drake.viz.meshcat import frame_camera, frame_replay, robot_extent

# Session control labels (the names Meshcat shows; tests and scripts use them too).
BIAS = "Adapter bias (rad)"
PAUSE = "Pause / resume"
STOP = "Stop"
SAVE = "Save replay"
READ_PHI = "readout: phi (rad/step)"
READ_HZ = "readout: frequency (Hz)"
READ_ERROR = "readout: tracking error (rad)"

#: Where the strip chart and the block markers live in the Meshcat scene tree.
SESSION_PATH = "/interactive"
CHART_PATH = f"{SESSION_PATH}/chart"
MARKER_PATH = f"{SESSION_PATH}/blocked"
#: Seconds of history the strip chart shows.
CHART_SECONDS = 10.0


def _eval_port(port, root_context) -> np.ndarray:
    """An output or input port's value, from the Diagram's root Context."""
    return np.asarray(port.Eval(port.get_system().GetMyContextFromRoot(root_context)))


# --------------------------------------------------------------------------- Ctrl-C


class _CtrlC:
    """While entered, the first SIGINT sets :attr:`requested` instead of raising.

    A context manager for the session loop: a KeyboardInterrupt raised by
    Python's default SIGINT handler surfaces wherever the main thread next
    runs Python code, which during ``Simulator.AdvanceTo`` is a system's
    callback deep inside Drake's C++; this handler only records the request,
    and the loop ends at its next tick. A second SIGINT while a request is
    pending raises KeyboardInterrupt (for a step that does not return). The
    previous handler comes back on exit. Outside the main thread (where
    Python cannot set handlers) or when SIGINT is ignored, nothing changes.
    """

    def __init__(self) -> None:
        self.requested = False
        self._previous = None
        self._installed = False

    def _handle(self, signum, frame) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __enter__(self) -> _CtrlC:
        if threading.current_thread() is threading.main_thread():
            previous = signal.getsignal(signal.SIGINT)
            if previous is not signal.SIG_IGN:
                # None: a handler not set from Python; the default stands in for it.
                self._previous = signal.SIG_DFL if previous is None else previous
                signal.signal(signal.SIGINT, self._handle)
                self._installed = True
        return self

    def __exit__(self, *exc) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._previous)
            self._installed = False


# --------------------------------------------------------------------------- session


@dataclass
class InteractiveOptions:
    """How an interactive session runs.

    Attributes:
        realtime_rate: Drake's target real-time rate (1.0: simulated time
            follows the wall clock; 0: as fast as possible).
        until: end at this simulated time (s); None runs until Stop or Ctrl-C.
        readout_period: simulated seconds between readout and chart updates.
        replay_dir: where Save replay writes ``replay-t<time>s.html``
            (default: the run's output folder).
        on_tick: called with the session before every step (scripting, tests).
        quiet: no line on stderr per control change.
    """

    realtime_rate: float = 1.0
    until: float | None = None
    readout_period: float = 0.1
    replay_dir: Path | None = None
    on_tick: Callable[[InteractiveSession], None] | None = None
    quiet: bool = False

    def __post_init__(self):
        check_nonnegative("realtime_rate", self.realtime_rate)
        check_positive("readout_period", self.readout_period)
        if self.until is not None:
            check_positive("until", self.until)


class InteractiveSession:
    """One interactive run of a scenario in Meshcat (see the module docstring).

    Use :meth:`build`, then pass :meth:`loop` to
    :func:`morf_drake.simulation.simulate` as ``run_loop``
    (:func:`morf_drake.interactive.app.run_interactive` does both and writes
    the outputs). :attr:`events` lists every control change
    as (simulated time s, control label, new value).
    """

    def __init__(self, scenario, meshcat: Meshcat, options: InteractiveOptions | None = None):
        self.scenario, self.meshcat = scenario, meshcat
        self.options = options or InteractiveOptions()
        self.period = CONTROL_PERIOD
        self.controls = MeshcatControls(meshcat, scenario, self.period)
        self.built = None
        self.simulator = None
        self.monitor = None
        self.paused = False
        self.saved: list[Path] = []
        self.events: list[tuple[float, str, float]] = []
        self._bias: float | None = None
        self._last: dict[str, float] = {}
        self._history: deque = deque()
        self._next_readout = 0.0
        self._extent = None
        self._walks = False
        self._ctrl_c: _CtrlC | None = None

    # -- set-up ---------------------------------------------------------------
    def build(self):
        """Build the scenario with the Meshcat controls; add the session's own controls."""
        self.built = build_scenario(self.scenario, meshcat=self.meshcat, controls=self.controls)
        mc = self.meshcat
        adapter = self.built.adapter
        if adapter is not None:
            bias = adapter.get_bias(adapter.CreateDefaultContext())
            self._bias = bias
            mc.AddSlider(BIAS, min(0.0, bias), max(0.1, 4.0 * abs(bias)), 0.001, bias)
        mc.AddButton(PAUSE, "Space")
        mc.AddButton(SAVE)
        mc.AddButton(STOP)
        mc.AddSlider(READ_PHI, 0.0, 0.5 * math.pi, 1e-4, 0.0)
        mc.AddSlider(READ_HZ, 0.0, phi_to_hz(0.5 * math.pi), 1e-3, 0.0)
        mc.AddSlider(READ_ERROR, -1.0, 1.0, 1e-4, 0.0)  # amplitude errors can be < 0
        self._sinks = {names[0]: sink for names, sink in self.built.logs if len(names) == 1}
        return self.built

    def attach(self, simulator, monitor) -> None:
        """Take over an initialized Simulator (:meth:`loop` does this first)."""
        self.simulator, self.monitor = simulator, monitor
        self._walks = self.built.walks
        simulator.set_target_realtime_rate(self.options.realtime_rate)
        simulator.ResetStatistics()
        context = simulator.get_context()
        robot = self.built.robot
        self._extent = robot_extent(robot.plant, robot.model_instance, context)
        frame_camera(self.meshcat, *self._extent)
        self._last = self._control_values(context)
        self._next_readout = context.get_time()
        self._update_readout(context)
        self._say(f"running at {self.meshcat.web_url()}; Stop (in the page) or Ctrl-C ends it")

    def loop(self, simulator, monitor) -> None:
        """Step until Stop, Ctrl-C, ``until`` or a stopped run (fallen, diverged).

        From before the start line until the loop ends, a Ctrl-C (SIGINT)
        only sets a flag (:class:`_CtrlC`) that the next tick reads: the
        session ends between two steps instead of with a KeyboardInterrupt
        raised in the middle of a step, inside the Python callbacks that
        Drake's C++ calls. A second Ctrl-C before that tick raises
        KeyboardInterrupt as usual; it ends the session too.
        """
        with _CtrlC() as self._ctrl_c:
            try:
                self.attach(simulator, monitor)
                while self.tick():
                    pass
            except KeyboardInterrupt:
                self._say("interrupted: ending the session and writing the outputs")
            finally:
                # The controls act no more; the page keeps the scene and the recording.
                self.meshcat.DeleteAddedControls()
                self.meshcat.Delete(SESSION_PATH)

    # -- one step -------------------------------------------------------------
    @property
    def context(self):
        return self.simulator.get_mutable_context()

    def time(self) -> float:
        return self.context.get_time()

    def stop_requested(self) -> bool:
        return self.meshcat.GetButtonClicks(STOP) > 0

    def tick(self) -> bool:
        """One controller period of simulation (or a pause of as long); False when the run ends."""
        if self.options.on_tick is not None:
            self.options.on_tick(self)
        if self._ctrl_c is not None and self._ctrl_c.requested:
            self._say("interrupted: ending the session and writing the outputs")
            return False
        if self.stop_requested():
            self._say("stop")
            return False
        context = self.context
        self._poll_session_controls(context)
        if self.paused:
            time.sleep(self.period)
            return True
        k = int(round(context.get_time() / self.period)) + 1
        self.simulator.AdvanceTo(k * self.period)
        self._record_changes(context)
        if context.get_time() >= self._next_readout - 1e-9:
            self._update_readout(context)
        if self.monitor is not None and self.monitor.status is not RunStatus.OK:
            return False
        return self.options.until is None or context.get_time() < self.options.until - 1e-9

    def _poll_session_controls(self, context) -> None:
        paused = bool(self.meshcat.GetButtonClicks(PAUSE) % 2)
        if paused != self.paused:
            self.paused = paused
            self._event(context.get_time(), PAUSE, float(paused))
            if not paused:
                # Real-time pacing starts again from here, not from before the pause.
                self.simulator.ResetStatistics()
        if self._bias is not None:
            bias = self.meshcat.GetSliderValue(BIAS)
            if bias != self._bias:
                adapter = self.built.adapter
                adapter.set_bias(adapter.GetMyMutableContextFromRoot(context), bias)
                self._bias = bias
                self._event(context.get_time(), BIAS, bias)
        clicks = self.meshcat.GetButtonClicks(SAVE)
        if clicks > len(self.saved):
            self.save_replay()

    # -- controls -------------------------------------------------------------
    def _control_values(self, context) -> dict[str, float]:
        c = self.controls
        sources = {}
        if c.supply is not None:
            sources[SUPPLY] = c.supply.value_output_port
        if c.phi is not None:
            sources[PHI] = c.phi.value_output_port
        for m, src in c.modules.items():
            sources[module_label(m)] = src.on_output_port
        for body, (src, _) in c.blocks.items():
            sources[block_label(body)] = src.on_output_port
        return {name: float(_eval_port(port, context)[0]) for name, port in sources.items()}

    def _record_changes(self, context) -> None:
        values = self._control_values(context)
        # The sources took the new value at the tick this step started from.
        t = context.get_time() - self.period
        for name, v in values.items():
            if v != self._last.get(name):
                self._event(t, name, v)
        self._last = values

    def _event(self, t: float, name: str, value: float) -> None:
        self.events.append((round(t, 9), name, value))
        self._say(f"t = {t:.3f} s: {name} = {value:g}")

    def _say(self, text: str) -> None:
        if not self.options.quiet:
            print(f"morf-drake interactive: {text}", file=sys.stderr, flush=True)

    # -- readout --------------------------------------------------------------
    def _signal(self, name: str, context) -> float | None:
        sink = self._sinks.get(name)
        if sink is None:
            return None
        return float(_eval_port(sink.get_input_port(), context)[0])

    def readout(self) -> dict[str, float | None]:
        """φ (rad/step), frequency (Hz), tracking error (rad) and supply (V) now."""
        context = self.context
        phi = self._signal("phi", context)
        return {
            "phi": phi,
            "frequency_hz": None if phi is None else phi_to_hz(phi),
            "tracking_error": self._signal("tracking_error_filtered", context),
            "supply_voltage": self._signal("supply_voltage", context),
        }

    def _update_readout(self, context) -> None:
        self._next_readout = context.get_time() + self.options.readout_period
        r = self.readout()
        mc = self.meshcat
        if r["phi"] is not None:
            mc.SetSliderValue(READ_PHI, r["phi"])
            mc.SetSliderValue(READ_HZ, r["frequency_hz"])
        if r["tracking_error"] is not None:
            mc.SetSliderValue(READ_ERROR, r["tracking_error"])
        self._draw_chart(context.get_time(), r)
        self._draw_block_markers(context)

    def _draw_chart(self, t: float, r: dict) -> None:
        """Frequency (blue, 0–6 Hz) and tracking error (red, 0–0.2 rad) over the last seconds.

        A 0.6 m × 0.25 m panel standing 0.4 m to the robot's left (+y), moved
        along with a robot that walks.
        """
        self._history.append((t, r["frequency_hz"] or 0.0, r["tracking_error"] or 0.0))
        while self._history and self._history[0][0] < t - CHART_SECONDS:
            self._history.popleft()
        if len(self._history) < 2:
            return
        h = np.array(self._history)
        x = (h[:, 0] - t) / CHART_SECONDS * 0.6 + 0.3
        for col, scale, colour, name in (
            (1, 6.0, Rgba(0.1, 0.3, 0.9, 1), "frequency"),
            (2, 0.2, Rgba(0.9, 0.1, 0.1, 1), "tracking_error"),
        ):
            z = 0.35 + 0.25 * np.clip(h[:, col] / scale, 0.0, 1.0)
            points = np.vstack([x, np.full_like(x, 0.4), z])
            self.meshcat.SetLine(f"{CHART_PATH}/{name}", points, 2.0, colour)
        frame = np.array([[-0.3, 0.3, 0.3, -0.3, -0.3], [0.4] * 5, [0.35, 0.35, 0.6, 0.6, 0.35]])
        self.meshcat.SetLine(f"{CHART_PATH}/frame", frame, 1.0, Rgba(0.3, 0.3, 0.3, 1))
        pose = self.built.robot.body_pose
        if self._walks and pose is not None:
            x, y = _eval_port(pose, self.context)[4:6]
            self.meshcat.SetTransform(CHART_PATH, RigidTransform([x, y, 0.0]))

    def _draw_block_markers(self, context) -> None:
        """A red sphere where each held point is anchored, while it is held."""
        for body, (_, hold) in self.controls.blocks.items():
            path = f"{MARKER_PATH}/{body}"
            hctx = hold.GetMyContextFromRoot(context)
            active = hold.active_output_port.Eval(hctx)[0] > 0.5
            if active and not self.meshcat.HasPath(path):
                self.meshcat.SetObject(path, Sphere(0.025), Rgba(0.9, 0.1, 0.1, 0.6))
                anchor = hctx.get_discrete_state_vector().get_value()[:3]
                self.meshcat.SetTransform(path, RigidTransform(anchor))
            elif not active and self.meshcat.HasPath(path):
                self.meshcat.Delete(path)

    # -- replay ---------------------------------------------------------------
    def save_replay(self, path: str | Path | None = None) -> Path:
        """Write an HTML replay of the run so far (``Meshcat.StaticHtml``); returns its path.

        The file plays the replay when opened. The recording goes on; in the
        live page the replay so far becomes available in the animation
        controls (not played automatically).
        """
        t = self.time()
        if path is None:
            folder = self.options.replay_dir or Path(".")
            path = Path(folder) / f"replay-t{t:08.2f}s.html"
        path = Path(path)
        viz = self.built.visualizer
        table = self.built.logged_table(self.context)
        if len(table["time"]) >= 2:
            frame_replay(viz, table["time"], body_track(self.built, table), *self._extent)
        recording = viz.get_mutable_recording()
        # The chart and markers show the session's present, not the replay's: leave
        # them out (the next readout draws them again).
        self.meshcat.Delete(SESSION_PATH)
        recording.set_autoplay(True)  # the file plays when opened, as other replays do
        viz.PublishRecording()
        html = self.meshcat.StaticHtml()
        recording.set_autoplay(False)  # the live page goes on showing the live run
        viz.PublishRecording()
        recording.set_autoplay(True)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(html, encoding="utf-8")
        self.saved.append(path)
        self._say(f"saved {path}")
        return path

    # -- outputs --------------------------------------------------------------
    def recorded_scenario(self, end: float):
        """The scenario with the session's supply steps, blocks and module switches as schedules.

        Rerunning it replays those changes (blocks start a plant step earlier
        than the session's). φ and bias changes have no scenario field: the
        description says when there were any, and :attr:`events` lists them.
        """
        sc = self.scenario
        per = replace(sc.perturbations)
        per.supply = [SupplyStep(t, v) for t, n, v in self.events if n == SUPPLY]
        stiffness = {b.body: b.stiffness for b in sc.perturbations.blocks}
        blocks = []
        for body in self.controls.blocks:
            for start, stop in self._windows(block_label(body), False, end):
                k = stiffness.get(body, BlockWindow().stiffness)
                blocks.append(BlockWindow(body, start, float(stop), k))
        per.blocks = sorted(blocks, key=lambda b: b.start)
        modules = []
        for m, src in self.controls.modules.items():
            for start, stop in self._windows(module_label(m), src.initial, end):
                modules.append(ModuleWindow(m, start, float(stop), not src.initial))
        per.modules = sorted(modules, key=lambda w: w.start)
        untold = sorted({n for _, n, _ in self.events if n in (PHI, BIAS)})
        description = f"{sc.description} (interactive session)"
        if untold:
            description += f"; not replayed: changes of {', '.join(untold)}"
        return replace(sc, description=description, duration=float(end), perturbations=per)

    def _windows(self, label: str, initial: bool, end: float) -> list[tuple[float, float]]:
        """(start, end) of the spans in which a toggle differed from its initial state."""
        out, start = [], None
        for t, name, v in self.events:
            if name != label:
                continue
            if bool(v) != initial and start is None:
                start = t
            elif bool(v) == initial and start is not None:
                out.append((start, t))
                start = None
        if start is not None and start < end:
            out.append((start, end))
        return [(a, b) for a, b in out if b > a]

    def write_events(self, path: Path) -> None:
        """The control changes as CSV: time (s), control, value."""
        lines = ["time,control,value"] + [f"{t:.6g},{n},{v:.6g}" for t, n, v in self.events]
        Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


__all__ = [
    "BIAS",
    "PAUSE",
    "PHI",
    "READ_ERROR",
    "READ_HZ",
    "READ_PHI",
    "SAVE",
    "STOP",
    "SUPPLY",
    "InteractiveOptions",
    "InteractiveSession",
    "MeshcatControls",
    "MeshcatSliderSource",
    "MeshcatToggleSource",
    "block_label",
    "blockable_bodies",
    "module_label",
]
