"""Where a command's results go: checked, locked and staged before any work starts.

Every command that writes (``run``, ``diagram``, ``diagrams``, ``compare``,
``compare-plants``, ``bench avoidance``, ``sweep``) claims its destination first, so that a
destination it cannot or must not write is refused (exit 2) before a single run:

- ``--out`` is resolved: a file where a folder is wanted, a link to nothing, a link to a
  file, or a link standing where a file is wanted is refused; a link to a folder is followed;
- the destination is locked for the whole command (``flock`` on ``.<name>.lock`` beside it),
  so a second command into it is refused instead of silently replacing the first's results;
- a folder must hold nothing, or (with ``--force``) only what an earlier run listed in its
  manifest; a file is replaced only with ``--force``;
- results are staged beside the destination (inside it when it is a mount point, where a
  rename from outside cannot work) and published only when all are complete: a new folder
  is the staging folder renamed; into an existing one (empty, a mount point, or an earlier
  run's results) files move one by one, and old files are removed only after every new one
  is in place;
- the staging and the lock of an earlier command that was killed (``kill -9``) are removed
  once the lock is held: no live command can own them then.
"""

import errno
import fcntl
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from usv_drake.errors import InputError, Problem
from usv_drake.outputs.files import MANIFEST, fresh_name, hidden_prefix
from usv_drake.stopping import signals_held

#: Staging folders: ``.<name>.partial-<hex>`` beside the destination, or this prefix inside
#: a mount point.
INSIDE_STAGING = ".usv-drake.partial-"


class WriteError(OSError):
    """A result that could not be written, named by where the user asked for it."""


#: Errors of writing that a stream reports without a file name (``flush``, ``fsync``).
_WRITE_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EIO, errno.EFBIG}


def _named(error: OSError, staging: Path | None, shown: str) -> OSError:
    """``error`` naming the destination the user gave instead of a staging path."""
    filename = error.filename
    staged = staging is not None and filename is not None and str(filename).startswith(str(staging))
    if staged or (filename is None and error.errno in _WRITE_ERRNOS):
        return WriteError(error.errno, error.strerror, shown)
    return error


def plain_name(name: str, source: str) -> str:
    """A scenario's name, refused unless it can be a file name (it is never a path).

    Raises:
        InputError: Naming ``source`` and ``name``.
    """
    bad = (
        not name
        or name in (".", "..")
        or name.startswith(".")
        or any(c in name for c in "/\\")
        or any(ord(c) < 32 or ord(c) == 127 for c in name)
        or len(name.encode("utf-8")) > 200
    )
    if bad:
        raise InputError(
            source,
            [
                Problem(
                    "name",
                    f"{name!r} cannot name an output (a plain file name of at most 200 "
                    "bytes, no '/', '\\', control characters or leading '.'); "
                    "or give --out",
                )
            ],
        )
    return name


class _Lock:
    """An exclusive ``flock`` on ``.<name>.lock`` beside ``target``, held by this process."""

    def __init__(self, target: Path, option: str, shown: str):
        self.path = target.parent / hidden_prefix(target.name, "lock", room=0)
        while True:
            try:
                # Never through a link planted at the lock's name: it could point anywhere.
                flags = os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW
                fd = os.open(self.path, flags, 0o666)
            except OSError as error:
                why = (
                    f"its lock {self.path} is a link, not a lock this program made"
                    if error.errno == errno.ELOOP
                    else f"cannot be written ({error.strerror})"
                )
                raise InputError(option, [Problem(shown, why)]) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise InputError(
                    option,
                    [
                        Problem(
                            shown, f"is being written by another usv-drake command ({self.path})"
                        )
                    ],
                ) from None
            # The holder before us may have removed the file after we opened it: then our
            # lock is on a file nobody else will find; take the one at the path instead.
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                self._fd = fd
                return
            os.close(fd)

    def release(self) -> None:
        """Removes the lock file, then lets go of the lock."""
        with suppress(OSError):
            self.path.unlink()
        os.close(self._fd)


