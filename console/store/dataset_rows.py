"""The rows of a dataset: one session's description, the key columns every row starts with,
the documented row order, and the sessions table.

Every row of every table carries `session_status` (from session.json) beside the key columns,
so an interrupted session can never be mixed with complete ones without it being visible.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa

from console.store.from_journal import derived_tables
from console.store.journal import read_journal
from console.store.meta import JOURNAL
from console.store.schema import TABLES as STORED_TABLES
from console.store.sessions import COMPLETE
from console.store.telemetry import telemetry_files

#: The dataset's tables, in the order they are exported: the per-session tables, then telemetry.
TABLES: tuple[str, ...] = (*STORED_TABLES, "telemetry")
#: Columns every exported row starts with.
KEY_COLUMNS: tuple[str, ...] = (
    "session_id",
    "participant_id",
    "condition",
    "session_status",
    "generation",
)
#: How each table's rows are ordered (after session_id), where the columns exist.
ROW_ORDER: dict[str, tuple[str, ...]] = {
    "trials": ("generation", "trial"),
    "individuals": ("generation", "individual"),
    "generations": ("generation",),
    "questionnaire": ("generation",),
    "events": (),  # the store's order is the session's timeline
    "telemetry": ("generation", "trial", "t"),
}


@dataclass(frozen=True)
class SessionInfo:
    """One session as `session.json` describes it (or an export's sessions table, with the
    export's folder as its path)."""

    session_id: str
    participant_id: str
    condition: str
    status: str
    path: Path
    meta: dict[str, Any] = field(repr=False, hash=False, compare=False)

    @property
    def complete(self) -> bool:
        return self.status == COMPLETE

    @property
    def tags(self) -> dict[str, str]:
        """The key values session.json gives every row of this session (all but generation)."""
        return {
            "session_id": self.session_id,
            "participant_id": self.participant_id,
            "condition": self.condition,
            "session_status": self.status,
        }

    def table_path(self, table: str) -> Path | None:
        path = self.path / f"{table}.parquet"
        return path if path.is_file() else None

    def table_paths(self, table: str) -> list[Path]:
        """The files holding a table: telemetry has one per rated trial (console.store.telemetry;
        a damaged one is left out, and noted by `read_dataset`)."""
        if table == "telemetry":
            return telemetry_files(self.path)[0]
        path = self.table_path(table)
        return [] if path is None else [path]


def tag_rows(frame: pd.DataFrame, session: SessionInfo) -> pd.DataFrame:
    """Put the session's key columns first; session.json is the truth for them."""
    frame = frame.copy()
    for name, value in session.tags.items():
        frame[name] = value
    first = [c for c in KEY_COLUMNS if c in frame.columns]
    return frame[first + [c for c in frame.columns if c not in first]]


def tag_arrow(chunk: pa.Table, session: SessionInfo) -> pa.Table:
    """`tag_rows` for an Arrow table (no pandas round trip for the large tables)."""
    n = chunk.num_rows
    columns: dict[str, pa.Array | pa.ChunkedArray] = {
        name: pa.array([value] * n, pa.string()) for name, value in session.tags.items()
    }
    if "generation" in chunk.column_names:
        columns["generation"] = chunk.column("generation")
    for name in chunk.column_names:
        columns.setdefault(name, chunk.column(name))
    return pa.table(columns)


def order_rows(frame: pd.DataFrame, table: str) -> pd.DataFrame:
    """A stable, documented row order: session, then the table's natural keys."""
    keys = ["session_id", *(c for c in ROW_ORDER.get(table, ()) if c in frame.columns)]
    keys = [k for k in keys if k in frame.columns]
    if not keys or frame.empty:
        return frame.reset_index(drop=True)
    return frame.sort_values(keys, kind="stable").reset_index(drop=True)


SESSION_COLUMNS: tuple[str, ...] = (
    "session_id",
    "participant_id",
    "condition",
    "status",
    "reason",
    "generations_planned",
    "generations_done",
    "resumed",
    "seed",
    "study_seed",
    "subject",
    "started_at",
    "ended_at",
    "pool_size",
    "n_rated",
    "estimator",
    "config_json",
    "versions_json",
    "participant_state_json",
    "sweep_json",
)


def final_participant_state(session_dir: Path) -> Any:
    """The simulated participant's state saved with the session's last rating or answer (None
    for people, or before the first): what a re-run of its final elites starts from."""
    path = session_dir / JOURNAL
    if not path.is_file():
        return None
    state = None
    for record in read_journal(path)[0]:
        if record.get("frontend_state") is not None:
            state = record["frontend_state"]
    return state


def _session_row(s: SessionInfo) -> dict[str, Any]:
    m = s.meta
    config = m.get("config") or {}
    evolution = config.get("evolution") or {}
    generations = derived_tables(s.path).table("generations")
    return {
        "session_id": s.session_id,
        "participant_id": s.participant_id,
        "condition": s.condition,
        "status": s.status,
        "reason": m.get("reason"),
        "generations_planned": m.get(
            "generations", (config.get("protocol") or {}).get("generations")
        ),
        "generations_done": 0 if generations is None else generations.num_rows,
        "resumed": m.get("resumed"),
        "seed": m.get("seed"),
        "study_seed": m.get("study_seed"),
        "subject": m.get("subject"),
        "started_at": m.get("started_at"),
        "ended_at": m.get("ended_at"),
        "pool_size": evolution.get("pool_size"),
        "n_rated": evolution.get("n_rated"),
        "estimator": evolution.get("estimator"),
        "config_json": json.dumps(config, sort_keys=True),
        "versions_json": json.dumps(m.get("versions"), sort_keys=True),
        "participant_state_json": json.dumps(final_participant_state(s.path), sort_keys=True),
        "sweep_json": json.dumps(m.get("sweep"), sort_keys=True),
    }


def sessions_frame(sessions: Iterable[SessionInfo]) -> pd.DataFrame:
    """The sessions table of a store's sessions: one row each, from session.json and journal."""
    frame = pd.DataFrame([_session_row(s) for s in sessions], columns=list(SESSION_COLUMNS))
    # Seeds are 64-bit; keep them exact (an all-null column would otherwise become float).
    for column in ("seed", "study_seed", "generations_planned", "resumed"):
        frame[column] = (
            frame[column].astype("Int64") if frame[column].notna().any() else frame[column]
        )
    return frame
