"""Fixtures of the hostile-input suite: a user's folder per case and a fast way to run commands.

A case gets a :class:`Sandbox`: a folder ``work/`` that is the command's working directory
and holds what a user has there (a small valid scenario, a sweep file, notes of their own, the
results of an earlier run in ``prev/``), and a folder ``elsewhere/`` outside it. Snapshots of
the whole sandbox before and after a command show exactly what it created, changed or
deleted: a refused command must show nothing.
"""

import os
import shutil
import signal
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from .runner import Budget, Children, Outcome, console_script, kill_group
from .support import QUICK, RUN, assert_done, changes, tree

# A user's shell starts a command with Ctrl-C at its default. A test run started in the
# background (``make test &``, nohup) inherits SIGINT ignored, and would pass that on to
# every console script it starts, which would then sail through the Ctrl-C cases. Handled
# here, SIGINT is at its default again in every program this process executes.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

#: The user's scenario: three vessels, one obstacle, five steps (a run costs about 1.5 s,
#: nearly all of it drawing the figures).
BASE_YAML = """\
name: small
vessels:
  - {name: flagship, pose: [0.0, 0.0, 0.0], offset: [0.0, 0.0]}
  - {name: port, pose: [-1.5, 1.5, 0.0], offset: [-1.5, 1.5]}
  - {name: starboard, pose: [-1.5, -1.5, 0.0], offset: [-1.5, -1.5]}
adjacency:
  - [0, 0, 0]
  - [1, 0, 0]
  - [1, 0, 0]
goal: [10.0, 0.0]
obstacles:
  - {position: [5.0, 0.8], radius: 0.5}
gains: {goal: 0.2, consensus: 0.5, leader_feedforward: 1.0, repulsion: 10.0, saturation_length: 2.0}
limits: {max_speed: 0.5, max_acceleration: 0.5}
sensing: {detection_range: 1.0}
avoidance: {law: traditional, gain: 1.0}
escape: {strategy: random_kick}
communication: {delay_steps: 1}
time_step: 0.1
steps: 5
seed: 5489
"""

#: A sweep of two runs of the user's scenario.
SWEEP_YAML = """\
base: base.yaml
set: [steps=5]
grid:
  gains.consensus: [0.3, 0.5]
"""

#: The user's own notes, without a final newline (a CSV reader would call the line cut short).
NOTES = "l1\nlast"


