"""Export a session store as tidy tables: Parquet, CSV with a data dictionary, or Psych-DS.

    from console.store.dataset import read_dataset
    from console.export import export_study
    export_study(read_dataset("data"), "out", "csv")

`load_study` and `Study` are the old names of `console.store.dataset.read_dataset` and
`Dataset`, kept for one release.
"""

from console.export.dictionary import data_dictionary, describe
from console.export.formats import export_study
from console.export.study import COMPLETE, TABLES, SessionInfo, Study, load_study
from console.export.writer import FORMATS, ExportResult
from console.store.dataset import Dataset, read_dataset

__all__ = [
    "COMPLETE",
    "Dataset",
    "FORMATS",
    "TABLES",
    "ExportResult",
    "SessionInfo",
    "Study",
    "data_dictionary",
    "describe",
    "export_study",
    "load_study",
    "read_dataset",
]
