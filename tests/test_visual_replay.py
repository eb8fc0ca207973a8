"""The Meshcat views: the replay plays in a real browser, and drawing never changes a run."""

import io
import re
import time

import numpy as np
import pytest
from matplotlib.image import imread
from pydrake.geometry import Meshcat, MeshcatParams

from usv_drake import build_fleet, simulate
from usv_drake.palette import LEADER_COLOR, rgb
from usv_drake.systems.visualizer import ROOT, VisualizerOptions

from .browser import Browser, chromium_path


def local_meshcat() -> Meshcat:
    return Meshcat(MeshcatParams(host="localhost", port=0))


def pixels(png: bytes) -> np.ndarray:
    """RGB in 0..255, shape (H, W, 3)."""
    image = imread(io.BytesIO(png))
    return np.rint(image[..., :3] * 255.0)


def leader_pixels(image: np.ndarray) -> np.ndarray:
    """(row, col) of pixels in the leader's hull colour (within lighting tolerance)."""
    target = np.array(rgb(LEADER_COLOR)) * 255.0
    close = np.linalg.norm(image - target, axis=-1) < 45.0
    return np.argwhere(close)


def test_drawing_in_meshcat_leaves_the_run_bit_identical(reference_scenario, reference_result):
    meshcat = local_meshcat()
    drawn = simulate(reference_scenario, meshcat=meshcat, progress=False)
    np.testing.assert_array_equal(drawn.states, reference_result.states)
    assert drawn.escape_steps == reference_result.escape_steps
    for name in reference_scenario.names:
        assert meshcat.HasPath(f"{ROOT}/vessels/{name}/hull")
        assert meshcat.HasPath(f"{ROOT}/trails/{name}/0")
    for k in range(len(reference_scenario.obstacles)):
        assert meshcat.HasPath(f"{ROOT}/obstacles/{k}")
        assert meshcat.HasPath(f"{ROOT}/obstacles/{k}_influence")
    for sender, receiver in (("usv_6", "usv_1"), ("usv_1", "usv_3"), ("usv_4", "usv_5")):
        assert meshcat.HasPath(f"{ROOT}/edges/{sender}_to_{receiver}/head")
    assert meshcat.HasPath(f"{ROOT}/goal/area")


def test_a_fleet_built_without_meshcat_is_refused_for_a_meshcat_run(reference_scenario):
    fleet = build_fleet(reference_scenario)
    with pytest.raises(ValueError, match="built with build_fleet"):
        simulate(reference_scenario, steps=2, fleet=fleet, meshcat=local_meshcat())


def test_detection_discs_and_trails_can_be_turned_off(reference_scenario):
    meshcat = local_meshcat()
    options = VisualizerOptions(detection_discs=False, trails=False)
    fleet = build_fleet(reference_scenario, meshcat=meshcat, visualizer_options=options)
    simulate(reference_scenario, steps=5, fleet=fleet, meshcat=meshcat, progress=False)
    assert meshcat.HasPath(f"{ROOT}/vessels/usv_1/hull")
    assert not meshcat.HasPath(f"{ROOT}/vessels/usv_1/detection")
    assert not meshcat.HasPath(f"{ROOT}/trails/usv_1/0")


@pytest.mark.skipif(
    chromium_path() is None, reason="chromium is not installed (.ci/run installs it)"
)
def test_replay_html_plays_offline_in_headless_chromium(tmp_path, reference_scenario):
    meshcat = local_meshcat()
    simulate(reference_scenario, steps=200, stop_at_goal=False, meshcat=meshcat, progress=False)
    replay = tmp_path / "replay.html"
    replay.write_text(meshcat.StaticHtml())
    html = replay.read_text()
    # Self-contained: three.js is inlined, no script or style is fetched from anywhere.
    assert re.findall(r"<script[^>]*\bsrc=|<link[^>]*stylesheet", html) == []
    assert "three" in html.lower() and len(html) > 1_000_000
    with Browser(width=800, height=800) as browser:
        browser.open(replay)
        time.sleep(1.5)  # let the first frames render
        first = pixels(browser.screenshot())
        time.sleep(1.0)
        second = pixels(browser.screenshot())
    for image in (first, second):
        # Drawn, not blank: plenty of non-background pixels and the leader's hull is there.
        assert np.count_nonzero(np.any(image < 230, axis=-1)) > 2000
        assert len(leader_pixels(image)) > 20
    # The animation moves: pixels changed, and the leader went toward the goal (up-right
    # on screen: columns grow, rows shrink).
    assert np.count_nonzero(np.any(np.abs(first - second) > 30, axis=-1)) > 200
    row_1, col_1 = leader_pixels(first).mean(axis=0)
    row_2, col_2 = leader_pixels(second).mean(axis=0)
    assert col_2 - col_1 > 3 and row_1 - row_2 > 3, (row_1, col_1, row_2, col_2)


@pytest.mark.skipif(
    chromium_path() is None, reason="chromium is not installed (.ci/run installs it)"
)
def test_live_meshcat_waits_for_a_browser_then_runs(tmp_path):
    import subprocess
    import sys

    from .conftest import ROOT, SCENARIOS

    command = [
        sys.executable,
        "-m",
        "usv_drake.cli",
        "run",
        str(SCENARIOS / "paper_reference.yaml"),
    ]
    command += ["--out", str(tmp_path / "live"), "--meshcat", "--steps", "20", "--no-replay"]
    cli = subprocess.Popen(
        command,
        cwd=ROOT,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    try:
        url = re.search(r"open (http://localhost:\d+) in a browser", cli.stdout.readline()).group(1)
        assert "waiting for a browser" in cli.stdout.readline()
        time.sleep(1.0)
        assert cli.poll() is None  # still waiting: nobody has opened the page
        assert not (tmp_path / "live" / "trajectory.csv").exists()
        with Browser() as browser:
            browser.call("Target.createTarget", {"url": url}, session=False)
            assert cli.wait(timeout=120) == 0
        assert "did not arrive within 20 steps" in cli.stdout.read()
        assert (tmp_path / "live" / "trajectory.csv").exists()
    finally:
        if cli.poll() is None:
            cli.kill()
            cli.wait()
