"""What an export folder holds, as far as reading it back needs: its kinds of folder, its file
names, the columns the export adds, and how CSV spells what text cannot hold.

`console.export` writes these folders; `console.store.dataset` reads them back as the dataset
of the store they came from. Both take the names from here, so the two never disagree.
"""

from __future__ import annotations

import re

import pyarrow as pa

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
