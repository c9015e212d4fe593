"""A dataset: sessions, their tables read once from a source (a store or an export folder),
and the notes on what was left out. Built by `console.store.dataset.read_dataset`."""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any, Protocol

import pandas as pd
import pyarrow as pa

from console.store.dataset_rows import KEY_COLUMNS, SessionInfo, order_rows


class Source(Protocol):
    """Where a dataset's tables come from (a store, or an export folder)."""

    def has_table(self, table: str, sessions: Sequence[SessionInfo]) -> bool: ...

    def session_parts(
        self, table: str, sessions: Sequence[SessionInfo]
    ) -> Iterator[tuple[SessionInfo, pd.DataFrame]]:
        """One session's part of TABLE at a time, tagged with the session's key columns."""
        ...

    def row_groups(self, table: str, sessions: Sequence[SessionInfo]) -> Iterator[pa.Table]:
        """TABLE one Parquet row group (one trial of telemetry) at a time, tagged."""
        ...

    def sessions_frame(self, sessions: Sequence[SessionInfo]) -> pd.DataFrame: ...


class Dataset:
    """Every session of one store (or export) and their tables read as one.

    `data.table("trials")` is the trials of every selected session, one DataFrame, read once.
    `data.select(include_incomplete=False)` gives the dataset restricted to complete sessions.
    """

    def __init__(
        self,
        root: Path,
        sessions: Iterable[SessionInfo],
        notes: list[str],
        source: Source,
        unreadable: Iterable[str] = (),
    ) -> None:
        self.root = root
        self.sessions = sorted(sessions, key=lambda s: s.session_id)
        self.notes = notes
        self.source = source
        # Why each session folder whose session.json does not read was left out (its condition
        # is unknown): a command refuses to go on without it unless told (--skip-unreadable).
        self.unreadable = list(unreadable)
        self._cache: dict[str, pd.DataFrame] = {}

    def __len__(self) -> int:
        return len(self.sessions)

    @property
    def session_frame(self) -> pd.DataFrame:
        """The sessions table: one row per session (`console.store.dataset_rows`)."""
        if "sessions" not in self._cache:
            self._cache["sessions"] = self.source.sessions_frame(self.sessions)
        return self._cache["sessions"]

    @property
    def incomplete(self) -> list[SessionInfo]:
        return [s for s in self.sessions if not s.complete]

    def select(self, include_incomplete: bool = False) -> Dataset:
        chosen = self.sessions if include_incomplete else [s for s in self.sessions if s.complete]
        return Dataset(self.root, chosen, list(self.notes), self.source, self.unreadable)

    def only(self, session_ids: Iterable[str]) -> Dataset:
        """The dataset of these sessions alone (ids not in it are ignored)."""
        wanted = set(session_ids)
        chosen = [s for s in self.sessions if s.session_id in wanted]
        return Dataset(self.root, chosen, list(self.notes), self.source, self.unreadable)

    def has_table(self, table: str) -> bool:
        return self.source.has_table(table, self.sessions)

    def iter_table(self, table: str) -> Iterator[tuple[SessionInfo, pd.DataFrame]]:
        """One session's part of a table at a time, tagged (keeps telemetry's memory bounded)."""
        return self.source.session_parts(table, self.sessions)

    def iter_arrow_row_groups(self, table: str) -> Iterator[pa.Table]:
        """The table one Parquet row group at a time as Arrow, tagged like `tag_rows` and in
        file order, so memory holds one trial."""
        return self.source.row_groups(table, self.sessions)

    def table(self, table: str) -> pd.DataFrame:
        """The table across all sessions (empty, with the key columns, when none wrote it)."""
        if table not in self._cache:
            parts = [frame for _, frame in self.iter_table(table) if not frame.empty]
            if parts:
                frame = pd.concat(parts, ignore_index=True, sort=False)
            else:
                frame = pd.DataFrame(columns=list(KEY_COLUMNS))
            self._cache[table] = order_rows(frame, table)
        return self._cache[table]

    def participant_states(self) -> dict[str, Any] | None:
        """session_id -> the simulated participant's final state (None for people); None when
        the source does not hold them (an export written before they were exported)."""
        frame = self.session_frame
        if "participant_state_json" not in frame:
            return None
        return {
            str(sid): None if not isinstance(text, str) else json.loads(text)
            for sid, text in zip(frame["session_id"], frame["participant_state_json"], strict=True)
        }
