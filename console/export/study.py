"""Old names of the dataset reader, kept for one release: the reader is
`console.store.dataset` now ("study" names the study plan, `console.plan.study_plan`).

    Study       = console.store.dataset.Dataset
    load_study  = console.store.dataset.read_dataset   (a store, a session or an export folder)
    SessionInfo, TABLES, KEY_COLUMNS, ROW_ORDER, tag_rows, tag_arrow, order_rows: as there
    COMPLETE    = console.store.sessions.COMPLETE
"""

from __future__ import annotations

from pathlib import Path

from console.store.dataset import Dataset, read_dataset
from console.store.dataset_rows import (
    KEY_COLUMNS,
    ROW_ORDER,
    SESSION_COLUMNS,
    TABLES,
    SessionInfo,
    order_rows,
    tag_arrow,
    tag_rows,
)
from console.store.sessions import COMPLETE

#: Old name of `console.store.dataset.Dataset`, kept for one release.
Study = Dataset

__all__ = [
    "COMPLETE",
    "KEY_COLUMNS",
    "ROW_ORDER",
    "SESSION_COLUMNS",
    "TABLES",
    "SessionInfo",
    "Study",
    "load_study",
    "order_rows",
    "tag_arrow",
    "tag_rows",
]


def load_study(data: str | Path) -> Dataset:
    """Old name of `console.store.dataset.read_dataset`, kept for one release: every session
    under DATA (or an export folder) as a Dataset; ConsoleError when there is none."""
    return read_dataset(data)
