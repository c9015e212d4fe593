"""An export folder read back as a dataset, so `analyze` gives a collaborator who was sent the
export the same report as the store it came from.

An export folder is recognised by its files: `sessions.parquet` (Parquet), `sessions.csv` with
`data_dictionary.csv` (CSV), or `dataset_description.json` with `data/` (Psych-DS). CSV columns
are read back in the types the data dictionary gives (TRUE/FALSE as booleans, seeds' "s" text
as integers, ISO 8601 text as UTC timestamps, integer columns as integers), the JSON columns
from their sidecar files, and the columns the export added (row_id, value_unit, and
after_generation where the store has none: on events) are dropped, so each table is the frame the
store itself gives.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa

from console.errors import ConsoleError
from console.store.dataset_rows import TABLES, SessionInfo
from console.store.dataset_view import Dataset
from console.store.export_layout import (
    ADDED,
    DICTIONARY,
    JSON_COLUMNS,
    SEED_COLUMNS,
    SEED_PREFIX,
    SESSIONS_TABLE,
    SIDECARS,
    check_manifest,
    parse_keyword_filename,
)
from console.store.schema import TABLES as STORE_TABLES
from console.store.schema import schema as store_schema

_DROP = [c for c in ADDED if c != "session_status"]
_EXPORTED = (SESSIONS_TABLE, *TABLES)


class ExportSource:
    """An export folder's files (one per table, every session in it), each read once, in the
    types the store gives."""

    def __init__(
        self, kind: str, files: dict[str, Path], dictionary: Path | None, sidecars: Path
    ) -> None:
        self.kind = kind
        self.files = files
        self.sidecars = sidecars
        self._types: dict[tuple[str, str], str] = {}
        if dictionary is not None:
            d = pd.read_csv(dictionary, keep_default_na=False, dtype=str)
            self._types = dict(zip(zip(d["table"], d["name"], strict=True), d["type"], strict=True))
        self._frames: dict[str, pd.DataFrame] = {}

    def has_table(self, table: str, sessions: Sequence[SessionInfo]) -> bool:
        return table in self.files

    def session_parts(
        self, table: str, sessions: Sequence[SessionInfo]
    ) -> Iterator[tuple[SessionInfo, pd.DataFrame]]:
        if table not in self.files:
            return
        frame = self.read(table)
        frame = frame.drop(columns=[c for c in _DROP if c in frame and c not in _stored(table)])
        for session in sessions:
            part = frame[frame["session_id"] == session.session_id]
            if not part.empty:
                yield session, part.reset_index(drop=True)

    def row_groups(self, table: str, sessions: Sequence[SessionInfo]) -> Iterator[pa.Table]:
        for _, frame in self.session_parts(table, sessions):
            yield pa.Table.from_pandas(frame, preserve_index=False)

    def sessions_frame(self, sessions: Sequence[SessionInfo]) -> pd.DataFrame:
        frame = self.read(SESSIONS_TABLE)
        ids = {s.session_id for s in sessions}
        return frame[frame["session_id"].isin(ids)].reset_index(drop=True)

    def read(self, table: str) -> pd.DataFrame:
        if table not in self._frames:
            path = self.files[table]
            try:
                if self.kind == "parquet":
                    frame = pd.read_parquet(path)
                else:
                    frame = self._read_csv(table, path)
            except (OSError, ValueError) as exc:
                raise ConsoleError(f"cannot read {path}: {exc}") from exc
            self._frames[table] = frame
        return self._frames[table]

    def _read_csv(self, table: str, path: Path) -> pd.DataFrame:
        names = pd.read_csv(path, nrows=0).columns
        types = {c: self._types.get((table, c), "string") for c in names}
        text = [c for c, t in types.items() if t in ("string", "boolean", "datetime")]
        text += [c for c in names if c in SEED_COLUMNS]
        frame = pd.read_csv(path, dtype=dict.fromkeys(text, str))
        for column, kind in types.items():
            frame[column] = _typed(frame[column], kind, column in SEED_COLUMNS)
        sidecar = self.sidecars / SIDECARS[table] if table in SIDECARS else None
        if sidecar is not None and sidecar.is_file():
            frame = _with_json_columns(table, frame, json.loads(sidecar.read_text("utf-8")))
        return frame


def _stored(table: str) -> set[str]:
    """The columns the store itself writes for TABLE (none known for telemetry)."""
    return set(store_schema(table).names) if table in STORE_TABLES else set()


def _typed(values: pd.Series, kind: str, seed: bool) -> pd.Series:
    """A CSV column in the type the dictionary gives it."""
    if seed and kind == "integer":
        return _integers(values.str.removeprefix(SEED_PREFIX))
    if kind == "boolean":
        flags = values.map({"TRUE": True, "FALSE": False})
        return flags.astype(bool) if flags.notna().all() else flags
    if kind == "datetime":
        return pd.to_datetime(values, utc=True, format="ISO8601")
    if kind == "integer":
        return _integers(values)
    return values


def _integers(values: pd.Series) -> pd.Series:
    """int64, as the store's Parquet reads; float64 (NaN for missing) where a cell is empty,
    as pyarrow's to_pandas gives an integer column with nulls."""
    numbers = pd.to_numeric(values, errors="raise")
    if numbers.isna().any():
        return numbers.astype("float64")
    return numbers.astype("int64")


