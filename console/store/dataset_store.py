"""A store read as a dataset: its sessions found by `console.store.sessions`, each table as the
session's journal says it is (`console.store.from_journal`), telemetry from its files."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from console.errors import ConsoleError
from console.store.dataset_rows import SessionInfo, sessions_frame, tag_arrow, tag_rows
from console.store.dataset_view import Dataset
from console.store.from_journal import derived_tables
from console.store.meta import META, sessions_dir
from console.store.schema import TABLES as STORED_TABLES
from console.store.sessions import SessionEntry, read_entry, scan_folder
from console.store.telemetry import telemetry_files


class StoreSource:
    """The tables of a store's session folders."""

    def has_table(self, table: str, sessions: Sequence[SessionInfo]) -> bool:
        if table in STORED_TABLES:
            return any(derived_tables(s.path).table(table) is not None for s in sessions)
        return any(s.table_paths(table) for s in sessions)

    def session_parts(
        self, table: str, sessions: Sequence[SessionInfo]
    ) -> Iterator[tuple[SessionInfo, pd.DataFrame]]:
        for session in sessions:
            if table in STORED_TABLES:
                stored = derived_tables(session.path).table(table)
                if stored is not None:
                    yield session, tag_rows(stored.to_pandas(), session)
                continue
            path = session.table_path(table)
            if path is None:
                continue
            try:
                frame = pq.read_table(path).to_pandas()
            except (OSError, ValueError) as exc:
                raise ConsoleError(f"cannot read {path}: {exc}") from exc
            yield session, tag_rows(frame, session)

    def row_groups(self, table: str, sessions: Sequence[SessionInfo]) -> Iterator[pa.Table]:
        for session in sessions:
            for path in session.table_paths(table):
                try:
                    parquet = pq.ParquetFile(path)
                    for i in range(parquet.num_row_groups):
                        yield tag_arrow(parquet.read_row_group(i), session)
                except (OSError, ValueError) as exc:
                    raise ConsoleError(f"cannot read {path}: {exc}") from exc

    def sessions_frame(self, sessions: Sequence[SessionInfo]) -> pd.DataFrame:
        return sessions_frame(sessions)


def _sessions_folder(data: Path) -> Path:
    """DATA may be the store root (with sessions/), the sessions folder itself, or one session."""
    if not data.exists():
        raise ConsoleError(f"data folder {str(data)!r} does not exist")
    if not data.is_dir():
        raise ConsoleError(f"data folder {str(data)!r} is not a folder")
    if (data / META).is_file():
        return data
    if sessions_dir(data).is_dir():
        return sessions_dir(data)
    if any(p.is_file() for p in data.glob(f"*/{META}")):
        return data
    raise ConsoleError(f"no sessions in {str(data)!r} (expected {str(sessions_dir(data))!r})")


def _session_info(entry: SessionEntry) -> SessionInfo | str:
    """The session of ENTRY, or why it is left out."""
    meta = entry.meta
    if meta is None:
        return f"{entry.folder.name}: {entry.problem}, left out"
    missing = [k for k in ("participant_id", "condition") if not meta.get(k)]
    if missing:
        return (
            f"{entry.folder.name}: unreadable {META} ({META} lacks {', '.join(missing)}), left out"
        )
    return SessionInfo(
        session_id=entry.session_id,
        participant_id=str(meta["participant_id"]),
        condition=str(meta["condition"]),
        status=str(meta.get("status") or "unknown"),
        path=entry.folder,
        meta=meta,
    )


def _session_notes(s: SessionInfo) -> list[str]:
    """What the reader must know of one session: damaged telemetry, and for an unfinished one
    what only its journal holds (exported, and marked incomplete)."""
    notes = [f"{s.session_id}: {p.name} damaged, left out" for p in telemetry_files(s.path)[1]]
    if not s.complete:
        derived = derived_tables(s.path)
        notes += derived.notes
        if derived.unfinished:
            notes.append(f"{s.session_id} ({s.status}): {'; '.join(derived.unfinished)}")
    return notes


def read_store(data: Path) -> Dataset:
    """Every session under DATA (a store, its sessions folder, or one session's folder)."""
    folder = _sessions_folder(data)
    entries = [read_entry(folder)] if (folder / META).is_file() else list(scan_folder(folder))
    sessions: list[SessionInfo] = []
    notes: list[str] = []
    unreadable: list[str] = []
    for entry in entries:
        found = _session_info(entry)
        if isinstance(found, str):
            notes.append(found)
            unreadable.append(
                f"{entry.folder}: {found.split(': ', 1)[1].removesuffix(', left out')}"
            )
        else:
            sessions.append(found)
    if not sessions:
        detail = f" ({'; '.join(notes)})" if notes else ""
        raise ConsoleError(f"no readable sessions in {str(folder)!r}{detail}")
    seen: dict[str, Path] = {}
    for s in sessions:
        if s.session_id in seen:
            raise ConsoleError(
                f"session id {s.session_id!r} appears twice ({seen[s.session_id]} and {s.path})"
            )
        seen[s.session_id] = s.path
    for s in sessions:
        notes += _session_notes(s)
    return Dataset(data, sessions, notes, StoreSource(), unreadable)
