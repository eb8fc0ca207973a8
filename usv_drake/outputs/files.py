"""The one way results reach the disk: atomic files in a staged output folder.

Files and folders are created with modes ``0o666`` and ``0o777`` and so follow the umask
(``0644``/``0755`` under ``022``), like any other tool's output; ``tempfile``'s private
``0600``/``0700`` would make shared results unreadable to anyone else.
"""

import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

#: Lists the files a run wrote into its output folder, so that a later ``--force`` run
#: removes exactly those (a stale ``diagram.svg`` must not pass for the new run's) and never
#: touches other files the user keeps there.
MANIFEST = ".usv-drake-files"

#: A new file, never an existing one (its mode is 0o666 less the umask).
_NEW_FILE = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC


@contextmanager
def atomic_file(path: Path, binary: bool = False) -> Iterator[IO]:
    """A new file beside ``path`` that takes its name only when the block succeeds.

    An interrupted or failed write therefore never leaves a half-written file under the
    final name, and an earlier file of that name stays as it was.

    Args:
        path: The destination (its folder is created when missing).
        binary: Open the stream for bytes instead of UTF-8 text.

    Yields:
        The open stream (text streams write newlines as given).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary, handle = fresh_name(
        lambda name: os.open(name, _NEW_FILE, 0o666), path, suffix=".tmp"
    )
    try:
        if binary:
            stream = os.fdopen(handle, "wb")
        else:
            stream = os.fdopen(handle, "w", encoding="utf-8", newline="")
        with stream:
            yield stream
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def write_atomically(path: Path, content: str | bytes) -> None:
    """Writes text (UTF-8) or bytes to ``path`` through :func:`atomic_file`.

    Args:
        path: The destination.
        content: The content.
    """
    with atomic_file(path, binary=isinstance(content, bytes)) as stream:
        stream.write(content)


def fresh_name(create, beside: Path, infix: str = "", suffix: str = "") -> tuple[Path, object]:
    """Creates a hidden, unused name beside ``beside`` with ``create(name)``."""
    while True:
        name = beside.parent / f".{beside.name}.{infix}{secrets.token_hex(6)}{suffix}"
        try:
            return name, create(name)
        except FileExistsError:
            continue  # another writer drew the same name
