"""Export a study in one of FORMATS: tidy files (`console.export.writer`) or a Psych-DS dataset
(`console.export.psychds`, which writes its files with the writer's helpers).

The choice lives here, above both, so that neither imports the other in a circle.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from console.errors import ConsoleError
from console.export.psychds import write_psychds
from console.export.writer import (
    FORMATS,
    ExportResult,
    atomic_path,
    ensure_writable,
    export_tables,
    refuse_non_empty,
    write_csv,
    write_dictionary,
    write_parquet,
)
from console.store.dataset import TABLES, Dataset
from console.store.export_layout import MANIFEST, SIDECARS, manifest_files


def _export_names() -> set[str]:
    """Every name an export of any format writes at the top of its folder."""
    names = {"data_dictionary.csv", "data", "documentation", "dataset_description.json"}
    names |= {"README.md", MANIFEST, *SIDECARS.values()}
    names |= {f"{t}.{ext}" for t in ("sessions", *TABLES) for ext in ("parquet", "csv")}
    return names


def clear_earlier_export(out: Path, found: list[str]) -> list[str]:
    """Remove what an earlier export wrote in OUT (FOUND: its names); notes of what was removed
    and of what was left."""
    ours = _export_names()
    removed = [name for name in found if name in ours]
    for name in removed:
        path = out / name
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        else:
            path.unlink()
    notes = [f"--force: removed an earlier export's {', '.join(removed)}"] if removed else []
    left = [name for name in found if name not in ours and not name.startswith(".")]
    if left:
        notes.append(f"--force: left files this export does not write: {', '.join(left)}")
    return notes


def export_study(
    study: Dataset,
    out: str | Path,
    fmt: str = "parquet",
    *,
    telemetry: bool = False,
    complete_only: bool = False,
    study_id: str | None = None,
    force: bool = False,
    metadata: Mapping[str, Any] | None = None,
) -> ExportResult:
    """Export STUDY into OUT in format FMT ("parquet", "csv" or "psych-ds").

    OUT must be empty or new unless FORCE; with FORCE, the files an earlier export of any
    format wrote there are removed first (no Parquet left beside a CSV export), and anything
    else is left and named in the notes. METADATA (Psych-DS): name, description, authors,
    license, over the study plan's `study` entry (`console.export.psychds.study_metadata`)."""
    if fmt not in FORMATS:
        raise ConsoleError(f"unknown export format {fmt!r} (one of: {', '.join(FORMATS)})")
    out = Path(out)
    found = refuse_non_empty(out, force, "export")
    ensure_writable(out)
    cleared = clear_earlier_export(out, found)
    excluded = [(s.session_id, s.status) for s in study.incomplete]
    chosen = study.select(include_incomplete=not complete_only)
    if not chosen.sessions:
        raise ConsoleError(
            "no complete sessions to export (leave out --complete-only to export all)"
        )
    result = ExportResult(out=out, format=fmt, sessions=len(chosen), notes=list(study.notes))
    result.notes += cleared
    if complete_only:
        result.notes += [f"{sid} ({status}) left out: --complete-only" for sid, status in excluded]
    else:
        result.incomplete = excluded
    if fmt == "psych-ds":
        write_psychds(
            chosen, out, telemetry=telemetry, study_id=study_id, result=result, metadata=metadata
        )
    else:
        ext = "parquet" if fmt == "parquet" else "csv"
        write = write_parquet if fmt == "parquet" else write_csv
        schemas = export_tables(chosen, out, write, lambda t: f"{t}.{ext}", telemetry, result)
        dictionary_path = out / "data_dictionary.csv"
        result.dictionary = write_dictionary(dictionary_path, schemas)
        result.files.append(dictionary_path)
    write_manifest(out, fmt)  # last: a folder without it is an export that did not finish
    return result


def write_manifest(out: Path, fmt: str) -> None:
    """The export's manifest (`console.store.export_layout.MANIFEST`): its files and sizes."""
    text = json.dumps({"format": fmt, "files": manifest_files(out)}, indent=1, sort_keys=True)
    with atomic_path(out / MANIFEST) as tmp:
        tmp.write_text(text + "\n", encoding="utf-8")
