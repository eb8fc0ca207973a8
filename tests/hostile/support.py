"""What every hostile case asserts, said once: exit code, one line naming the culprit, no
traceback, nothing of the user's touched, an answer in time."""

import hashlib
import os
import re
from pathlib import Path

import pytest

from .runner import Budget, Outcome

#: An answer that needs no simulation: validation, an option check, a refusal of the
#: destination. A forked child does this in tens of milliseconds of CPU; a case that hangs
#: today costs the suite this one CPU second.
QUICK = Budget(cpu=1, wall=10)
#: Parsing and checking a 4 MB scenario (100 000 listed obstacles): a C YAML parser reads
#: it in well under a second.
PARSE = Budget(cpu=3, wall=30)
#: A command that simulates the small scenario (``--steps 5``) and draws its figures
#: (about 1.5 s of CPU).
RUN = Budget(cpu=60, wall=180)

#: The line argparse ends its usage message with: ``usv-drake run: error: ...``.
_ARGPARSE_ERROR = re.compile(r"^usv-drake( [a-z-]+)*: error: ")


def defect(number: int, why: str):
    """Marks a case that fails today because of defect D<number> of tests/hostile/README.md.

    Strict: the day the defect is fixed, the case passes, the suite reports it, and the
    mark is removed.
    """
    return pytest.mark.xfail(strict=True, reason=f"D{number}: {why}")


def assert_answered(outcome: Outcome) -> None:
    """The command answered within its time and showed no traceback."""
    assert not outcome.timed_out, outcome.describe()
    assert "Traceback (most recent call last)" not in outcome.err, outcome.describe()
    assert "Traceback (most recent call last)" not in outcome.out, outcome.describe()


def assert_refused(outcome: Outcome, *names: str, code: int = 2, usage: bool = False) -> str:
    """Refused with ``code`` and one ``error:`` line (besides ``note:`` lines) naming ``names``.

    Args:
        outcome: The command's outcome.
        names: What the line must name: the file, the key path, the option.
        code: The exit status (2: bad input; 1: a run that failed, a file that cannot be
            written).
        usage: An argparse refusal: its usage lines may come first, its last line is
            ``usv-drake CMD: error: ...``.

    Returns:
        The error line.
    """
    assert_answered(outcome)
    assert outcome.code == code, f"exit {outcome.code}, not {code}\n{outcome.describe()}"
    lines = outcome.err_lines
    assert lines, f"no message\n{outcome.describe()}"
    if usage:
        line = lines[-1]
        assert _ARGPARSE_ERROR.match(line), outcome.describe()
        assert all(
            not _ARGPARSE_ERROR.match(other) and not other.startswith("error:")
            for other in lines[:-1]
        ), outcome.describe()
    else:
        # One error line; ``note:`` lines before it (a missing Graphviz) are not errors.
        errors = [other for other in lines if not other.startswith("note: ")]
        assert len(errors) == 1, f"not one line\n{outcome.describe()}"
        line = errors[0]
        assert line.startswith("error: "), outcome.describe()
    assert "internal error" not in line, outcome.describe()
    for name in names:
        assert name in line, f"{name!r} is not named\n{outcome.describe()}"
    return line


def assert_done(outcome: Outcome) -> None:
    """Exit 0 in time, no traceback, nothing on stderr but ``note:`` lines."""
    assert_answered(outcome)
    assert outcome.code == 0, outcome.describe()
    assert all(line.startswith("note: ") for line in outcome.err_lines), outcome.describe()


def tree(root: Path) -> dict[str, tuple]:
    """Every entry under ``root``: a file by its SHA-256, a link by its target, a folder.

    Symbolic links are recorded, not followed; mount points are walked like folders.
    """
    root = Path(root)
    entries: dict[str, tuple] = {}
    for folder, dirs, files in os.walk(root, followlinks=False):
        for name in dirs + files:
            path = Path(folder) / name
            key = str(path.relative_to(root))
            if path.is_symlink():
                entries[key] = ("link", os.readlink(path))
            elif path.is_dir():
                entries[key] = ("folder",)
            elif path.is_file():
                entries[key] = ("file", hashlib.sha256(path.read_bytes()).hexdigest())
            else:
                entries[key] = ("other",)
    return entries


def changes(before: dict[str, tuple], after: dict[str, tuple]) -> dict[str, str]:
    """What differs between two :func:`tree` snapshots: path -> created/deleted/changed."""
    found = {}
    for key in before.keys() | after.keys():
        if key not in after:
            found[key] = "deleted"
        elif key not in before:
            found[key] = "created"
        elif before[key] != after[key]:
            found[key] = "changed"
    return dict(sorted(found.items()))
