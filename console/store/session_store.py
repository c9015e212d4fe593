"""An open session folder: its description, its journal, its tables, and its lock."""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq

from console.errors import ConsoleError
from console.store.files import (
    StoreError,
    atomic_write_all,
    fsync_dir,
    make_private_dir,
    os_error_line,
    refuse_foreign,
    refuse_symlink,
)
from console.store.journal import Journal
from console.store.lock import lock, unlock
from console.store.meta import (
    JOURNAL,
    holds_session,
    iso_time,
    read_meta,
    sessions_dir,
    software_versions,
    write_meta,
)
from console.store.schema import TABLES
from console.store.tables import ArrowTables
from console.store.telemetry import PARTS, TelemetryWriter, tidy, trial_key


class SessionStore:
    """An open session folder. Build with `create` or `open`."""

    def __init__(self, path: Path, meta: dict[str, Any], journal: Journal, lock_fd: int) -> None:
        self.path = path
        self.meta = meta
        self.journal = journal
        self.records: list[dict[str, Any]] = []
        self.repaired = 0  # bytes of a torn last journal line dropped on open
        self._lock_fd = lock_fd
        self._arrow: ArrowTables | None = None  # the tables' rows converted so far

    # -- opening -----------------------------------------------------------------------------
    @classmethod
    def create(
        cls, data_dir: str | Path, session_id: str, meta: Mapping[str, Any], *, now: float
    ) -> SessionStore:
        """Make DATA/sessions/<session_id>/ with session.json and an empty journal.

        ConsoleError if a session is there (a session is never overwritten) or another process
        holds the folder. The lock is taken first, before anything in the folder is judged or
        made, so two runs racing for one folder cannot undo each other's work: the second is
        refused. A folder left by a creation killed before its first record holds no data and is
        taken over; one holding data beside an empty journal is refused (see `session_meta`).
        """
        root = sessions_dir(data_dir)
        path = root / session_id
        try:
            make_private_dir(root)
            with contextlib.suppress(FileExistsError):
                os.mkdir(path, 0o700)
        except OSError as exc:
            raise StoreError(f"cannot create {os_error_line(exc, path)}") from None
        refuse_symlink(path, " (a session folder)")
        refuse_foreign(path)
        lock_fd = lock(path)
        try:
            if holds_session(path):
                raise ConsoleError(f"session {path} already exists")
            try:
                os.chmod(path, 0o700, follow_symlinks=False)
                make_private_dir(path / PARTS)
            except OSError as exc:
                raise StoreError(f"cannot create {os_error_line(exc, path)}") from None
            full = {
                **dict(meta),
                "session_id": session_id,
                "status": "running",
                "created_at": iso_time(now),
                "started_at": iso_time(now),
                "ended_at": None,
                "updated_at": iso_time(now),
                "resumed": 0,
                "versions": software_versions(),
                "store_format": 1,
            }
            write_meta(path, full)
            journal = Journal(path / JOURNAL)
        except BaseException:
            unlock(path, lock_fd)
            raise
        return cls(path, full, journal, lock_fd)

    @classmethod
    def open(cls, session_dir: str | Path, *, now: float) -> SessionStore:
        """Open an existing session for continuing it, in this folder whatever its name.

        The journal is read; a torn tail is dropped only when the first new record is written,
        so a resume refused after this leaves the journal as it found it.
        """
        path = Path(session_dir)
        refuse_symlink(path, " (a session folder)")
        if not path.is_dir():
            raise ConsoleError(f"{path}: no such session folder")
        lock_fd = lock(path)
        try:
            if not holds_session(path):
                raise ConsoleError(f"{path}: not a session folder (no {JOURNAL} record)")
            meta = read_meta(path)
            refuse_symlink(path / JOURNAL)
            journal, records, torn = Journal.open_existing(path / JOURNAL)
            make_private_dir(path / PARTS)
        except BaseException:
            unlock(path, lock_fd)
            raise
        store = cls(path, meta, journal, lock_fd)
        store.records, store.repaired = records, torn
        store.meta["versions_at_resume"] = software_versions()
        store.meta["updated_at"] = iso_time(now)
        return store

    # -- writing -----------------------------------------------------------------------------
    def update_meta(self, **changes: Any) -> None:
        """Rewrite session.json atomically with these keys changed."""
        self.meta.update(changes)
        self.meta["updated_at"] = iso_time(time.time())
        write_meta(self.path, self.meta)

    def write_tables(
        self, tables: Mapping[str, list[dict[str, Any]]], keys: Mapping[str, Any]
    ) -> None:
        """Write every table atomically (telemetry has its own files, see .telemetry), and
        make the renames of the trials' telemetry files since the last write durable."""
        journal_bytes = self.journal.path.stat().st_size  # the stamp `from_journal` checks
        if self._arrow is None or self._arrow.keys != dict(keys):
            self._arrow = ArrowTables(keys)
        arrow = {n: self._arrow.table(n, tables.get(n, []), journal_bytes) for n in TABLES}
        # One fsync per file, then one for the folder's renames together.
        atomic_write_all(
            [
                (self.path / f"{name}.parquet", lambda fh, t=arrow[name]: pq.write_table(t, fh))
                for name in TABLES
            ]
        )
        if (self.path / PARTS).is_dir():
            fsync_dir(self.path / PARTS)

    def telemetry_writer(
        self, generation: int, trial: int, constants: Mapping[str, Any], *, row_group: int
    ) -> TelemetryWriter:
        return TelemetryWriter(
            self.path / PARTS, trial_key(generation, trial), constants, row_group
        )

    def discard_partial_telemetry(self, rated: list[tuple[int, int]]) -> list[str]:
        """Drop telemetry of trials never rated (they will be run again), publish rated ones,
        set damaged files aside; returns one line per file set aside (see `.telemetry.tidy`)."""
        return tidy(self.path, {trial_key(g, k) for g, k in rated})

    def release_reserve(self) -> None:
        """Free the space kept in the lock file (see `_lock`) for the last words of a session
        stopping on a full disk: its stop record and its status."""
        if self._lock_fd >= 0:
            with contextlib.suppress(OSError):
                os.ftruncate(self._lock_fd, 0)

    def close(self) -> None:
        """Release the folder: the journal closed, empty scratch folders and the lock file
        removed (a closed session leaves only its data behind)."""
        self.journal.close()
        remove_empty_folders(self.path)
        if self._lock_fd >= 0:
            unlock(self.path, self._lock_fd)
            self._lock_fd = -1


def remove_empty_folders(path: Path) -> None:
    with contextlib.suppress(OSError):
        for entry in os.scandir(path):
            if entry.is_dir(follow_symlinks=False):
                with contextlib.suppress(OSError):
                    os.rmdir(entry.path)  # only an empty folder goes; never data