def _remove_stale_staging(folder: Path, prefix: str) -> None:
    """Removes staging folders named ``prefix*`` in ``folder`` (the lock proves them stale)."""
    with suppress(OSError):
        for entry in folder.iterdir():
            if entry.name.startswith(prefix) and entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry, ignore_errors=True)


def _create_parents(folder: Path, option: str, shown: str) -> list[Path]:
    """Creates ``folder`` and its missing parents; returns those created (deepest last)."""
    missing = []
    for parent in [folder, *folder.parents]:
        if parent.exists() or parent.is_symlink():
            break
        missing.append(parent)
    created = []
    try:
        for parent in reversed(missing):
            os.mkdir(parent, 0o777)
            created.append(parent)
    except OSError as error:
        _remove_folders(created)
        raise InputError(
            option, [Problem(shown, f"cannot be created ({error.strerror})")]
        ) from None
    return created


def _remove_folders(created: list[Path]) -> None:
    """Removes the folders :func:`_create_parents` created, if they are still empty."""
    for folder in reversed(created):
        with suppress(OSError):
            folder.rmdir()


def _resolve(path: Path, option: str, shown: str, want_folder: bool) -> Path:
    """The real path to write: a link to a folder is followed; other links are refused."""
    if not path.is_symlink():
        return path
    target = path.resolve()
    if not target.exists():
        raise InputError(option, [Problem(shown, f"is a link to nothing ({os.readlink(path)})")])
    if not want_folder or not target.is_dir():
        raise InputError(
            option,
            [Problem(shown, f"is a link ({os.readlink(path)}); give the real path to write")],
        )
    return target


def _manifest(folder: Path) -> list[str] | None:
    """The names ``folder``'s manifest lists, or ``None`` without one."""
    path = folder / MANIFEST
    if path.is_symlink() or not path.is_file():
        return None
    try:
        return [n for n in path.read_text(encoding="utf-8").splitlines() if n]
    except (OSError, UnicodeDecodeError):
        return None


def _check_folder(folder: Path, option: str, shown: str, force: bool) -> list[str]:
    """Refuses a folder holding what this program did not write; returns its old outputs."""
    if folder.exists() and not folder.is_dir():
        raise InputError(option, [Problem(shown, "exists and is not a folder")])
    if not folder.is_dir():
        return []
    present = sorted(p.name for p in folder.iterdir() if not p.name.startswith(INSIDE_STAGING))
    if not present:
        return []
    if not force:
        raise InputError(option, [Problem(shown, "already has files; use --force to replace them")])
    listed = _manifest(folder)
    if listed is None:
        raise InputError(
            option,
            [
                Problem(
                    shown,
                    f"holds files this program did not write ({', '.join(present[:5])}"
                    f"{', …' if len(present) > 5 else ''}) and no {MANIFEST}; "
                    "--force replaces only an earlier run's results",
                )
            ],
        )
    plain = []
    for name in listed:
        entry = folder / name
        if "/" in name or "\\" in name or name in (".", "..", MANIFEST):
            raise InputError(
                option, [Problem(shown, f"{MANIFEST} lists {name!r}, not a file name")]
            )
        if entry.is_symlink() or (entry.exists() and not entry.is_file()):
            raise InputError(
                option,
                [
                    Problem(
                        shown, f"{MANIFEST} lists {name}, which is not a file this program wrote"
                    )
                ],
            )
        plain.append(name)
    return plain


def _publish_into(staging: Path, folder: Path, old: list[str], manifest: bool) -> None:
    """Moves every staged file into ``folder``; then removes old outputs not written again."""
    names = sorted(p.name for p in staging.iterdir() if p.name != MANIFEST)
    for name in names:
        entry = folder / name
        if name not in old and (entry.exists() or entry.is_symlink()):
            raise InputError(
                str(folder),
                [Problem(name, "exists and was not written by this program; left as it was")],
            )
    for name in names:
        os.replace(staging / name, folder / name)
    if manifest:
        os.replace(staging / MANIFEST, folder / MANIFEST)
    for name in old:
        if name not in names:
            with suppress(FileNotFoundError):
                (folder / name).unlink()


