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


@pytest.mark.slow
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


@pytest.mark.slow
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
    command += ["--out", str(tmp_path / "live"), "--meshcat", "--steps", "30", "--no-replay"]
    command += ["--realtime", "1"]  # 3 s of simulated time, for the clock to be read live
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
        with Browser(width=1000, height=760) as browser:
            browser.open_page(url)  # the live page: Meshcat's view framed, legend, clock
            # It stops waiting as soon as the page connects, and says so.
            assert cli.stdout.readline() == "a browser is connected: running\n"
            glyphs = _evaluate(
                browser,
                "[...document.querySelectorAll('#usv-legend li')].map(e => e.dataset.glyph)",
            )
            assert {"hull", "detection", "link", "trail", "obstacle", "influence", "goal"} <= set(
                glyphs
            )
            times = []
            while cli.poll() is None and len(times) < 200:
                shown = _evaluate(browser, "document.getElementById('usv-clock').textContent")
                times.append(float(re.match(r"t = (\d+\.\d) s", shown).group(1)))
                time.sleep(0.1)
            # The clock ran with the simulation, live.
            assert max(times) > 0.5 and times == sorted(times), times
            assert cli.wait(timeout=120) == 0
        assert "did not arrive within 30 steps" in cli.stdout.read()
        assert (tmp_path / "live" / "trajectory.csv").exists()
    finally:
        if cli.poll() is None:
            cli.kill()
            cli.wait()


def test_grid_spacing_is_round_and_about_ten_cells():
    from usv_drake.systems.view_guides import grid_over, grid_spacing

    assert [grid_spacing(e) for e in (9.0, 20.0, 26.0, 45.0, 120.0, 0.7)] == [
        1.0,
        2.0,
        5.0,
        5.0,
        20.0,
        0.1,
    ]
    grid = grid_over(np.array([-3.2, -1.0]), np.array([21.0, 14.0]))
    assert grid.spacing == 5.0 and grid.low == (-5.0, -5.0) and grid.high == (25.0, 15.0)
    starts, ends = grid.segments(0.0)
    assert starts.shape == (3, 7 + 5)  # x = -5 … 25 and y = -5 … 15


def test_replay_html_carries_a_legend_of_every_glyph_a_clock_and_controls(reference_scenario):
    meshcat = local_meshcat()
    fleet = build_fleet(reference_scenario, meshcat=meshcat)
    simulate(reference_scenario, steps=20, fleet=fleet, meshcat=meshcat, progress=False)
    page = fleet.visualizer.replay_html()
    assert page.index('id="usv-overlay"') > page.index("new MeshCat.Viewer")
    glyphs = re.findall(r'data-glyph="(\w+)"', page)
    assert set(glyphs) == {
        "hull",
        "detection",
        "link",
        "trail",
        "obstacle",
        "influence",
        "goal",
        "grid",
    }
    assert glyphs.count("hull") == 6 and "usv_6 (leader)" in page
    for element in ("usv-clock", "usv-scale-bar", "usv-play", "usv-scrub", "usv-speed"):
        assert f'id="{element}"' in page
    assert 'max="2"' in page  # the scrubber spans the 20 steps recorded (2 s)
    assert meshcat.HasPath(f"{ROOT}/grid")


def _evaluate(browser, expression):
    reply = browser.call("Runtime.evaluate", {"expression": expression, "returnByValue": True})
    return reply["result"].get("value")


