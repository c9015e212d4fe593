"""The journal is the truth: a session killed mid-generation exports and analyses every rating and
answer its journal holds, and the reader gives the very tables resume rebuilds."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest
from console_fakes import FakeClock, drive, small_config

from console.analysis import analyze_study
from console.cli import main
from console.export import load_study
from console.protocol import ExperimentProtocol
from console.store.from_journal import SOURCE_FILE, SOURCE_JOURNAL, derived_tables
from console.store.journal import read_journal
from console.store.schema import TABLES

TESTS = Path(__file__).resolve().parent

# Drives a session with the scripted front end and SIGKILLs itself the moment the journal holds
# what the test asks for: a kill the session cannot tidy up after, at a point chosen from the
# run's progress, not from wall time.
KILLER = """
import os, signal, sys
from console_fakes import FakeClock, small_config, run_trial, rating_for
from console.protocol import ExperimentProtocol, QuestionnaireStep, RatingStep, TrialStep

data, kind, count = sys.argv[1], sys.argv[2], int(sys.argv[3])
clock = FakeClock()
proto = ExperimentProtocol.create(data, "P01", "hmhe", small_config(), seed=5, clock=clock,
                                  session_id="S1")
answers = ratings_in_gen1 = 0
while True:
    step = proto.next_step()
    if isinstance(step, TrialStep):
        run_trial(proto, clock)
    elif isinstance(step, RatingStep):
        clock.advance(0.5)
        proto.submit_rating(rating_for(step))
        ratings_in_gen1 += step.generation == 1
        if kind == "ratings" and ratings_in_gen1 == count:
            os.kill(os.getpid(), signal.SIGKILL)
    elif isinstance(step, QuestionnaireStep):
        clock.advance(0.3)
        proto.submit_answer(step.item.id, float(step.position % 7))
        answers += 1
        if kind == "answers" and answers == count:
            os.kill(os.getpid(), signal.SIGKILL)
    else:
        raise SystemExit("the session ended before the kill")
"""


def killed_session(data: Path, kind: str, count: int) -> Path:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(TESTS), *sys.path])}
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(KILLER), str(data), kind, str(count)],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    return data / "sessions" / "S1"


def completed_session(data: Path, condition: str) -> Path:
    clock = FakeClock()
    proto = ExperimentProtocol.create(data, "P01", condition, small_config(), seed=3, clock=clock)
    drive(proto, clock)
    proto.close()
    return proto.session_dir


def journal_of(path: Path, kind: str) -> list[dict]:
    records, _, _ = read_journal(path / "journal.jsonl")
    return [r for r in records if r["kind"] == kind]


@pytest.mark.slow
def test_killed_in_the_questionnaire_exports_and_analyses_every_answer(tmp_path: Path) -> None:
    # small_config: questionnaire after generation 1 (every 2), 14 items; killed after 10.
    path = killed_session(tmp_path, "answers", 10)
    answers = journal_of(path, "answer")
    assert len(answers) == 10
    on_disk = pq.read_table(path / "questionnaire.parquet").num_rows
    assert on_disk == 0  # the tables as last written: the generation's end, before any answer

    out = tmp_path / "csv"
    assert main(["export", str(tmp_path), "--out", str(out), "--format", "csv"]) == 0
    exported = pd.read_csv(out / "questionnaire.csv")
    assert list(exported["item"]) == [a["item"] for a in answers]
    assert list(exported["score"]) == [a["score"] for a in answers]
    assert set(exported["session_status"]) == {"running"}  # marked incomplete
    ratings = journal_of(path, "rating")
    trials = pd.read_csv(out / "trials.csv")
    assert list(trials["rating"]) == [r["rating"] for r in ratings]

    study = load_study(tmp_path)
    assert any("10 of 14 answers" in note for note in study.notes)
    analysis = analyze_study(study, tmp_path / "report", include_incomplete=True, figures=False)
    assert int(analysis.behaviour["n_trials"].sum()) == len(ratings)


@pytest.mark.slow
def test_ratings_of_an_unfinished_generation_are_exported(tmp_path: Path, capsys) -> None:
    path = killed_session(tmp_path, "ratings", 2)
    ratings = journal_of(path, "rating")
    n_rated = small_config().evolution.n_rated
    assert len(ratings) == n_rated + 2
    assert pq.read_table(path / "trials.parquet").num_rows == n_rated  # generation 0 only

    out = tmp_path / "parquet"
    assert main(["export", str(tmp_path), "--out", str(out)]) == 0
    assert "S1 (running): 2 ratings of unfinished generation 1" in capsys.readouterr().out
    trials = pd.read_parquet(out / "trials.parquet")
    assert list(zip(trials["generation"], trials["trial"], trials["rating"], strict=True)) == [
        (r["generation"], r["trial"], r["rating"]) for r in ratings
    ]
    # The untold generation has no individuals or generations rows: the journal has none.
    assert list(pd.read_parquet(out / "generations.parquet")["generation"]) == [0]

    # What the reader gives is what resume rebuilds from the same journal, row for row.
    before = derived_tables(path)
    assert before.rebuilt and set(before.source.values()) == {SOURCE_JOURNAL}
    proto = ExperimentProtocol.reopen(path, clock=FakeClock())
    proto.close()
    for name in TABLES:
        assert pq.read_table(path / f"{name}.parquet").equals(before.table(name)), name


def test_a_session_s_tables_come_from_its_journal_and_equal_its_files(tmp_path: Path) -> None:
    session = completed_session(tmp_path, "iec")
    files = {name: pq.read_table(session / f"{name}.parquet") for name in TABLES}
    current = derived_tables(session)
    assert not current.rebuilt  # every file is stamped with the journal's size: read as is
    # A file without the stamp (as an older version wrote it): every table is re-derived from
    # the journal, and the rows are the very rows the live session wrote.
    pq.write_table(files["events"].replace_schema_metadata(None), session / "events.parquet")
    derived = derived_tables(session)
    assert derived.rebuilt
    for name in TABLES:
        assert derived.source[name] == SOURCE_JOURNAL
        assert derived.table(name).equals(files[name]), name
        assert current.table(name).equals(files[name]), name
    assert derived.unfinished == [] and derived.notes == []


def test_without_a_readable_journal_the_files_are_read_and_it_is_said(tmp_path: Path) -> None:
    session = completed_session(tmp_path, "hmhe")
    journal = session / "journal.jsonl"
    lines = journal.read_bytes().split(b"\n")
    lines[1] = b"garbage"  # damage in the middle: the journal cannot be trusted
    journal.write_bytes(b"\n".join(lines))
    derived = derived_tables(session)
    assert set(derived.source.values()) == {SOURCE_FILE}
    assert derived.table("trials").num_rows == 21  # 3 generations of 7 rated
    assert any("journal not read" in n and "line 2" in n for n in derived.notes)


def test_a_file_holding_more_rows_than_the_journal_wins(tmp_path: Path) -> None:
    session = completed_session(tmp_path, "hmhe")
    journal = session / "journal.jsonl"
    records, _, _ = read_journal(journal)
    # Cut the journal short after the first generation's end (as a restore from an old backup).
    cut = next(r["seq"] for r in records if r["kind"] == "generation_completed")
    keep = journal.read_bytes().split(b"\n")[:cut]
    journal.write_bytes(b"\n".join(keep) + b"\n")
    derived = derived_tables(session)
    assert derived.source["trials"] == SOURCE_FILE
    assert derived.table("trials").num_rows == 21  # 3 generations of 7 rated
    assert any("trials.parquet holds 21 rows, the journal 7" in n for n in derived.notes)
