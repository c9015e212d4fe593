"""A session folder's description, session.json, and the names of the store's files.

session.json holds the participant, condition, seed, full config, subject, software and
dependency versions, status and times. `session_meta` is the one strict reading of it: what it
refuses (a symbolic link, a folder holding data without a journal, a description without the keys
every reader needs) it refuses with one line saying what to do.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from collections.abc import Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

from console.store.files import StoreError, atomic_write_bytes, os_error_line, refuse_symlink

SESSIONS = "sessions"
JOURNAL = "journal.jsonl"
META = "session.json"
LOCK = ".lock"
_DEPENDENCIES = ("numpy", "scipy", "pybullet", "pyarrow", "pandas", "textual", "rich")


def iso_after(iso: str, seconds: float) -> str:
    """`iso_time` of the moment `seconds` after the `iso_time` string ISO."""
    import calendar

    whole, _, frac = iso.rstrip("Z").partition(".")
    epoch = calendar.timegm(time.strptime(whole, "%Y-%m-%dT%H:%M:%S")) + float(f"0.{frac or 0}")
    return iso_time(epoch + seconds)


def iso_time(epoch: float) -> str:
    """ISO 8601 UTC with milliseconds: 2026-01-31T09:15:02.123Z."""
    whole = int(epoch)
    ms = int(round((epoch - whole) * 1000))
    if ms == 1000:
        whole, ms = whole + 1, 0
    return time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(whole)) + f".{ms:03d}Z"


def software_versions() -> dict[str, str]:
    """Python, platform, this package and its dependencies, as recorded in session.json."""
    versions = {"python": sys.version.split()[0], "platform": platform.platform()}
    for name in ("hmhe-console", *_DEPENDENCIES):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def sessions_dir(data_dir: str | Path) -> Path:
    """DATA/sessions (not created)."""
    return Path(data_dir) / SESSIONS


# What session.json must hold for any reader to use it.
_META_KEYS = ("session_id", "participant_id", "condition", "status", "config")


def session_meta(path: str | Path) -> dict[str, Any] | None:
    """A session folder's session.json; None when there is no session there.

    No session: no folder, or a folder killed while it was being created (nothing in it but an
    empty or missing journal, a session.json, empty folders and the lock): it holds no
    participant data and `SessionStore.create` takes it over. A folder that holds anything else
    beside an empty or missing journal is refused (StoreError, saying what to do), never
    counted as empty; so is a symbolic link, an unreadable folder, and a session.json that is not
    a JSON object with the keys every reader needs.
    """
    path = Path(path)
    if not holds_session(path):
        return None
    return read_meta(path)


def session_status(path: str | Path) -> str | None:
    """The status in a session folder's session.json; None when there is no session there
    (see `session_meta`)."""
    meta = session_meta(path)
    return None if meta is None else str(meta.get("status"))


def holds_session(path: Path) -> bool:
    """True when the folder holds a session (a journal record); False when it holds nothing a
    participant gave; StoreError when it holds data but no journal to make sense of it."""
    refuse_symlink(path, " (a session folder)")
    try:
        names = set(os.listdir(path))
        journal_bytes = os.lstat(path / JOURNAL).st_size if JOURNAL in names else 0
    except FileNotFoundError:
        return False
    except OSError as exc:
        raise StoreError(f"cannot read {os_error_line(exc, path)}") from None
    if journal_bytes > 0:
        if META not in names:
            raise StoreError(
                f"{path}: {JOURNAL} holds records but {META} is missing; restore {META} from "
                "a backup (nothing was changed)"
            )
        return True
    data = sorted(n for n in names - {META, JOURNAL, LOCK} if not _scratch(path / n))
    if data:
        state = "empty" if JOURNAL in names else "missing"
        raise StoreError(
            f"{path}: holds {data[0]}{' and more' if len(data) > 1 else ''} but its {JOURNAL} is "
            f"{state}; the journal is the record of truth, so nothing was replaced: restore "
            f"{JOURNAL} from a backup, or move the folder out of {path.parent} to start afresh"
        )
    return False


def _scratch(path: Path) -> bool:
    """What creating a session leaves before it holds data: temporaries and empty folders."""
    if path.name.startswith(".") and path.name.endswith(".tmp"):
        return True
    try:
        return path.is_dir() and not path.is_symlink() and not any(path.iterdir())
    except OSError:
        return False


def read_meta(path: Path) -> dict[str, Any]:
    where = path / META
    try:
        meta = json.loads(where.read_bytes().decode("utf-8"))
    except OSError as exc:
        raise StoreError(f"cannot read {os_error_line(exc, where)}") from None
    except (UnicodeDecodeError, ValueError) as exc:
        raise StoreError(f"{where}: unreadable, not JSON ({exc})") from None
    if not isinstance(meta, dict):
        raise StoreError(f"{where}: not a session description (a JSON object is expected)")
    missing = [key for key in _META_KEYS if key not in meta]
    if missing:
        raise StoreError(f"{where}: no {missing[0]!r} key; restore {META} from a backup")
    return meta


def write_meta(path: Path, meta: Mapping[str, Any]) -> None:
    text = json.dumps(meta, indent=2, sort_keys=False, allow_nan=False) + "\n"
    atomic_write_bytes(path / META, text.encode("utf-8"))
