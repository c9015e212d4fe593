"""The sessions the start screen offers: those of people (not simulated participants) that can
be resumed, and the complete ones (to open their summary again), newest first. No Textual."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from console.store.sessions import COMPLETE, UNFINISHED, iter_sessions

#: Statuses listed: a complete session is listed to open its summary again.
LISTED: tuple[str, ...] = (*UNFINISHED, COMPLETE)


@dataclass(frozen=True, slots=True)
class SessionListing:
    path: Path
    session_id: str
    participant_id: str
    condition: str
    status: str
    generations: int | None
    started_at: str


def list_sessions(data_dir: str | Path) -> list[SessionListing]:
    """Sessions under DATA/sessions that can be resumed or have completed, newest first (from
    their session.json; an unreadable one is left out: `resume` on the command line says why)."""
    out: list[SessionListing] = []
    for entry in iter_sessions(data_dir):
        meta = entry.meta
        if meta is None or meta.get("status") not in LISTED or meta.get("subject"):
            continue  # unknown status, or a simulated participant's (`resume` runs those headless)
        out.append(
            SessionListing(
                path=entry.folder,
                session_id=entry.session_id,
                participant_id=str(meta.get("participant_id", "?")),
                condition=str(meta.get("condition", "?")),
                status=str(meta.get("status")),
                generations=meta.get("generations"),
                started_at=str(meta.get("started_at") or meta.get("created_at") or ""),
            )
        )
    return sorted(out, key=lambda s: s.started_at, reverse=True)
