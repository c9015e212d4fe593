"""Read an export back as a Study, so `analyze` gives a collaborator who was sent the export
the same report as the store it came from.

    from console.export.exported import load_any
    study = load_any("out")      # a store, or a Parquet, CSV or Psych-DS export folder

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
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa

from console.errors import ConsoleError
from console.export.study import KEY_COLUMNS, SessionInfo, Study, load_study, order_rows
from console.export.types import ADDED, SEED_COLUMNS, SEED_PREFIX, SIDECARS
from console.store.tables import TABLES as STORE_TABLES
from console.store.tables import schema as store_schema

_DROP = [c for c in ADDED if c != "session_status"]


class ExportedStudy(Study):
    """A Study whose tables are an export's files (one file per table, every session in it)."""

    def __init__(
        self,
        root: Path,
        sessions: list[SessionInfo],
        notes: list[str],
        reader: _ExportReader,
    ) -> None:
        super().__init__(root, sessions, notes)
        self._reader = reader

    @property
    def session_frame(self) -> pd.DataFrame:
        frame = self._reader.read("sessions")
        ids = {s.session_id for s in self.sessions}
        return frame[frame["session_id"].isin(ids)].reset_index(drop=True)

    def select(self, include_incomplete: bool = False) -> Study:
        chosen = self.sessions if include_incomplete else [s for s in self.sessions if s.complete]
        return ExportedStudy(self.root, chosen, list(self.notes), self._reader)

    def has_table(self, table: str) -> bool:
        return table in self._reader.files

    def iter_table(self, table: str):  # type: ignore[override]
        frame = self.table(table)
        for session in self.sessions:
            part = frame[frame["session_id"] == session.session_id]
            if not part.empty:
                yield session, part.reset_index(drop=True)

    def iter_arrow_row_groups(self, table: str):  # type: ignore[override]
        for _, frame in self.iter_table(table):
            yield pa.Table.from_pandas(frame, preserve_index=False)

    def table(self, table: str) -> pd.DataFrame:
        if table not in self._cache:
            if table not in self._reader.files:
                frame = pd.DataFrame(columns=list(KEY_COLUMNS))
            else:
                frame = self._reader.read(table)
                ids = {s.session_id for s in self.sessions}
                frame = frame[frame["session_id"].isin(ids)]
                stored = _stored_columns(table)  # the store's questionnaire has after_generation
                frame = frame.drop(
                    columns=[c for c in _DROP if c in frame.columns and c not in stored]
                )
            self._cache[table] = order_rows(frame, table)
        return self._cache[table]


def _stored_columns(table: str) -> set[str]:
    """The columns the store itself writes for TABLE (none known for telemetry)."""
    return set(store_schema(table).names) if table in STORE_TABLES else set()


class _ExportReader:
    """An export folder's files, each read once, in the types the store gives."""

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
            values = frame[column]
            if column in SEED_COLUMNS and kind == "integer":
                frame[column] = _integers(values.str.removeprefix(SEED_PREFIX))
            elif kind == "boolean":
                frame[column] = values.map({"TRUE": True, "FALSE": False})
                if frame[column].notna().all():
                    frame[column] = frame[column].astype(bool)
            elif kind == "datetime":
                frame[column] = pd.to_datetime(values, utc=True, format="ISO8601")
            elif kind == "integer":
                frame[column] = _integers(values)
        sidecar = self.sidecars / SIDECARS[table] if table in SIDECARS else None
        if sidecar is not None and sidecar.is_file():
            frame = _with_json_columns(table, frame, json.loads(sidecar.read_text("utf-8")))
        return frame


def _integers(values: pd.Series) -> pd.Series:
    """int64, as the store's Parquet reads; float64 (NaN for missing) where a cell is empty,
    as pyarrow's to_pandas gives an integer column with nulls."""
    numbers = pd.to_numeric(values, errors="raise")
    if numbers.isna().any():
        return numbers.astype("float64")
    return numbers.astype("int64")


def _with_json_columns(table: str, frame: pd.DataFrame, sidecar: dict[str, Any]) -> pd.DataFrame:
    frame = frame.copy()
    if table == "sessions":
        for column in ("config", "versions"):
            frame[f"{column}_json"] = [
                json.dumps((sidecar.get(str(s)) or {}).get(column), sort_keys=True)
                for s in frame["session_id"]
            ]
    elif table == "events" and "row_id" in frame:
        frame["detail"] = [
            json.dumps(sidecar[str(r)]["detail"], sort_keys=True) if str(r) in sidecar else None
            for r in frame["row_id"]
        ]
    return frame


def find_export(folder: Path) -> _ExportReader | None:
    """The reader of an export folder, or None when FOLDER is not one."""
    from console.export.psychds import parse_keyword_filename
    from console.export.study import TABLES

    tables = ("sessions", *TABLES)
    if (folder / "sessions.parquet").is_file():
        files = {t: folder / f"{t}.parquet" for t in tables if (folder / f"{t}.parquet").is_file()}
        return _ExportReader("parquet", files, None, folder)
    if (folder / "sessions.csv").is_file() and (folder / "data_dictionary.csv").is_file():
        files = {t: folder / f"{t}.csv" for t in tables if (folder / f"{t}.csv").is_file()}
        return _ExportReader("csv", files, folder / "data_dictionary.csv", folder)
    if (folder / "dataset_description.json").is_file() and (folder / "data").is_dir():
        files = {}
        for path in sorted((folder / "data").glob("*_data.csv")):
            try:
                name = parse_keyword_filename(path.name).get("description", "")
            except ValueError:
                continue
            if name in tables:
                files[name] = path
        if "sessions" in files:
            docs = folder / "documentation"
            dictionary = docs / "data_dictionary.csv"
            return _ExportReader("csv", files, dictionary if dictionary.is_file() else None, docs)
    return None


def load_export(folder: str | Path) -> ExportedStudy:
    """An export folder as a Study (ConsoleError when it is not one)."""
    root = Path(folder)
    reader = find_export(root) if root.is_dir() else None
    if reader is None:
        raise ConsoleError(f"{str(root)!r} is not an export folder (no sessions table)")
    sessions_frame = reader.read("sessions")
    sessions = []
    for row in sessions_frame.to_dict("records"):
        meta = {k: (None if _missing(v) else v) for k, v in row.items()}
        for column in ("config_json", "versions_json"):
            text = meta.pop(column, None)
            meta[column.removesuffix("_json")] = json.loads(text) if text else None
        sessions.append(
            SessionInfo(
                session_id=str(row["session_id"]),
                participant_id=str(row["participant_id"]),
                condition=str(row["condition"]),
                status=str(row["status"]),
                path=root,
                meta=meta,
            )
        )
    if not sessions:
        raise ConsoleError(f"no sessions in the export {str(root)!r}")
    notes = [f"read from a {reader.kind} export: {root}"]
    return ExportedStudy(root, sessions, notes, reader)


def _missing(value: Any) -> bool:
    try:
        return bool(pd.isna(value))
    except (TypeError, ValueError):
        return False


def load_any(data: str | Path) -> Study:
    """A session store, or an export folder (Parquet, CSV, Psych-DS) as the same Study."""
    path = Path(data)
    if path.is_dir() and find_export(path) is not None:
        return load_export(path)
    return load_study(path)
