"""The one way results reach the disk: atomic files in a staged output folder.

Files and folders are created with modes ``0o666`` and ``0o777`` and so follow the umask
(``0644``/``0755`` under ``022``), like any other tool's output; ``tempfile``'s private
``0600``/``0700`` would make shared results unreadable to anyone else.
"""

import hashlib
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


#: The longest file name (bytes) of the file systems written to; a hidden name made from
#: a destination's is kept within it.
NAME_MAX = 255

#: Bytes :func:`fresh_name` adds after the prefix: a random part and the longest suffix.
_FRESH_TAIL = 12 + len(".tmp")


def hidden_prefix(name: str, infix: str, room: int = _FRESH_TAIL) -> str:
    """``.<name>.<infix>``, the start of a hidden name beside ``name``, within NAME_MAX.

    A destination's name may itself be as long as the file system allows; then its start
    is kept and the rest replaced by a digest of the whole, so that the hidden name stays
    legal and still belongs to that destination alone.

    Args:
        name: The destination's name.
        infix: What the hidden name is (``partial-``, ``lock``).
        room: Bytes that will follow the prefix.
    """
    prefix = f".{name}.{infix}"
    if len(prefix.encode("utf-8")) + room <= NAME_MAX:
        return prefix
    digest = hashlib.sha256(name.encode("utf-8", "surrogateescape")).hexdigest()[:16]
    keep = NAME_MAX - room - len(f"..~{digest}.{infix}".encode())
    start = name.encode("utf-8", "surrogateescape")[:keep].decode("utf-8", "ignore")
    return f".{start}~{digest}.{infix}"


def fresh_name(create, beside: Path, infix: str = "", suffix: str = "") -> tuple[Path, object]:
    """Creates a hidden, unused name beside ``beside`` with ``create(name)``.

    ``create`` must refuse an existing name (``O_EXCL``, ``mkdir``), a link included, so
    nothing is ever written through a link planted there.
    """
    prefix = hidden_prefix(beside.name, infix, 12 + len(suffix))
    while True:
        name = beside.parent / f"{prefix}{secrets.token_hex(6)}{suffix}"
        try:
            return name, create(name)
        except FileExistsError:
            continue  # another writer drew the same name
