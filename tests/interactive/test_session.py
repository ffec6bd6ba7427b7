"""The interactive Meshcat session, driven headless through pydrake's Meshcat API.

Sliders are set with ``Meshcat.SetSliderValue``; button clicks are the
websocket messages a browser sends (``{"type": "button", "name": ...}``, msgpack),
handed to Meshcat through its ``_InjectWebsocketMessage`` test hook, which
runs the same code path as a message from a connected page. Everything runs
on localhost, with no browser.
"""

import base64
import json
import os
import re
import socket
import time
import warnings
from urllib.parse import urlparse

import msgpack
import numpy as np
import pytest
from pydrake.geometry import MeshcatParams

from morf_drake.interactive import session as ia
from morf_drake.interactive.app import run_interactive
from morf_drake.scenario import ScenarioWarning, load_scenario, validate_scenario
from morf_drake.simulation import simulate
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.viz.meshcat import start_meshcat


@pytest.fixture
def meshcat():
    return start_meshcat(MeshcatParams(host="localhost", port=0), quiet=True)


def click(meshcat, name: str) -> None:
    """What a browser sends when its button ``name`` is clicked."""
    meshcat._InjectWebsocketMessage(msgpack.packb({"type": "button", "name": name}))


def move_slider(meshcat, name: str, value: float) -> None:
    """What a browser sends when its slider ``name`` is moved."""
    meshcat._InjectWebsocketMessage(
        msgpack.packb({"type": "slider", "name": name, "value": value})
    )


class _Page:
    """A stand-in for a browser page: a websocket client on loopback, sending what a page sends."""

    def __init__(self, meshcat):
        url = urlparse(meshcat.ws_url())
        self.sock = socket.create_connection((url.hostname, url.port), timeout=10)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall(
            (
                f"GET / HTTP/1.1\r\nHost: {url.hostname}:{url.port}\r\nUpgrade: websocket\r\n"
                f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                "Sec-WebSocket-Version: 13\r\n\r\n"
            ).encode()
        )
        reply = b""
        while b"\r\n\r\n" not in reply:
            reply += self.sock.recv(1024)
        assert reply.startswith(b"HTTP/1.1 101"), reply[:100]

    def send(self, message: dict) -> None:
        """One masked binary frame (client to server), payload < 126 bytes."""
        payload = msgpack.packb(message)
        mask = os.urandom(4)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.sock.sendall(bytes([0x82, 0x80 | len(payload)]) + mask + masked)

    def close(self) -> None:
        self.sock.close()


def _wait_for(condition, timeout=5.0) -> None:
    end = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < end, "the server did not see the page's message"
        time.sleep(0.01)


def _load_written(path):
    """A written scenario.yaml (its learner starts after the short run ends: expected)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ScenarioWarning)
        return load_scenario(path)


def _eval(port, context):
    return np.array(port.Eval(port.get_system().GetMyContextFromRoot(context)))


def _session(meshcat, scenario="quickstart", sets=(), **options):
    sc = load_scenario(scenario, list(sets))
    options.setdefault("realtime_rate", 0.0)
    options.setdefault("quiet", True)
    session = ia.InteractiveSession(sc, meshcat, ia.InteractiveOptions(**options))
    return session, session.build()


def _scripted(session, built, script):
    """Run ``script(session)`` as the session's loop inside ``simulate``; return the table."""

    def loop(simulator, monitor):
        session.attach(simulator, monitor)
        script(session)

    return simulate(built, run_loop=loop)


def _ticks(session, seconds: float) -> None:
    for _ in range(int(round(seconds / CONTROL_PERIOD))):
        assert session.tick()


