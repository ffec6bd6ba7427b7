"""A scenario's HTML replay renders the robot in headless Chromium (software WebGL, offline).

The same replay is written twice from one Meshcat: as recorded, and after the
robot's subtree is deleted. Both are screenshotted; the pixels that differ are
the robot's. The camera looks at the origin, where MORF starts, so those
pixels must be many and sit in the middle of the image.
"""

import re
import stat
import sys
import time
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from morf_drake.paths import scenarios_dir
from morf_drake.run import run_scenario
from morf_drake.scenario import load_scenario
from morf_drake.viz.browser import ChromiumError, find_chromium, screenshot_html

WIDTH, HEIGHT = 400, 300  # enough pixels for the shares tested; rendering cost grows with them
#: A pixel belongs to the robot when some channel differs by more than this (of 1).
DIFF_THRESHOLD = 0.1
ROBOT_PATH = "/drake/visualizer/morf"


def _rgb(path):
    image = mpimg.imread(str(path))
    assert image.shape[:2] == (HEIGHT, WIDTH), image.shape
    return np.asarray(image[..., :3], dtype=float)


def _working_chromium(folder, missing_tool):
    """The installed Chromium, checked on a plain page.

    Skips only when no Chromium binary is installed. An installed Chromium
    that cannot start or render (a bad flag, an unusable profile, a crash) is
    a failure: the replay check must not quietly turn into a skip.
    """
    binary = find_chromium()
    if binary is None:
        missing_tool(
            "chromium",
            "no Chromium installed (apt-get install chromium-headless-shell or chromium); "
            "the HTML replay was not rendered",
        )
    page = folder / "probe.html"
    page.write_text(
        "<html><body style='margin:0;background:rgb(0,128,255)'></body></html>",
        encoding="utf-8",
    )
    try:
        png = screenshot_html(page, folder / "probe.png", WIDTH, HEIGHT, timeout=60.0)
    except ChromiumError as exc:
        pytest.fail(f"Chromium at {binary} is installed but cannot render a plain page: {exc}")
    colour = _rgb(png)[HEIGHT // 2, WIDTH // 2]
    np.testing.assert_allclose(colour, [0.0, 128 / 255, 1.0], atol=2 / 255)
    return binary


@pytest.fixture(scope="module")
def chromium(tmp_path_factory, missing_tool):
    return _working_chromium(tmp_path_factory.mktemp("probe"), missing_tool)


@pytest.fixture(scope="module")
def replays(tmp_path_factory):
    """The HTML replay of a 0.5 s MORF scenario run, and the same page without the robot.

    The run goes through ``run_scenario`` (what ``morf-drake run --html`` does);
    its Meshcat then writes the page again with the camera on the robot, and
    once more after the robot's subtree is deleted.
    """
    folder = tmp_path_factory.mktemp("replay")
    scenario = load_scenario(scenarios_dir() / "morf_open_loop.yaml", ["duration=0.5"])
    result = run_scenario(
        scenario, folder / "run", html=folder / "cli.html", meshcat=True, progress=False
    )
    assert result.html.stat().st_size > 100_000
    meshcat = result.meshcat
    meshcat.SetProperty("/Grid", "visible", False)
    meshcat.SetProperty("/Axes", "visible", False)
    # three.js frame (y up): 0.35 m to the side, 0.35 m up, 0.5 m back from
    # the origin the camera orbits, where MORF starts.
    meshcat.SetProperty("/Cameras/default/rotated/<object>", "position", [0.35, 0.35, 0.5])
    with_robot = folder / "morf.html"
    with_robot.write_text(meshcat.StaticHtml(), encoding="utf-8")
    assert meshcat.HasPath(ROBOT_PATH)
    meshcat.Delete(ROBOT_PATH)
    assert not meshcat.HasPath(ROBOT_PATH)
    without_robot = folder / "no_robot.html"
    without_robot.write_text(meshcat.StaticHtml(), encoding="utf-8")
    return with_robot, without_robot


@pytest.fixture(scope="module")
def screenshots(chromium, replays):
    out = []
    for html in replays:
        png = screenshot_html(
            html, html.with_suffix(".png"), WIDTH, HEIGHT, timeout=30.0, chromium=chromium
        )
        out.append(_rgb(png))
    return out


def test_capture_waits_for_the_page_fetches(chromium, tmp_path):
    # Like a Meshcat replay, the page builds its content from fetched data:
    # URLs after it has loaded: here 2000 fetches one after the other (longer
    # than a few animation frames), then the colour changes.
    page = tmp_path / "fetches.html"
    page.write_text(
        "<html><body style='margin:0;background:rgb(0,0,255)'><script>"
        "const step = (n) => n === 0"
        " ? (document.body.style.background = 'rgb(255,0,0)')"
        " : fetch('data:application/octet-stream;base64,AAEC')"
        "     .then((r) => r.arrayBuffer()).then(() => step(n - 1));"
        "step(2000);"
        "</script></body></html>",
        encoding="utf-8",
    )
    png = screenshot_html(page, tmp_path / "fetches.png", WIDTH, HEIGHT, chromium=chromium)
    np.testing.assert_allclose(_rgb(png)[HEIGHT // 2, WIDTH // 2], [1.0, 0.0, 0.0], atol=2 / 255)


def test_replay_is_self_contained(replays):
    text = replays[0].read_text(encoding="utf-8")
    # No external scripts or styles: three.js and the scene are inside the page
    # (the screenshots are also taken with every host lookup failing).
    assert not re.search(r"<script[^>]*\bsrc\s*=", text, re.IGNORECASE)
    assert not re.search(r"<link[^>]*\bhref\s*=\s*[\"']?https?:", text, re.IGNORECASE)
    assert "THREE" in text or "three" in text


def test_scene_without_robot_still_renders(screenshots):
    _, background = screenshots
    # WebGL drew the ground and the sky (two clearly different colours),
    # so an empty robot region below is not a blank page.
    sky = background[: HEIGHT // 10, : WIDTH // 2].mean(axis=(0, 1))
    ground = background[-HEIGHT // 4 :].mean(axis=(0, 1))
    assert np.abs(sky - ground).max() > 0.05, (sky, ground)


def test_robot_pixels_are_drawn_in_the_middle(screenshots):
    with_robot, background = screenshots
    robot = np.abs(with_robot - background).max(axis=2) > DIFF_THRESHOLD
    fraction = robot.mean()
    # MORF (≈0.35 m long, seen from ≈0.7 m) covers about 5 % of the image.
    assert fraction > 0.02, f"only {fraction:.4f} of the pixels show the robot"
    rows, cols = np.nonzero(robot)
    central = (
        (rows > 0.15 * HEIGHT)
        & (rows < 0.85 * HEIGHT)
        & (cols > 0.15 * WIDTH)
        & (cols < 0.85 * WIDTH)
    )
    assert central.mean() > 0.95, f"{central.mean():.3f} of the robot pixels are central"
    # The image centre (the orbit target) is on or right next to the robot.
    h, w = HEIGHT // 10, WIDTH // 10
    centre = robot[HEIGHT // 2 - h : HEIGHT // 2 + h, WIDTH // 2 - w : WIDTH // 2 + w]
    assert centre.mean() > 0.3, f"robot covers {centre.mean():.3f} of the centre"


def _fake_browser(tmp_path, body):
    script = tmp_path / "fake-chromium"
    script.write_text(f"#!/bin/sh\n{body}\n", encoding="utf-8")
    script.chmod(script.stat().st_mode | stat.S_IXUSR)
    page = tmp_path / "page.html"
    page.write_text("<html></html>", encoding="utf-8")
    return str(script), page


#: A stand-in for Chromium that speaks just enough of the DevTools protocol on
#: fds 3/4 to deliver a "screenshot" (the bytes b"png"); it first runs HANG.
_FAKE_DEVTOOLS = """\
import base64, json, os, sys, time
HANG
replies = {
    "Target.createTarget": {"targetId": "T"},
    "Target.attachToTarget": {"sessionId": "S"},
    "Runtime.evaluate": {"result": {"type": "boolean", "value": True}},
    "Page.captureScreenshot": {"data": base64.b64encode(b"png").decode()},
}
buf = b""
while True:
    chunk = os.read(3, 65536)
    if not chunk:
        sys.exit(0)
    buf += chunk
    while b"\\0" in buf:
        raw, buf = buf.split(b"\\0", 1)
        msg = json.loads(raw)
        out = [{"id": msg["id"], "result": replies.get(msg["method"], {})}]
        if msg["method"] == "Page.navigate":
            out.append({"method": "Page.loadEventFired", "sessionId": "S", "params": {}})
        for m in out:
            os.write(4, json.dumps(m).encode() + b"\\0")
        if msg["method"] == "Browser.close":
            sys.exit(0)
"""


def _fake_devtools_browser(tmp_path, hang=""):
    script = tmp_path / "fake-devtools.py"
    script.write_text(_FAKE_DEVTOOLS.replace("HANG", hang), encoding="utf-8")
    return _fake_browser(tmp_path, f'exec "{sys.executable}" "{script}" "$@"')


def test_fake_devtools_browser_delivers_its_image(tmp_path):
    binary, page = _fake_devtools_browser(tmp_path)
    png = screenshot_html(page, tmp_path / "x.png", timeout=20, chromium=binary)
    assert png.read_bytes() == b"png"


def test_screenshot_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        screenshot_html(tmp_path / "missing.html", tmp_path / "x.png", chromium="/bin/true")
    binary, page = _fake_browser(tmp_path, "echo broken >&2; exit 3")
    with pytest.raises(ChromiumError, match=r"(?s)exit status 3\).*broken"):
        screenshot_html(page, tmp_path / "x.png", chromium=binary)
    binary, page = _fake_browser(tmp_path, "exit 0")
    with pytest.raises(ChromiumError, match="closed the DevTools pipe"):
        screenshot_html(page, tmp_path / "x.png", chromium=binary)
    binary, page = _fake_browser(tmp_path, "sleep 30")
    with pytest.raises(ChromiumError, match="within 0.5 s"):
        screenshot_html(page, tmp_path / "x.png", timeout=0.5, chromium=binary)
    with pytest.raises(ChromiumError, match="cannot start"):
        screenshot_html(page, tmp_path / "x.png", chromium=str(tmp_path / "no-such-browser"))
    with pytest.raises(ValueError, match="width"):
        screenshot_html(page, tmp_path / "x.png", width=0, chromium=binary)
    with pytest.raises(ValueError, match="frames"):
        screenshot_html(page, tmp_path / "x.png", frames=0, chromium=binary)


def _running(pid, wait=2.0):
    """Whether process ``pid`` still runs (a zombie does not) after up to ``wait`` s."""
    end = time.monotonic() + wait
    while True:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except FileNotFoundError:
            return False
        if state in ("Z", "X"):
            return False
        if time.monotonic() > end:
            return True
        time.sleep(0.05)


def test_a_hung_run_is_killed_with_its_children_and_retried_once(tmp_path):
    # The first run starts a child and hangs (both are killed); the second
    # delivers the image.
    marker = tmp_path / "ran-once"
    child_pid = tmp_path / "child.pid"
    hang = (
        "import subprocess\n"
        f"if not os.path.exists({str(marker)!r}):\n"
        f"    open({str(marker)!r}, 'w').close()\n"
        "    child = subprocess.Popen(['sleep', '60'])\n"
        f"    open({str(child_pid)!r}, 'w').write(str(child.pid))\n"
        "    time.sleep(60)\n"
    )
    binary, page = _fake_devtools_browser(tmp_path, hang)
    png = tmp_path / "x.png"
    # 1 s: the fake browser is a small Python script, started in well under that.
    assert screenshot_html(page, png, timeout=1.0, chromium=binary) == png.resolve()
    assert png.read_bytes() == b"png"
    # The hung run's child was killed with it (gone, or a zombie left to init).
    assert not _running(int(child_pid.read_text()))
    marker.unlink()
    with pytest.raises(ChromiumError, match=r"within 1 s .*\(1 attempt"):
        screenshot_html(page, png, timeout=1.0, chromium=binary, attempts=1)


def test_an_installed_chromium_that_cannot_launch_fails_the_check(
    tmp_path, monkeypatch, missing_tool
):
    binary, _ = _fake_browser(tmp_path, "echo 'cannot use profile' >&2; exit 21")
    monkeypatch.setenv("MORF_DRAKE_CHROMIUM", binary)
    # Caught as BaseException: a skip must not escape and mark this test skipped.
    with pytest.raises(BaseException) as info:
        _working_chromium(tmp_path, missing_tool)
    assert info.type is pytest.fail.Exception, info.type
    assert "cannot use profile" in str(info.value)
    monkeypatch.setenv("MORF_DRAKE_CHROMIUM", str(tmp_path / "no-such-browser"))
    monkeypatch.delenv("MORF_DRAKE_REQUIRE_TOOLS", raising=False)
    with pytest.raises(pytest.skip.Exception, match="no Chromium installed"):
        _working_chromium(tmp_path, missing_tool)
    # Where CI installed Chromium (.ci/run sets the variable), a missing one fails.
    monkeypatch.setenv("MORF_DRAKE_REQUIRE_TOOLS", "graphviz,chromium")
    with pytest.raises(BaseException) as info:
        _working_chromium(tmp_path, missing_tool)
    assert info.type is pytest.fail.Exception, info.type
    assert "requires chromium" in str(info.value)


def test_find_chromium_override(monkeypatch, tmp_path):
    monkeypatch.setenv("MORF_DRAKE_CHROMIUM", str(tmp_path / "no-such-browser"))
    assert find_chromium() is None
    binary, _ = _fake_browser(tmp_path, "exit 0")
    monkeypatch.setenv("MORF_DRAKE_CHROMIUM", binary)
    assert find_chromium() == binary
