"""Write a study's tables as tidy files: Parquet, CSV, or a Psych-DS dataset.

One file per table (`sessions`, `trials`, `individuals`, `generations`, `questionnaire`, `events`,
and `telemetry` when asked), one row per observation, `row_id` (1..n, unique within the file) and
the key columns (session_id, participant_id, condition, session_status, generation) first. The
data dictionary (`data_dictionary.csv`: table, name, type, unit, description) is written beside.

Decisions a reader of the files should know:
- Incomplete sessions (interrupted, still running, aborted) are exported, with their status on
  every row (`session_status`) and in the `sessions` table; `complete_only=True` leaves them out.
  Export preserves data; it is analysis that excludes them by default.
- CSV is UTF-8 with a header row; a missing value (null or NaN) is an empty cell (pandas, R's
  read.csv, SPSS and DuckDB all read it as missing); floats are written with full round-trip
  precision, booleans as true/false; text is quoted only where it must be.
- Telemetry is streamed one row group (one trial) at a time, as Arrow tables straight from the
  store's files to the output, so memory stays bounded by one trial's ticks whatever the study's
  size; rows keep the store's order (generation, trial, tick).
- Every file is written to a temporary name and renamed into place, and is readable by its owner
  only (0600), like the store it comes from: it is participant data.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from console.errors import ConsoleError
from console.export.dictionary import data_dictionary, describe
from console.export.types import csv_ready, csv_schema, json_sidecar, typed
from console.store.dataset import TABLES, Dataset
from console.store.export_layout import SIDECARS
from console.store.files import fsync_dir, make_output_dir

FORMATS: tuple[str, ...] = ("parquet", "csv", "psych-ds")
BATCH_ROWS = 65_536
_FILE_MODE = 0o600


@dataclass
class ExportResult:
    """What an export wrote."""

    out: Path
    format: str
    files: list[Path] = field(default_factory=list)
    rows: dict[str, int] = field(default_factory=dict)
    sessions: int = 0
    incomplete: list[tuple[str, str]] = field(default_factory=list)  # (session_id, status)
    notes: list[str] = field(default_factory=list)
    dictionary: pd.DataFrame | None = None
    sidecars: dict[str, dict[str, Any]] = field(default_factory=dict)  # table -> JSON columns


def refuse_non_empty(out: Path, force: bool, what: str) -> list[str]:
    """Raise a one-line ConsoleError when OUT holds anything and FORCE is not given (a second
    run must not silently mix with or overwrite the first); the names found, with FORCE."""
    if not out.is_dir():
        return []
    found = sorted(p.name for p in out.iterdir())
    if found and not force:
        shown = ", ".join(found[:3]) + (", ..." if len(found) > 3 else "")
        raise ConsoleError(
            f"{what} folder {str(out)!r} is not empty ({shown}); "
            "choose an empty or new folder, or --force to write into it"
        )
    return found


def ensure_writable(out: Path) -> None:
    """Create OUT (owner-only) and prove a file can be written there, or raise one line."""
    try:
        make_output_dir(out)
        with tempfile.NamedTemporaryFile(dir=out, prefix=".probe-"):
            pass
    except OSError as exc:
        reason = exc.strerror or exc.__class__.__name__
        raise ConsoleError(f"cannot write to output folder {str(out)!r}: {reason}") from exc


@contextlib.contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """Yield a temporary path beside PATH; on success fsync it and rename it onto PATH."""
    fd, tmp_name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, _FILE_MODE)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        fsync_dir(path.parent)  # the rename itself is durable only once its folder is
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def with_row_id(chunk: pa.Table, start: int = 1) -> pa.Table:
    if "row_id" in chunk.column_names:
        chunk = chunk.drop_columns(["row_id"])
    ids = pa.array(np.arange(start, start + chunk.num_rows, dtype=np.int64))
    return chunk.add_column(0, pa.field("row_id", pa.int64()), ids)


def table_chunks(study: Dataset, table: str, notes: list[str] | None = None) -> Iterator[pa.Table]:
    """The table in order, as one Arrow table in its declared types (`console.export.types`),
    or one per trial (row group) for telemetry."""
    if table == "telemetry":
        yield from study.iter_arrow_row_groups(table)  # the store's order: generation, trial
        return
    frame = study.session_frame if table == "sessions" else study.table(table)
    chunk = pa.Table.from_pandas(frame, preserve_index=False).replace_schema_metadata(None)
    yield typed(table, chunk, [] if notes is None else notes)


def target_schema(study: Dataset, table: str, first: pa.Table) -> pa.Schema:
    """The file's schema: row_id, then the chunk's (keys first); for telemetry the union of
    every session's columns, so sessions written with different columns still share one file."""
    if table != "telemetry":
        return with_row_id(first.slice(0, 0)).schema
    try:
        stored = pa.unify_schemas(
            [pq.read_schema(p) for s in study.sessions for p in s.table_paths(table)]
        )
    except (pa.ArrowInvalid, pa.ArrowTypeError) as exc:
        raise ConsoleError(f"telemetry columns disagree between sessions: {exc}") from exc
    fields = {f.name: f for f in with_row_id(first.slice(0, 0)).schema}
    for f in stored:
        fields.setdefault(f.name, f.remove_metadata())
    return pa.schema(list(fields.values()))


