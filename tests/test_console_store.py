"""The session store: journal integrity and repair, atomic tables, full disks, and the tables
read as one dataset by DuckDB, polars and pyarrow."""

from __future__ import annotations

import errno
import json
import os

import duckdb
import pandas as pd
import polars as pl
import pyarrow as pa
import pyarrow.dataset as pads
import pyarrow.parquet as pq
import pytest
from console_fakes import FakeClock, drive, run_trial, small_config, snapshot

from console.cli import main
from console.protocol import ExperimentProtocol, RatingStep, TrialStep
from console.store import StoreError
from console.store.files import atomic_write_all, atomic_write_bytes
from console.store.journal import Journal, JournalError, decode_line, encode_record, read_journal
from console.store.telemetry import SnapshotRows


def journal_with(tmp_path, n=4):
    path = tmp_path / "journal.jsonl"
    j = Journal(path)
    for i in range(n):
        j.append("answer", item=f"q{i}", score=float(i) + 0.25)
    j.close()
    return path


def test_record_round_trip_and_checksum_catches_a_changed_byte() -> None:
    line = encode_record({"seq": 1, "kind": "rating", "rating": 0.1 + 0.2, "x": [1, 2]})
    assert decode_line(line.rstrip(b"\n")) == {
        "seq": 1,
        "kind": "rating",
        "rating": 0.1 + 0.2,
        "x": [1, 2],
    }
    assert decode_line(line.replace(b"0.3", b"0.4").rstrip(b"\n")) is None


def test_torn_last_line_is_dropped_and_reported(tmp_path) -> None:
    path = journal_with(tmp_path)
    good = path.read_bytes()
    with open(path, "ab") as fh:
        fh.write(b'{"seq":5,"kind":"answer","item":"q4","sco')
    records, size, torn = read_journal(path)
    assert len(records) == 4 and size == len(good) and torn > 0
    torn_bytes = path.read_bytes()
    journal, records, torn = Journal.open_existing(path)
    # Opening changes nothing (a refused resume leaves the journal as found) ...
    assert path.read_bytes() == torn_bytes
    journal.append("answer", item="q4", score=4.0)
    # ... the first new record replaces the torn tail.
    assert path.read_bytes().startswith(good) and b'"sco\n' not in path.read_bytes()
    journal.close()
    assert [r["seq"] for r in read_journal(path)[0]] == [1, 2, 3, 4, 5]


def test_garbled_last_line_with_newline_is_torn_too(tmp_path) -> None:
    path = journal_with(tmp_path)
    lines = path.read_bytes().splitlines(keepends=True)
    lines[-1] = lines[-1].replace(b"3.25", b"9.25")
    path.write_bytes(b"".join(lines))
    records, _size, torn = read_journal(path)
    assert len(records) == 3 and torn == len(lines[-1])


def test_damage_before_the_last_line_is_an_error(tmp_path) -> None:
    path = journal_with(tmp_path)
    lines = path.read_bytes().splitlines(keepends=True)
    lines[1] = lines[1].replace(b"1.25", b"7.25")
    path.write_bytes(b"".join(lines))
    with pytest.raises(JournalError, match="line 2 is damaged"):
        read_journal(path)


def test_a_missing_record_is_an_error(tmp_path) -> None:
    path = journal_with(tmp_path)
    lines = path.read_bytes().splitlines(keepends=True)
    path.write_bytes(b"".join(lines[:1] + lines[2:]))
    with pytest.raises(JournalError, match="seq 3, expected 2"):
        read_journal(path)


def new(tmp_path, **kw):
    clock = FakeClock()
    pid, condition, sid = kw.pop("pid", "P01"), kw.pop("condition", "iec"), kw.pop("sid", None)
    proto = ExperimentProtocol.create(
        tmp_path, pid, condition, small_config(**kw), seed=3, clock=clock, session_id=sid
    )
    return proto, clock


def test_session_with_a_torn_last_line_resumes(tmp_path) -> None:
    proto, clock = new(tmp_path, sid="s")
    drive(proto, clock, max_steps=6)
    proto.close()
    journal = proto.session_dir / "journal.jsonl"
    with open(journal, "ab") as fh:
        fh.write(b'{"seq":999,"kind":"rat')  # the power went out mid-append
    again = ExperimentProtocol.reopen(proto.session_dir, clock=clock)
    kinds = [json.loads(line)["kind"] for line in journal.read_text().splitlines()]
    assert "journal_repaired" in kinds and kinds[-1] == "session_resumed"
    assert again.progress[0] == 3
    drive(again, clock)
    assert again.status == "complete"
    again.close()