@dataclass
class Sandbox:
    """A user's folder for one case.

    Attributes:
        root: The sandbox (snapshots cover all of it).
        work: The working directory of commands.
        elsewhere: A folder outside ``work`` with a file of the user's.
        children: Runs the commands.
        started: Real console-script processes of the case, killed after it.
    """

    root: Path
    work: Path
    elsewhere: Path
    children: Children
    started: list

    def cli(
        self, *args, budget: Budget = QUICK, cwd: Path | None = None, env=None, stdout=None
    ) -> Outcome:
        """Runs ``usv-drake ARGS`` in ``work`` (or ``cwd``) and returns what it did."""
        return self.children.cli(*args, cwd=cwd or self.work, budget=budget, env=env, stdout=stdout)

    def write(self, name: str, text: str) -> Path:
        """Writes a file of the user's into ``work``."""
        path = self.work / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        return path

    def scenario(self, name: str, *extra_lines: str, replace: dict | None = None) -> Path:
        """The base scenario with some lines replaced (``old -> new``) and others appended."""
        text = BASE_YAML
        for old, new in (replace or {}).items():
            assert old in text, old
            text = text.replace(old, new)
        return self.write(name, text + "".join(f"{line}\n" for line in extra_lines))

    def start(self, *args, real: bool = False) -> "Running":
        """Starts ``usv-drake ARGS`` in ``work`` without waiting for it.

        Args:
            args: The command line.
            real: Start the installed console script (a fresh interpreter, as a user's
                shell does) instead of a child of the fork server.
        """
        if not real:
            label = ("usv-drake", *map(str, args))
            handle = self.children.start("cli", label[1:], label, self.work, None, RUN)
            return Running(handle.pid, None, handle)
        process = subprocess.Popen(
            [*console_script(), *map(str, args)],
            cwd=self.work,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        self.started.append(process)
        return Running(process.pid, process, None)

    def wait_for_entry(self, running: "Running", folder: Path, timeout: float = 60) -> None:
        """Waits until something new appears in ``folder``: the command is at work there."""
        known = set(os.listdir(folder))
        deadline = time.monotonic() + timeout
        while not set(os.listdir(folder)) - known:
            assert running.alive(), running.finish()
            assert time.monotonic() < deadline, f"nothing appeared in {folder} in {timeout} s"
            time.sleep(0.05)

    def snapshot(self) -> dict[str, tuple]:
        """Every entry of the sandbox (see :func:`tree`)."""
        return tree(self.root)

    def changes_since(self, before: dict[str, tuple]) -> dict[str, str]:
        """What was created, changed or deleted since ``before``."""
        return changes(before, self.snapshot())

    def assert_untouched(self, before: dict[str, tuple]) -> None:
        """Nothing in the sandbox was created, changed or deleted since ``before``."""
        found = self.changes_since(before)
        assert not found, f"the command touched the user's files: {found}"


@dataclass
class Running:
    """A command at work: the real console script (``popen``) or a forked child (``child``)."""

    pid: int
    popen: subprocess.Popen | None
    child: object | None

    def alive(self) -> bool:
        """Whether it is still running."""
        if self.popen is not None:
            return self.popen.poll() is None
        return self.child.process.is_alive()

    def signal(self, which: int) -> None:
        """Sends it a signal (to the command itself, as a terminal or ``kill`` would)."""
        os.kill(self.pid, which)

    def finish(self) -> tuple[int | None, str]:
        """Waits for it; returns its exit status (``-N``: died of signal N) and its stderr."""
        if self.popen is not None:
            _, err = self.popen.communicate(timeout=RUN.wall)
            return self.popen.returncode, err
        outcome = self.child.wait()
        return outcome.code, outcome.err


@pytest.fixture(scope="session")
def children(tmp_path_factory) -> Children:
    """The fork server every case's process comes from (one per test worker)."""
    return Children(tmp_path_factory.mktemp("children"))


@pytest.fixture(scope="session")
def previous_results(tmp_path_factory, children) -> Path:
    """The results of one complete run of the base scenario (replay included), made once."""
    folder = tmp_path_factory.mktemp("previous")
    (folder / "base.yaml").write_text(BASE_YAML, encoding="utf-8")
    done = children.cli("run", "base.yaml", "--out", "prev", cwd=folder, budget=RUN)
    assert_done(done)
    return folder / "prev"


@pytest.fixture
def sandbox(tmp_path, children, previous_results):
    """A user's folder: the scenario, a sweep, their notes and an earlier run's results."""
    work, elsewhere = tmp_path / "work", tmp_path / "elsewhere"
    work.mkdir()
    elsewhere.mkdir()
    (work / "base.yaml").write_text(BASE_YAML, encoding="utf-8")
    (work / "sweep.yaml").write_text(SWEEP_YAML, encoding="utf-8")
    (work / "notes.txt").write_text(NOTES, encoding="utf-8")
    (elsewhere / "keep.txt").write_text("the user's\n", encoding="utf-8")
    shutil.copytree(previous_results, work / "prev")
    made = Sandbox(tmp_path, work, elsewhere, children, [])
    yield made
    for process in made.started:  # a case that failed midway leaves nothing running
        kill_group(process.pid)
        if process.poll() is None:
            process.send_signal(signal.SIGKILL)
        process.communicate()


@dataclass
class Mounts:
    """Mounts small tmpfs file systems for a case and unmounts them after it."""

    mounted: list[Path]

    def tmpfs(self, where: Path, size: str = "1m") -> Path:
        """A tmpfs of ``size`` at ``where`` (created); skips the case where mounting fails."""
        where.mkdir(parents=True, exist_ok=True)
        done = subprocess.run(
            ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)],
            capture_output=True,
            text=True,
            check=False,
        )
        if done.returncode != 0:
            pytest.skip(
                f"mount -t tmpfs -o size={size} is refused here ({done.stderr.strip()}); "
                "full-disk, mount-point and read-only cases need root or CAP_SYS_ADMIN"
            )
        self.mounted.append(where)
        return where

    def read_only(self, where: Path) -> None:
        """Remounts a tmpfs of this case read-only."""
        subprocess.run(["mount", "-o", "remount,ro", str(where)], check=True)


@pytest.fixture
def mounts():
    """Mount tmpfs file systems inside the sandbox (root only; others skip)."""
    made = Mounts([])
    yield made
    for where in reversed(made.mounted):
        subprocess.run(["umount", "-l", str(where)], check=False)