def test_supply_slider_and_block_button_act_within_one_controller_period(meshcat):
    session, built = _session(meshcat)
    robot = built.robot
    toggle, hold = session.controls.blocks["foot0"]
    _, other = session.controls.blocks["foot3"]
    seen = {}

    def script(s):
        _ticks(s, 0.5)
        ctx = s.context
        assert _eval(robot.supply_voltage, ctx)[0] == pytest.approx(15.5)
        assert _eval(hold.active_output_port, ctx)[0] == 0.0
        assert _eval(hold.spatial_forces_output_port, ctx).size == 0
        t0 = s.time()
        meshcat.SetSliderValue(ia.SUPPLY, 12.0)
        click(meshcat, ia.block_label("foot0"))
        assert s.tick()
        assert s.time() == pytest.approx(t0 + CONTROL_PERIOD)
        # The Diagram's supply input and the hold took the new values in this period.
        assert _eval(robot.supply_voltage, ctx)[0] == pytest.approx(12.0)
        assert _eval(hold.active_output_port, ctx)[0] == 1.0
        assert len(hold.spatial_forces_output_port.Eval(hold.GetMyContextFromRoot(ctx))) == 1
        assert _eval(other.active_output_port, ctx)[0] == 0.0
        anchor = hold.GetMyContextFromRoot(ctx).get_discrete_state_vector().get_value()[:3]
        seen["anchor"], seen["t_block"] = anchor.copy(), s.time()
        _ticks(s, 0.5)
        # The page marks the held point (a red sphere at the anchor).
        assert meshcat.HasPath(f"{ia.MARKER_PATH}/foot0")
        assert not meshcat.HasPath(f"{ia.MARKER_PATH}/foot3")
        t1 = s.time()
        click(meshcat, ia.block_label("foot0"))
        assert s.tick()
        assert s.time() == pytest.approx(t1 + CONTROL_PERIOD)
        assert _eval(hold.active_output_port, ctx)[0] == 0.0
        seen["t_release"] = t1
        _ticks(s, 0.2)

    table = _scripted(session, built, script)
    t = table["time"]
    foot = np.column_stack([table[f"foot0_{a}"] for a in "xyz"])
    before = (t > 0.0) & (t < 0.5)
    held = (t > seen["t_block"] + 0.05) & (t <= seen["t_release"])
    # Unheld, the walking foot swings by centimetres; held, it stays near the anchor
    # (2000 N/m, the scenario default: a soft hand, within 3 cm of the anchor).
    swing = np.ptp(foot[before], axis=0).max()
    assert swing > 0.05
    assert np.ptp(foot[held], axis=0).max() < 0.2 * swing
    assert np.linalg.norm(foot[held] - seen["anchor"], axis=1).max() < 0.03
    assert table["supply_voltage"][-1] == pytest.approx(12.0)
    assert (0.5, ia.SUPPLY, 12.0) in session.events
    assert (0.5, ia.block_label("foot0"), 1.0) in session.events
    # As schedules, the session's changes make a valid scenario.
    recorded = session.recorded_scenario(t[-1])
    validate_scenario(recorded, warn=False)
    assert [(s.time, s.voltage) for s in recorded.perturbations.supply] == [(0.5, 12.0)]
    (block,) = recorded.perturbations.blocks
    assert (block.body, block.start) == ("foot0", 0.5)
    assert block.end == pytest.approx(seen["t_release"])


def _animation(html: str) -> dict:
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    for blob in blobs:
        message = msgpack.unpackb(base64.b64decode(blob))
        if isinstance(message, dict) and message.get("type") == "set_animation":
            return message
    raise AssertionError("no set_animation message in the replay")


