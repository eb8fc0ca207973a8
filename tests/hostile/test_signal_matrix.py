"""Every command stops when told: command × moment × worker pool or none, within 5 s.

Each cell starts a command, waits for a moment of its work that the files show (the
staging folder appears: it is at work; a figure appears in it: it is drawing; its
manifest appears: it is publishing; a run's row appears: a worker is mid-run), sends
SIGTERM, or Ctrl-C as a terminal does (to the whole process group, workers included), and
checks that the command:

- has ended, with every process of its group, within :data:`BOUND` seconds of the signal;
- exits 143 for SIGTERM (or died of it) and 130 for Ctrl-C;
- says so in one line, with no traceback (from itself or any worker);
- left the user's folder as it was: previous results byte-identical, no staging, no
  lock, nothing half-written (a sweep keeps only complete rows; a run stopped while it
  published has either left the previous results or published its complete new ones).

The commands are the small scenario's (a few steps): each cell costs one to two seconds.
"""

import os
import shutil
import signal
import time
from pathlib import Path

import pytest

from .support import changes

#: Seconds within which a stopped command and all its processes must be gone.
BOUND = 5.0

#: What ``$?`` reads for each signal: handled (128 + N), or died of it (``-N``).
STATUS = {
    signal.SIGTERM: (128 + signal.SIGTERM, -signal.SIGTERM),
    signal.SIGINT: (128 + signal.SIGINT,),
}
WORD = {signal.SIGTERM: "terminated", signal.SIGINT: "interrupted"}

MANIFEST = ".usv-drake-files"

#: Sweeps of runs long enough to be caught mid-run (each run a few seconds).
LONG_SWEEP = """\
base: base.yaml
set: [steps=3000, stop_at_goal=false]
grid:
  gains.consensus: [0.1, 0.2, 0.3, 0.4]
"""


def _staging(work: Path, name: str) -> list[Path]:
    return [p for p in work.iterdir() if p.name.startswith(f".{name}.partial-")]


def _wait(running, found, what: str, timeout: float = 60.0) -> None:
    """Polls until ``found()`` is true; fails if the command ended or time ran out."""
    assert _caught(running, found, timeout), f"ended before {what}: {running.finish()}"


#: Runs started to catch a brief moment before the case gives up.
ATTEMPTS = 5


def _caught(running, found, timeout: float = 60.0) -> bool:
    """Polls until ``found()``: true, or false when the command ended first."""
    deadline = time.monotonic() + timeout
    while not found():
        if not running.alive():
            return False
        assert time.monotonic() < deadline, f"no sign of the moment in {timeout} s"
        time.sleep(0.002)
    return True


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _stop(running, which: int, group: bool) -> tuple[int | None, str, float]:
    """Sends the signal; waits until the command and its group are gone (bounded)."""
    sent = time.monotonic()
    if group:
        os.killpg(running.pid, which)  # a terminal's Ctrl-C: every process of the job
    else:
        running.signal(which)
    while (running.alive() or _group_alive(running.pid)) and time.monotonic() < sent + BOUND:
        time.sleep(0.01)
    took = time.monotonic() - sent
    code, err = running.finish()  # kills whatever is left, then reads what it said
    return code, err, took


def _assert_stopped(code, err: str, took: float, which: int) -> None:
    assert took < BOUND, f"still running {took:.1f} s after the signal: {err!r}"
    assert code in STATUS[which], f"exit {code}: {err!r}"
    lines = [line for line in err.splitlines() if line.strip() and not line.startswith("note: ")]
    assert "Traceback" not in err, err
    assert len(lines) == 1 and WORD[which] in lines[0], lines


def _in_staging(sandbox, name: str, pattern: str):
    def found() -> bool:
        return any(any(folder.glob(pattern)) for folder in _staging(sandbox.work, name))

    return found


RUN_MOMENTS = {
    # moment: (what the files show, signal)
    "at_start": (lambda sandbox: lambda: bool(_staging(sandbox.work, "prev")), signal.SIGTERM),
    "while_drawing": (lambda sandbox: _in_staging(sandbox, "prev", "*.png"), signal.SIGTERM),
    "while_drawing_ctrl_c": (lambda sandbox: _in_staging(sandbox, "prev", "*.svg"), signal.SIGINT),
    "while_publishing": (lambda sandbox: _in_staging(sandbox, "prev", MANIFEST), signal.SIGTERM),
}


