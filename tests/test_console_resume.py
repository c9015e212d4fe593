"""`hmhe-console resume`: continues an interrupted session; refuses what cannot be resumed."""

from __future__ import annotations

import json

import pyarrow.parquet as pq
from console_fakes import FakeClock, drive, small_config

from console.cli import main
from console.config import ExperimentConfig
from console.protocol import ExperimentProtocol
from console.run.headless import run_session
from console.run.signals import StopRequest

CONFIG = ExperimentConfig().with_overrides(
    {"protocol.generations": 2, "protocol.trial_seconds": 1.0, "evolution.som_epochs": 5}
)


def interrupted_simulated_session(data):
    stop = StopRequest()

    def after(done: int, total: int) -> None:
        if done == 3:
            stop.set("test")

    return run_session(data, "S01", "iec", "chaser", CONFIG, seed=2, stop=stop, on_rating=after)


def test_resume_finishes_an_interrupted_simulated_session(tmp_path, capsys) -> None:
    result = interrupted_simulated_session(tmp_path)
    assert result.status == "interrupted"
    assert main(["resume", str(result.path), "--quiet"]) == 0
    assert "complete, 14 ratings" in capsys.readouterr().err
    assert pq.read_metadata(result.path / "trials.parquet").num_rows == 14
    meta = json.loads((result.path / "session.json").read_text())
    assert meta["status"] == "complete" and meta["resumed"] == 1
    assert main(["resume", str(result.path)]) == 2
    assert "complete; it cannot be resumed" in capsys.readouterr().err


def test_resume_of_something_that_is_not_a_session(tmp_path, capsys) -> None:
    assert main(["resume", str(tmp_path / "nothing")]) == 2
    assert "no session there" in capsys.readouterr().err


def test_participant_session_resumes_only_in_a_terminal_and_is_left_untouched(
    tmp_path, capsys
) -> None:
    clock = FakeClock()
    proto = ExperimentProtocol.create(tmp_path, "P01", "hmhe", small_config(), seed=1, clock=clock)
    drive(proto, clock, max_steps=3)
    proto.close()
    journal = (proto.session_dir / "journal.jsonl").read_bytes()
    assert main(["resume", str(proto.session_dir)]) == 2  # pytest's stdin is not a terminal
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "terminal" in err[0]
    assert (proto.session_dir / "journal.jsonl").read_bytes() == journal


def test_a_session_killed_after_its_last_record_resumes_to_nothing_new(tmp_path) -> None:
    """Killed between journalling session_completed and marking session.json complete: the
    resume journals nothing (no session_resumed, no second session_completed), marks it
    complete and leaves the tables as they were."""
    result = run_session(tmp_path, "S01", "iec", "chaser", CONFIG, seed=2)
    journal = (result.path / "journal.jsonl").read_bytes()
    tables = {p.name: pq.read_table(p) for p in result.path.glob("*.parquet")}
    meta_path = result.path / "session.json"
    meta = json.loads(meta_path.read_text())
    meta.update(status="running", ended_at=None)
    meta_path.write_text(json.dumps(meta))
    again = run_session(tmp_path, "S01", "iec", "chaser", CONFIG, seed=2, resume=True)
    assert again.status == "complete"
    assert (result.path / "journal.jsonl").read_bytes() == journal
    assert json.loads(meta_path.read_text())["status"] == "complete"
    for name, table in tables.items():
        assert pq.read_table(result.path / name).equals(table), name


def test_every_event_row_has_a_time_within_its_trial(tmp_path) -> None:
    import pandas as pd

    result = run_session(tmp_path, "S01", "hmhe", "socialite", CONFIG, seed=2)
    events = pd.read_parquet(result.path / "events.parquet")
    assert events["at"].notna().all()
    world = events[events["kind"].isin(["contact", "sound", "charge"])]
    assert len(world) > 0
    for (g, k), rows in world.groupby(["generation", "trial"]):
        trial = events[(events.generation == g) & (events.trial == k)]
        started = trial.loc[trial.kind == "trial_started", "at"].iloc[0]
        ended = trial.loc[trial.kind == "trial_ended", "at"].iloc[0]
        assert ((rows["at"] >= started) & (rows["at"] <= ended)).all()
