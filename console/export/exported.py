"""Old names of the export folder reader, kept for one release: it is
`console.store.dataset_export` now, and `console.store.dataset.read_dataset` reads a store and
an export folder alike.

    load_any     = console.store.dataset.read_dataset
    load_export  = console.store.dataset_export.read_export
    find_export  = console.store.dataset_export.find_export
"""

from __future__ import annotations

from pathlib import Path

from console.store.dataset import Dataset, read_dataset
from console.store.dataset_export import find_export, read_export

__all__ = ["find_export", "load_any", "load_export"]


def load_any(data: str | Path) -> Dataset:
    """Old name of `console.store.dataset.read_dataset`, kept for one release."""
    return read_dataset(data)


def load_export(folder: str | Path) -> Dataset:
    """Old name of `console.store.dataset_export.read_export`, kept for one release."""
    return read_export(Path(folder))