def _unlisted_conflicts(folder: Path, old: list[str], writes, option: str, shown: str) -> None:
    """Refuses, before any work, a file the command will write that it did not write before.

    Publishing would refuse it after the work (a user put it there since the last run).
    """
    for name in sorted(set(writes)):
        entry = folder / name
        if name not in old and (entry.exists() or entry.is_symlink()):
            raise InputError(
                option,
                [
                    Problem(
                        shown,
                        f"holds {name}, which this command writes but an earlier run did not "
                        "(a file of yours?); move it, or choose another --out",
                    )
                ],
            )


@contextmanager
def output_folder(
    folder: Path, force: bool = False, option: str = "--out", writes: tuple[str, ...] = ()
) -> Iterator[Path]:
    """Claims an output folder; yields a staging folder published when the block succeeds.

    Before the block runs: the folder is resolved (see the module docstring), locked, and
    must be empty or, with ``force``, hold only an earlier run's listed results (they are
    replaced; other files are left alone). If the block raises, or the command is
    interrupted or terminated, the staging folder is deleted and the folder is left exactly
    as it was.

    Args:
        folder: The output folder.
        option: The option that named it (for messages).
        force: Replace the results of an earlier run in ``folder``.
        writes: Names the command will write (those it knows before the work): one that is
            there and is not an earlier run's is refused before the work, not after it.

    Yields:
        The staging folder to write into.

    Raises:
        InputError: Before any work, when the folder cannot or must not be written.
    """
    shown = str(folder)
    real = Path(os.path.abspath(_resolve(Path(folder), option, shown, want_folder=True)))
    created = _create_parents(real.parent, option, shown)
    try:
        lock = _Lock(real, option, shown)
    except BaseException:
        _remove_folders(created)
        raise
    staging = None
    try:
        _remove_stale_staging(real.parent, hidden_prefix(real.name, "partial-"))
        if real.is_dir():
            _remove_stale_staging(real, INSIDE_STAGING)
        old = _check_folder(real, option, shown, force)
        if real.is_dir():
            _unlisted_conflicts(real, old, writes, option, shown)
        mounted = real.is_dir() and os.path.ismount(real)
        try:
            if mounted:  # a rename from beside it cannot cross into another file system
                staging, _ = fresh_name(
                    lambda n: os.mkdir(n, 0o777), real / "usv-drake", "partial-"
                )
            else:
                staging, _ = fresh_name(lambda n: os.mkdir(n, 0o777), real, "partial-")
        except OSError as error:
            raise InputError(
                option, [Problem(shown, f"cannot be written ({error.strerror})")]
            ) from None
        try:
            yield staging
            names = sorted(p.name for p in staging.iterdir() if p.name != MANIFEST)
            (staging / MANIFEST).write_text("".join(f"{n}\n" for n in names), encoding="utf-8")
            with signals_held():  # never half old, half new: a signal waits for the end
                if not real.exists():
                    os.rename(staging, real)  # one rename: the folder appears whole or not at all
                else:
                    _publish_into(staging, real, old, manifest=True)
        except WriteError:
            raise
        except OSError as error:
            raise _named(error, staging, shown) from error
    except BaseException:
        _remove_folders(created)
        raise
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
        lock.release()