@pytest.mark.skipif(
    chromium_path() is None, reason="chromium is not installed (.ci/run installs it)"
)
def test_replay_shows_grid_clock_legend_and_controls_in_headless_chromium(
    tmp_path, reference_scenario
):
    from usv_drake.systems.view_guides import GRID_COLOR

    meshcat = local_meshcat()
    fleet = build_fleet(reference_scenario, meshcat=meshcat)
    simulate(
        reference_scenario,
        steps=200,
        stop_at_goal=False,
        fleet=fleet,
        meshcat=meshcat,
        progress=False,
    )
    replay = tmp_path / "replay.html"
    replay.write_text(fleet.visualizer.replay_html())
    with Browser(width=1000, height=800) as browser:
        browser.open(replay)
        time.sleep(1.5)
        first = float(_evaluate(browser, "document.getElementById('usv-clock').dataset.time"))
        time.sleep(1.0)
        shown = _evaluate(
            browser,
            "JSON.stringify({clock: document.getElementById('usv-clock').textContent,"
            " time: document.getElementById('usv-clock').dataset.time,"
            " grid: document.getElementById('usv-grid-label').textContent,"
            " metres: document.getElementById('usv-scale-bar').dataset.metres,"
            " pixels: document.getElementById('usv-scale-bar').dataset.pixels,"
            " legend: [...document.querySelectorAll('#usv-legend li')].map("
            "   e => [e.dataset.glyph, e.textContent]),"
            " boxes: ['usv-clock', 'usv-legend', 'usv-play', 'usv-scrub', 'usv-speed'].map("
            "   id => { const r = document.getElementById(id).getBoundingClientRect();"
            "           return [r.left, r.top, r.right, r.bottom]; })})",
        )
        image = pixels(browser.screenshot())
        # The controls work: pause stops the clock, the scrubber moves it, speed scales it.
        _evaluate(browser, "document.getElementById('usv-play').click()")
        assert _evaluate(browser, "viewer.animator.playing") is False
        _evaluate(
            browser,
            "const s = document.getElementById('usv-scrub'); s.value = '12.5';"
            " s.dispatchEvent(new Event('input'));",
        )
        time.sleep(0.3)
        assert _evaluate(browser, "document.getElementById('usv-clock').textContent") == (
            "t = 12.5 s"
        )
        _evaluate(
            browser,
            "const p = document.getElementById('usv-speed'); p.value = '4';"
            " p.dispatchEvent(new Event('change'));",
        )
        assert _evaluate(browser, "viewer.animator.mixer.timeScale") == 4
    import json

    shown = json.loads(shown)
    # The clock runs with the animation.
    assert re.fullmatch(r"t = \d+\.\d s", shown["clock"])
    assert float(shown["time"]) > first + 0.5
    # The legend names every glyph.
    glyphs = dict(shown["legend"])
    assert glyphs["hull"].startswith("usv_") and "usv_6 (leader)" in [t for _, t in shown["legend"]]
    for glyph in ("detection", "link", "trail", "obstacle", "influence", "goal"):
        assert glyph in glyphs
    assert shown["grid"] == "grid: 5 m squares"
    # Everything is on screen, without opening a panel.
    for left, top, right, bottom in shown["boxes"]:
        assert 0 <= left < right <= 1000 and 0 <= top < bottom <= 800
    # The screenshot shows them: the clock's and the legend's boxes hold dark text.
    for left, top, right, bottom in shown["boxes"][:2]:
        region = image[int(top) : int(bottom), int(left) : int(right)]
        assert np.count_nonzero(np.all(region < 80, axis=-1)) > 30
    # The grid is drawn, and its lines are one spacing apart as the scale bar measures it.
    spacing_px = float(shown["pixels"]) / (float(shown["metres"]) / 5.0)
    # A grid line is the grid's blue-grey, however faint its antialiasing leaves it: a
    # light pixel bluer than it is red (the background is white, the discs neutral grey).
    red, _, blue = rgb(GRID_COLOR)
    assert blue - red > 0.05
    legend_left = shown["boxes"][1][0]
    row = image[400, : int(legend_left) - 5]
    columns = np.flatnonzero((row[:, 0] > 170) & (row[:, 2] - row[:, 0] >= 5))
    assert len(columns) >= 3, columns
    centres = [c for k, c in enumerate(columns) if k == 0 or c - columns[k - 1] > 2]
    gaps = np.diff(centres)
    gaps = gaps[gaps > spacing_px / 2]  # a hull or a disc over a line may hide one
    assert len(gaps) >= 2
    np.testing.assert_allclose(gaps, spacing_px, atol=2.0)
