"""Writing a user's file: the one place a workbook is written (a tool workbook by read,
vertical, steering and plot, the results of ``run -o``, a template by export).

The rules, the same for every command that writes:

* **Symbolic links**: the file a link points to is written; the link stays a link.
* **Refused before anything is computed** (``WorkbookError``, one line naming the path):
  a folder, a file name too long for the file system, a missing folder, a read-only
  file or folder, a file open in Excel (Excel's ``~$<name>`` lock file beside it).
* **Concurrent commands**: a command holds the file's lock, ``.~suskin-<tag>.lock``
  beside it, from reading the file to replacing it (an operating-system lock on that
  file, so a killed command never leaves it held). A second command on the same file
  waits for the first (at most ``LOCK_WAIT_S`` seconds) and then reads the first's
  result: no run is lost, and run names stay unique because the second sees the
  first's run sheet.
* **Temporary files**: the new content is written to ``.~suskin-<pid>-<tag>-<random>.tmp``
  in the same folder and then replaces the file in one step (``os.replace``), keeping its
  permission bits. A temporary file left by a killed command is removed by the next
  command on that file: it holds the lock, so no command of ours is still writing it.

``<tag>`` is 10 hex digits of a hash of the file name (case-folded), so the lock and temp
names stay short however long the workbook's name is.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import stat
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from addin.errors import WorkbookError

#: Longest wait (s) for another suskin command on the same file to finish.
LOCK_WAIT_S = 120.0
_POLL_S = 0.05
_PREFIX = ".~suskin-"
_held: dict[Path, int] = {}   # real path -> nesting depth of the locks this process holds

if sys.platform == "win32":
    import msvcrt

    def _try_lock(fd: int) -> bool:
        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
            return True
        except OSError:
            return False

    def _unlock(fd: int) -> None:
        os.lseek(fd, 0, os.SEEK_SET)
        msvcrt.locking(fd, msvcrt.LK_UNLCK, 1)
else:
    import fcntl

    def _try_lock(fd: int) -> bool:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return True
        except BlockingIOError:
            return False

    def _unlock(fd: int) -> None:
        fcntl.flock(fd, fcntl.LOCK_UN)


def _tag(real: Path) -> str:
    return hashlib.sha256(os.fsencode(real.name.casefold())).hexdigest()[:10]


def lock_path(real: Path) -> Path:
    """The lock file of the file ``real`` (symlinks already resolved)."""
    return real.with_name(f"{_PREFIX}{_tag(real)}.lock")


def is_read_only(path: Path) -> bool:
    """True when the file or folder ``path`` has no write permission bit at all (chmod
    444 / 555: read-only even for an administrator) or this user cannot write it."""
    return not os.access(path, os.W_OK) or not path.stat().st_mode & (
        stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH)


def refuse_read_only(path: Path, shown: Path | None = None) -> None:
    """WorkbookError when the file ``path`` exists and is read-only (``shown`` names it)."""
    if path.exists() and is_read_only(path):
        raise WorkbookError(f"{shown or path}: the file is read-only; make it writable or "
                            "choose another file")


def _name_max(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (AttributeError, OSError, ValueError):
        return 255


def _refuse_open_in_excel(*paths: Path) -> None:
    for path in paths:
        lock = path.with_name("~$" + path.name)
        if lock.exists():
            raise WorkbookError(f"{path}: the file is open in Excel (lock file {lock.name}); "
                                "close it and try again")


def writable_target(path: Path) -> Path:
    """The file to write for ``path`` (a symbolic link resolved to the file it points to),
    or WorkbookError when it cannot be written (see the module's rules)."""
    path = Path(path)
    try:
        real = Path(os.path.realpath(path))
        size, limit = len(os.fsencode(real.name)), _name_max(real.parent)
        if size > limit:
            raise WorkbookError(f"{real.parent / real.name[:40]}...: the file name is too long "
                                f"for the file system ({size} bytes, at most {limit})")
        if real.is_dir():
            raise WorkbookError(f"{path}: is a folder, not a file; give a file name "
                                f"such as {path / 'results.xlsx'}")
        if not real.parent.is_dir():
            raise WorkbookError(f"{real.parent}: folder not found")
        refuse_read_only(real, path)
        if is_read_only(real.parent):
            raise WorkbookError(f"{real.parent}: the folder is read-only (not writable)")
    except OSError as exc:   # ELOOP, EACCES, ENAMETOOLONG for the whole path, ...
        raise WorkbookError(f"{path}: {exc.strerror or exc}") from None
    _refuse_open_in_excel(path, real)
    return real


@contextmanager
def locked(path: Path) -> Iterator[Path]:
    """Hold ``path``'s lock (waiting for another command's) for a read-modify-write;
    yields the real file to read and to ``replace``. Nested use in one process is fine."""
    real = writable_target(path)
    if real in _held:
        _held[real] += 1
        try:
            yield real
        finally:
            _held[real] -= 1
        return
    lock, fd = _acquire(real, Path(path))
    _held[real] = 1
    try:
        _refuse_open_in_excel(Path(path), real)   # Excel may have opened it while we waited
        _remove_stale_temps(real)
        yield real
    finally:
        del _held[real]
        _release(lock, fd)


def replace(path: Path, write: Callable[[Path], None]) -> None:
    """Write ``path`` through ``write(temporary_path)``, then replace it in one step.

    Takes the lock unless the caller holds it. Nothing is left behind when ``write`` or
    the replace fails: the temporary file is removed and ``path`` is as it was.
    """
    with locked(path) as real:
        tmp = None
        try:
            fd, name = tempfile.mkstemp(prefix=f"{_PREFIX}{os.getpid()}-{_tag(real)}-",
                                        suffix=".tmp", dir=real.parent)
            os.close(fd)
            tmp = Path(name)
            write(tmp)
            if real.exists():
                shutil.copymode(real, tmp)
            else:
                umask = os.umask(0)
                os.umask(umask)
                os.chmod(tmp, 0o666 & ~umask)
            os.replace(tmp, real)
        except OSError as exc:
            raise WorkbookError(f"{path}: cannot write the file ({exc.strerror or exc})") from None
        finally:
            if tmp is not None:
                with suppress(FileNotFoundError):
                    tmp.unlink()


def _acquire(real: Path, shown: Path) -> tuple[Path, int]:
    lock = lock_path(real)
    deadline = time.monotonic() + LOCK_WAIT_S
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise WorkbookError(f"{lock}: cannot create the lock file ({exc.strerror})") from None
        if _try_lock(fd):
            if _same_file(fd, lock):
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode())
                return lock, fd
            _unlock(fd)   # the holder removed it as we opened it: take the new one
        owner = _owner(fd)
        os.close(fd)
        if time.monotonic() > deadline:
            raise WorkbookError(f"{shown}: another suskin command{owner} is still writing the "
                                f"file after {LOCK_WAIT_S:g} s (lock file {lock.name}); try "
                                "again when it has finished")
        time.sleep(_POLL_S)


def _same_file(fd: int, path: Path) -> bool:
    try:
        now = os.stat(path)
    except FileNotFoundError:
        return False
    mine = os.fstat(fd)
    return (mine.st_dev, mine.st_ino) == (now.st_dev, now.st_ino)


def _owner(fd: int) -> str:
    try:
        pid = os.pread(fd, 32, 0).decode().strip() if hasattr(os, "pread") else ""
    except OSError:
        pid = ""
    return f" (process {pid})" if pid.isdigit() else ""


def _release(lock: Path, fd: int) -> None:
    if sys.platform == "win32":   # an open file cannot be removed there: close first
        _unlock(fd)
        os.close(fd)
        with suppress(OSError):
            lock.unlink()
        return
    with suppress(OSError):       # remove while locked: a waiter sees a new file is needed
        lock.unlink()
    _unlock(fd)
    os.close(fd)


def _remove_stale_temps(real: Path) -> None:
    """Remove temporary files of ours for ``real`` (only called holding its lock)."""
    for stale in real.parent.glob(f"{_PREFIX}*-{_tag(real)}-*.tmp"):
        with suppress(OSError):
            stale.unlink()
