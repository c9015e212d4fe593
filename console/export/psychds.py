"""A study as a Psych-DS dataset (https://psych-ds.github.io/).

Layout written:

    OUT/dataset_description.json      schema.org Dataset: name, description, author, license,
                                      keywords, variableMeasured
    OUT/README.md                     what the dataset is, its authors and licence, how to read it
    OUT/data/study-<id>_description-<table>_data.csv     one file per table
    OUT/documentation/data_dictionary.csv                the same dictionary as the CSV export
    OUT/documentation/*.json          the JSON columns (config, event details), out of the cells

The dataset's name, description, authors and licence are the lab's: export flags (`--name`,
`--description`, `--author`, `--license`, or `--metadata FILE.toml` with a [study] section)
over a `study` entry in the study plan (DATA/study.json); never the data folder's name. Without
a name the dataset is "Unnamed HMHE study" and the export says so. The study id in the file
names is `--study-id`, else the letters and digits of the name.

File names are keyword-value pairs joined by `_` and ending in `_data.csv`; keywords are the
official `study` and `description`, and values are letters and digits only, as the Psych-DS
validator requires (anything else in a study id is dropped). One file per table rather than one
per session keeps every file's columns identical across participants, which is what R and SPSS
users load; the session, participant and condition are columns on every row.

`variableMeasured` lists every column of every data file once, as a schema.org PropertyValue with
its description and, where it has one, its unit (unitText: an SI symbol such as s, m, m/s, rad,
N; counts, fractions, ratings and timestamps have none, their description gives the range or the
zone); where two tables use one name, their descriptions are joined.
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from console.errors import ConsoleError
from console.export.writer import (
    ExportResult,
    atomic_path,
    export_tables,
    write_csv,
    write_dictionary,
)
from console.plan.study_plan import plan_path
from console.store.dataset import Dataset
from console.store.export_layout import is_keyword, is_keyword_value
from console.store.files import make_private_dir
from console.wording import count


def keyword_value(text: str) -> str:
    """A Psych-DS keyword value: the letters and digits of TEXT."""
    value = "".join(ch for ch in text if ch.isascii() and ch.isalnum())
    if not value:
        raise ConsoleError(f"{text!r} has no letters or digits to use in a Psych-DS file name")
    return value


def keyword_filename(keywords: dict[str, str], suffix: str = "data", ext: str = ".csv") -> str:
    """`study-X_description-Y_data.csv` from {"study": "X", "description": "Y"}."""
    parts = []
    for key, value in keywords.items():
        if not is_keyword(key):
            raise ValueError(f"Psych-DS keyword {key!r} must be lowercase letters")
        if not is_keyword_value(value):
            raise ValueError(f"Psych-DS value {value!r} must be letters and digits")
        parts.append(f"{key}-{value}")
    return "_".join([*parts, suffix]) + ext


def dataset_description(
    name: str, description: str, dictionary: pd.DataFrame, extra: dict[str, Any] | None = None
) -> dict[str, Any]:
    """The schema.org Dataset object, variableMeasured naming every column of every table."""
    variables: list[dict[str, Any]] = []
    for column, rows in dictionary.groupby("name", sort=False):
        descriptions = list(dict.fromkeys(rows["description"]))
        units = [u for u in dict.fromkeys(rows["unit"]) if u]
        tables = ", ".join(rows["table"])
        variable: dict[str, Any] = {
            "@type": "PropertyValue",
            "name": str(column),
            "description": f"{'; '.join(descriptions)} (in: {tables})",
        }
        if len(units) == 1:
            variable["unitText"] = units[0]
        variables.append(variable)
    return {
        "@context": "https://schema.org/",
        "@type": "Dataset",
        "name": name,
        "description": description,
        "variableMeasured": variables,
        **(extra or {}),
    }


#: the metadata a lab publishes with its dataset, and where each comes from
METADATA_KEYS = ("name", "description", "authors", "license", "keywords")
UNNAMED = "Unnamed HMHE study"


def study_metadata(data_root: Path, given: Mapping[str, Any] | None) -> dict[str, Any]:
    """Name, description, authors, licence and keywords of the dataset: GIVEN (export flags, or
    a metadata file's [study] section) over the `study` entry of the study plan (DATA/study.json),
    never the data folder's name. Unknown keys are refused by name."""
    merged: dict[str, Any] = {}
    plan = plan_path(data_root)
    if plan.is_file():
        try:
            stored = json.loads(plan.read_text(encoding="utf-8")).get("study") or {}
        except (OSError, ValueError, AttributeError):
            stored = {}
        if isinstance(stored, dict):
            merged.update({k: v for k, v in stored.items() if k in METADATA_KEYS})
    for key, value in (given or {}).items():
        if key not in METADATA_KEYS:
            raise ConsoleError(
                f"study metadata: unknown key {key!r} (known: {', '.join(METADATA_KEYS)})"
            )
        if value not in (None, "", [], ()):
            merged[key] = value
    for key in ("authors", "keywords"):
        if isinstance(merged.get(key), str):
            merged[key] = [merged[key]]
    return merged


def load_metadata_file(path: str | Path) -> dict[str, Any]:
    """The [study] section of a TOML file (name, description, authors, license, keywords)."""
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise ConsoleError(f"--metadata {str(path)!r}: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConsoleError(f"--metadata {str(path)!r}: not TOML ({exc})") from None
    section = data.get("study")
    if not isinstance(section, dict):
        raise ConsoleError(f"--metadata {str(path)!r}: no [study] section")
    return dict(section)


def readme_text(doc: Mapping[str, Any], files: list[str], sidecars: list[str]) -> str:
    """The dataset's README.md: what it is, who made it, its licence, and how to read it."""
    authors = ", ".join(a["name"] for a in doc.get("author", [])) or "(not given)"
    lines = [
        f"# {doc['name']}",
        "",
        doc["description"],
        "",
        f"Authors: {authors}",
        f"Licence: {doc.get('license', '(not given: ask the authors before reuse)')}",
        "",
        "## Files",
        "",
        "- `dataset_description.json`: Psych-DS / schema.org metadata, every column described",
        "  (variableMeasured).",
        "- `documentation/data_dictionary.csv`: every column of every data file: table, name,",
        "  type, unit, description.",
        *[f"- `data/{name}`" for name in files],
        *[
            f"- `documentation/{name}`: JSON columns, kept out of the CSV cells"
            for name in sidecars
        ],
        "",
        "## Reading the CSV files",
        "",
        "UTF-8, one header row, a missing value is an empty cell. Booleans are TRUE / FALSE;",
        "timestamps ISO 8601 UTC (2026-01-31T09:15:02.123000Z); seeds are text, `s` and the",
        "digits, so that no reader rounds them to a double. Generations count from 0 in",
        "`generation`; `after_generation` (questionnaire rows) counts the generations finished",
        "as the participants counted them (1-based). Every row carries `session_status`:",
        "filter on `complete` for the sessions that ran to their end.",
        "",
    ]
    return "\n".join(lines)


def write_psychds(
    study: Dataset,
    out: Path,
    *,
    telemetry: bool,
    study_id: str | None,
    result: ExportResult,
    metadata: Mapping[str, Any] | None = None,
) -> None:
    """Write STUDY as a Psych-DS dataset into OUT (see the module docs for the layout)."""
    meta = study_metadata(study.root, metadata)
    name = _dataset_name(meta, result.notes)
    sid = keyword_value(study_id or name)[:40]
    data_dir = out / "data"
    docs_dir = out / "documentation"
    for folder in (data_dir, docs_dir):
        make_private_dir(folder)

    def filename(table: str) -> str:
        return keyword_filename({"study": sid, "description": keyword_value(table)})

    schemas = export_tables(
        study, data_dir, write_csv, filename, telemetry, result, sidecar_dir=docs_dir
    )
    dictionary_path = docs_dir / "data_dictionary.csv"
    dictionary = write_dictionary(dictionary_path, schemas)
    result.dictionary = dictionary
    summary = _study_summary(study, sorted(schemas))
    description = f"{meta['description']} {summary}" if meta.get("description") else summary
    doc = dataset_description(
        name=name, description=description, dictionary=dictionary, extra=_published(meta)
    )
    path = out / "dataset_description.json"
    _write_text(path, json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
    readme = out / "README.md"
    data_files = [p.name for p in result.files if p.parent == data_dir]
    sidecars = [p.name for p in result.files if p.parent == docs_dir and p.suffix == ".json"]
    _write_text(readme, readme_text(doc, data_files, sidecars))
    result.files += [dictionary_path, path, readme]


def _dataset_name(meta: Mapping[str, Any], notes: list[str]) -> str:
    """The dataset's name, with a note for each thing a published dataset should have and META
    lacks."""
    if "name" not in meta:
        notes.append(
            f"the dataset is named {UNNAMED!r}: give --name (and --author, --license) "
            "or a study plan entry before publishing it"
        )
    if "license" not in meta:
        notes.append("no licence given (--license, e.g. CC-BY-4.0)")
    return str(meta.get("name") or UNNAMED)


def _study_summary(study: Dataset, tables: list[str]) -> str:
    """What the data are: sessions, participants, conditions, statuses and TABLES."""
    conditions = sorted({s.condition for s in study.sessions})
    participants = sorted({s.participant_id for s in study.sessions})
    statuses = sorted({s.status for s in study.sessions})
    return (
        "Interactive Evolutionary Computation of a simulated communication robot's behaviour, "
        "with and without Human-Machine Hybrid Evaluation (HMHE). "
        f"{count(len(study.sessions), 'session')} of "
        f"{count(len(participants), 'participant')} in conditions "
        f"{', '.join(conditions)}; session statuses: {', '.join(statuses)} (column "
        "session_status on every row). Tables: "
        + ", ".join(tables)
        + ". One row per trial, per individual per generation, per generation, per "
        "questionnaire item answer, per event"
        + (", per telemetry tick." if "telemetry" in tables else ".")
    )


def _published(meta: Mapping[str, Any]) -> dict[str, Any]:
    """The dataset description's keywords, authors and licence from META."""
    extra: dict[str, Any] = {
        "keywords": list(
            meta.get("keywords")
            or ["interactive evolutionary computation", "human-robot interaction"]
        )
    }
    if meta.get("authors"):
        extra["author"] = [{"@type": "Person", "name": str(a)} for a in meta["authors"]]
    if meta.get("license"):
        extra["license"] = str(meta["license"])
    return extra


def _write_text(path: Path, text: str) -> None:
    """TEXT into PATH, atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
