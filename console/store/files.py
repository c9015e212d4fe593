"""Private, durable files: folders 0700, files 0600, atomic replacement with fsync.

Participant data is for the machine's owner alone, so every folder and file the store makes is
created with owner-only permissions (set explicitly, whatever the umask). A file is replaced
atomically: written to a hidden temporary beside it, fsynced, renamed over the old one, and the
folder fsynced, so a reader (or a power cut) sees the old file or the new one, never half of one.

Nothing is written through a symbolic link: files are opened with O_NOFOLLOW (a link where a
file should be is refused in one line, naming it), and a folder the store makes or tightens is
checked with lstat first. A link could point anywhere (another session, another user's file), so
following it would write participant data where no one looks for it, or chmod a stranger's file.
"""

from __future__ import annotations

import contextlib
import errno
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import BinaryIO

from console.errors import ConsoleError

DIR_MODE = 0o700
FILE_MODE = 0o600


class StoreError(ConsoleError):
    """The session store cannot read or write (full disk, permissions, damage): one line."""


def describe_os_error(exc: OSError) -> str:
    """'No space left on device' rather than '[Errno 28] ...: path'."""
    if exc.errno == errno.ELOOP:
        return "is a symbolic link; refusing to write through it"
    return exc.strerror or errno.errorcode.get(exc.errno or 0, "") or str(exc)


def os_error_line(exc: OSError, path: Path | str | None = None) -> str:
    """One line for an OSError, naming its path: 'DATA/sessions: Permission denied'."""
    where = path if path is not None else exc.filename
    why = describe_os_error(exc)
    return f"{where}: {why}" if where is not None else why


def refuse_symlink(path: Path, what: str = "") -> None:
    """StoreError (one line) when `path` is a symbolic link; nothing is written through one."""
    if path.is_symlink():
        raise StoreError(
            f"{path}: is a symbolic link{what}; refusing to write through it "
            "(replace it with the real file or folder)"
        )


def make_private_dir(path: Path, *, tighten: bool = True) -> Path:
    """Create `path` (and missing parents) as 0700 folders; an existing one is tightened
    (unless `tighten` is False: an output folder the user chose, such as /tmp, is theirs).

    The folders created here, and `path` itself, must not be symbolic links (StoreError): a
    parent that already exists is the user's choice of place and is left as it is.
    """
    missing = []
    p = path
    while not os.path.lexists(p):
        missing.append(p)
        p = p.parent
    for d in reversed(missing):
        with contextlib.suppress(FileExistsError):
            os.mkdir(d, DIR_MODE)
        refuse_symlink(d)
        os.chmod(d, DIR_MODE, follow_symlinks=False)
    refuse_symlink(path)
    if tighten and path.is_dir():
        refuse_foreign(path)
        if path.lstat().st_mode & 0o077:
            os.chmod(path, DIR_MODE, follow_symlinks=False)
    return path


def refuse_foreign(path: Path) -> None:
    """StoreError unless the running user owns `path`: a store folder another user made (or
    took) stays theirs whatever its mode, and its owner can move sessions out of it."""
    owner = path.lstat().st_uid
    if owner != os.geteuid():
        raise StoreError(
            f"{path}: owned by {_user_name(owner)}, not by {_user_name(os.geteuid())} who runs "
            "the console; a store folder must belong to the user who writes it"
        )


def _user_name(uid: int) -> str:
    try:
        import pwd

        return f"{pwd.getpwuid(uid).pw_name} (uid {uid})"
    except (KeyError, ImportError):
        return f"uid {uid}"


def fsync_dir(path: Path) -> None:
    """Make a rename or a new file in `path` durable."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def open_private(path: Path, flags: int) -> int:
    """os.open with owner-only permissions, enforced even on an existing file; never through a
    symbolic link (OSError ELOOP, which `describe_os_error` words as a link)."""
    fd = os.open(path, flags | os.O_CLOEXEC | os.O_NOFOLLOW, FILE_MODE)
    os.fchmod(fd, FILE_MODE)
    return fd


def atomic_write(path: Path, write: Callable[[BinaryIO], None]) -> None:
    """Write `path` atomically through `write(fileobj)`; StoreError (one line) on failure.

    On failure the old file (if any) is untouched and the temporary is removed.
    """
    atomic_write_all([(path, write)])


def atomic_write_all(files: Sequence[tuple[Path, Callable[[BinaryIO], None]]]) -> None:
    """`atomic_write` for several files: each one written to its temporary, fsynced and renamed
    in turn, then each folder fsynced once for all its renames (one folder fsync per batch, not
    per file: the renames become durable together). StoreError (one line) on the first failure:
    that file is untouched, the ones renamed before it stay replaced (each file is whole, old or
    new) and are made durable all the same."""
    renamed: dict[Path, Path] = {}  # folder -> its last file renamed, in order
    try:
        for path, write in files:
            _write_and_rename(path, write)
            renamed[path.parent] = path
    except BaseException:
        for folder in renamed:
            with contextlib.suppress(OSError):
                fsync_dir(folder)
        raise
    for folder, path in renamed.items():
        try:
            fsync_dir(folder)
        except OSError as exc:
            raise StoreError(f"cannot write {path}: {describe_os_error(exc)}") from None


def _write_and_rename(path: Path, write: Callable[[BinaryIO], None]) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.unlink(missing_ok=True)  # a stale temporary (or a link put there) is ours to drop
        fd = open_private(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        # A link at `path` is replaced by the file, never written through.
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)
        raise StoreError(f"cannot write {path}: {describe_os_error(exc)}") from None


def atomic_write_bytes(path: Path, data: bytes) -> None:
    def write(fh: BinaryIO) -> None:
        fh.write(data)

    atomic_write(path, write)


def make_output_dir(path: Path) -> Path:
    """An output folder (export, analyze, sweep reports): the folders made are 0700, one that
    already exists is left as the user has it. A symbolic link is refused (StoreError)."""
    return make_private_dir(path, tighten=False)
