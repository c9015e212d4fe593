"""`export`: tidy tables that pandas, pyarrow and DuckDB read back, a data dictionary, Psych-DS."""

from __future__ import annotations

import json
import os
from pathlib import Path

import duckdb
import numpy as np
import pandas as pd
import pyarrow.csv as pacsv
import pyarrow.parquet as pq
import pytest
from test_export_helpers import simulated_store, write_session, write_study

from console.cli import main
from console.errors import ConsoleError
from console.export import export_study, load_study
from console.export.psychds import keyword_filename
from console.store.export_layout import parse_keyword_filename

TABLES = ("sessions", "trials", "individuals", "generations", "questionnaire", "events")


@pytest.fixture(params=["synthetic", pytest.param("simulated", marks=pytest.mark.slow)])
def data(request, tmp_path: Path, tmp_path_factory) -> Path:
    """A store with complete sessions of both conditions and one interrupted HMHE session."""
    if request.param == "simulated":
        return simulated_store(tmp_path_factory)
    root = write_study(tmp_path / "data", participants=2)
    write_session(root, "P03-hmhe", "P03", "hmhe", status="interrupted", seed=50, generations=2)
    return root


def _interrupted(data: Path) -> str:
    (sid,) = [
        p.parent.name
        for p in data.glob("sessions/*/session.json")
        if json.loads(p.read_text())["status"] != "complete"
    ]
    return sid


TIMES = ("started_at", "ended_at", "rated_at", "answered_at")


def _source(data: Path, table: str) -> pd.DataFrame:
    """The store's own rows for TABLE, read file by file (no export code involved)."""
    files = sorted(data.glob(f"sessions/*/{table}.parquet"))
    if table == "telemetry":  # one file per rated trial (older sessions: telemetry.parquet)
        files = sorted([*files, *data.glob("sessions/*/telemetry/*.parquet")])
    parts = [pd.read_parquet(p) for p in files]
    return pd.concat(parts, ignore_index=True)