@pytest.mark.slow
@pytest.mark.parametrize("moment", sorted(RUN_MOMENTS))
def test_a_forced_run_stops_at_every_moment_and_keeps_whole_results(sandbox, moment):
    sign_of, which = RUN_MOMENTS[moment]
    for _ in range(ATTEMPTS):  # publishing lasts milliseconds: a run may finish unseen
        before = sandbox.snapshot()
        running = sandbox.start("run", "base.yaml", "--out", "prev", "--force")
        if _caught(running, sign_of(sandbox)):
            break
        assert running.finish()[0] == 0  # it ran to the end, and is tried again
    else:
        pytest.fail(f"{moment} was not caught in {ATTEMPTS} runs")
    code, err, took = _stop(running, which, group=which == signal.SIGINT)
    _assert_stopped(code, err, took, which)
    changed = changes(before, sandbox.snapshot())
    if moment == "while_publishing" and changed:
        # Published whole before the signal was taken: every file the new manifest lists.
        listed = (sandbox.work / "prev" / MANIFEST).read_text().split()
        assert all((sandbox.work / "prev" / name).is_file() for name in listed)
        assert all(path.startswith("work/prev/") for path in changed), changed
        return
    assert not changed, f"the command touched the user's files: {changed}"


def test_a_run_stops_mid_run(sandbox):
    before = sandbox.snapshot()
    running = sandbox.start(
        "run", "base.yaml", "--out", "res", "--steps", "100000", "--set", "stop_at_goal=false"
    )
    _wait(running, lambda: bool(_staging(sandbox.work, "res")), "its staging")
    time.sleep(0.3)
    _assert_stopped(*_stop(running, signal.SIGINT, group=True), signal.SIGINT)
    sandbox.assert_untouched(before)


def test_compare_stops_while_drawing(sandbox):
    before = sandbox.snapshot()
    running = sandbox.start("compare", "base.yaml", "--law", "traditional", "--out", "cmp")
    _wait(running, _in_staging(sandbox, "cmp", "compare.txt"), "its table")
    _assert_stopped(*_stop(running, signal.SIGTERM, group=False), signal.SIGTERM)
    sandbox.assert_untouched(before)


def _rows_only(sandbox, before, csv_name: str) -> None:
    changed = changes(before, sandbox.snapshot())
    assert set(changed) <= {f"work/{csv_name}"}, changed
    path = sandbox.work / csv_name
    text = path.read_text(encoding="utf-8") if path.exists() else ""
    assert text == "" or text.endswith("\n"), "a row cut short"


SWEEP_CELLS = {
    # cell: (signal, to the group, when)
    "worker_starting_sigterm": (signal.SIGTERM, False, "start"),
    "worker_starting_ctrl_c": (signal.SIGINT, True, "start"),
    "mid_run_ctrl_c": (signal.SIGINT, True, "mid"),
}


@pytest.mark.slow
@pytest.mark.parametrize("cell", sorted(SWEEP_CELLS))
def test_a_sweep_with_a_worker_pool_stops_with_its_workers(sandbox, cell):
    which, group, when = SWEEP_CELLS[cell]
    sandbox.write("long.yaml", LONG_SWEEP)
    before = sandbox.snapshot()
    running = sandbox.start("sweep", "long.yaml", "--out", "s.csv", "--workers", "1")
    _wait(running, lambda: (sandbox.work / ".s.csv.lock").exists(), "its lock")
    time.sleep(0.2 if when == "start" else 4.0)  # importing in the worker, or sailing
    _assert_stopped(*_stop(running, which, group), which)
    _rows_only(sandbox, before, "s.csv")


@pytest.mark.slow
def test_a_dask_sweep_stops_with_its_cluster(sandbox):
    pytest.importorskip("distributed")
    sandbox.write("long.yaml", LONG_SWEEP)
    before = sandbox.snapshot()
    running = sandbox.start(
        "sweep", "long.yaml", "--out", "s.csv", "--workers", "1", "--executor", "dask"
    )
    _wait(running, lambda: (sandbox.work / ".s.csv.lock").exists(), "its lock")
    time.sleep(2.0)
    _assert_stopped(*_stop(running, signal.SIGTERM, group=False), signal.SIGTERM)
    _rows_only(sandbox, before, "s.csv")