def conform(chunk: pa.Table, schema: pa.Schema) -> pa.Table:
    """CHUNK with SCHEMA's columns in its order and types (missing columns null)."""
    if chunk.schema.remove_metadata().equals(schema.remove_metadata()):
        return chunk
    index = {name: i for i, name in enumerate(chunk.column_names)}
    arrays = []
    for f in schema:
        if f.name not in index:
            arrays.append(pa.nulls(chunk.num_rows, f.type))
            continue
        column = chunk.column(index[f.name])
        arrays.append(column if column.type == f.type else column.cast(f.type))
    return pa.Table.from_arrays(arrays, schema=schema)


def _described(schema: pa.Schema, table: str) -> pa.Schema:
    fields = []
    for f in schema:
        unit, description = describe(table, f.name)
        fields.append(f.with_metadata({"description": description, "unit": unit}))
    return pa.schema(fields)


def _without_nan(chunk: pa.Table) -> pa.Table:
    """NaN as a missing value: CSV readers agree on an empty cell, not on "nan"."""
    for i, f in enumerate(chunk.schema):
        if pa.types.is_floating(f.type):
            column = chunk.column(i)
            chunk = chunk.set_column(i, f, pc.if_else(pc.is_nan(column), None, column))
    return chunk


def _stream(
    path: Path,
    study: Dataset,
    table: str,
    open_writer: Callable[[Path, pa.Schema], Any],
    result: ExportResult,
    csv: bool = False,
) -> tuple[int, pa.Schema]:
    """Write every chunk of TABLE through the writer OPEN_WRITER makes; (rows, the file's
    schema). With CSV, each chunk as `csv_ready` makes it, its JSON columns into
    `result.sidecars`."""
    rows = 0
    chunks = table_chunks(study, table, result.notes)
    # A telemetry file with no row group yet (a session stopped before its first trial ended)
    # still gives the file its columns.
    empty = pa.table({k: pa.array([], pa.string()) for k in ("session_id", "participant_id")})
    first = next(chunks, empty)
    schema = target_schema(study, table, first)
    file_schema = csv_schema(table, schema) if csv else schema
    json_chunks: list[pa.Table] = []
    with atomic_path(path) as tmp:
        writer = open_writer(tmp, _described(file_schema, table))
        try:
            # Trials are small; gather them into row groups of about BATCH_ROWS rows (bounded
            # memory, far fewer and larger row groups than one per trial).
            pending: list[pa.Table] = []
            size = 0
            for chunk in itertools.chain([first], chunks):
                chunk = conform(with_row_id(chunk, rows + size + 1), schema)
                if csv:
                    json_chunks.append(chunk)
                    chunk = csv_ready(table, chunk)
                pending.append(chunk)
                size += chunk.num_rows
                if size >= BATCH_ROWS:
                    writer.write_table(pa.concat_tables(pending))
                    rows, pending, size = rows + size, [], 0
            if pending:
                writer.write_table(pa.concat_tables(pending))
                rows += size
        finally:
            writer.close()
    sidecar = json_sidecar(table, json_chunks) if csv else None
    if sidecar is not None:
        result.sidecars[table] = sidecar
    # the dictionary describes each written column by its logical type (a CSV's TRUE/FALSE is
    # boolean, its seed text an integer)
    return rows, pa.schema([f for f in schema if f.name in file_schema.names])


