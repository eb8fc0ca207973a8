"""Signals to a running ``usv-drake``: Ctrl-C (SIGINT), SIGTERM (what ``timeout``, CI
cancellation and ``docker stop`` send) and kill -9.

A run is signalled once it is at work: once something new appears beside its destination.
Ctrl-C and SIGTERM of a plain run go to the real console script (a fresh interpreter, as a
user's shell starts it); the other cases go to a child of the fork server, which runs the
same entry point with the same signal dispositions, for a second less of CPU each.
"""

import signal
import time

import pytest

from .support import RUN, changes

#: A run long enough to be signalled in the middle: 100 000 steps of the three vessels.
LONG_RUN = ("--steps", "100000", "--set", "stop_at_goal=false", "--no-replay")

#: A sweep of four long runs (3000 steps each).
LONG_SWEEP = """\
base: base.yaml
set: [steps=3000, stop_at_goal=false]
grid:
  gains.consensus: [0.1, 0.2, 0.3, 0.4]
"""


def signalled(sandbox, running, which: int) -> tuple[int, str]:
    """Signals a command at work and waits for its answer; returns (exit status, stderr)."""
    sandbox.wait_for_entry(running, sandbox.work)
    time.sleep(0.3)  # into the work
    running.signal(which)
    return running.finish()


#: What a shell reports for a process ended by SIGTERM: it handled the signal and exited
#: 128 + 15, or it died of it (``Popen`` says -15); both read 143 in ``$?``.
TERMINATED = (128 + signal.SIGTERM, -signal.SIGTERM)


def one_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, f"not one line: {lines}"
    assert "Traceback" not in err
    return lines[0]


def test_ctrl_c_during_a_run_leaves_nothing_behind(sandbox):
    before = sandbox.snapshot()
    process = sandbox.start("run", "base.yaml", "--out", "res", *LONG_RUN, real=True)
    code, err = signalled(sandbox, process, signal.SIGINT)
    assert code == 130, err
    assert "interrupted" in one_line(err)
    sandbox.assert_untouched(before)


def test_ctrl_c_during_a_forced_run_keeps_the_previous_results(sandbox):
    before = sandbox.snapshot()
    process = sandbox.start("run", "base.yaml", "--out", "prev", "--force", *LONG_RUN)
    code, err = signalled(sandbox, process, signal.SIGINT)
    assert code == 130, err
    assert "interrupted" in one_line(err)
    sandbox.assert_untouched(before)


def test_sigterm_during_a_run_says_so_and_leaves_nothing_behind(sandbox):
    before = sandbox.snapshot()
    process = sandbox.start("run", "base.yaml", "--out", "res", *LONG_RUN, real=True)
    code, err = signalled(sandbox, process, signal.SIGTERM)
    assert code in TERMINATED, err
    assert "terminated" in one_line(err)
    sandbox.assert_untouched(before)


def test_sigterm_during_a_forced_run_keeps_the_previous_results(sandbox):
    before = sandbox.snapshot()
    process = sandbox.start("run", "base.yaml", "--out", "prev", "--force", *LONG_RUN)
    code, err = signalled(sandbox, process, signal.SIGTERM)
    assert code in TERMINATED, err
    one_line(err)
    sandbox.assert_untouched(before)


@pytest.mark.slow
def test_the_leftovers_of_a_killed_run_are_cleaned_up_by_the_next(sandbox):
    before = sandbox.snapshot()
    process = sandbox.start("run", "base.yaml", "--out", "res", *LONG_RUN)
    code, _ = signalled(sandbox, process, signal.SIGKILL)
    assert code == -signal.SIGKILL
    again = sandbox.cli("run", "base.yaml", "--out", "res", "--no-replay", budget=RUN)
    assert again.code == 0, again.describe()
    left = {path for path in changes(before, sandbox.snapshot()) if not path.startswith("work/res")}
    assert not left, f"left beside the results: {left}"


def test_ctrl_c_during_a_sweep_keeps_only_finished_rows(sandbox):
    sandbox.write("long.yaml", LONG_SWEEP)
    before = sandbox.snapshot()
    process = sandbox.start("sweep", "long.yaml", "--out", "s.csv", "--workers", "1")
    code, err = signalled(sandbox, process, signal.SIGINT)
    assert code == 130, err
    assert "interrupted" in one_line(err)
    assert set(sandbox.changes_since(before)) <= {"work/s.csv"}
    text = (
        (sandbox.work / "s.csv").read_text(encoding="utf-8")
        if (sandbox.work / "s.csv").exists()
        else ""
    )
    assert text == "" or text.endswith("\n"), "a row cut short"


def test_sigterm_during_a_sweep_says_so_in_one_line(sandbox):
    sandbox.write("long.yaml", LONG_SWEEP)
    before = sandbox.snapshot()
    process = sandbox.start("sweep", "long.yaml", "--out", "s.csv", "--workers", "1")
    code, err = signalled(sandbox, process, signal.SIGTERM)
    assert code in TERMINATED, err
    assert "terminated" in one_line(err)
    assert set(sandbox.changes_since(before)) <= {"work/s.csv"}