def test_session_with_damage_inside_the_journal_is_refused(tmp_path) -> None:
    proto, clock = new(tmp_path, sid="s")
    drive(proto, clock, max_steps=6)
    proto.close()
    journal = proto.session_dir / "journal.jsonl"
    lines = journal.read_bytes().splitlines(keepends=True)
    lines[2] = lines[2][:10] + b"X" + lines[2][11:]
    journal.write_bytes(b"".join(lines))
    with pytest.raises(JournalError, match="line 3 is damaged"):
        ExperimentProtocol.reopen(proto.session_dir)


def enospc(*_a, **_k):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def test_full_disk_on_the_journal_refuses_the_answer_and_keeps_the_journal(
    tmp_path, monkeypatch
) -> None:
    proto, clock = new(tmp_path, sid="s")
    run_trial(proto, clock)
    journal = proto.session_dir / "journal.jsonl"
    before = journal.read_bytes()
    monkeypatch.setattr("console.store.journal.os.fsync", enospc)
    with pytest.raises(StoreError) as err:
        proto.submit_rating(0.5)
    message = str(err.value)
    assert "\n" not in message and "No space left on device" in message and "journal" in message
    assert journal.read_bytes() == before  # the partial line was taken back
    assert isinstance(proto.next_step(), RatingStep)  # the answer was not taken
    monkeypatch.undo()
    proto.submit_rating(0.5)
    assert isinstance(proto.next_step(), TrialStep)
    proto.close()


def test_full_disk_on_a_table_is_one_line_and_the_journal_is_intact(tmp_path, monkeypatch) -> None:
    proto, clock = new(tmp_path, sid="s")
    drive(proto, clock, max_steps=13)  # up to the generation's last rating
    monkeypatch.setattr("console.store.session_store.pq.write_table", enospc)
    with pytest.raises(StoreError, match=r"cannot write .*trials\.parquet: No space left"):
        proto.submit_rating(0.5)
    records, _, torn = read_journal(proto.session_dir / "journal.jsonl")
    assert torn == 0 and records[-1]["kind"] == "generation_completed"
    assert not list(proto.session_dir.glob(".*.tmp"))
    monkeypatch.undo()
    proto.close()
    again = ExperimentProtocol.reopen(proto.session_dir, clock=clock)
    assert again.generation == 1 and again.progress[0] == 7
    again.close()


