"""The lock that keeps two processes from running one session at once."""

from __future__ import annotations

import contextlib
import fcntl
import os
from pathlib import Path

from console.errors import ConsoleError
from console.store.files import StoreError, open_private, os_error_line
from console.store.meta import LOCK

# Bytes kept allocated in the lock file while a session is open; freed when it stops, so that
# on a full disk its stop record and status can still be written (a session left "running"
# after a disk-full failure would look as if it were still being run).
RESERVE_BYTES = 256 * 1024


def lock(path: Path) -> int:
    """Hold an exclusive lock on the session so two processes never run it at once.

    The lock file is removed when the session is released (`_unlock`); a process that opened it
    just before that would hold a lock on a file no longer there, so the lock counts only when
    the file locked is still the one at the path.
    """
    lock = path / LOCK
    for _ in range(100):
        try:
            fd = open_private(lock, os.O_RDWR | os.O_CREAT)
        except OSError as exc:
            raise StoreError(f"cannot lock {os_error_line(exc, lock)}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise ConsoleError(f"session {path} is in use by another process") from None
        held, there = os.fstat(fd), _lstat(lock)
        if there is not None and (held.st_ino, held.st_dev) == (there.st_ino, there.st_dev):
            with contextlib.suppress(OSError):
                os.posix_fallocate(fd, 0, RESERVE_BYTES)
            return fd
        os.close(fd)
    raise StoreError(f"cannot lock {path}: its {LOCK} keeps being replaced")


def _lstat(path: Path) -> os.stat_result | None:
    try:
        return os.lstat(path)
    except FileNotFoundError:
        return None


def unlock(path: Path, fd: int) -> None:
    """Remove the lock file while still holding it, then release it."""
    with contextlib.suppress(OSError):
        os.unlink(path / LOCK)
    os.close(fd)
