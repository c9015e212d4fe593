"""The sweep manifest: what a sweep is, kept beside the session store it fills.

    DATA/sweeps/<name>/manifest.json     the spec, the swept keys, every cell (id, overrides) and
                                         every planned session (ids, condition, subject,
                                         replicate, seed), merged over runs: a grid that grows
                                         keeps its earlier cells
    DATA/sweeps/<name>/sessions.parquet  one row per planned session: session_id, participant_id,
                                         cell_id, cell_index, condition, subject, replicate,
                                         seed, study_seed, and one column per swept key
                                         (named by the dotted key), to join with any table of
                                         `DATA/sessions/*/`
    DATA/sweeps/<name>/failures.jsonl    one line per failed attempt (time, session, error)
    DATA/sweeps/<name>/lock              held while a sweep runs, so two runs of one sweep never
                                         work on the same sessions at once

The sessions themselves are ordinary sessions of the store (`DATA/sessions/<session_id>/`), so
export and analysis read them as any others; this folder only says how they group into cells.
Files are written atomically (temp file, fsync, rename) and, like the store, only for the owner.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from console.errors import ConsoleError
from console.store.files import atomic_write_bytes, make_private_dir, open_private
from console.sweep.grid import Cell, SessionPlan, plan_to_dict
from console.sweep.spec import SweepSpec

MANIFEST_FORMAT = 1


def sweep_dir(data_dir: str | Path, name: str) -> Path:
    return Path(data_dir) / "sweeps" / name


@dataclass
class Manifest:
    name: str
    spec: dict[str, Any]
    swept_keys: list[str]
    cells: list[dict[str, Any]]
    sessions: list[dict[str, Any]]

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": MANIFEST_FORMAT,
            "name": self.name,
            "spec": self.spec,
            "swept_keys": self.swept_keys,
            "cells": self.cells,
            "sessions": self.sessions,
        }


def read_manifest(path: Path) -> Manifest:
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ConsoleError(f"cannot read sweep manifest {path}: {exc}") from None
    if raw.get("format") != MANIFEST_FORMAT:
        raise ConsoleError(f"{path}: unknown manifest format {raw.get('format')!r}")
    return Manifest(
        name=raw["name"],
        spec=raw["spec"],
        swept_keys=list(raw["swept_keys"]),
        cells=list(raw["cells"]),
        sessions=list(raw["sessions"]),
    )


def build_manifest(
    spec: SweepSpec, cells: list[Cell], plans: list[SessionPlan], previous: Manifest | None
) -> Manifest:
    """This run's manifest, merged with the previous one (its cells and sessions kept first)."""
    new_cells: list[dict[str, Any]] = [
        {"cell_id": c.cell_id, "overrides": c.overrides, "label": c.label()} for c in cells
    ]
    new_sessions = [plan_to_dict(p) for p in plans]
    keys = list(spec.grid)
    if previous is not None:
        known = {c["cell_id"] for c in previous.cells}
        new_cells = previous.cells + [c for c in new_cells if c["cell_id"] not in known]
        known = {s["session_id"] for s in previous.sessions}
        new_sessions = previous.sessions + [s for s in new_sessions if s["session_id"] not in known]
        keys = previous.swept_keys + [k for k in keys if k not in previous.swept_keys]
    for index, cell in enumerate(new_cells):
        cell["index"] = index
    return Manifest(
        name=spec.name, spec=spec.to_dict(), swept_keys=keys, cells=new_cells, sessions=new_sessions
    )


def sessions_frame(manifest: Manifest) -> pd.DataFrame:
    """One row per planned session with its cell's swept values as columns."""
    cells = {c["cell_id"]: c for c in manifest.cells}
    rows = []
    for s in manifest.sessions:
        cell = cells[s["cell_id"]]
        row = {**s, "cell_index": cell["index"], "sweep": manifest.name}
        for key in manifest.swept_keys:
            row[key] = cell["overrides"].get(key)
        rows.append(row)
    columns = [
        "sweep",
        "session_id",
        "participant_id",
        "cell_id",
        "cell_index",
        "condition",
        "subject",
        "replicate",
        "seed",
        "study_seed",
        *manifest.swept_keys,
    ]
    frame = pd.DataFrame(rows, columns=columns)
    return frame.astype(
        {"seed": "int64", "study_seed": "int64", "replicate": "int64", "cell_index": "int64"}
    )


def write_manifest(directory: Path, manifest: Manifest) -> None:
    make_private_dir(directory)
    text = json.dumps(manifest.to_dict(), indent=2, sort_keys=False) + "\n"
    atomic_write_bytes(directory / "manifest.json", text.encode("utf-8"))
    frame = sessions_frame(manifest)
    # Parquet needs one type per column: mixed ints and floats become floats; anything else
    # mixed (a number in one cell, a string in another) becomes text.
    for key in manifest.swept_keys:
        types = set(frame[key].map(type))
        if types == {int, float}:
            frame[key] = frame[key].astype(float)
        elif len(types) > 1:
            frame[key] = frame[key].astype(str)
    buffer = frame.to_parquet(index=False)
    atomic_write_bytes(directory / "sessions.parquet", buffer)


def record_failure(directory: Path, session_id: str, error: str) -> None:
    line = {"at": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "session_id": session_id, "error": error}
    fd = open_private(directory / "failures.jsonl", os.O_WRONLY | os.O_APPEND | os.O_CREAT)
    try:
        os.write(fd, (json.dumps(line) + "\n").encode("utf-8"))
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def sweep_lock(directory: Path) -> Iterator[None]:
    """Hold the sweep's lock, or refuse at once if another run holds it."""
    make_private_dir(directory)
    fd = open_private(directory / "lock", os.O_RDWR | os.O_CREAT)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ConsoleError(
                f"sweep {directory.name!r} is already running on {directory.parent.parent} "
                "(another process holds its lock)"
            ) from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        os.close(fd)