@pytest.mark.parametrize("fmt", ["parquet", "csv"])
def test_export_round_trips_through_pandas_pyarrow_and_duckdb(data: Path, tmp_path: Path, fmt):
    out = tmp_path / "out"
    assert main(["export", str(data), "--out", str(out), "--format", fmt, "--telemetry"]) == 0
    for table in (*TABLES, "telemetry"):
        path = out / f"{table}.{fmt}"
        if fmt == "parquet":
            by_pandas = pd.read_parquet(path)
            by_arrow = pq.read_table(path)
            by_duck = duckdb.sql(f"SELECT * FROM read_parquet('{path}')").df()
        else:
            by_pandas = pd.read_csv(path)
            by_arrow = pacsv.read_csv(path)
            by_duck = duckdb.sql(f"SELECT * FROM read_csv('{path}', header=true)").df()
        assert by_arrow.num_rows == len(by_pandas) == len(by_duck)
        assert list(by_duck.columns) == list(by_pandas.columns) == by_arrow.column_names
        assert by_pandas["row_id"].tolist() == list(range(1, len(by_pandas) + 1))
        if table == "sessions":
            assert len(by_pandas) == len(list(data.glob("sessions/*/session.json")))
            continue
        source = _source(data, table)
        assert len(by_pandas) == len(source)
        assert list(by_pandas.columns[:6]) == [
            "row_id",
            "session_id",
            "participant_id",
            "condition",
            "session_status",
            "generation",
        ]
        # every source value survives, row for row (matched on the table's keys)
        keys = [c for c in ("session_id", "generation", "trial", "individual", "tick", "item")]
        keys = [k for k in keys if k in source.columns]
        if source.duplicated(keys).any():  # events: no natural key; the store's order is kept
            source = source.sort_values(["session_id"], kind="stable")
            source = source.reset_index(drop=True)
            merged = source.join(by_pandas.add_suffix("_out"))
            keys = []
        else:
            merged = source.merge(by_pandas, on=keys, suffixes=("", "_out"), validate="1:1")
        for column in source.columns:
            if column in keys:
                continue
            if column == "detail" and fmt == "csv":  # no JSON in a CSV cell: the sidecar has it
                sidecar = json.loads((out / "events_detail.json").read_text())
                for row_id, text in zip(merged["row_id_out"], merged["detail"], strict=True):
                    expected = None if pd.isna(text) else {"detail": json.loads(text)}
                    assert sidecar.get(str(row_id)) == expected
                continue
            a, b = merged[column], merged[f"{column}_out"]
            if column.endswith("seed") and fmt == "csv":  # text, "s" and every digit
                b = b.str.removeprefix("s").astype("int64")
            if pd.api.types.is_float_dtype(a):
                assert np.array_equal(a.to_numpy(), b.to_numpy(), equal_nan=True), column
            elif column.endswith("at") and column in ("at", *TIMES):  # typed on the way out
                a = pd.to_datetime(a, utc=True, format="ISO8601")
                b = pd.to_datetime(b, utc=True, format="ISO8601")
                assert ((a == b) | (a.isna() & b.isna())).all(), column
            else:
                assert a.astype(str).tolist() == b.astype(str).tolist(), column
    dictionary = pd.read_csv(out / "data_dictionary.csv", keep_default_na=False)
    assert list(dictionary.columns) == ["table", "name", "type", "unit", "description"]
    for table in (*TABLES, "telemetry"):
        columns = pd.read_csv(out / f"{table}.csv").columns if fmt == "csv" else None
        columns = columns if columns is not None else pq.read_schema(out / f"{table}.parquet").names
        listed = dictionary.loc[dictionary.table == table, "name"].tolist()
        assert listed == list(columns)
    assert (dictionary.description.str.len() > 0).all()
    types = dict(zip(dictionary.name + "@" + dictionary.table, dictionary.type, strict=True))
    assert types["rating@trials"] == "number"
    assert types["trial@trials"] == "integer"
    assert types["elite@individuals"] == "boolean"
    assert types["condition@trials"] == "string"


def test_parquet_fields_carry_their_description(data: Path, tmp_path: Path) -> None:
    export_study(load_study(data), tmp_path / "out", "parquet")
    field = pq.read_schema(tmp_path / "out" / "trials.parquet").field("rating")
    assert b"participant" in field.metadata[b"description"]


def test_interrupted_sessions_are_marked_or_left_out(data: Path, tmp_path: Path, capsys) -> None:
    assert main(["export", str(data), "--out", str(tmp_path / "all"), "--format", "csv"]) == 0
    out = capsys.readouterr().out
    sid = _interrupted(data)
    assert f"{sid} (interrupted)" in out
    trials = pd.read_csv(tmp_path / "all" / "trials.csv")
    assert set(trials.loc[trials.session_id == sid, "session_status"]) == {"interrupted"}
    assert set(trials.loc[trials.session_id != sid, "session_status"]) == {"complete"}
    sessions = pd.read_csv(tmp_path / "all" / "sessions.csv")
    assert dict(zip(sessions.session_id, sessions.status, strict=True))[sid] == "interrupted"
    row = sessions.set_index("session_id").loc[sid]
    assert isinstance(row.reason, str) and row.reason
    done = pq.ParquetFile(data / "sessions" / sid / "generations.parquet").metadata.num_rows
    assert row.generations_done == done <= row.generations_planned
    assert sessions.reason.isna().sum() == len(sessions) - 1  # complete sessions have none

    args = ["export", str(data), "--out", str(tmp_path / "done"), "--format", "csv"]
    assert main([*args, "--complete-only"]) == 0
    assert f"{sid} (interrupted) left out" in capsys.readouterr().out
    trials = pd.read_csv(tmp_path / "done" / "trials.csv")
    assert sid not in set(trials.session_id)
    assert set(trials.session_status) == {"complete"}


