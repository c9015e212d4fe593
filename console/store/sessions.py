"""The sessions of a store, found in one place, and the statuses a session can have.

    for entry in iter_sessions("data"):      # every folder under DATA/sessions, by name
        if entry.meta is None:
            print(entry.folder, entry.problem)   # no session.json, or not one that reads

Every reader of the store (the start screen's list, the study plan, the monitor, the dataset)
finds sessions here, so they agree on what a session folder is. This reading is tolerant: it
never raises for one bad folder, it says why that folder has no description; what each reader
does with such a folder (leave it out silently, or note it) is the reader's decision.
`console.store.meta.session_meta` is the strict reading a session about to be opened gets.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from console.store.meta import META, sessions_dir

RUNNING = "running"
INTERRUPTED = "interrupted"  # stopped by the experimenter or a signal; resumable
ABORTED = "aborted"  # stopped by the participant; resumable
COMPLETE = "complete"
#: Every status session.json can hold (a SIGKILLed session stays "running" with no lock holder).
STATUSES: tuple[str, ...] = (RUNNING, INTERRUPTED, ABORTED, COMPLETE)
#: A session not finished: it can be resumed.
UNFINISHED: tuple[str, ...] = (RUNNING, INTERRUPTED, ABORTED)


@dataclass(frozen=True, slots=True)
class SessionEntry:
    """One folder of a store's sessions and its session.json (or why it has none that reads)."""

    folder: Path
    session_id: str  # session.json's, else the folder's name
    meta: dict[str, Any] | None = field(repr=False)
    problem: str | None = None  # why meta is None

    @property
    def status(self) -> str | None:
        return None if self.meta is None else str(self.meta.get("status"))


def read_entry(folder: Path) -> SessionEntry:
    """FOLDER as a session: its session.json read as a JSON object, or the reason it is not."""
    where = folder / META
    if not where.is_file():
        return SessionEntry(folder, folder.name, None, f"no {META}")
    try:
        meta = json.loads(where.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        return SessionEntry(folder, folder.name, None, f"unreadable {META} ({exc})")
    if not isinstance(meta, dict):
        return SessionEntry(folder, folder.name, None, f"unreadable {META} (not an object)")
    return SessionEntry(folder, str(meta.get("session_id") or folder.name), meta)


def scan_folder(folder: Path) -> Iterator[SessionEntry]:
    """Every sub-folder of FOLDER (a folder of sessions) as a session, in name order."""
    if not folder.is_dir():
        return
    for path in sorted(p for p in folder.iterdir() if p.is_dir()):
        yield read_entry(path)


def iter_sessions(data_dir: str | Path) -> Iterator[SessionEntry]:
    """Every folder under DATA/sessions as a session, in name order (none when there is no
    DATA/sessions)."""
    yield from scan_folder(sessions_dir(data_dir))
