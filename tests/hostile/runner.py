"""Runs ``usv-drake`` as a user does, each case in a process of its own, without the import cost.

Every hostile case needs a process of its own: an exit code, its own stdout and stderr, a
budget of CPU seconds and of wall seconds after which it is killed, and a memory limit that
turns a runaway allocation into a failure of that case instead of the machine's. The CPU
budget is what "answers in time" means: it does not depend on how loaded the machine is,
and it bounds what a case that hangs today costs the suite.

Starting Python and importing Drake costs about a second of CPU a process, which 200 cases
cannot afford, so the children are forked from a server process that has imported the
command line once (multiprocessing's forkserver). A child runs ``usv_drake.cli.main`` (the
console script's entry point) with the interpreter's semantics: an exception that escapes
prints its traceback and exits 1, ``sys.exit(code)`` exits ``code``.

Cases that need a fresh interpreter (Ctrl-C and SIGTERM of a run) start the installed
console script, :func:`console_script`.
"""

import json
import math
import multiprocessing
import multiprocessing.forkserver
import os
import resource
import signal
import sys
import time
import traceback
from dataclasses import dataclass
from itertools import count
from pathlib import Path

from usv_drake.cli import main

#: Address-space limit of every child: a case that allocates beyond it fails with MemoryError
#: instead of starving the machine (an import of Drake maps about 0.5 GiB; a run, a sweep
#: or a comparison of the small scenario stays below 1.5).
MEMORY_LIMIT = 3 * 2**29

#: Set in the server before it imports anything, so that the children start single-threaded
#: numerical libraries and draw figures headless.
SERVER_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MPLBACKEND": "Agg"}


@dataclass(frozen=True)
class Budget:
    """What a case may spend before it counts as not answering.

    Attributes:
        cpu: CPU seconds of the command's own process (RLIMIT_CPU; each process it starts
            has its own).
        wall: Wall seconds, for a command that waits instead of computing.
    """

    cpu: float
    wall: float

    def __str__(self) -> str:
        return f"{self.cpu:g} s of CPU ({self.wall:g} s of wall time)"


@dataclass(frozen=True)
class Outcome:
    """What one child did.

    Attributes:
        argv: The command line (or the function called).
        code: Exit status; negative: killed by that signal; ``None``: out of wall time.
        out: Its standard output.
        err: Its standard error.
        seconds: Wall time until it answered or was killed.
        budget: What it was given.
    """

    argv: tuple[str, ...]
    code: int | None
    out: str
    err: str
    seconds: float
    budget: Budget

    @property
    def timed_out(self) -> bool:
        """Whether it was killed for not answering within its budget (wall or CPU)."""
        return self.code is None or self.code == -signal.SIGXCPU

    @property
    def err_lines(self) -> list[str]:
        """The non-blank lines of standard error."""
        return [line for line in self.err.splitlines() if line.strip()]

    def describe(self) -> str:
        """Everything about the case, for an assertion message."""
        answer = f"no answer within {self.budget}" if self.timed_out else f"exit {self.code}"
        return (
            f"{' '.join(self.argv)}\n  {answer} after {self.seconds:.1f} s\n"
            f"  stdout: {self.out[-1500:]!r}\n  stderr: {self.err[-3000:]!r}"
        )


def _redirect(stdout: str, stderr: str) -> None:
    null = os.open(os.devnull, os.O_RDONLY)
    os.dup2(null, 0)
    os.close(null)
    for fd, path in ((1, stdout), (2, stderr)):
        target = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(target, fd)
        os.close(target)


def _child(kind: str, payload, cwd: str, stdout: str, stderr: str, env: dict, cpu: float) -> None:
    """The child: its own process group, limits, folder and files; then the case."""
    os.setpgrp()  # so that a timeout kills what it started too (workers, Graphviz)
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    seconds = math.ceil(cpu)  # the limit is in whole seconds
    resource.setrlimit(resource.RLIMIT_CPU, (seconds, seconds + 1))  # then SIGXCPU
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))  # no core file in the user's folder
    os.chdir(cwd)
    os.environ.update(env)
    _redirect(stdout, stderr)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        if kind == "cli":
            sys.argv = ["usv-drake", *payload]
            code = main(list(payload))
        else:
            function, args = payload
            code = _call(function, args)
    except SystemExit as exit_:
        code = exit_.code
    except BaseException:  # noqa: BLE001 (what the interpreter does with an escaping error)
        traceback.print_exc()
        code = 1
    if code is not None and not isinstance(code, int):
        print(code, file=sys.stderr)
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    raise SystemExit(code)