def test_save_button_writes_a_replay_with_the_recording(meshcat, tmp_path):
    session, built = _session(meshcat, replay_dir=tmp_path)

    def script(s):
        _ticks(s, 0.4)
        assert not list(tmp_path.glob("*.html"))
        click(meshcat, ia.SAVE)
        assert s.tick()
        _ticks(s, 0.4)
        click(meshcat, ia.SAVE)
        assert s.tick()

    _scripted(session, built, script)
    assert len(session.saved) == 2
    first, second = session.saved
    assert first.parent == tmp_path and first.name.startswith("replay-t")
    html = first.read_text()
    assert "<html" in html.lower()
    # The live chart is not part of the replay.
    assert ia.CHART_PATH.encode() not in b"".join(
        base64.b64decode(b)
        for b in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    )
    message = _animation(html)
    assert message["options"]["play"] is True
    clips = {a["path"]: a["clip"] for a in message["animations"]}
    tibia = [p for p in clips if p.endswith("/morf/tibia_0")]
    assert tibia, sorted(clips)
    clip = clips[tibia[0]]
    # Frames at 30 per second from 0 to the save at 0.4 s (the second file: 0.8 s).
    last = max(k["time"] for track in clip["tracks"] for k in track["keys"])
    assert last / clip["fps"] == pytest.approx(0.4, abs=2.0 / clip["fps"])
    clip2 = {a["path"]: a["clip"] for a in _animation(second.read_text())["animations"]}
    last2 = max(k["time"] for track in clip2[tibia[0]]["tracks"] for k in track["keys"])
    assert last2 / clip["fps"] == pytest.approx(0.8, abs=2.0 / clip["fps"])


