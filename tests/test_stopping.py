"""Stopping when told, at the level of the mechanism: whatever a library makes of the signal's
exception, the command ends with the signal's status and one line, within seconds."""

import argparse
import os
import signal
import subprocess
import sys
import time

import pytest

from usv_drake.cli.main import EXIT_INTERRUPTED, EXIT_TERMINATED, _run
from usv_drake.stopping import GRACE_SECONDS, signals_held, stoppable


def _command(handler) -> argparse.Namespace:
    return argparse.Namespace(handler=handler, debug=False, scenario=None)


def _signal_turned_into_value_error(args) -> int:
    # What matplotlib did while drawing: the signal's exception, caught and replaced.
    try:
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(2)
    except BaseException as error:
        raise ValueError("Invalid affine transformation matrix") from error
    return 0


def _signal_swallowed(args) -> int:
    try:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(2)
    except BaseException:  # noqa: BLE001, S110 (what a careless library does)
        pass
    return 0


@pytest.mark.parametrize(
    ("handler", "status", "word"),
    [
        (_signal_turned_into_value_error, EXIT_TERMINATED, "terminated"),
        (_signal_swallowed, EXIT_INTERRUPTED, "interrupted"),
    ],
)
def test_a_signal_a_library_mangled_is_still_the_signal(capsys, handler, status, word):
    with stoppable():
        code = _run(_command(handler))
    assert code == status
    err = capsys.readouterr().err
    assert err == f"{word}; no half-written files were left\n"


def test_a_signal_is_held_while_results_are_published():
    order = []
    with pytest.raises(KeyboardInterrupt), stoppable():
        with signals_held():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            order.append("published")
        time.sleep(1)  # the held signal arrives here
        order.append("after")
    assert order == ["published"]


#: A command that swallows the signal and goes on working for a minute.
DEAF = """\
import argparse, os, signal, sys, time
from usv_drake.cli.main import _run
from usv_drake.stopping import stoppable

def deaf(args):
    for _ in range(600):
        try:
            time.sleep(0.1)
        except BaseException:
            pass
    return 0

print("ready", flush=True)
with stoppable():
    sys.exit(_run(argparse.Namespace(handler=deaf, debug=False, scenario=None)))
"""


@pytest.mark.slow
def test_a_command_deaf_to_the_signal_is_ended_by_the_watchdog():
    process = subprocess.Popen(
        [sys.executable, "-c", DEAF], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert process.stdout.readline() == "ready\n"
        time.sleep(0.2)
        sent = time.monotonic()
        process.send_signal(signal.SIGTERM)
        _, err = process.communicate(timeout=30)
        took = time.monotonic() - sent
    finally:
        process.kill()
    assert process.returncode == EXIT_TERMINATED
    assert err == "terminated; no half-written files were left\n"
    assert GRACE_SECONDS - 0.5 < took < 5.0
