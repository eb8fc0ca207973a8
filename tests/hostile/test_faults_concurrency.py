"""Two commands at once into one destination: the second must not silently replace the first.

Both are started together as children; each takes a second or more to simulate and draw,
so both are past their start before either writes its results.
"""

import json

import pytest

from .support import assert_answered, assert_done, assert_refused


def run_together(sandbox, *commands):
    """Starts every command at once; returns their outcomes in the same order."""
    running = [sandbox.start(*command) for command in commands]
    return [process.child.wait() for process in running]


def winner_and_loser(outcomes):
    """The one that finished (exit 0) and the one refused (exit 2)."""
    for outcome in outcomes:
        assert_answered(outcome)
    codes = sorted(outcome.code for outcome in outcomes)
    assert codes == [0, 2], "\n".join(outcome.describe() for outcome in outcomes)
    winner = next(outcome for outcome in outcomes if outcome.code == 0)
    loser = next(outcome for outcome in outcomes if outcome.code == 2)
    return winner, loser


def steps_written(folder) -> int:
    return json.loads((folder / "metrics.json").read_text(encoding="utf-8"))["steps"]


def test_two_runs_into_one_new_folder_do_not_both_succeed(sandbox):
    first = ("run", "base.yaml", "--out", "res", "--no-replay", "--steps", "4")
    second = ("run", "base.yaml", "--out", "res", "--no-replay", "--steps", "5")
    winner, loser = winner_and_loser(run_together(sandbox, first, second))
    assert_refused(loser, "res")
    assert steps_written(sandbox.work / "res") == int(winner.argv[-1])


def test_two_sweeps_into_one_csv_do_not_both_run(sandbox):
    command = ("sweep", "sweep.yaml", "--out", "s.csv", "--workers", "1")
    _, loser = winner_and_loser(run_together(sandbox, command, command))
    assert_refused(loser, "s.csv")


@pytest.mark.slow
def test_two_runs_into_two_folders_both_succeed(sandbox):
    before = sandbox.snapshot()
    first = ("run", "base.yaml", "--out", "one", "--no-replay", "--steps", "4")
    second = ("run", "base.yaml", "--out", "two", "--no-replay", "--steps", "5")
    for outcome in run_together(sandbox, first, second):
        assert_done(outcome)
    assert steps_written(sandbox.work / "one") == 4 and steps_written(sandbox.work / "two") == 5
    created = {path.split("/")[1] for path in sandbox.changes_since(before)}
    assert created == {"one", "two"}
