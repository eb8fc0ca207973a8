"""Stopping when told: Ctrl-C (SIGINT) and SIGTERM end a command, its workers included.

A command runs inside :func:`stoppable`. The first signal raises where the program is
(``KeyboardInterrupt`` or :class:`Terminated`), so that every ``finally`` removes its
staging and the previous results stay as they were; later signals are only noted, so they
cannot cut that cleanup short. If the command has not ended :data:`GRACE_SECONDS` after
the first signal (a library that swallowed it, a pool joining busy workers), a watchdog
kills the worker processes, says so in the same one line and exits with the signal's
status; a stopped command that ends in time kills any worker still alive as it ends.

Worker processes ignore Ctrl-C (:func:`ignore_interrupts`, :func:`quiet_start`): the
terminal sends it to the whole process group, and the parent ends its workers itself.
Publishing results holds both signals back (:func:`signals_held`), so a folder is never
left half old, half new.
"""

import contextlib
import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Iterator

#: Seconds a command may take to end after the first signal before the watchdog ends it.
GRACE_SECONDS = 3.5

_STOPPING = (signal.SIGINT, signal.SIGTERM)


class Terminated(BaseException):
    """SIGTERM, raised where the program is, so that staging is removed as for Ctrl-C.

    A ``BaseException`` like ``KeyboardInterrupt``: no ``except Exception`` swallows it.
    """


_received: int | None = None
_reported = threading.Event()
#: Set when the command's block ends: its watchdog stands down.
_ended = threading.Event()


def received() -> int | None:
    """The first stopping signal this command received (``None``: none yet)."""
    return _received


def stop_message(signum: int) -> str:
    """The one line a stopped command prints."""
    word = "interrupted" if signum == signal.SIGINT else "terminated"
    return f"{word}; no half-written files were left"


def report_stop(signum: int) -> None:
    """Prints the stop's one line, once, however many ways the command ends."""
    if not _reported.is_set():
        _reported.set()
        print(stop_message(signum), file=sys.stderr, flush=True)


#: Within :func:`signals_held`: a signal is noted, and raised when the block ends.
_holding = False


def _on_signal(signum, frame) -> None:
    global _received
    if _received is not None:
        return  # already stopping: let the cleanup finish
    _received = signum
    threading.Thread(target=_watchdog, args=(signum,), daemon=True, name="stop-watchdog").start()
    if not _holding:
        _raise(signum)


def _raise(signum: int) -> None:
    if signum == signal.SIGTERM:
        raise Terminated
    raise KeyboardInterrupt


def _watchdog(signum: int) -> None:
    """Ends the process if it is still alive :data:`GRACE_SECONDS` after the signal."""
    if _ended.wait(GRACE_SECONDS):
        return  # the command ended in time
    for child in multiprocessing.active_children():
        with contextlib.suppress(Exception):
            child.kill()
    report_stop(signum)
    os._exit(128 + signum)


@contextlib.contextmanager
def stoppable() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM stop the command as the module says.

    Only the main thread can install signal handlers; elsewhere the block changes nothing.
    """
    global _received
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _received = None
    _reported.clear()
    _ended.clear()
    previous = {signum: signal.signal(signum, _on_signal) for signum in _STOPPING}
    try:
        yield
    finally:
        if _received is not None:  # no worker outlives a stopped command
            for child in multiprocessing.active_children():
                with contextlib.suppress(Exception):
                    child.kill()
        _ended.set()
        for signum, handler in previous.items():
            signal.signal(signum, handler)


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Holds SIGINT and SIGTERM back within the block; they arrive when it ends.

    For steps that must not stop halfway (moving a run's files into place).
    """
    global _holding
    if threading.current_thread() is not threading.main_thread() or _holding:
        yield
        return
    # Python runs signal handlers in the main thread only, so a flag the handler reads
    # holds them wherever the operating system delivers the signal.
    before = _received
    _holding = True
    try:
        yield
    finally:
        _holding = False
    if _received is not None and before is None:
        _raise(_received)


def ignore_interrupts() -> None:
    """In a worker process: Ctrl-C is the parent's to handle, SIGTERM ends it at once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


@contextlib.contextmanager
def quiet_start() -> Iterator[None]:
    """Within the block, processes started do not see Ctrl-C from their first instruction.

    A spawned interpreter imports for seconds before a worker's own code runs. SIGINT is
    blocked while the parent starts it; a blocked signal stays blocked across ``fork`` and
    ``exec``, so the worker never gets it, and the parent gets a Ctrl-C that came meanwhile
    as soon as the block ends.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