def test_telemetry_only_when_asked(data: Path, tmp_path: Path) -> None:
    result = export_study(load_study(data), tmp_path / "out", "parquet")
    assert not (tmp_path / "out" / "telemetry.parquet").exists()
    assert "telemetry" not in result.rows


def test_files_are_owner_only(data: Path, tmp_path: Path) -> None:
    result = export_study(load_study(data), tmp_path / "out", "csv")
    for path in result.files:
        assert os.stat(path).st_mode & 0o077 == 0, path
    assert not list((tmp_path / "out").glob(".*tmp"))


def test_psych_ds_dataset(data: Path, tmp_path: Path) -> None:
    out = tmp_path / "pds"
    args = ["export", str(data), "--out", str(out), "--format", "psych-ds", "--telemetry"]
    assert main([*args, "--study-id", "hmhe-pilot_2"]) == 0
    description = json.loads((out / "dataset_description.json").read_text(encoding="utf-8"))
    assert description["@context"].startswith("https://schema.org")
    assert description["@type"] == "Dataset"
    assert description["name"] and description["description"]
    measured = [v["name"] for v in description["variableMeasured"]]
    assert len(measured) == len(set(measured))
    assert all(
        v["@type"] == "PropertyValue" and v["description"] for v in description["variableMeasured"]
    )
    files = sorted((out / "data").iterdir())
    described = {parse_keyword_filename(f.name)["description"] for f in files}
    # The slider's history exists where a person answered (simulated sessions store none), the
    # behaviour table's rows where HMHE ran in behaviour space (tests/test_behaviour_runs.py).
    assert described - {"slider", "behaviour"} == {*TABLES, "telemetry"}
    columns: set[str] = set()
    for f in files:
        keywords = parse_keyword_filename(f.name)
        assert keywords["study"] == "hmhepilot2"
        assert f.name == keyword_filename(keywords)
        frame = pd.read_csv(f)
        assert frame.columns[0] == "row_id" and frame["row_id"].is_unique
        assert len(duckdb.sql(f"SELECT * FROM read_csv('{f}', header=true)").df()) == len(frame)
        columns |= set(frame.columns)
    assert set(measured) == columns  # every column of every file, and nothing else
    assert (out / "documentation" / "data_dictionary.csv").is_file()


def test_psych_ds_metadata_is_the_labs_not_the_folders(tmp_path: Path, capsys) -> None:
    data = write_study(tmp_path / "study-data", participants=2, generations=3)
    plan = {
        "format": "hmhe-study-plan",
        "version": 1,
        "conditions": ["hmhe", "iec"],
        "participants": [],
        "study": {"name": "Plan name", "description": "From the plan.", "authors": "A. Plan"},
    }
    (data / "study.json").write_text(json.dumps(plan))
    toml = tmp_path / "meta.toml"
    toml.write_text('[study]\nlicense = "CC-BY-4.0"\nkeywords = ["HRI"]\n')
    out = tmp_path / "pds"
    args = ["export", str(data), "--out", str(out), "--format", "psych-ds"]
    assert main([*args, "--metadata", str(toml), "--author", "B. One", "--author", "C. Two"]) == 0
    doc = json.loads((out / "dataset_description.json").read_text())
    assert doc["name"] == "Plan name" and doc["description"].startswith("From the plan.")
    assert doc["author"] == [{"@type": "Person", "name": n} for n in ("B. One", "C. Two")]
    assert doc["license"] == "CC-BY-4.0" and doc["keywords"] == ["HRI"]
    assert all(
        parse_keyword_filename(f.name)["study"] == "Planname" for f in (out / "data").iterdir()
    )
    assert "studydata" not in json.dumps(doc).lower().replace(" ", "")
    units = {v.get("unitText") for v in doc["variableMeasured"]} - {None}
    assert units <= {"s", "m", "m/s", "rad", "rad/s", "N", "1/min"}, units
    readme = (out / "README.md").read_text()
    assert "# Plan name" in readme and "B. One, C. Two" in readme and "CC-BY-4.0" in readme
    assert (out / "documentation" / "sessions_config.json").is_file()
    # flags win over the plan; without a name the export says so
    out2 = tmp_path / "pds2"
    assert main([*args[:3], str(out2), *args[4:], "--name", "Flag name"]) == 0
    assert json.loads((out2 / "dataset_description.json").read_text())["name"] == "Flag name"
    (data / "study.json").unlink()
    capsys.readouterr()
    assert main([*args[:3], str(tmp_path / "pds3"), *args[4:]]) == 0
    assert "Unnamed HMHE study" in capsys.readouterr().out
    assert main([*args, "--force", "--metadata", str(tmp_path / "missing.toml")]) == 2