def test_stop_button_ends_a_real_time_run_and_writes_the_outputs(tmp_path):
    out = tmp_path / "out"
    sc = load_scenario("quickstart")

    def on_tick(s):
        t = s.time()
        if t == pytest.approx(0.1):
            move_slider(s.meshcat, ia.SUPPLY, 13.0)
        if t >= 0.3:
            click(s.meshcat, ia.STOP)

    wall = time.monotonic()
    result = run_interactive(
        sc,
        out,
        options=ia.InteractiveOptions(realtime_rate=1.0, on_tick=on_tick, quiet=True),
    )
    wall = time.monotonic() - wall
    t_end = result.table["time"][-1]
    assert t_end == pytest.approx(0.3, abs=1.5 * CONTROL_PERIOD)
    assert wall >= 0.9 * t_end  # paced by the wall clock, not as fast as possible
    for name in ("summary.json", "timeseries.csv", "scenario.yaml", "overview.png"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok"
    # The written scenario replays the session's supply change and loads as is.
    again = _load_written(out / "scenario.yaml")
    assert [(s.time, s.voltage) for s in again.perturbations.supply] == [
        (pytest.approx(0.1), 13.0)
    ]
    assert again.duration == pytest.approx(t_end)
    assert "Supply voltage (V),13" in (out / "interactive_events.csv").read_text()


def test_ctrl_c_ends_the_session_cleanly_with_outputs(tmp_path):
    def on_tick(s):
        if s.time() >= 0.2:
            raise KeyboardInterrupt

    result = run_interactive(
        load_scenario("morf_open_loop"),
        tmp_path,
        options=ia.InteractiveOptions(realtime_rate=0.0, on_tick=on_tick, quiet=True),
    )
    assert result.table["time"][-1] == pytest.approx(0.2, abs=CONTROL_PERIOD)
    assert (tmp_path / "summary.json").is_file() and (tmp_path / "timeseries.csv").is_file()


def test_sigint_while_paused_ends_the_session_and_the_handler_is_restored(tmp_path):
    """A real SIGINT to this process: during the session it ends the loop, without
    a KeyboardInterrupt, also while paused; afterwards Ctrl-C raises as before."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signal handlers can only be set in the main thread")
    inherited = signal.getsignal(signal.SIGINT)
    if inherited is signal.SIG_IGN:
        # Started as a shell's background job: Ctrl-C as in a terminal, for this test.
        signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        _sigint_while_paused(tmp_path)
    finally:
        signal.signal(signal.SIGINT, inherited)


def _sigint_while_paused(tmp_path):
    import signal

    before = signal.getsignal(signal.SIGINT)
    seen = {}

    def on_tick(s):
        if s.time() >= 0.1 and "paused" not in seen:
            click(s.meshcat, ia.PAUSE)
            seen["paused"] = s.time()
        elif s.paused and "signal" not in seen:
            seen["signal"] = s.time()
            signal.raise_signal(signal.SIGINT)  # handled at once: only a flag is set
            seen["after"] = 0
        elif "after" in seen:
            seen["after"] += 1
            assert seen["after"] < 10, "Ctrl-C did not end the paused session"

    result = run_interactive(
        load_scenario("morf_open_loop"),
        tmp_path,
        # until: a bound for a session that Ctrl-C fails to end
        options=ia.InteractiveOptions(realtime_rate=0.0, until=1.0, on_tick=on_tick, quiet=True),
    )
    assert seen.get("after") == 0 and seen["signal"] == seen["paused"]
    # The session stood paused when Ctrl-C came: it ended there.
    assert result.table["time"][-1] == pytest.approx(seen["paused"], abs=CONTROL_PERIOD)
    assert (tmp_path / "summary.json").is_file() and (tmp_path / "overview.png").is_file()
    assert signal.getsignal(signal.SIGINT) is before
    with pytest.raises(KeyboardInterrupt):
        signal.raise_signal(signal.SIGINT)


def test_pause_holds_simulated_time(meshcat):
    session, built = _session(meshcat, "morf_open_loop")

    def script(s):
        _ticks(s, 0.1)
        t0 = s.time()
        click(meshcat, ia.PAUSE)
        for _ in range(3):
            assert s.tick()
        assert s.paused and s.time() == t0
        click(meshcat, ia.PAUSE)
        assert s.tick()
        assert not s.paused and s.time() == pytest.approx(t0 + CONTROL_PERIOD)

    _scripted(session, built, script)


def test_phi_slider_drives_the_open_loop_cpg(meshcat):
    session, built = _session(meshcat, "morf_open_loop")
    cpg = built.cpg

    def script(s):
        _ticks(s, 0.1)
        assert cpg.current_phi(cpg.GetMyContextFromRoot(s.context)) == pytest.approx(0.2)
        meshcat.SetSliderValue(ia.PHI, 0.35)
        assert s.tick()
        assert cpg.current_phi(cpg.GetMyContextFromRoot(s.context)) == pytest.approx(0.35)
        _ticks(s, 0.2)
        assert s.readout()["frequency_hz"] == pytest.approx(0.35 * 60 / (2 * np.pi))
        assert meshcat.GetSliderValue(ia.READ_PHI) == pytest.approx(0.35, abs=1e-4)
        assert meshcat.GetSliderValue(ia.READ_HZ) == pytest.approx(3.342, abs=1e-3)
        assert meshcat.HasPath(f"{ia.CHART_PATH}/frequency")

    table = _scripted(session, built, script)
    assert table["phi"][0] == pytest.approx(0.2) and table["phi"][-1] == pytest.approx(0.35)


def test_bias_slider_sets_the_adapters_bias(meshcat):
    session, built = _session(meshcat)
    adapter = built.adapter

    def script(s):
        _ticks(s, 0.1)
        ctx = adapter.GetMyContextFromRoot(s.context)
        assert adapter.get_bias(ctx) == pytest.approx(0.03)
        move_slider(meshcat, ia.BIAS, 0.05)
        assert s.tick()
        assert adapter.get_bias(ctx) == pytest.approx(0.05)

    _scripted(session, built, script)
    assert (pytest.approx(0.1), ia.BIAS, 0.05) in session.events


def test_module_button_switches_the_motor_layer_module(meshcat):
    session, built = _session(
        meshcat,
        "morf_open_loop",
        [
            "controller.pattern=cpg_rbf",
            "perturbations.modules=[{module: tilt, start: 1.0, end: 2.0, enabled: false}]",
        ],
    )
    enable = built.motor.GetInputPort("enable_tilt")

    def script(s):
        _ticks(s, 0.1)
        assert _eval(enable, s.context)[0] == 1.0  # on outside its "disabled" window
        click(meshcat, ia.module_label("tilt"))
        assert s.tick()
        assert _eval(enable, s.context)[0] == 0.0
        _ticks(s, 0.1)
        click(meshcat, ia.module_label("tilt"))
        assert s.tick()
        assert _eval(enable, s.context)[0] == 1.0

    _scripted(session, built, script)
    recorded = session.recorded_scenario(session.time())
    assert [(w.module, w.enabled) for w in recorded.perturbations.modules] == [("tilt", False)]
    (w,) = recorded.perturbations.modules
    assert (w.start, w.end) == (pytest.approx(0.1), pytest.approx(0.2 + CONTROL_PERIOD))


def test_gummiarm_offers_its_forearm_and_the_cli_flag_runs(tmp_path):
    from morf_drake.cli import main

    out = tmp_path / "arm"
    rc = main(
        [
            "run",
            "gummiarm_sawing_dil_block",
            "--out",
            str(out),
            "--interactive",
            "--duration",
            "0.2",
            "--no-progress",
        ]
    )
    assert rc == 0
    table = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
    assert table["time"][-1] == pytest.approx(0.2, abs=CONTROL_PERIOD)
    # The scheduled block (20–30 s) is replaced by the session's button: none recorded.
    again = _load_written(out / "scenario.yaml")
    assert again.perturbations.blocks == []
    assert ia.blockable_bodies("gummiarm") == ["forearm"]


#: Runs the CLI with Python's own SIGINT handler (KeyboardInterrupt), also when
#: the test runs where SIGINT is ignored (a shell's background job passes
#: SIG_IGN on through exec, and Python then installs no handler). Done in the
#: child's first lines rather than in a ``preexec_fn``, which forks a
#: multi-threaded pytest process (Meshcat servers) and runs Python in the fork.
_CLI_WITH_CTRL_C = (
    "import runpy, signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
    "runpy.run_module('morf_drake.cli', run_name='__main__', alter_sys=True)"
)


class _Child:
    """A CLI subprocess whose merged stdout/stderr a thread collects line by line."""

    def __init__(self, args, **popen):
        import subprocess
        import sys
        import threading

        self.lines: list[str] = []
        self._cond = threading.Condition()
        self.proc = subprocess.Popen(
            [sys.executable, "-c", _CLI_WITH_CTRL_C, *args],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            # Unbuffered, and Python's tracebacks of every thread on SIGABRT
            # (sent when the child outlives its time, before it is killed).
            env={**os.environ, "PYTHONUNBUFFERED": "1", "PYTHONFAULTHANDLER": "1"},
            **popen,
        )
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            with self._cond:
                self.lines.append(line)
                self._cond.notify_all()
        with self._cond:
            self.lines.append(None)  # end of output
            self._cond.notify_all()

    def text(self) -> str:
        with self._cond:
            return "".join(x for x in self.lines if x is not None)

    def wait_for_line(self, needle: str, timeout: float) -> bool:
        """True once a line containing ``needle`` was printed; False at EOF or timeout."""
        end = time.monotonic() + timeout
        with self._cond:
            while True:
                if any(x is not None and needle in x for x in self.lines):
                    return True
                if self.lines and self.lines[-1] is None:
                    return False
                left = end - time.monotonic()
                if left <= 0:
                    return False
                self._cond.wait(left)

    def wait(self, timeout: float) -> int | None:
        """The exit status, once the child has exited and its output is read; None on timeout."""
        import subprocess

        try:
            rc = self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            return None
        self._reader.join(timeout=10)
        return rc

    def dump_and_kill(self) -> str:
        """The output so far, with the child's Python stacks (faulthandler on SIGABRT)."""
        import signal
        import subprocess

        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGABRT)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                pass
        self.proc.kill()
        self.proc.wait()
        self._reader.join(timeout=10)
        return self.text()