def test_full_disk_through_the_command_line_is_one_line(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.setattr("console.store.session_store.pq.write_table", enospc)
    code = main(
        [
            "simulate",
            "--participants",
            "P01",
            "--conditions",
            "iec",
            "--generations",
            "1",
            "--trial-seconds",
            "0.5",
            "--data",
            str(tmp_path),
            "--quiet",
        ]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and err[-1].startswith("error: cannot write") and "No space left" in err[-1]
    records, _, torn = read_journal(tmp_path / "sessions" / "P01_iec" / "journal.jsonl")
    assert torn == 0 and [r["kind"] for r in records].count("rating") == 7


def test_atomic_write_failure_keeps_the_old_file(tmp_path, monkeypatch) -> None:
    target = tmp_path / "t.json"
    atomic_write_bytes(target, b"old")
    monkeypatch.setattr("console.store.files.os.replace", enospc)
    with pytest.raises(StoreError):
        atomic_write_bytes(target, b"new")
    assert target.read_bytes() == b"old" and list(tmp_path.iterdir()) == [target]


@pytest.fixture(scope="module")
def two_sessions(tmp_path_factory):
    data = tmp_path_factory.mktemp("data")
    for pid, condition in (("P01", "hmhe"), ("P02", "iec")):
        proto, clock = new(
            data,
            pid=pid,
            condition=condition,
            sid=f"{pid}_{condition}",
            **{"protocol.generations": 2},
        )
        drive(proto, clock)
        proto.close()
    return data


# Each table's files across sessions; telemetry has one file per rated trial.
FILES = {
    **{t: f"{t}.parquet" for t in ("trials", "individuals", "generations", "questionnaire")},
    "events": "events.parquet",
    "telemetry": "telemetry/*.parquet",
}


def test_duckdb_reads_all_sessions_as_one_table(two_sessions) -> None:
    for table, name in FILES.items():
        glob = str(two_sessions / "sessions" / "*" / name)
        n = duckdb.sql(f"SELECT count(*) FROM '{glob}'").fetchall()[0][0]
        files = sorted(two_sessions.glob(f"sessions/*/{name}"))
        assert len(files) == (28 if table == "telemetry" else 2)
        assert n == sum(pq.read_metadata(p).num_rows for p in files) > 0
    glob = str(two_sessions / "sessions" / "*" / "trials.parquet")
    rows = duckdb.sql(f"SELECT condition, count(*) FROM '{glob}' GROUP BY 1 ORDER BY 1").fetchall()
    assert rows == [("hmhe", 14), ("iec", 14)]


def test_polars_and_pyarrow_dataset_read_all_sessions(two_sessions) -> None:
    for name in FILES.values():
        glob = str(two_sessions / "sessions" / "*" / name)
        frame = pl.scan_parquet(glob).collect()
        ds = pads.dataset(sorted(two_sessions.glob(f"sessions/*/{name}")), format="parquet")
        assert frame.height == ds.count_rows()
        assert frame.height == 0 or set(frame["session_id"]) == {"P01_hmhe", "P02_iec"}
    ind = pl.scan_parquet(str(two_sessions / "sessions/*/individuals.parquet")).collect()
    assert ind.group_by("condition").len().sort("condition")["len"].to_list() == [20, 14]


def test_pandas_reads_the_folder_of_sessions(two_sessions) -> None:
    frames = [pd.read_parquet(p) for p in sorted(two_sessions.glob("sessions/*/trials.parquet"))]
    trials = pd.concat(frames, ignore_index=True)
    assert len(trials) == 28 and trials.rating.between(0, 1).all()
    assert pa.types.is_int64(
        pq.read_schema(next(two_sessions.glob("sessions/*/trials.parquet"))).field("trial").type
    )


def test_snapshot_rows_are_exactly_flat() -> None:
    first = snapshot(1, 0.3)
    rows = SnapshotRows(first)
    assert rows.exact and rows.names == list(first.flat())
    for tick in (2, 3, 50):
        snap = snapshot(tick, 0.3, sound=tick == 3)
        assert rows.row(snap) == tuple(snap.flat().values())


def test_snapshot_rows_fall_back_to_flat_for_another_layout() -> None:
    class Odd:
        tick, t = 1, 0.05

        def flat(self):
            return {"tick": self.tick, "t": self.t, "extra": 7.0}

    rows = SnapshotRows(Odd())
    assert not rows.exact and rows.row(Odd()) == (1, 0.05, 7.0)


def _event(g: int, k: int, at: str | None) -> dict:
    return {"at": at, "generation": g, "trial": k, "t_trial": 0.5 * k, "kind": "contact",
            "value": float(k), "detail": None}  # fmt: skip


def test_arrow_tables_convert_only_new_rows_and_equal_a_full_conversion(monkeypatch) -> None:
    import console.store.tables as tables

    converted: list[int] = []
    full = tables.to_arrow

    def counted(table: str, rows: list, *args: object) -> pa.Table:
        converted.append(len(rows))
        return full(table, rows, *args)

    monkeypatch.setattr(tables, "to_arrow", counted)
    keys = {"session_id": "S", "participant_id": "P01", "condition": "hmhe"}
    cache = tables.ArrowTables(keys)
    rows: list[dict] = []

    def check(journal_bytes: int) -> None:
        got = cache.table("events", rows, journal_bytes)
        want = full("events", rows, keys, journal_bytes)
        assert got.equals(want) and got.schema.metadata == want.schema.metadata
        a, b = pa.BufferOutputStream(), pa.BufferOutputStream()
        pq.write_table(got, a)
        pq.write_table(want, b)
        assert a.getvalue() == b.getvalue()  # the same file, byte for byte

    check(0)  # no rows yet: an empty table of the schema
    for g in range(4):
        rows += [_event(g, k, "2026-01-01T00:00:00.000000+00:00" if k else None) for k in range(3)]
        check(100 + g)
    assert converted == [0, 3, 3, 3, 3]  # each generation's rows converted once
    del rows[4]  # a row of generation 1 leaves (as a withdrawn answer does)
    check(200)
    assert converted[-1] == 8  # from generation 1's chunk on, converted again
    rows = [r for r in rows if r["generation"] != 3]  # a new list of the same rows
    check(201)
    assert converted[-1] == 5  # the chunk after generation 0 lost rows: its rows converted again
    rows.append(_event(4, 0, None))
    check(202)
    assert converted[-1] == 1


def test_atomic_write_all_fsyncs_each_file_and_the_folder_once(tmp_path, monkeypatch) -> None:
    synced: list[int] = []
    fsync = os.fsync
    monkeypatch.setattr("console.store.files.os.fsync", lambda fd: synced.append(fd) or fsync(fd))
    names = [tmp_path / f"{n}.bin" for n in "abc"]
    atomic_write_all([(p, lambda fh, p=p: fh.write(p.name.encode())) for p in names])
    assert [p.read_bytes() for p in names] == [b"a.bin", b"b.bin", b"c.bin"]
    assert len(synced) == 4 and sorted(tmp_path.iterdir()) == names


def test_atomic_write_all_failure_keeps_the_file_that_failed(tmp_path, monkeypatch) -> None:
    a, b = tmp_path / "a.bin", tmp_path / "b.bin"
    atomic_write_bytes(b, b"old")

    def fail(fh) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(StoreError, match=r"cannot write .*b\.bin: No space left"):
        atomic_write_all([(a, lambda fh: fh.write(b"new")), (b, fail)])
    assert a.read_bytes() == b"new" and b.read_bytes() == b"old"
    assert sorted(tmp_path.iterdir()) == [a, b]  # no temporary left