def _with_json_columns(table: str, frame: pd.DataFrame, sidecar: dict[str, Any]) -> pd.DataFrame:
    """FRAME with the JSON columns its CSV left to the sidecar put back."""
    frame = frame.copy()
    key, columns = JSON_COLUMNS[table]
    if key not in frame:
        return frame
    keys = [str(k) for k in frame[key]]
    for column in columns:
        name = column.removesuffix("_json")
        if table == SESSIONS_TABLE:  # every session has each, JSON null when it had none
            frame[column] = [
                json.dumps((sidecar.get(k) or {}).get(name), sort_keys=True) for k in keys
            ]
        else:  # a row without one has none
            frame[column] = [
                json.dumps(sidecar[k][name], sort_keys=True) if k in sidecar else None for k in keys
            ]
    return frame


def find_export(folder: Path) -> ExportSource | None:
    """The source of an export folder, or None when FOLDER is not one; ConsoleError for an
    export that did not finish or whose files changed since (`check_manifest`)."""
    source = _export_source(folder)
    if source is not None:
        check_manifest(folder)
    return source


def _export_source(folder: Path) -> ExportSource | None:
    if (folder / "sessions.parquet").is_file():
        files = {
            t: folder / f"{t}.parquet" for t in _EXPORTED if (folder / f"{t}.parquet").is_file()
        }
        return ExportSource("parquet", files, None, folder)
    if (folder / "sessions.csv").is_file() and (folder / DICTIONARY).is_file():
        files = {t: folder / f"{t}.csv" for t in _EXPORTED if (folder / f"{t}.csv").is_file()}
        return ExportSource("csv", files, folder / DICTIONARY, folder)
    if (folder / "dataset_description.json").is_file() and (folder / "data").is_dir():
        files = {}
        for path in sorted((folder / "data").glob("*_data.csv")):
            try:
                name = parse_keyword_filename(path.name).get("description", "")
            except ValueError:
                continue
            if name in _EXPORTED:
                files[name] = path
        if SESSIONS_TABLE in files:
            docs = folder / "documentation"
            dictionary = docs / DICTIONARY
            return ExportSource("csv", files, dictionary if dictionary.is_file() else None, docs)
    return None


def _missing(value: Any) -> bool:
    try:
        return bool(pd.isna(value))
    except (TypeError, ValueError):
        return False


def _session(row: dict[str, Any], root: Path) -> SessionInfo:
    """One row of the sessions table as the session it describes (JSON columns parsed)."""
    meta = {k: (None if _missing(v) else v) for k, v in row.items()}
    for column in JSON_COLUMNS[SESSIONS_TABLE][1]:
        text = meta.pop(column, None)
        meta[column.removesuffix("_json")] = json.loads(text) if text else None
    return SessionInfo(
        session_id=str(row["session_id"]),
        participant_id=str(row["participant_id"]),
        condition=str(row["condition"]),
        status=str(row["status"]),
        path=root,
        meta=meta,
    )


def read_export(folder: Path) -> Dataset:
    """An export folder as a Dataset (ConsoleError when it is not one)."""
    source = find_export(folder) if folder.is_dir() else None
    if source is None:
        raise ConsoleError(f"{str(folder)!r} is not an export folder (no sessions table)")
    sessions = [_session(row, folder) for row in source.read(SESSIONS_TABLE).to_dict("records")]
    if not sessions:
        raise ConsoleError(f"no sessions in the export {str(folder)!r}")
    notes = [f"read from a {source.kind} export: {folder}"]
    return Dataset(folder, sessions, notes, source)
