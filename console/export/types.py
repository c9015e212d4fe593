"""Column types that survive every reader: one declared type per exported column.

Parquet keeps the store's declared types (`console.store.schema.schema`), whatever pandas did on
the way (an integer column with a null, such as `events.trial`, stays int64; a column that is
always empty, such as `sessions.reason` in a study with no aborted session, keeps its type
instead of becoming Arrow's null type). Wall-clock columns are timestamp[us, UTC]; a store
written before they were typed (ISO 8601 text) is converted, and text that is not a time is kept
as text with a note rather than lost.

CSV is read by tools that guess types from text (base R, readr, data.table, pandas, polars,
DuckDB), so it is written for them:
- booleans as TRUE / FALSE, the spelling every one of them reads as logical;
- seeds (63-bit integers) as text, "s" and the decimal digits (s734846590218407594): base R
  and readr read anything that looks like a number as a double, which keeps 53 bits, so
  734846590218407594 would come back as 734846590218407552 (quoting does not stop them) and a
  session could not be reproduced from the export; the dictionary says so;
- timestamps as ISO 8601 UTC text, 2026-01-31T09:15:02.123000Z;
- no JSON in a cell: `sessions.config_json` / `versions_json` / `participant_state_json` /
  `sweep_json` and `events.detail` go to a JSON sidecar file keyed by session_id / row_id (see
  `json_sidecar`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import pyarrow as pa
import pyarrow.compute as pc

from console.store.export_layout import ADDED, JSON_COLUMNS, SEED_COLUMNS, SEED_PREFIX
from console.store.schema import TIMESTAMP
from console.store.schema import schema as store_schema

#: the sessions table's columns and types
SESSION_TYPES: dict[str, pa.DataType] = {
    "session_id": pa.string(),
    "participant_id": pa.string(),
    "condition": pa.string(),
    "status": pa.string(),
    "reason": pa.string(),
    "generations_planned": pa.int64(),
    "generations_done": pa.int64(),
    "resumed": pa.int64(),
    "seed": pa.int64(),
    "study_seed": pa.int64(),
    "subject": pa.string(),
    "started_at": TIMESTAMP,
    "ended_at": TIMESTAMP,
    "pool_size": pa.int64(),
    "n_rated": pa.int64(),
    "estimator": pa.string(),
    "config_json": pa.string(),
    "versions_json": pa.string(),
    "participant_state_json": pa.string(),
    "sweep_json": pa.string(),
}
#: the unit of events.value for each kind of event that has a value
EVENT_VALUE_UNITS: dict[str, str] = {
    "contact": "N",  # peak contact force
    "charge": "1",  # battery level gained, a fraction of a full battery
    "rating": "1",  # the rating, 0..1
    "pause": "s",  # the pause's length (on the resume row)
    "resume": "s",
    "practice": "s",  # the practice trial's length
    "rating_retracted": "1",  # the rating retracted, 0..1
    "answer_replaced": "item scale",  # the replaced answer, on its item's scale
}
CSV_TIME_FORMAT = "%Y-%m-%dT%H:%M:%SZ"  # %S carries the microseconds of a timestamp[us]


def declared_types(table: str) -> dict[str, pa.DataType]:
    """Every column's type in the export of TABLE (telemetry: none declared, kept as stored)."""
    if table == "sessions":
        return {**SESSION_TYPES}
    if table == "telemetry":
        return {}
    return {**ADDED, **{f.name: f.type for f in store_schema(table)}}


def _cast(column: pa.ChunkedArray, to: pa.DataType, name: str, notes: list[str]) -> Any:
    if column.type == to:
        return column
    try:
        return column.cast(to)
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError) as exc:
        notes.append(f"column {name} kept as {column.type}, not {to}: {exc}")
        return column


def with_derived(table: str, chunk: pa.Table) -> pa.Table:
    """Columns the export derives: `after_generation` (the generations finished, as participants
    counted them) on questionnaire rows and questionnaire_completed events, `value_unit` on
    events."""
    names = chunk.column_names
    if table == "events" and not {"kind", "generation"} <= set(names):
        return chunk
    if table in ("questionnaire", "events") and "after_generation" not in names:
        after = pc.add(chunk.column("generation").cast(pa.int64()), 1)
        if table == "events":
            after = pc.if_else(
                pc.equal(chunk.column("kind"), "questionnaire_completed"), after, None
            )
        chunk = chunk.add_column(names.index("generation") + 1, "after_generation", after)
    if table == "events" and "value" in names and "value_unit" not in names:
        kinds = chunk.column("kind").to_pylist()
        values = chunk.column("value").to_pylist()
        units = [
            EVENT_VALUE_UNITS.get(k) if v is not None else None
            for k, v in zip(kinds, values, strict=True)
        ]
        index = chunk.column_names.index("value") + 1
        chunk = chunk.add_column(index, "value_unit", pa.array(units, pa.string()))
    return chunk


def typed(table: str, chunk: pa.Table, notes: list[str]) -> pa.Table:
    """CHUNK with every declared column in its declared type (others as they are)."""
    if table == "telemetry":
        return chunk
    chunk = with_derived(table, chunk)
    types = declared_types(table)
    arrays = []
    fields = []
    for name, column in zip(chunk.column_names, chunk.columns, strict=True):
        to = types.get(name)
        if to is None:
            # an undeclared column that is always empty: text, not Arrow's null type
            to = pa.string() if pa.types.is_null(column.type) else column.type
        column = _cast(column, to, f"{table}.{name}", notes)
        arrays.append(column)
        fields.append(pa.field(name, column.type))
    return pa.Table.from_arrays(arrays, schema=pa.schema(fields))


def csv_ready(table: str, chunk: pa.Table) -> pa.Table:
    """CHUNK as its CSV will hold it (see the module docs): TRUE/FALSE, seeds and timestamps as
    text, no JSON column."""
    drop = set(JSON_COLUMNS.get(table, ("", ()))[1])
    arrays, fields = [], []
    for f, column in zip(chunk.schema, chunk.columns, strict=True):
        if f.name in drop:
            continue
        if pa.types.is_boolean(f.type):
            column = pc.if_else(column, "TRUE", "FALSE")
        elif f.name in SEED_COLUMNS and pa.types.is_integer(f.type):
            column = pc.binary_join_element_wise(SEED_PREFIX, column.cast(pa.string()), "")
        elif pa.types.is_timestamp(f.type):
            column = pc.strftime(column.cast(TIMESTAMP), format=CSV_TIME_FORMAT)
        arrays.append(column)
        fields.append(pa.field(f.name, column.type, metadata=f.metadata))
    return pa.Table.from_arrays(arrays, schema=pa.schema(fields))


def csv_schema(table: str, schema: pa.Schema) -> pa.Schema:
    """The schema `csv_ready` gives a table of SCHEMA."""
    return csv_ready(table, schema.empty_table()).schema


def json_sidecar(table: str, chunks: list[pa.Table]) -> dict[str, Any] | None:
    """{key: {column: parsed JSON}} of TABLE's JSON columns (None when it has none), for the
    sidecar file beside its CSV."""
    if table not in JSON_COLUMNS:
        return None
    key, columns = JSON_COLUMNS[table]
    out: dict[str, Any] = {}
    for chunk in chunks:
        present = [c for c in columns if c in chunk.column_names]
        if not present:
            continue
        rows = chunk.select([key, *present]).to_pylist()
        for row in rows:
            cells: Mapping[str, Any] = {
                c.removesuffix("_json"): json.loads(row[c]) for c in present if row[c] is not None
            }
            if cells:
                out[str(row[key])] = dict(cells)
    return out
