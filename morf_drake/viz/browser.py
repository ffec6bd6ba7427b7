"""Headless Chromium: screenshots of HTML pages such as Meshcat replays.

``find_chromium()`` locates a Chromium binary and ``screenshot_html()`` renders
a local HTML file to a PNG with it, headless and offline. WebGL (three.js in
Meshcat's replays) comes from SwiftShader, Chromium's software renderer, so no
GPU or display is needed::

    from morf_drake.viz.browser import screenshot_html

    screenshot_html("run.html", "run.png", width=800, height=600)

On Debian, ``apt-get install chromium-headless-shell`` (or ``chromium``)
provides a binary; ``MORF_DRAKE_CHROMIUM`` overrides the search.

Chromium is driven through the DevTools protocol over a pipe
(``--remote-debugging-pipe``: commands on its fd 3, replies on its fd 4, one
JSON message per NUL-terminated record), not with ``--screenshot`` and
``--virtual-time-budget``. With a virtual-time budget Chromium pauses virtual
time while a fetch is pending, and a Meshcat replay fetches its scene as about
a hundred ``data:`` URLs; now and then the budget then never expired and the
run sat idle until killed (3 of 90 runs of a MORF replay on two busy cores;
none in 60 runs in real time). Here the page runs in real time and the capture
waits until the page has loaded, every ``fetch`` (and the reading of its
body) has settled, and a few animation frames have been drawn.
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import select
import shutil
import signal
import tempfile
import time
from pathlib import Path

from morf_drake.validation import check_int, check_positive

#: Environment variable naming the Chromium binary to use (path or command name).
CHROMIUM_ENV = "MORF_DRAKE_CHROMIUM"

#: Binaries tried by :func:`find_chromium`, in order.
CHROMIUM_NAMES = (
    "chromium-headless-shell",
    "chromium",
    "chromium-browser",
    "google-chrome-stable",
    "google-chrome",
)

#: Flags for a headless, offline, sandbox-free run with software WebGL.
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
    "--no-first-run",
    "--no-default-browser-check",
    "--hide-scrollbars",
    "--mute-audio",
    # Fail every host lookup: the page must render from the file alone.
    "--host-resolver-rules=MAP * ~NOTFOUND",
    # DevTools protocol on file descriptors 3 (commands in) and 4 (replies out).
    "--remote-debugging-pipe",
)

#: Run in the page before its own scripts: counts the ``fetch`` calls, and the
#: reads of their bodies, that have not settled yet. A settled one is counted
#: off in a later task, after the page's own handlers chained on it have run.
_TRACK_FETCHES_JS = """
(() => {
  let pending = 0;
  const settled = () => setTimeout(() => { pending -= 1; }, 0);
  const track = (promise) => { pending += 1; promise.then(settled, settled); return promise; };
  const fetch0 = window.fetch;
  window.fetch = function (...args) { return track(fetch0.apply(this, args)); };
  for (const name of ["arrayBuffer", "blob", "json", "text", "formData"]) {
    const read = Response.prototype[name];
    Response.prototype[name] = function () { return track(read.call(this)); };
  }
  Object.defineProperty(window, "__morfDrakePendingFetches", { get: () => pending });
})();
"""

#: Resolves once the page has loaded, no fetch is pending, and FRAMES animation
#: frames have been drawn with none pending in between.
_WAIT_READY_JS = """
new Promise((resolve) => {
  const idle = () => document.readyState === "complete" && window.__morfDrakePendingFetches === 0;
  const check = () => {
    if (!idle()) { setTimeout(check, 20); return; }
    let n = FRAMES;
    const tick = () => {
      if (!idle()) { setTimeout(check, 20); return; }
      if (--n <= 0) { resolve(true); return; }
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  };
  check();
})
"""


class ChromiumError(RuntimeError):
    """Chromium is missing, failed, timed out or wrote no screenshot."""


class _Timeout(Exception):
    """One Chromium run took longer than its time limit (it has been killed)."""


def find_chromium() -> str | None:
    """Path of a Chromium binary, or None when none is installed.

    ``$MORF_DRAKE_CHROMIUM`` (a path or a command name) wins when set; then
    the names in :data:`CHROMIUM_NAMES` are looked up on ``PATH``.
    """
    override = os.environ.get(CHROMIUM_ENV)
    if override:
        return shutil.which(override)
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path is not None:
            return path
    return None


def _tail(text: str, lines: int = 15) -> str:
    return "\n".join(text.strip().splitlines()[-lines:])


class _Browser:
    """One Chromium process in its own session, spoken to over the DevTools pipe.

    Every read and write waits at most until ``deadline`` (``time.monotonic``),
    then raises ``_Timeout``; a closed pipe raises ``EOFError``.
    """

    def __init__(self, binary: str, args: list[str], log_path: Path, deadline: float):
        self.deadline = deadline
        self.returncode: int | None = None
        self._next_id = 0
        self._buffer = b""
        self._events: list[dict] = []
        to_browser_r, to_browser_w = os.pipe()
        from_browser_r, from_browser_w = os.pipe()
        # Moved above fd 4, so that the dup2 onto 3 and 4 cannot clobber each other.
        child_in = fcntl.fcntl(to_browser_r, fcntl.F_DUPFD_CLOEXEC, 10)
        child_out = fcntl.fcntl(from_browser_w, fcntl.F_DUPFD_CLOEXEC, 10)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._log = open(log_path, "wb")  # noqa: SIM115 (closed in close())
        try:
            # posix_spawnp rather than subprocess: the pipe ends must land on
            # fds 3 and 4, which subprocess can do only with a preexec_fn
            # (unsafe with threads, e.g. a running Meshcat server). Own
            # session, so that a kill ends the whole process group (renderer,
            # GPU process, zygotes).
            self.pid = os.posix_spawnp(
                binary,
                [binary, *args],
                os.environ,
                file_actions=[
                    (os.POSIX_SPAWN_DUP2, child_in, 3),
                    (os.POSIX_SPAWN_DUP2, child_out, 4),
                    (os.POSIX_SPAWN_DUP2, self._log.fileno(), 1),
                    (os.POSIX_SPAWN_DUP2, self._log.fileno(), 2),
                ],
                setsid=True,
            )
        except OSError as exc:
            for fd in (child_in, child_out, to_browser_w, from_browser_r):
                os.close(fd)
            self._log.close()
            raise ChromiumError(f"cannot start Chromium {binary!r}: {exc}") from exc
        os.close(child_in)
        os.close(child_out)
        self._write_fd, self._read_fd = to_browser_w, from_browser_r

    # -- protocol -----------------------------------------------------------
    def _remaining(self) -> float:
        left = self.deadline - time.monotonic()
        if left <= 0:
            raise _Timeout
        return left

    def _receive(self) -> dict:
        while b"\0" not in self._buffer:
            ready, _, _ = select.select([self._read_fd], [], [], self._remaining())
            if not ready:
                raise _Timeout
            chunk = os.read(self._read_fd, 1 << 20)
            if not chunk:
                raise EOFError
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method: str, params: dict | None = None, session: str | None = None) -> dict:
        """Send one command and return its result (events met on the way are kept)."""
        self._next_id += 1
        msg = {"id": self._next_id, "method": method, "params": params or {}}
        if session is not None:
            msg["sessionId"] = session
        data = json.dumps(msg).encode() + b"\0"
        while data:
            _, ready, _ = select.select([], [self._write_fd], [], self._remaining())
            if not ready:
                raise _Timeout
            try:
                data = data[os.write(self._write_fd, data) :]
            except BrokenPipeError:
                raise EOFError from None
        while True:
            reply = self._receive()
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise ChromiumError(f"Chromium refused {method}: {reply['error']}")
                return reply.get("result", {})
            self._events.append(reply)

    def wait_event(self, method: str, session: str) -> dict:
        """The next event ``method`` of ``session`` (kept ones first)."""
        while True:
            for k, event in enumerate(self._events):
                if event.get("method") == method and event.get("sessionId") == session:
                    return self._events.pop(k)
            self._events.append(self._receive())

    # -- process ------------------------------------------------------------
    def _poll(self) -> int | None:
        if self.returncode is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def close(self, grace: float = 5.0) -> None:
        """Close the pipe, wait up to ``grace`` s for an exit, then kill the process group."""
        for fd in (self._write_fd, self._read_fd):
            try:
                os.close(fd)
            except OSError:
                pass
        end = time.monotonic() + grace
        while self._poll() is None and time.monotonic() < end:
            time.sleep(0.02)
        try:
            os.killpg(self.pid, signal.SIGKILL)  # also ends helpers left behind
        except (ProcessLookupError, PermissionError):
            pass
        if self.returncode is None:
            _, status = os.waitpid(self.pid, 0)
            self.returncode = os.waitstatus_to_exitcode(status)
        self._log.close()


def _capture(binary, html_path, png_path, width, height, frames, timeout) -> None:
    """One headless run in a fresh profile.

    Raises ``_Timeout`` (with the log's tail; the run has been killed) or
    :class:`ChromiumError`.
    """
    png_path.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory(
        prefix="morf-drake-chromium-", ignore_cleanup_errors=True
    ) as tmp:
        profile = Path(tmp) / "profile"
        log_path = Path(tmp) / "chromium.log"
        args = [
            *CHROMIUM_FLAGS,
            f"--user-data-dir={profile}",
            f"--window-size={width},{height}",
            "about:blank",
        ]
        browser = _Browser(binary, args, log_path, time.monotonic() + timeout)
        failure = None
        try:
            target = browser.call("Target.createTarget", {"url": "about:blank"})["targetId"]
            session = browser.call("Target.attachToTarget", {"targetId": target, "flatten": True})[
                "sessionId"
            ]
            browser.call("Page.enable", {}, session)
            browser.call(
                "Emulation.setDeviceMetricsOverride",
                {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
                session,
            )
            browser.call(
                "Page.addScriptToEvaluateOnNewDocument", {"source": _TRACK_FETCHES_JS}, session
            )
            nav = browser.call("Page.navigate", {"url": html_path.as_uri()}, session)
            if nav.get("errorText"):
                raise ChromiumError(f"Chromium could not open {html_path}: {nav['errorText']}")
            browser.wait_event("Page.loadEventFired", session)
            ready = browser.call(
                "Runtime.evaluate",
                {
                    "expression": _WAIT_READY_JS.replace("FRAMES", str(frames)),
                    "awaitPromise": True,
                    "returnByValue": True,
                },
                session,
            )
            if "exceptionDetails" in ready:
                raise ChromiumError(f"waiting for {html_path} failed: {ready['exceptionDetails']}")
            shot = browser.call("Page.captureScreenshot", {"format": "png"}, session)
            png_path.write_bytes(base64.b64decode(shot.get("data", "")))
            try:
                browser.call("Browser.close")
            except (EOFError, _Timeout):
                pass  # closing anyway
        except EOFError:
            failure = "closed the DevTools pipe"
        except _Timeout:
            browser.close(grace=0.0)
            raise _Timeout(_tail(log_path.read_text(errors="replace"))) from None
        finally:
            browser.close()
        log = log_path.read_text(errors="replace")
    if failure is not None:
        raise ChromiumError(
            f"Chromium {failure} (exit status {browser.returncode}) rendering {html_path}:\n"
            f"{_tail(log)}"
        )


def screenshot_html(
    html_path: str | Path,
    png_path: str | Path,
    width: int = 800,
    height: int = 600,
    timeout: float = 60.0,
    *,
    frames: int = 3,
    chromium: str | None = None,
    attempts: int = 2,
) -> Path:
    """Render ``html_path`` in headless Chromium and save a ``width``×``height`` PNG.

    The capture is taken once the page has loaded, every ``fetch`` it made
    (and the reading of the response bodies) has settled, and ``frames``
    animation frames have been drawn after that, all in real time: a Meshcat
    replay has then built its whole scene. Resources a page loads after its
    load event by other means than ``fetch`` are not waited for. A fresh
    temporary profile is used for each run and removed afterwards.
    ``chromium`` is the binary (default :func:`find_chromium`).

    A run that exceeds ``timeout`` s is killed (its whole process group) and
    started afresh in a new profile, up to ``attempts`` runs in all; a
    browser that fails is not retried.

    Returns ``png_path``. Raises :class:`ChromiumError` when no Chromium is
    found, when it cannot be started, when it exits (or closes the pipe)
    before the capture, when every attempt runs longer than ``timeout`` s or
    when it delivers no image; ``FileNotFoundError`` when ``html_path`` does
    not exist.
    """
    html_path = Path(html_path).resolve()
    png_path = Path(png_path).resolve()
    if not html_path.is_file():
        raise FileNotFoundError(f"no HTML file at {html_path}")
    width = check_int("width", width, low=1)
    height = check_int("height", height, low=1)
    timeout = check_positive("timeout", timeout)
    frames = check_int("frames", frames, low=1)
    attempts = check_int("attempts", attempts, low=1)
    binary = chromium or find_chromium()
    if binary is None:
        raise ChromiumError(
            "no Chromium found: install chromium-headless-shell or chromium, "
            f"or set {CHROMIUM_ENV} to its path"
        )
    png_path.parent.mkdir(parents=True, exist_ok=True)
    for attempt in range(1, attempts + 1):
        try:
            _capture(binary, html_path, png_path, width, height, frames, timeout)
            break
        except _Timeout as exc:
            if attempt == attempts:
                raise ChromiumError(
                    f"Chromium did not finish within {timeout:g} s rendering {html_path} "
                    f"({attempts} attempt(s)):\n{exc}"
                ) from None
    if not png_path.is_file() or png_path.stat().st_size == 0:
        raise ChromiumError(f"Chromium wrote no screenshot to {png_path}")
    return png_path


__all__ = [
    "CHROMIUM_ENV",
    "CHROMIUM_FLAGS",
    "ChromiumError",
    "find_chromium",
    "screenshot_html",
]
