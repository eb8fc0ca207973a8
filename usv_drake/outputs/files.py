"""The one way results reach the disk: atomic files in a staged output folder.

Files and folders are created with modes ``0o666`` and ``0o777`` and so follow the umask
(``0644``/``0755`` under ``022``), like any other tool's output; ``tempfile``'s private
``0600``/``0700`` would make shared results unreadable to anyone else.
"""

import os
import secrets
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

from usv_drake.errors import InputError, Problem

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
    temporary, handle = _fresh(lambda name: os.open(name, _NEW_FILE, 0o666), path, suffix=".tmp")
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


def _fresh(create, beside: Path, infix: str = "", suffix: str = "") -> tuple[Path, object]:
    """Creates a hidden, unused name beside ``beside`` with ``create(name)``."""
    while True:
        name = beside.parent / f".{beside.name}.{infix}{secrets.token_hex(6)}{suffix}"
        try:
            return name, create(name)
        except FileExistsError:
            continue  # another writer drew the same name


@contextmanager
def output_folder(folder: Path, force: bool = False) -> Iterator[Path]:
    """A staging folder whose files move into ``folder`` only when the block succeeds.

    Everything is written into a hidden folder beside ``folder`` (same file system, so the
    moves are renames). If the block raises, or the run is interrupted, the staging folder
    is deleted and ``folder`` is left exactly as it was: no half-written results, and the
    previous run's results intact. A folder that already holds files is refused unless
    ``force`` is set; then the files of the previous run (as its manifest lists them) are
    replaced and any other files are left alone.

    Args:
        folder: The output folder.
        force: Replace the results of an earlier run in ``folder``.

    Yields:
        The staging folder to write into.

    Raises:
        InputError: ``folder`` is a file, or holds files and ``force`` is not set, or cannot
            be created.
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError("--out", [Problem(str(folder), "exists and is not a folder")])
    if folder.is_dir() and any(folder.iterdir()) and not force:
        raise InputError(
            "--out", [Problem(str(folder), "already has files; use --force to replace them")]
        )
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        staging, _ = _fresh(lambda name: os.mkdir(name, 0o777), folder, infix="partial-")
    except OSError as error:
        raise InputError(
            "--out", [Problem(str(folder), f"cannot be created ({error.strerror})")]
        ) from None
    try:
        yield staging
        _publish(staging, folder)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _publish(staging: Path, folder: Path) -> None:
    """Moves the staged files into ``folder``, replacing the previous run's files."""
    names = sorted(p.name for p in staging.iterdir() if p.name != MANIFEST)
    write_atomically(staging / MANIFEST, "".join(f"{n}\n" for n in names))
    if folder.is_dir() and not any(folder.iterdir()):
        folder.rmdir()
    if not folder.exists():
        os.rename(staging, folder)  # one rename: the folder appears complete or not at all
        return
    for name in _previous_outputs(folder):
        old = folder / name
        if old.is_dir() and not old.is_symlink():
            shutil.rmtree(old)  # a folder of outputs (os.replace cannot overwrite it)
        elif name not in names:
            old.unlink(missing_ok=True)
    for name in [*names, MANIFEST]:
        os.replace(staging / name, folder / name)


def _previous_outputs(folder: Path) -> list[str]:
    """Plain file names listed by ``folder``'s manifest (nothing outside the folder)."""
    try:
        listed = (folder / MANIFEST).read_text(encoding="utf-8").splitlines()
    except OSError:
        return []
    return [n for n in listed if n and "/" not in n and "\\" not in n and n not in (".", "..")]
