"""What an export folder holds, as far as reading it back needs: its kinds of folder, its file
names, the columns the export adds, and how CSV spells what text cannot hold.

`console.export` writes these folders; `console.store.dataset` reads them back as the dataset
of the store they came from. Both take the names from here, so the two never disagree.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pyarrow as pa

from console.errors import ConsoleError

#: Every exported table: the sessions, the store's per-session tables, then telemetry.
SESSIONS_TABLE = "sessions"
DICTIONARY = "data_dictionary.csv"
#: columns the export adds to the store's tables
ADDED: dict[str, pa.DataType] = {
    "row_id": pa.int64(),
    "session_status": pa.string(),
    "after_generation": pa.int64(),
    "value_unit": pa.string(),
}
#: 63-bit integers: text in CSV, "s" and the digits (see `console.export.types`)
SEED_COLUMNS = frozenset({"seed", "study_seed", "world_seed"})
SEED_PREFIX = "s"
#: JSON-valued columns: a sidecar in CSV, keyed by the first column named
JSON_COLUMNS: dict[str, tuple[str, tuple[str, ...]]] = {
    "sessions": (
        "session_id",
        ("config_json", "versions_json", "participant_state_json", "sweep_json"),
    ),
    "events": ("row_id", ("detail",)),
}
#: the sidecar file of each table with JSON columns
SIDECARS: dict[str, str] = {"sessions": "sessions_config.json", "events": "events_detail.json"}

_KEY = re.compile(r"[a-z]+")
_VALUE = re.compile(r"[A-Za-z0-9]+")


def is_keyword(key: str) -> bool:
    """A Psych-DS keyword: lowercase letters."""
    return _KEY.fullmatch(key) is not None


def is_keyword_value(value: str) -> bool:
    """A Psych-DS keyword value: letters and digits."""
    return _VALUE.fullmatch(value) is not None


def parse_keyword_filename(name: str) -> dict[str, str]:
    """The keywords of a Psych-DS data file name (ValueError when it is not one)."""
    if not name.endswith("_data.csv"):
        raise ValueError(f"{name!r} does not end in _data.csv")
    pairs = name[: -len("_data.csv")].split("_")
    out: dict[str, str] = {}
    for pair in pairs:
        key, sep, value = pair.partition("-")
        if not sep or not is_keyword(key) or not is_keyword_value(value):
            raise ValueError(f"{pair!r} in {name!r} is not a keyword-value pair")
        out[key] = value
    return out


#: Written last by every export: the files it wrote and their sizes. A folder without it (an
#: export killed part-way) or whose files differ from it is not read as an export.
MANIFEST = "export_manifest.json"


def manifest_files(folder: Path) -> dict[str, int]:
    """Every file under FOLDER but the manifest and hidden temporary files, with its size."""
    return {
        str(p.relative_to(folder)): p.stat().st_size
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name != MANIFEST and not p.name.startswith(".")
    }


def check_manifest(folder: Path) -> None:
    """ConsoleError unless FOLDER's export finished and its files are the ones it wrote."""
    path = folder / MANIFEST
    try:
        listed = json.loads(path.read_text(encoding="utf-8"))["files"]
    except FileNotFoundError:
        raise ConsoleError(
            f"{folder}: an export that did not finish (no {MANIFEST}); export it again"
        ) from None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ConsoleError(f"{folder / MANIFEST}: unreadable ({exc})") from None
    present = manifest_files(folder)
    for name, size in listed.items():
        if name not in present:
            raise ConsoleError(f"{folder}: {name} is missing from the export; export it again")
        if present[name] != size:
            raise ConsoleError(f"{folder}: {name} changed since it was exported; export it again")