@contextmanager
def output_files(paths: list[Path], option: str, force: bool = False) -> Iterator[Path]:
    """Claims files in one folder (``graph.dot`` and ``graph.svg``, say), staged until done.

    The staging folder's files of those names replace them when the block succeeds.

    Every path must be a plain file name's place: not a folder, not a link, and, unless
    ``force`` is given, not an existing file.

    Args:
        paths: The files (all in one folder); the first names the lock and the messages.
        option: The option that named them.
        force: Replace existing files of those names.

    Yields:
        The staging folder: write each file under its own name in it.

    Raises:
        InputError: Before any work, when a file cannot or must not be written.
    """
    first = Path(os.path.abspath(paths[0]))
    shown = str(paths[0])
    for path in map(Path, paths):
        if path.is_symlink():
            raise InputError(
                option, [Problem(str(path), f"is a link ({os.readlink(path)}); give a file path")]
            )
        if path.exists() and not path.is_file():
            raise InputError(option, [Problem(str(path), "exists and is not a file")])
    folder = first.parent
    created = _create_parents(folder, option, shown)
    try:
        lock = _Lock(first, option, shown)
    except BaseException:
        _remove_folders(created)
        raise
    staging = None
    try:
        _remove_stale_staging(folder, hidden_prefix(first.name, "partial-"))
        if not force:
            for path in map(Path, paths):
                if path.exists():
                    raise InputError(
                        option, [Problem(str(path), "already exists; use --force to replace it")]
                    )
        try:
            staging, _ = fresh_name(lambda n: os.mkdir(n, 0o777), first, "partial-")
        except OSError as error:
            raise InputError(
                option, [Problem(shown, f"cannot be written ({error.strerror})")]
            ) from None
        try:
            yield staging
            wanted = {Path(p).name for p in paths}
            with signals_held():  # every file or none: a signal waits for the end
                for entry in sorted(staging.iterdir()):
                    if entry.name in wanted:
                        os.replace(entry, folder / entry.name)
        except WriteError:
            raise
        except OSError as error:
            raise _named(error, staging, shown) from error
    except BaseException:
        _remove_folders(created)
        raise
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
        lock.release()


@contextmanager
def appended_file(path: Path, option: str = "--out") -> Iterator[tuple[Path, bool]]:
    """Claims a file that grows as a command works (a sweep's CSV): resolved and locked.

    The caller checks what the file holds before it changes it. A file this command
    created is removed again if the command fails before it holds a single complete row.

    Args:
        path: The file.
        option: The option that named it.

    Yields:
        The path, and whether it existed before the command.

    Raises:
        InputError: Before any work, when it is a folder, a link, or cannot be written.
    """
    path = Path(path)
    shown = str(path)
    if path.is_symlink():
        target = "nothing" if not path.exists() else os.readlink(path)
        raise InputError(option, [Problem(shown, f"is a link (to {target}); give a file path")])
    if path.exists() and not path.is_file():
        raise InputError(option, [Problem(shown, "is a folder, not a file")])
    created = _create_parents(path.parent, option, shown)
    try:
        lock = _Lock(path, option, shown)
    except BaseException:
        _remove_folders(created)
        raise
    existed = path.exists()
    try:
        if existed and not os.access(path, os.W_OK):
            raise InputError(
                option, [Problem(shown, f"cannot be written ({os.strerror(errno.EACCES)})")]
            )
        try:
            yield path, existed
        except WriteError:
            raise
        except OSError as error:
            raise _named(error, None, shown) from error
    except BaseException as error:
        if not existed and not isinstance(error, KeyboardInterrupt) and _rowless(path):
            with suppress(OSError):
                path.unlink()
        _remove_folders(created)
        raise
    finally:
        lock.release()


def _rowless(path: Path) -> bool:
    """Whether ``path`` holds at most a header line (nothing a run produced)."""
    try:
        return path.read_bytes().count(b"\n") <= 1
    except OSError:
        return False


@contextmanager
def staged_replacement(path: Path) -> Iterator[Path]:
    """A new file to write in place of ``path``, which stays as it was until the block ends.

    The caller holds ``path``'s lock (:func:`appended_file`). The new file is written in a
    staging folder beside it and replaces ``path`` only when the block succeeds; stopped
    or failed, the staging goes and ``path`` keeps every byte.

    Args:
        path: The file to replace.

    Yields:
        Where to write the new file.
    """
    path = Path(path)
    prefix = hidden_prefix(path.name, "partial-")
    _remove_stale_staging(path.parent, prefix)
    staging, _ = fresh_name(lambda n: os.mkdir(n, 0o777), path, "partial-")
    try:
        yield staging / path.name
        with signals_held():
            os.replace(staging / path.name, path)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