def test_sigint_ends_the_cli_session_and_writes_the_outputs(tmp_path):
    """A real Ctrl-C (SIGINT) to ``morf-drake run --interactive`` in a subprocess.

    SIGINT is sent once the session has printed its start line and stepped
    for a moment; the session must end within a minute, exit 0 and write
    the outputs. A child that outlives a time limit is dumped (its Python
    stacks) and killed, and the test fails with its output.
    """
    import signal

    out = tmp_path / "out"
    child = _Child(["run", "morf_open_loop", "--out", str(out), "--interactive", "--no-progress"])
    try:
        # Start-up (imports, building the Diagram) takes seconds; minutes on a loaded machine.
        if not child.wait_for_line("Ctrl-C ends it", timeout=180):
            pytest.fail(
                f"the session printed no start line within 180 s:\n{child.dump_and_kill()}"
            )
        time.sleep(0.3)  # inside the stepping loop (the start line comes just before it)
        child.proc.send_signal(signal.SIGINT)
        rc = child.wait(timeout=60)
        if rc is None:
            pytest.fail(
                f"the session did not end within 60 s of SIGINT; its output and stacks:\n"
                f"{child.dump_and_kill()}"
            )
    finally:
        if child.proc.poll() is None:
            child.dump_and_kill()
    text = child.text()
    assert rc == 0, text
    assert "interrupted: ending the session" in text, text
    assert "Traceback" not in text, text
    for name in ("summary.json", "timeseries.csv", "scenario.yaml", "overview.png"):
        assert (out / name).is_file(), (name, text)


