"""One reader of a study's data: a store, one session folder, or an export folder in; the same
complete tables out, each read once, with notes on what was left out and why.

    from console.store.dataset import read_dataset
    data = read_dataset("data")          # or DATA/sessions/<id>, or an export folder
    data.table("trials")                 # every session's trials, one DataFrame
    data.select(include_incomplete=False)

A store is read through `console.store.from_journal`: as each session's journal says its tables
are, so a session stopped mid-generation gives every rating and answer it was given
(`console.store.dataset_store`). An export folder (Parquet, CSV or Psych-DS) is read back in the
store's types, without the columns the export added (`console.store.dataset_export`), so the
analysis of an export is the analysis of the store it came from.

Sessions written by different versions may carry different columns (the union is kept, missing
cells are null). What the reader refuses is what would make results silently wrong: a folder with
no readable session.json is named in `Dataset.notes` and left out (its condition is unknown),
never guessed.
"""

from __future__ import annotations

from pathlib import Path

from console.store.dataset_export import find_export, read_export
from console.store.dataset_rows import KEY_COLUMNS, TABLES, SessionInfo
from console.store.dataset_store import read_store
from console.store.dataset_view import Dataset

__all__ = ["KEY_COLUMNS", "TABLES", "Dataset", "SessionInfo", "read_dataset"]


def read_dataset(path: str | Path) -> Dataset:
    """A store (DATA, DATA/sessions or one session's folder) or an export folder as a Dataset;
    ConsoleError when it holds no readable session."""
    folder = Path(path)
    if folder.is_dir() and find_export(folder) is not None:
        return read_export(folder)
    return read_store(folder)