BENCH_CELLS = {
    # cell: (workers, signal, to the group)
    "pool_sigterm": ("2", signal.SIGTERM, False),
    "pool_ctrl_c": ("2", signal.SIGINT, True),
    "no_pool_sigterm": ("1", signal.SIGTERM, False),
}


@pytest.mark.slow
@pytest.mark.parametrize("cell", sorted(BENCH_CELLS))
def test_bench_avoidance_stops_with_its_workers(sandbox, cell):
    workers, which, group = BENCH_CELLS[cell]
    sandbox.scenario("long.yaml", replace={"steps: 5": "steps: 3000"})
    before = sandbox.snapshot()
    running = sandbox.start(
        "bench", "avoidance", "--base", "long.yaml", "--runs", "2", "--workers", workers,
        "--laws", "traditional", "--escapes", "none", "--filters", "none", "--out", "av",
    )  # fmt: skip
    _wait(running, lambda: bool(_staging(sandbox.work, "av")), "its staging")
    time.sleep(1.0)  # the workers are at their runs
    _assert_stopped(*_stop(running, which, group), which)
    changed = changes(before, sandbox.snapshot())
    assert set(changed) <= {"work/long.yaml"}, changed


def test_bench_speed_stops_with_its_worker(sandbox):
    before = sandbox.snapshot()
    running = sandbox.start(
        "bench", "speed", "--sizes", "6", "--otter-sizes", "", "--batch", "0", "--steps", "20000"
    )
    time.sleep(2.5)  # its worker process is importing or timing
    _assert_stopped(*_stop(running, signal.SIGTERM, group=False), signal.SIGTERM)
    sandbox.assert_untouched(before)


SHIPPED = Path(__file__).resolve().parents[2] / "scenarios"

#: The other commands that run for more than a second, each a few seconds' work: a
#: plant comparison (two plants in turn), the Otter's fidelity table, a sea-state study, the
#: COLREGs bench with a worker pool and the graphs of every shipped scenario.
LONG_COMMANDS = {
    "compare_plants": (
        "compare-plants", "long.yaml", "--plant", "kinematic", "--plant", "otter",
        "--set", "stop_at_goal=false", "--figure", "cp.png",
    ),
    "fidelity_otter": ("fidelity", "otter"),
    "study_sea_state": (
        "study", "sea-state", "long.yaml", "--hs", "0,0.1,0.2,0.3", "--set", "stop_at_goal=false",
        "--out", "st",
    ),
    "bench_colregs_pool": (
        "bench", "colregs", "--methods", "colregs", "--cases", "1,2", "--runs", "1",
        "--workers", "2", "--out", "bc",
    ),
    "diagrams": ("diagrams", "--scenarios", SHIPPED, "--out", "dg"),
}  # fmt: skip

#: moment: (seconds after the start, signal, to the group): SIGTERM while it reads and
#: checks its input and starts, Ctrl-C (to the whole job) once it is at its work.
LONG_MOMENTS = {
    "at_start_sigterm": (0.3, signal.SIGTERM, False),
    "mid_work_ctrl_c": (2.5, signal.SIGINT, True),
}

#: The graphs of the shipped scenarios take about two seconds in all: mid-work is sooner.
MID_WORK = {"diagrams": 0.8}


@pytest.mark.slow
@pytest.mark.parametrize("moment", sorted(LONG_MOMENTS))
@pytest.mark.parametrize("command", sorted(LONG_COMMANDS))
def test_every_long_command_stops_at_its_start_and_mid_work(sandbox, command, moment):
    if command == "diagrams" and shutil.which("dot") is None:
        pytest.skip("diagrams needs Graphviz's dot")
    delay, which, group = LONG_MOMENTS[moment]
    delay = min(delay, MID_WORK.get(command, delay))
    waves = "environment: {waves: {spectrum: jonswap, hs: 0.3, peak_period: 3.0}}"
    sandbox.scenario("long.yaml", waves, replace={"steps: 5": "steps: 3000"})
    before = sandbox.snapshot()
    running = sandbox.start(*LONG_COMMANDS[command])
    time.sleep(delay)
    assert running.alive(), f"ended within {delay} s, before the moment: {running.finish()}"
    _assert_stopped(*_stop(running, which, group), which)
    sandbox.assert_untouched(before)
