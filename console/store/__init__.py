"""The session store: one folder per session, a journal, and Parquet tables.

    DATA/                         --data (default ./data where the console starts), 0700
      sessions/<session_id>/      0700
        session.json              participant, condition, seed, full config, subject, software
                                  and dependency versions, status, created/started/ended times
        journal.jsonl             append-only, one fsynced JSON record per event (see .journal)
        trials.parquet  individuals.parquet  generations.parquet  questionnaire.parquet
        events.parquet                         (see .tables)
        telemetry/g000-t00.parquet  one file per rated trial, append-only (see .telemetry)
        .lock                     held (flock) by the process running the session

Files are 0600. Tables are replaced atomically (each: temp, fsync, rename; then one fsync of
the folder for all the renames) at every generation's end, when the session stops, and at its
end; they are always rebuildable from the journal, which is the record of truth. Status is one
of running, interrupted, aborted, complete (a SIGKILLed session stays "running" with no lock
holder; it can be resumed).
"""

from __future__ import annotations

from console.store.files import StoreError
from console.store.journal import JournalError
from console.store.meta import (
    JOURNAL,
    LOCK,
    META,
    SESSIONS,
    iso_time,
    session_meta,
    session_status,
    sessions_dir,
    software_versions,
)
from console.store.schema import schema
from console.store.session_store import SessionStore
from console.store.sessions import (
    ABORTED,
    COMPLETE,
    INTERRUPTED,
    RUNNING,
    STATUSES,
    UNFINISHED,
    SessionEntry,
    iter_sessions,
)

__all__ = [
    "ABORTED",
    "COMPLETE",
    "INTERRUPTED",
    "JOURNAL",
    "LOCK",
    "META",
    "RUNNING",
    "SESSIONS",
    "STATUSES",
    "UNFINISHED",
    "JournalError",
    "SessionEntry",
    "SessionStore",
    "StoreError",
    "iso_time",
    "iter_sessions",
    "schema",
    "session_meta",
    "session_status",
    "sessions_dir",
    "software_versions",
]
