"""A store's tables as digests, one per column: what "bit-identical tables" compares.

Wall-clock timestamps (Arrow timestamp columns) are left out, since they name when a run happened,
not what it recorded. Every other column is hashed on its values, so a changed value, type, null
or row order changes the digest. Floats are hashed at 12 significant digits: numpy picks its
tanh/exp kernels by the CPU's vector instructions (and its version), so the last bits of a
simulated participant's rating differ between machines that run the same code; a change of the
code that alters a record changes far more than the 13th digit.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq


def column_digest(column: pa.ChunkedArray) -> str:
    """SHA-256 of a column's type and values (nulls included), independent of its chunking."""
    h = hashlib.sha256(str(column.type).encode())
    for value in column.combine_chunks().to_pylist():
        if isinstance(value, float):
            value = float(f"{value:.12g}")
        h.update(repr(value).encode())
        h.update(b"\x00")
    return h.hexdigest()[:16]


def table_digest(path: Path) -> dict[str, str]:
    table = pq.read_table(path)
    return {
        name: column_digest(table.column(name))
        for name, kind in zip(table.column_names, table.schema.types, strict=True)
        if not pa.types.is_timestamp(kind)
    }


def store_digest(data_dir: Path) -> dict[str, dict[str, str]]:
    """{"<session>/<table file>": {column: digest}} for every Parquet file of every session."""
    sessions = Path(data_dir) / "sessions"
    return {
        str(path.relative_to(sessions)): table_digest(path)
        for path in sorted(sessions.glob("*/**/*.parquet"))
    }


if __name__ == "__main__":  # python tests/table_digest.py DATA > tests/fixtures/X.json
    import sys

    print(json.dumps(store_digest(Path(sys.argv[1])), indent=1, sort_keys=True))
