"""A course run's HTML replay shows the course, its zones and the robot (headless Chromium).

The replay of a short run on Paper V's course is written from its Meshcat,
then again after deleting, in turn, the zone markings, the robot and the
course's wall and steps; the pixels that change at each deletion are that
part's. The replay's camera frames the whole course (it does not follow the
robot), so each part must cover a clear share of the image.
"""

import matplotlib.image as mpimg
import numpy as np
import pytest

from morf_drake.robots.course import StepCourse
from morf_drake.run import run_scenario
from morf_drake.scenario import scenario_from_yaml
from morf_drake.viz.browser import find_chromium, screenshot_html

WIDTH, HEIGHT = 400, 300  # enough pixels for the shares tested; rendering cost grows with them
DIFF_THRESHOLD = 0.1
ROBOT_PATH = "/drake/visualizer/morf"


def _rgb(path):
    return np.asarray(mpimg.imread(str(path))[..., :3], dtype=float)


@pytest.fixture(scope="module")
def shots(tmp_path_factory):
    if find_chromium() is None:
        pytest.skip("no Chromium installed (apt-get install chromium-headless-shell)")
    folder = tmp_path_factory.mktemp("course_replay")
    scenario = scenario_from_yaml("duration: 0.3\nenvironments: [{preset: course}]\n")
    result = run_scenario(
        scenario, folder / "run", html=folder / "run.html", meshcat=True, progress=False
    )
    meshcat = result.meshcat
    meshcat.SetProperty("/Grid", "visible", False)
    meshcat.SetProperty("/Axes", "visible", False)
    course = StepCourse()
    marks = [f"{k}" for k in range(4)] + [
        f"{end}_{part}" for end in ("start", "end") for part in ("left", "right", "bar")
    ]
    zones = [
        f"/drake/visualizer/course_zone_{name}_{mark}"
        for name in course.zones
        for mark in marks
        if meshcat.HasPath(f"/drake/visualizer/course_zone_{name}_{mark}")
    ]
    solids = ["/drake/visualizer/course_wall_visual"] + [
        f"/drake/visualizer/course_step{k}_visual" for k in range(course.step_count)
    ]
    assert zones and all(meshcat.HasPath(p) for p in [*solids, ROBOT_PATH])
    pages = []
    for name, delete in (
        ("all", []),
        ("no_zones", zones),
        ("no_robot", [ROBOT_PATH]),
        ("no_course", solids),
    ):
        for path in delete:
            meshcat.Delete(path)
        page = folder / f"{name}.html"
        page.write_text(meshcat.StaticHtml(), encoding="utf-8")
        pages.append(page)
    return [
        _rgb(screenshot_html(p, p.with_suffix(".png"), WIDTH, HEIGHT, timeout=60.0)) for p in pages
    ]


def _changed(a, b):
    return np.abs(a - b).max(axis=2) > DIFF_THRESHOLD


@pytest.mark.slow
def test_course_zones_and_robot_are_in_view(shots):
    full, no_zones, no_robot, no_course = shots
    zones, robot, course = (
        _changed(full, no_zones),
        _changed(no_zones, no_robot),
        _changed(no_robot, no_course),
    )
    # Each part is drawn, inside the frame (not cut at the borders).
    for name, mask, least in (
        ("zones", zones, 0.003),
        ("robot", robot, 0.002),
        ("course", course, 0.01),
    ):
        assert mask.mean() > least, f"{name}: only {mask.mean():.4f} of the pixels"
        rows, cols = np.nonzero(mask)
        inside = (rows > 2) & (rows < HEIGHT - 3) & (cols > 2) & (cols < WIDTH - 3)
        assert inside.mean() > 0.95, f"{name}: {inside.mean():.3f} inside the image"
    # The robot at the start is left of the steps at the far end.
    assert np.nonzero(robot)[1].mean() < np.nonzero(course)[1].max()