def test_keyword_filenames_refuse_bad_parts() -> None:
    assert keyword_filename({"study": "s1", "description": "trials"}) == (
        "study-s1_description-trials_data.csv"
    )
    with pytest.raises(ValueError):
        keyword_filename({"study": "a_b"})
    with pytest.raises(ValueError):
        parse_keyword_filename("study-1_trials.csv")


def test_tables_missing_from_every_session_are_noted(tmp_path: Path) -> None:
    write_session(tmp_path, "S1", "P01", "hmhe", tables=("trials", "generations"))
    result = export_study(load_study(tmp_path), tmp_path / "out", "csv")
    assert set(result.rows) == {"sessions", "trials", "generations"}
    assert any("questionnaire" in note for note in result.notes)


@pytest.mark.parametrize("fmt", ["parquet", "csv", "psych-ds"])
def test_bad_input_is_one_line_exit_2(tmp_path: Path, capsys, fmt: str) -> None:
    assert (
        main(["export", str(tmp_path / "missing"), "--out", str(tmp_path / "o"), "--format", fmt])
        == 2
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "does not exist" in err[0]
    (tmp_path / "empty").mkdir()
    assert main(["export", str(tmp_path / "empty"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no sessions" in err[0]


def test_unwritable_out_is_one_line_exit_2(data: Path, tmp_path: Path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["export", str(data), "--out", str(blocker / "sub")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot write to output folder" in err[0]


def test_complete_only_with_nothing_complete_is_an_error(tmp_path: Path) -> None:
    write_session(tmp_path, "S1", "P01", "hmhe", status="interrupted")
    with pytest.raises(ConsoleError, match="no complete sessions"):
        export_study(load_study(tmp_path), tmp_path / "out", "csv", complete_only=True)


def test_dictionary_describes_every_column_the_store_writes(data: Path, tmp_path: Path) -> None:
    result = export_study(load_study(data), tmp_path / "out", "csv", telemetry=True)
    dictionary = result.dictionary
    assert dictionary is not None
    undescribed = dictionary[dictionary.description.str.contains("recorded by the session store")]
    assert undescribed.empty, undescribed[["table", "name"]].to_dict("records")


def test_a_non_empty_out_is_refused_unless_forced_and_forced_leaves_no_mix(
    tmp_path: Path, capsys
) -> None:
    data = write_study(tmp_path / "data", participants=1)
    out = tmp_path / "out"
    export_study(load_study(data), out, "parquet", telemetry=True)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    with pytest.raises(ConsoleError, match="not empty.*--force"):
        export_study(load_study(data), out, "csv")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # nothing touched
    assert main(["export", str(data), "--out", str(out), "--format", "csv"]) == 2
    assert "--force" in capsys.readouterr().err
    (out / "notes.txt").write_text("the lab's own file")
    result = export_study(load_study(data), out, "csv", force=True)
    names = {p.name for p in out.iterdir()}
    assert not any(n.endswith(".parquet") for n in names)  # no Parquet beside the CSV
    assert "telemetry.csv" not in names and "notes.txt" in names
    assert any("left files" in n and "notes.txt" in n for n in result.notes)
    dictionary = pd.read_csv(out / "data_dictionary.csv")
    assert "telemetry" not in set(dictionary.table)
    analysis = tmp_path / "analysis"
    assert main(["analyze", str(data), "--out", str(analysis), "--no-figures"]) == 0
    assert main(["analyze", str(data), "--out", str(analysis), "--no-figures"]) == 2
    assert main(["analyze", str(data), "--out", str(analysis), "--no-figures", "--force"]) == 0


def test_version(capsys) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.startswith("hmhe-console ")


def test_telemetry_of_sessions_with_different_columns_shares_one_file(tmp_path: Path) -> None:
    write_session(tmp_path, "S1", "P01", "hmhe", generations=1)
    write_session(tmp_path, "S2", "P02", "hmhe", generations=1, seed=2)
    # S2 written by another version: one column fewer, one more; S3 stopped before any tick
    path = tmp_path / "sessions" / "S2" / "telemetry.parquet"
    frame = pd.read_parquet(path).drop(columns=["cmd_vx"]).assign(robot_y=0.5)
    frame.to_parquet(path, index=False)
    write_session(tmp_path, "S3", "P03", "hmhe", generations=1, seed=3, status="interrupted")
    path = tmp_path / "sessions" / "S3" / "telemetry.parquet"
    pq.write_table(pq.read_table(path).slice(0, 0), path)
    for fmt in ("parquet", "csv"):
        export_study(load_study(tmp_path), tmp_path / fmt, fmt, telemetry=True)
        out = tmp_path / fmt / f"telemetry.{fmt}"
        got = pd.read_parquet(out) if fmt == "parquet" else pd.read_csv(out)
        assert {"cmd_vx", "robot_y"} <= set(got.columns)
        assert got.loc[got.session_id == "S1", "robot_y"].isna().all()
        assert got.loc[got.session_id == "S2", "cmd_vx"].isna().all()
        assert (got.loc[got.session_id == "S2", "robot_y"] == 0.5).all()
        assert set(got.session_id) == {"S1", "S2"} and got.row_id.is_unique


@pytest.mark.parametrize("fmt", ["parquet", "csv", "psych-ds"])
def test_an_export_that_did_not_finish_is_not_read_as_one(
    data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], fmt: str
) -> None:
    """A killed export leaves files but no manifest (it is written last): analyze refuses the
    folder in one line instead of reporting on part of the data."""
    out = tmp_path / "out"
    assert main(["export", str(data), "--out", str(out), "--format", fmt]) == 0
    manifest = json.loads((out / "export_manifest.json").read_text())
    assert manifest["format"] == fmt and len(manifest["files"]) >= 5
    assert load_study(out).sessions  # finished: read back
    (out / "export_manifest.json").unlink()  # as a kill before the last file leaves it
    capsys.readouterr()
    assert main(["analyze", str(out), "--out", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err
    assert "an export that did not finish" in err and len(err.strip().splitlines()) == 1
    assert main(["export", str(data), "--out", str(out), "--format", fmt, "--force"]) == 0
    assert load_study(out).sessions  # exported again: read back


def test_an_unreadable_session_json_stops_export_and_analyze_unless_told(
    data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil

    store = tmp_path / "store"
    shutil.copytree(data, store)
    broken = sorted((store / "sessions").iterdir())[0]
    (broken / "session.json").write_text("{ torn")
    capsys.readouterr()
    for command in (
        ["export", "--out", str(tmp_path / "e")],
        ["analyze", "--out", str(tmp_path / "a")],
    ):
        assert main([command[0], str(store), *command[1:]]) == 2
        err = capsys.readouterr().err.strip()
        assert str(broken) in err and "--skip-unreadable" in err and "\n" not in err
    assert not (tmp_path / "e").exists()
    assert main(["export", str(store), "--out", str(tmp_path / "e"), "--skip-unreadable"]) == 0
    assert broken.name not in set(load_study(tmp_path / "e").session_frame["session_id"])
