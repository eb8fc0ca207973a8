"""Files the program creates are created safely: never through a link someone planted at
a name it uses, and with names that stay legal for any legal destination name."""

import os

import pytest

from .support import QUICK, RUN, assert_done, assert_refused

#: The longest name most file systems take (bytes).
NAME_MAX = 255


def test_a_link_planted_at_the_lock_is_not_followed(sandbox):
    victim = sandbox.elsewhere / "victim"
    os.symlink(victim, sandbox.work / ".res.lock")
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "res", budget=QUICK)
    assert_refused(outcome, "--out", "res", "link")
    assert not victim.exists(), "the lock was opened through the link"
    sandbox.assert_untouched(before)


def test_a_link_planted_at_a_sweeps_lock_is_not_followed(sandbox):
    victim = sandbox.elsewhere / "victim"
    os.symlink(victim, sandbox.work / ".s.csv.lock")
    outcome = sandbox.cli("sweep", "sweep.yaml", "--out", "s.csv", budget=QUICK)
    assert_refused(outcome, "--out", "link")
    assert not victim.exists()


@pytest.mark.slow
def test_a_destination_named_as_long_as_the_file_system_allows_is_written(sandbox):
    name = "r" * (NAME_MAX - 5)  # legal; its hidden staging and lock names would not be
    outcome = sandbox.cli("run", "base.yaml", "--out", name, "--no-replay", budget=RUN)
    assert_done(outcome)
    assert (sandbox.work / name / "metrics.json").is_file()
    left = [p.name for p in sandbox.work.iterdir() if p.name.startswith(".")]
    assert not left, left


def test_a_sweep_csv_named_as_long_as_allowed_is_written(sandbox):
    name = "s" * (NAME_MAX - 4) + ".csv"  # its lock's name would be 261 bytes
    outcome = sandbox.cli("sweep", "sweep.yaml", "--out", name, "--workers", "1", budget=RUN)
    assert_done(outcome)
    assert (sandbox.work / name).read_text().count("\n") == 3
    left = [p.name for p in sandbox.work.iterdir() if p.name.startswith(".")]
    assert not left, left
