"""Every session of a store as the monitor lists it: session.json, the status file, the lock.

State, in the monitor's words:
- running / paused: session.json says running and a process holds the session's lock (read from
  /proc/locks, without taking the lock); paused from the status file.
- interrupted: session.json says interrupted, or says running while no process holds the lock
  (the session crashed or was SIGKILLed; `resume` continues it).
- aborted, complete: as session.json says.
Where /proc/locks cannot be read the status file's pid is checked instead.

A live session's trial time, last rating, questionnaire progress and the time since the
participant's last input come from its status file; a status file older than `stale_s` is shown
as such (the session's process is alive but not publishing: a headless run, or a stalled one).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from console.live.status import read_status
from console.store.meta import LOCK
from console.store.sessions import INTERRUPTED, RUNNING, SessionEntry, iter_sessions, read_entry

STALE_S = 5.0
IDLE_S = 60.0


@dataclass(frozen=True)
class SessionRow:
    """One session as the monitor shows it."""

    path: Path
    session_id: str
    participant_id: str
    condition: str
    state: str
    generation: int | None  # 0-based; None when unknown
    n_generations: int | None
    trial: int | None
    n_trials: int | None
    trial_time_s: float | None
    last_rating: float | None
    questionnaire: tuple[int, int] | None  # (answered, items)
    idle_s: float | None  # since the participant's last input
    idle: bool  # idle_s over the threshold while running
    live: bool  # a fresh status file from the running process
    started_at: str
    status: dict[str, Any] | None = field(default=None, repr=False)

    @property
    def running(self) -> bool:
        return self.state in ("running", "paused")


def _locked_inodes() -> dict[tuple[int, int, int], int] | None:
    """(major, minor, inode) -> pid of every flock on the machine; None if unreadable."""
    try:
        text = Path("/proc/locks").read_text()
    except OSError:
        return None
    out: dict[tuple[int, int, int], int] = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) < 6 or parts[1] != "FLOCK":
            continue
        try:
            pid = int(parts[4])
            major, minor, inode = parts[5].split(":")
            out[(int(major, 16), int(minor, 16), int(inode))] = pid
        except ValueError:
            continue
    return out


def lock_holder(folder: Path, locks: dict[tuple[int, int, int], int] | None) -> int | None:
    """The pid holding the session's lock (0 when held but unknown), None when not held."""
    try:
        st = os.stat(folder / LOCK)
    except OSError:
        return None
    if locks is None:
        return None
    return locks.get((os.major(st.st_dev), os.minor(st.st_dev), st.st_ino))


def _pid_alive(pid: Any) -> bool:
    try:
        os.kill(int(pid), 0)
    except (OSError, ValueError, TypeError):
        return False
    return True


def session_row(
    folder: Path,
    now: float,
    *,
    idle_after_s: float = IDLE_S,
    stale_s: float = STALE_S,
    locks: dict[tuple[int, int, int], int] | None = None,
) -> SessionRow | None:
    """The row of one session folder (None when its session.json cannot be read)."""
    return _row(read_entry(folder), now, idle_after_s, stale_s, locks)


def _row(
    entry: SessionEntry,
    now: float,
    idle_after_s: float,
    stale_s: float,
    locks: dict[tuple[int, int, int], int] | None,
) -> SessionRow | None:
    folder, meta = entry.folder, entry.meta
    if meta is None:
        return None
    status = read_status(folder)
    if status is not None and status.get("session_id") != meta.get("session_id"):
        status = None
    state = str(meta.get("status", "?"))
    if state == RUNNING:
        if locks is not None:
            held = lock_holder(folder, locks) is not None
        else:
            held = status is not None and _pid_alive(status.get("pid"))
        if not held:
            state = INTERRUPTED
    fresh = status is not None and now - float(status.get("updated_at", 0.0)) <= stale_s
    live = state == RUNNING and fresh
    if live and status is not None and status.get("paused"):
        state = "paused"
    g = status.get("generation") if live and status else None
    q = status.get("questionnaire") if live and status else None
    last_input = status.get("last_input_at") if status else None
    idle_s = max(0.0, now - float(last_input)) if live and last_input is not None else None
    rating = (status or {}).get("last_rating") or {}
    return SessionRow(
        path=folder,
        session_id=entry.session_id,
        participant_id=str(meta.get("participant_id", "?")),
        condition=str(meta.get("condition", "?")),
        state=state,
        generation=int(g) if g is not None else None,
        n_generations=meta.get("generations"),
        trial=(status or {}).get("trial") if live else None,
        n_trials=(status or {}).get("n_trials") if live else None,
        trial_time_s=(status or {}).get("trial_time_s") if live else None,
        last_rating=rating.get("value"),
        questionnaire=(int(q["position"]), int(q["n_items"])) if q else None,
        idle_s=idle_s,
        idle=state == RUNNING and idle_s is not None and idle_s > idle_after_s,
        live=live,
        started_at=str(meta.get("started_at") or meta.get("created_at") or ""),
        status=status,
    )


def scan_sessions(
    data_dir: str | Path, now: float, *, idle_after_s: float = IDLE_S, stale_s: float = STALE_S
) -> list[SessionRow]:
    """Every readable session of the store, running ones first, then newest first."""
    locks = _locked_inodes()
    rows = [
        row
        for entry in iter_sessions(data_dir)
        if (row := _row(entry, now, idle_after_s, stale_s, locks)) is not None
    ]
    rows.sort(key=lambda r: r.started_at, reverse=True)
    rows.sort(key=lambda r: not r.running)
    return rows
