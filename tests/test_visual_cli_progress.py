"""What `usv-drake run` writes for the eye, and the progress bar."""

import io
import re
import time

import pytest

from usv_drake import simulate
from usv_drake.analysis.plots import FIGURES
from usv_drake.cli import main
from usv_drake.progress import ProgressBar, render_bar

from .conftest import SCENARIOS

REFERENCE = SCENARIOS / "paper_reference.yaml"


def test_run_writes_the_replay_and_every_figure_and_says_so(tmp_path, capsys):
    out = tmp_path / "short"
    assert main(["run", str(REFERENCE), "--out", str(out), "--steps", "40"]) == 0
    printed = capsys.readouterr()
    expected = ["replay.html"] + [f"{n}.{e}" for n in FIGURES for e in ("png", "svg")]
    for name in expected:
        assert (out / name).stat().st_size > 1000, name
        assert f"wrote {out / name}" in printed.out
    assert "Meshcat listening" not in printed.err  # the recorder is not announced
    assert "<html" in (out / "replay.html").read_text()[:200].lower()


@pytest.mark.parametrize("rate", ["-1", "nan"])
def test_a_bad_realtime_rate_is_refused_before_anything_is_written(tmp_path, capsys, rate):
    out = tmp_path / "never"
    assert main(["run", str(REFERENCE), "--out", str(out), "--realtime", rate]) == 2
    assert "error: --realtime: must be 0 (flat out) or at least 0.01" in capsys.readouterr().err
    assert not out.exists()


def test_render_bar():
    assert render_bar(0, 10, 0.0, width=10) == "[..........]  0/10 steps  0.0 s"
    assert render_bar(5, 10, 1.25, width=10) == "[#####.....]  5/10 steps  1.2 s"
    assert render_bar(12, 10, 3.0, width=10) == "[##########] 10/10 steps  3.0 s"


class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_progress_bar_waits_then_draws_in_place_and_ends_its_line():
    stream, clock = io.StringIO(), FakeClock()
    bar = ProgressBar(100, stream=stream, enabled=True, delay=2.0, clock=clock)
    clock.now = 1.0
    bar.update(10)
    assert stream.getvalue() == ""  # short runs print nothing
    clock.now = 2.5
    bar.update(40)
    clock.now = 2.55
    bar.update(41)  # too soon to redraw
    clock.now = 3.0
    bar.update(60)
    bar.close()
    drawn = stream.getvalue()
    assert drawn.count("\r") == 2 and drawn.endswith("\n")
    assert " 40/100 steps  2.5 s" in drawn and " 60/100 steps  3.0 s" in drawn


def test_progress_bar_is_off_when_the_stream_is_not_a_terminal():
    stream, clock = io.StringIO(), FakeClock()  # StringIO.isatty() is False
    bar = ProgressBar(10, stream=stream, clock=clock)
    clock.now = 100.0
    bar.update(5)
    bar.close()
    assert not bar.enabled and stream.getvalue() == ""


@pytest.mark.slow
def test_meshcat_no_wait_prints_the_live_url_and_runs_at_once(tmp_path, capsys):
    out = tmp_path / "live"
    argv = ["run", str(REFERENCE), "--out", str(out), "--steps", "5", "--meshcat", "--no-wait"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert re.search(r"^Meshcat: open http://localhost:\d+ in a browser$", printed, re.M)
    assert "waiting for a browser" not in printed
    assert (out / "replay.html").exists()


def test_realtime_rate_paces_the_run(reference_scenario):
    start = time.perf_counter()
    result = simulate(reference_scenario, steps=20, realtime_rate=8.0, progress=False)
    elapsed = time.perf_counter() - start
    assert len(result.t) == 21
    # 2 s of simulated time at 8 times real time; Drake paces the start of each step, so the
    # last step (1.9 s to 2.0 s) begins at 1.9 / 8 s of wall time.
    assert elapsed >= 1.9 / 8.0


@pytest.mark.slow
def test_no_replay_skips_the_recording_but_not_the_figures(tmp_path, capsys):
    out = tmp_path / "quick"
    assert main(["run", str(REFERENCE), "--out", str(out), "--steps", "5", "--no-replay"]) == 0
    assert not (out / "replay.html").exists()
    assert (out / "fig9_trajectories.png").exists()
    assert "replay.html" not in capsys.readouterr().out