def test_a_page_connected_over_a_websocket_drives_the_session(meshcat):
    """The browser's path: a websocket client on localhost moves a slider and clicks a button."""
    session, built = _session(meshcat, "morf_open_loop")
    _, hold = session.controls.blocks["foot2"]
    page = _Page(meshcat)

    def script(s):
        _ticks(s, 0.1)
        page.send({"type": "slider", "name": ia.SUPPLY, "value": 11.5})
        page.send({"type": "button", "name": ia.block_label("foot2")})
        _wait_for(lambda: meshcat.GetButtonClicks(ia.block_label("foot2")) == 1)
        _wait_for(lambda: meshcat.GetSliderValue(ia.SUPPLY) == pytest.approx(11.5))
        assert s.tick()
        assert _eval(built.robot.supply_voltage, s.context)[0] == pytest.approx(11.5)
        assert _eval(hold.active_output_port, s.context)[0] == 1.0

    try:
        _scripted(session, built, script)
    finally:
        page.close()


def test_slider_and_toggle_sources_in_a_hand_built_diagram(meshcat):
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from morf_drake.systems.so2 import SO2Oscillator

    builder = DiagramBuilder()
    phi = builder.AddSystem(ia.MeshcatSliderSource(meshcat, "my phi", 0.01, 0.5, 0.01, 0.1))
    cpg = builder.AddSystem(SO2Oscillator(phi_input=True))
    toggle = builder.AddSystem(ia.MeshcatToggleSource(meshcat, "my switch", initial=True))
    builder.Connect(phi.value_output_port, cpg.phi_input_port)
    sim = Simulator(builder.Build())
    ctx = sim.get_mutable_context()
    sim.AdvanceTo(0.1)
    assert cpg.current_phi(cpg.GetMyContextFromRoot(ctx)) == pytest.approx(0.1)
    assert _eval(toggle.on_output_port, ctx)[0] == 1.0
    meshcat.SetSliderValue("my phi", 0.3)
    click(meshcat, "my switch")
    sim.AdvanceTo(0.1 + CONTROL_PERIOD)
    assert cpg.current_phi(cpg.GetMyContextFromRoot(ctx)) == pytest.approx(0.3)
    assert _eval(toggle.on_output_port, ctx)[0] == 0.0
    click(meshcat, "my switch")
    sim.AdvanceTo(0.1 + 2 * CONTROL_PERIOD)
    assert _eval(toggle.on_output_port, ctx)[0] == 1.0
    with pytest.raises(ValueError, match="low must be < high"):
        ia.MeshcatSliderSource(meshcat, "bad", 1.0, 0.5, 0.1, 0.7)


def test_a_session_stopped_during_the_hold_phase_writes_outputs_without_metrics(tmp_path):
    sc = load_scenario("quickstart", ["controller.hold_time=1.0"])
    result = run_interactive(
        sc,
        tmp_path,
        options=ia.InteractiveOptions(realtime_rate=0.0, until=0.2, quiet=True),
    )
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "ok" and "mean_tracking_error" not in summary
    assert result.table["time"][-1] == pytest.approx(0.2, abs=CONTROL_PERIOD)
