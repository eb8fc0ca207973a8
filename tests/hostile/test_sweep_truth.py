"""Every number a sweep reports is true: one spelling per axis, one section per key, a
status that says when runs failed, and a forced sweep that loses nothing when stopped."""

import signal
import time

import pytest

from .support import QUICK, RUN, assert_refused
from .test_signal_matrix import LONG_SWEEP, _stop

DUPLICATE_AXES = {
    "leading_zero_index": (
        "grid:\n  vessels[0].pose: [[0.0, 0.0, 0.0]]\n  vessels[00].pose: [[0.0, 0.5, 0.0]]\n",
        "vessels[00].pose",
    ),
    "trailing_space": ('grid:\n  gains.goal: [0.2]\n  "gains.goal ": [0.3]\n', "gains.goal"),
    "leading_space_in_random": (
        "random:\n  samples: 2\n  parameters:\n    gains.goal: {uniform: [0.1, 0.5]}\n"
        '    " gains.goal": {uniform: [0.1, 0.5]}\n',
        "gains.goal",
    ),
    "grid_and_random": (
        "grid:\n  gains.goal: [0.2, 0.3]\nrandom:\n  samples: 2\n  parameters:\n"
        "    gains.goal: {uniform: [0.1, 0.5]}\n",
        "random.parameters.gains.goal",
    ),
    "grid_and_random_spelt_apart": (
        "grid:\n  vessels[1].offset: [[-1.5, 1.5]]\nrandom:\n  samples: 2\n  parameters:\n"
        "    vessels[01].offset: {choice: [[-1.5, 1.5], [-1.0, 1.5]]}\n",
        "vessels[1].offset",
    ),
    "not_a_key_path": ("grid:\n  'gains..goal': [0.2]\n", "gains..goal"),
}


@pytest.mark.parametrize("case", sorted(DUPLICATE_AXES))
def test_one_key_varied_twice_is_refused_before_any_run(sandbox, case):
    body, name = DUPLICATE_AXES[case]
    sandbox.write("twice.yaml", "base: base.yaml\n" + body)
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "twice.yaml", "--out", "t.csv", budget=QUICK)
    assert_refused(outcome, "twice.yaml", name)
    sandbox.assert_untouched(before)


def test_a_sweep_whose_runs_fail_exits_non_zero_with_the_count(sandbox):
    # Two slots in one place: a value of the right type that each run's validation refuses.
    sandbox.write(
        "failing.yaml", "base: base.yaml\ngrid:\n  vessels[1].offset: [[0.0, 0.0], [-1.5, 1.5]]\n"
    )
    outcome = sandbox.cli("sweep", "failing.yaml", "--out", "f.csv", "--workers", "1", budget=RUN)
    line = assert_refused(outcome, "failing.yaml", "1 of 2 runs failed", code=1)
    assert "f.csv" in line
    rows = (sandbox.work / "f.csv").read_text().splitlines()
    assert [row.split(",")[1] for row in rows[1:]] == ["failed", "ok"]


@pytest.mark.slow
def test_a_forced_sweep_stopped_midway_keeps_the_previous_csv(sandbox):
    sandbox.write("long.yaml", LONG_SWEEP)
    done = sandbox.cli(
        "sweep", "sweep.yaml", "--out", "s.csv", "--workers", "1", budget=RUN
    )  # the previous, complete results
    assert done.code == 0, done.describe()
    before = sandbox.snapshot()
    running = sandbox.start("sweep", "long.yaml", "--out", "s.csv", "--force", "--workers", "1")
    time.sleep(4.0)  # its worker is at the first run
    code, err, _ = _stop(running, signal.SIGINT, group=True)
    assert code == 130, err
    sandbox.assert_untouched(before)