def _call(function, args) -> int:
    """Calls ``function(*args)``; prints ``{"returned": repr}`` or ``{"raised": ...}`` as JSON."""
    try:
        value = function(*args)
    except BaseException as error:  # noqa: BLE001 (SystemExit from the API is a finding)
        report = {
            "raised": type(error).__name__,
            "mro": [c.__name__ for c in type(error).__mro__],
            "message": str(error),
        }
        print(json.dumps(report))
        return 0
    print(json.dumps({"returned": repr(value)[:2000]}))
    return 0


class Children:
    """Starts cases in children forked from a server that imported ``usv_drake.cli`` once.

    Args:
        scratch: A folder for the children's stdout and stderr files.
    """

    def __init__(self, scratch: Path):
        self._scratch = Path(scratch)
        self._numbers = count()
        self._context = multiprocessing.get_context("forkserver")
        self._context.set_forkserver_preload([__name__])
        saved = {key: os.environ.get(key) for key in SERVER_ENV}
        os.environ.update(SERVER_ENV)
        try:
            multiprocessing.forkserver.ensure_running()
        finally:
            for key, value in saved.items():
                if value is None:
                    os.environ.pop(key, None)
                else:
                    os.environ[key] = value

    def start(
        self,
        kind: str,
        payload,
        label: tuple[str, ...],
        cwd: Path,
        env: dict | None,
        budget: Budget,
        stdout: str | None = None,
    ):
        """Starts one case; returns a handle to :meth:`wait` on.

        ``stdout`` sends its standard output to that file instead (``/dev/full``); it is
        then not read back.
        """
        number = next(self._numbers)
        own = str(self._scratch / f"{number}.out")
        files = (stdout or own, str(self._scratch / f"{number}.err"))
        process = self._context.Process(
            target=_child, args=(kind, payload, str(cwd), *files, dict(env or {}), budget.cpu)
        )
        process.start()
        return _Running(process, label, files, str(self._scratch), budget, time.monotonic())

    def cli(
        self,
        *args,
        cwd: Path,
        budget: Budget,
        env: dict | None = None,
        stdout: str | None = None,
    ) -> Outcome:
        """Runs ``usv-drake ARGS`` in ``cwd``; kills it when it exceeds ``budget``."""
        argv = tuple(str(a) for a in args)
        return self.start("cli", argv, ("usv-drake", *argv), cwd, env, budget, stdout).wait()

    def call(self, function, *args, cwd: Path, budget: Budget) -> tuple[Outcome, dict]:
        """Calls a module-level ``function(*args)`` in a child; returns its report too."""
        label = (f"{function.__module__}.{function.__qualname__}", *map(repr, args))
        outcome = self.start("call", (function, args), label, cwd, None, budget).wait()
        report = {}
        if not outcome.timed_out and outcome.out.strip():
            report = json.loads(outcome.out.strip().splitlines()[-1])
        return outcome, report


@dataclass
class _Running:
    process: multiprocessing.Process
    label: tuple[str, ...]
    files: tuple[str, str]
    scratch: str
    budget: Budget
    started: float

    @property
    def pid(self) -> int:
        return self.process.pid

    def wait(self) -> Outcome:
        """Waits until the child answers or its wall time is up, then reads what it wrote."""
        self.process.join(max(0.0, self.started + self.budget.wall - time.monotonic()))
        code = self.process.exitcode
        seconds = time.monotonic() - self.started
        kill_group(self.process.pid)  # the case itself, if it hangs, and what it started
        if self.process.is_alive():  # not yet in its own group when the time ran out
            self.process.kill()
        self.process.join()
        out, err = (
            Path(f).read_text(encoding="utf-8", errors="replace") if f.startswith(scratch) else ""
            for f, scratch in zip(self.files, (self.scratch, self.scratch), strict=True)
        )
        return Outcome(self.label, code, out, err, seconds, self.budget)


def kill_group(pgid: int) -> None:
    """Kills the process group of a child this suite started (it is its group's leader)."""
    try:
        os.killpg(pgid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def console_script() -> list[str]:
    """The ``usv-drake`` command as installed beside this interpreter."""
    script = Path(sys.executable).with_name("usv-drake")
    return [str(script)] if script.exists() else [sys.executable, "-m", "usv_drake.cli"]