def write_parquet(
    path: Path, study: Dataset, table: str, result: ExportResult
) -> tuple[int, pa.Schema]:
    """One Parquet file; each column's description and unit go in its field metadata."""
    return _stream(path, study, table, lambda tmp, schema: pq.ParquetWriter(tmp, schema), result)


class _CsvWriter:
    def __init__(self, path: Path, schema: pa.Schema) -> None:
        self._writer = pacsv.CSVWriter(
            str(path), schema, write_options=pacsv.WriteOptions(quoting_style="needed")
        )

    def write_table(self, chunk: pa.Table) -> None:
        self._writer.write_table(_without_nan(chunk))

    def close(self) -> None:
        self._writer.close()


def write_csv(
    path: Path, study: Dataset, table: str, result: ExportResult
) -> tuple[int, pa.Schema]:
    """One CSV file: UTF-8, one header row, a missing value as an empty cell, types as
    `console.export.types.csv_ready` writes them."""
    return _stream(path, study, table, _CsvWriter, result, csv=True)


Writer = Callable[[Path, Dataset, str, ExportResult], tuple[int, pa.Schema]]


def export_tables(
    study: Dataset,
    folder: Path,
    write: Writer,
    filename: Callable[[str], str],
    telemetry: bool,
    result: ExportResult,
    sidecar_dir: Path | None = None,
) -> dict[str, pa.Schema]:
    """Write every table with WRITE into FOLDER; returns each file's schema for the dictionary."""
    schemas: dict[str, pa.Schema] = {}
    for table in ("sessions", *TABLES):
        if table == "telemetry" and not telemetry:
            continue
        if table != "sessions" and not study.has_table(table):
            result.notes.append(f"no session has a {table} table; {table} not written")
            continue
        path = folder / filename(table)
        result.rows[table], schemas[table] = write(path, study, table, result)
        result.files.append(path)
    for table, content in result.sidecars.items():
        sidecar = (sidecar_dir or folder) / SIDECARS[table]
        with atomic_path(sidecar) as tmp:
            tmp.write_text(json.dumps(content, indent=1, sort_keys=True) + "\n", encoding="utf-8")
        result.files.append(sidecar)
    # A table an earlier export into this folder wrote, and this one did not (no --telemetry
    # this time), must not pass for part of this export.
    for table in ("sessions", *TABLES):
        stale = folder / filename(table)
        if stale not in result.files and stale.exists():
            stale.unlink()
            result.notes.append(f"removed {stale.name} left by an earlier export")
    return schemas


def write_frame_csv(frame: pd.DataFrame, path: Path) -> Path:
    """A small table (dictionary, analysis results) as one UTF-8 CSV file, atomic and
    owner-only like every file written here."""
    with atomic_path(path) as tmp:
        csv_frame(frame).to_csv(tmp, index=False, encoding="utf-8")
    return path


def csv_frame(frame: pd.DataFrame) -> pd.DataFrame:
    """FRAME with its booleans spelt TRUE / FALSE, as every CSV here spells them (what base R,
    readr, pandas, polars and DuckDB all read as logical)."""
    out = frame.copy()
    for column in out.columns:
        values = out[column]
        cells = values.dropna()
        if pd.api.types.is_bool_dtype(values) or (
            values.dtype == object and len(cells) and cells.map(type).eq(bool).all()
        ):
            out[column] = values.map({True: "TRUE", False: "FALSE"})
    return out


def write_dictionary(path: Path, schemas: dict[str, pa.Schema]) -> pd.DataFrame:
    dictionary = data_dictionary(schemas)
    write_frame_csv(dictionary, path)
    return dictionary
