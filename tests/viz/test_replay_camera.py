"""The CLI's HTML replay frames the robot: it is large and central, also after walking away.

The replay of a 3 s walking run (MORF covers about 1 m) is written as the CLI
writes it, with the camera the run chose, and again with the robot deleted;
the pixels that differ between their screenshots are the robot's.
"""

import warnings

import matplotlib.image as mpimg
import numpy as np
import pytest

from morf_drake.paths import scenarios_dir
from morf_drake.run import run_scenario
from morf_drake.scenario import ScenarioWarning, load_scenario
from morf_drake.viz.browser import find_chromium, screenshot_html

WIDTH, HEIGHT = 400, 300  # enough pixels for the shares tested; rendering cost grows with them


@pytest.fixture(scope="module")
def robot_pixels(tmp_path_factory, missing_tool):
    if find_chromium() is None:
        missing_tool("chromium", "no Chromium installed (apt-get install chromium-headless-shell)")
    folder = tmp_path_factory.mktemp("camera")
    with warnings.catch_warnings():
        # The quickstart's supply steps (10 s, 20 s) come after this 3 s run: expected.
        warnings.simplefilter("ignore", ScenarioWarning)
        scenario = load_scenario(scenarios_dir() / "quickstart.yaml", ["duration=3.0"])
    result = run_scenario(
        scenario, folder / "run", html=folder / "replay.html", meshcat=True, progress=False
    )
    assert result.summary["distance"]["value"] > 0.5  # it did walk away from its start
    meshcat = result.meshcat
    meshcat.Delete("/drake/visualizer/morf")
    empty = folder / "empty.html"
    empty.write_text(meshcat.StaticHtml(), encoding="utf-8")
    images = []
    # A hung Chromium run (seen now and then) is killed after 30 s and retried once.
    for html in (result.html, empty):
        png = screenshot_html(html, html.with_suffix(".png"), WIDTH, HEIGHT, timeout=30.0)
        images.append(np.asarray(mpimg.imread(str(png))[..., :3], dtype=float))
    return np.abs(images[0] - images[1]).max(axis=2) > 0.1


def test_robot_fills_a_good_part_of_the_view(robot_pixels):
    assert robot_pixels.mean() > 0.04, f"robot covers {robot_pixels.mean():.3f} of the image"


def test_robot_is_central_after_walking(robot_pixels):
    rows, cols = np.nonzero(robot_pixels)
    assert abs(rows.mean() / HEIGHT - 0.5) < 0.15 and abs(cols.mean() / WIDTH - 0.5) < 0.15
    h, w = HEIGHT // 10, WIDTH // 10
    centre = robot_pixels[HEIGHT // 2 - h : HEIGHT // 2 + h, WIDTH // 2 - w : WIDTH // 2 + w]
    assert centre.mean() > 0.3
