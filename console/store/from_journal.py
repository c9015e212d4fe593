"""A session's tables as its journal says they are: the one reader export, analysis and sweep
reports use (resume rebuilds the same rows through `console.protocol.replay`).

The journal is the record of truth and the Parquet tables are derived from it, written at each
generation's end. A session stopped between two writes (killed in the questionnaire, or after
some ratings of an unfinished generation) holds in its journal answers and ratings its tables do
not have yet; reading the journal gives every one of them. The rows come from the same
`SessionTables.apply` the live session builds them with, so for a session whose tables are up
to date they are the very rows of its files.

Which source a table comes from, per table:
- the journal, when it can be read and holds the session's start. When every file is stamped
  with the journal's present size (`JOURNAL_BYTES_KEY`: written from exactly this journal, as a
  completed session's are), the files are those rows and are read instead of re-deriving them;
- the Parquet file, when the journal is missing or damaged (a note says so), or when the file
  holds more rows than the journal gives (a journal cut short: the note says so too): never
  fewer rows than either source holds;
- nothing (None), when neither has a row of it.

Reading takes no lock and writes nothing; a torn last journal line is left out, as resume would.
Results are cached per session folder until its journal or tables change.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from console.errors import ConsoleError
from console.store.journal import read_journal
from console.store.meta import JOURNAL, META
from console.store.schema import JOURNAL_BYTES_KEY, TABLES
from console.store.tables import SessionTables, to_arrow

SOURCE_JOURNAL = "journal"
SOURCE_FILE = "file"


@dataclass(frozen=True)
class DerivedTables:
    """One session's tables, each as an Arrow table of the store's schema (or None)."""

    tables: dict[str, pa.Table | None]
    source: dict[str, str]  # table -> SOURCE_JOURNAL | SOURCE_FILE (tables that exist)
    rebuilt: bool = False  # the rows were re-derived from the journal's records
    unfinished: list[str] = field(default_factory=list)  # what only the journal holds
    notes: list[str] = field(default_factory=list)  # sources that disagree or failed

    def table(self, name: str) -> pa.Table | None:
        return self.tables.get(name)


_cache: dict[Path, tuple[tuple[Any, ...], DerivedTables]] = {}


def derived_tables(session_dir: str | Path) -> DerivedTables:
    """The session's tables as its journal says they are (see the module docs)."""
    path = Path(session_dir)
    stamp = _stamp(path)
    hit = _cache.get(path)
    if hit is not None and hit[0] == stamp:
        return hit[1]
    result = _derive(path)
    _cache[path] = (stamp, result)
    return result


def _stamp(path: Path) -> tuple[Any, ...]:
    stamp: list[Any] = []
    for name in (JOURNAL, META, *(f"{t}.parquet" for t in TABLES)):
        try:
            st = (path / name).stat()
            stamp.append((st.st_size, st.st_mtime_ns, st.st_ino))
        except OSError:
            stamp.append(None)
    return tuple(stamp)


def _derive(path: Path) -> DerivedTables:
    current = _current_files(path)
    if current is not None:
        return DerivedTables(tables=current, source=dict.fromkeys(current, SOURCE_JOURNAL))
    notes: list[str] = []
    journal_rows: dict[str, list[dict[str, Any]]] | None = None
    unfinished: list[str] = []
    keys: dict[str, Any] | None = None
    try:
        meta = json.loads((path / META).read_text(encoding="utf-8"))
        if not isinstance(meta, dict):
            raise ValueError("not a JSON object")
        keys = {k: meta[k] for k in ("session_id", "participant_id", "condition")}
        records, _, _ = read_journal(path / JOURNAL) if (path / JOURNAL).exists() else ([], 0, 0)
        if any(r.get("kind") == "session_started" for r in records):
            rows = _rows(records, meta)
            journal_rows = rows.by_table()
            unfinished = unfinished_work(records)
    except (OSError, ValueError, KeyError, TypeError, ConsoleError) as exc:
        notes.append(f"{path.name}: journal not read ({_one_line(exc)}); tables as last written")
    tables: dict[str, pa.Table | None] = {}
    source: dict[str, str] = {}
    for name in TABLES:
        stored = _read_file(path / f"{name}.parquet", notes)
        derived = None
        if journal_rows is not None and keys is not None:
            derived = to_arrow(name, journal_rows[name], keys)
        if derived is not None and stored is not None and stored.num_rows > derived.num_rows:
            notes.append(
                f"{path.name}: {name}.parquet holds {stored.num_rows} rows, the journal "
                f"{derived.num_rows}; the file's rows are used"
            )
            derived = None
        if derived is not None and (derived.num_rows or stored is not None):
            tables[name], source[name] = derived, SOURCE_JOURNAL
        elif stored is not None:
            tables[name], source[name] = stored, SOURCE_FILE
        else:
            tables[name] = None
    return DerivedTables(
        tables=tables,
        source=source,
        rebuilt=journal_rows is not None,
        unfinished=unfinished,
        notes=notes,
    )


def _current_files(path: Path) -> dict[str, pa.Table | None] | None:
    """Every table's file, when each is stamped with the journal's present size; else None."""
    try:
        size = str((path / JOURNAL).stat().st_size).encode()
        tables = {}
        for name in TABLES:
            table = pq.read_table(path / f"{name}.parquet")
            if (table.schema.metadata or {}).get(JOURNAL_BYTES_KEY) != size:
                return None
            tables[name] = table
    except (OSError, ValueError):
        return None
    return tables


def _rows(records: Sequence[Mapping[str, Any]], meta: Mapping[str, Any]) -> SessionTables:
    from console.config import ExperimentConfig

    config = ExperimentConfig.from_dict(meta["config"])
    rows = SessionTables(config.load_instrument(), config.protocol.generations)
    for record in records:
        rows.apply(record)
    return rows


def unfinished_work(records: Sequence[Mapping[str, Any]]) -> list[str]:
    """What the journal holds past the last finished piece: ratings of a generation not yet
    told, answers of a questionnaire not yet completed (empty when nothing is unfinished).
    Generations are numbered from 0, as in the data."""
    ratings: dict[int, int] = {}
    answers: dict[int, int] = {}
    items: dict[int, int] = {}
    for rec in records:
        kind = rec.get("kind")
        if kind == "rating":
            g = int(rec["generation"])
            ratings[g] = ratings.get(g, 0) + 1
        elif kind == "generation_completed":
            ratings.pop(int(rec["generation"]), None)
        elif kind == "questionnaire_started":
            g = int(rec["generation"])
            items[g], answers[g] = len(rec.get("order", ())), 0
        elif kind == "answer":
            g = int(rec["generation"])
            answers[g] = answers.get(g, 0) + 1
        elif kind == "answer_withdrawn":  # gone back to an item: its answer comes again
            g = int(rec["generation"])
            answers[g] = answers.get(g, 1) - 1
        elif kind == "questionnaire_completed":
            g = int(rec["generation"])
            answers.pop(g, None)
            items.pop(g, None)
    out = [
        f"{n} rating{'s' if n != 1 else ''} of unfinished generation {g}"
        for g, n in sorted(ratings.items())
    ]
    out += [
        f"{n} of {items.get(g, n)} answers of the unfinished questionnaire after generation {g}"
        for g, n in sorted(answers.items())
    ]
    return out


def _read_file(path: Path, notes: list[str]) -> pa.Table | None:
    if not path.is_file():
        return None
    try:
        return pq.read_table(path)
    except (OSError, ValueError) as exc:  # ArrowInvalid is a ValueError
        notes.append(f"{path.parent.name}: {path.name} unreadable ({_one_line(exc)})")
        return None


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__
