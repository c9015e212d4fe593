"""Headless simulated sessions end to end: row counts, determinism across worker counts, and
SIGKILL / SIGTERM at random points followed by --resume giving the uninterrupted tables."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest

from console.cli import main
from console.config import ExperimentConfig
from console.run.headless import run_session
from console.run.signals import StopRequest

ROOT = Path(__file__).resolve().parents[1]
TABLES = ("trials", "individuals", "generations", "questionnaire", "events", "telemetry")
ARGS = [
    "--participants", "P01", "--conditions", "hmhe,iec", "--generations", "3",
    "--trial-seconds", "2.5", "--subject", "socialite", "--seed", "5",
    "--set", "evolution.pool_size=10", "--set", "evolution.som_epochs=5",
    "--set", "questionnaire.every=1", "--quiet",
]  # fmt: skip


def load_tables(data: Path) -> dict[str, pd.DataFrame]:
    """Every table of every session, without the wall-clock columns, in a stable order."""
    out = {}
    for table in TABLES:
        name = "telemetry/*.parquet" if table == "telemetry" else f"{table}.parquet"
        files = sorted((data / "sessions").glob(f"*/{name}"))
        frame = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
        frame = frame.drop(columns=[c for c in frame.columns if c == "at" or c.endswith("_at")])
        out[table] = frame.drop(columns=["restarts"], errors="ignore")
    return out


def assert_same_tables(a: Path, b: Path) -> None:
    ta, tb = load_tables(a), load_tables(b)
    for table in TABLES:
        pd.testing.assert_frame_equal(ta[table], tb[table], obj=table)


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    data = tmp_path_factory.mktemp("ref")
    assert main(["simulate", *ARGS, "--data", str(data), "--workers", "1"]) == 0
    return data


def test_simulate_both_conditions_row_counts(reference) -> None:
    t = load_tables(reference)
    by = t["trials"].groupby("condition").size().to_dict()
    assert by == {"hmhe": 3 * 7, "iec": 3 * 7}
    assert t["individuals"].groupby("condition").size().to_dict() == {"hmhe": 30, "iec": 21}
    assert len(t["generations"]) == 6
    assert len(t["questionnaire"]) == 3 * 2 * 14  # after each of 3 generations, 2 sessions
    assert len(t["telemetry"]) == t["trials"].ticks.sum()
    assert set(t["trials"].ended_by) <= {"participant", "time_limit"}
    assert t["trials"].rating.between(0, 1).all()
    for meta in (reference / "sessions").glob("*/session.json"):
        m = json.loads(meta.read_text())
        assert m["status"] == "complete" and m["subject"] == "socialite"


def test_simulated_timestamps_span_the_durations_and_answers_sit_on_the_step(reference) -> None:
    from questionnaires import load

    files = sorted((reference / "sessions").glob("*/trials.parquet"))
    trials = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
    spanned = (trials.ended_at - trials.started_at).dt.total_seconds()
    # timestamps are to the millisecond; the durations are simulated seconds
    assert (abs(spanned - trials.wall_duration_s - trials.paused_s) <= 0.002).all()
    assert (trials.wall_duration_s > 0.5).all()
    for _, session in trials.groupby("session_id"):
        assert session.started_at.is_monotonic_increasing
    files = sorted((reference / "sessions").glob("*/questionnaire.parquet"))
    answers = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
    instrument = load(answers.instrument.iloc[0])
    steps = answers.item.map({i.id: i.step for i in instrument.items})
    assert steps.notna().all()
    snapped = [instrument.item(i).snap(v) for i, v in zip(answers.item, answers.score, strict=True)]
    assert answers.score.tolist() == snapped


def test_run_session_resume_skips_a_complete_session(reference) -> None:
    result = run_session(reference, "P01", "iec", resume=True)
    assert result.skipped and result.status == "complete" and result.ratings == 21


def test_existing_sessions_are_refused_without_resume(reference, capsys) -> None:
    assert main(["simulate", *ARGS, "--data", str(reference)]) == 2
    assert "--resume" in capsys.readouterr().err


def test_resume_refuses_sessions_started_with_other_settings(reference, capsys) -> None:
    for change in (["--trial-seconds", "2"], ["--seed", "6"], ["--subject", "chaser"]):
        args = ["simulate", *ARGS, *change, "--data", str(reference), "--resume"]
        assert main(args) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "started by another run" in err[0]


@pytest.mark.parametrize(
    ("args", "text"),
    [
        (["--participants", "../x"], "invalid participant id"),
        (["--participants", "P01,P01"], "repeated"),
        (["--conditions", "hmhe,nope"], "unknown condition"),
        (["--subject", "nobody"], "--subject"),
        (["--set", "evolution.pool_size=2"], "evolution.pool_size"),
        (["--workers", "0"], "--workers"),
    ],
)
def test_bad_arguments_are_one_line_before_anything_is_written(
    tmp_path, capsys, args, text
) -> None:
    code = main(["simulate", "--data", str(tmp_path / "d"), "--quiet", *args])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and text in err[0]
    assert not (tmp_path / "d").exists()


def test_a_stop_request_interrupts_and_resume_finishes_identically(tmp_path, reference) -> None:
    config = ExperimentConfig().with_overrides(
        {"protocol.generations": 3, "protocol.trial_seconds": 2.5, "evolution.pool_size": 10,
         "evolution.som_epochs": 5, "questionnaire.every": 1}
    )  # fmt: skip
    stop = StopRequest()
    ratings = []

    def on_rating(done: int, total: int) -> None:
        ratings.append(done)
        if done == 9:
            stop.set("test")

    kw = {"subject": "socialite", "config": config, "seed": 5}
    result = run_session(tmp_path, "P01", "hmhe", on_rating=on_rating, stop=stop, **kw)
    assert result.status == "interrupted" and result.ratings == 9
    result = run_session(tmp_path, "P01", "hmhe", resume=True, **kw)
    assert result.status == "complete" and result.resumed
    run_session(tmp_path, "P01", "iec", **kw)
    assert_same_tables(reference, tmp_path)


def _simulate(data: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "console.cli", "simulate", *ARGS, "--data", str(data), *extra],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def _wait_for_journal(data: Path, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if any(p.stat().st_size > 0 for p in data.glob("sessions/*/journal.jsonl")):
            return
        time.sleep(0.05)


@pytest.mark.slow
def test_same_tables_whatever_the_worker_count(tmp_path, reference) -> None:
    assert main(["simulate", *ARGS, "--data", str(tmp_path), "--workers", "2"]) == 0
    assert_same_tables(reference, tmp_path)


def _records(data: Path) -> int:
    """Journal records written so far, over every session of a store."""
    return sum(p.read_bytes().count(b"\n") for p in data.glob("sessions/*/journal.jsonl"))


@pytest.mark.slow
def test_sigkill_at_random_points_then_resume_gives_identical_tables(tmp_path, reference) -> None:
    """Kill points are chosen from the run's progress (journal records seen), not wall time,
    so every planned kill lands before the run ends on any machine, fast or slow."""
    total = _records(reference)
    rng = random.Random(20240607)
    # Spread over the first 70 % of the run, one per third of it, increasing.
    targets = [1 + int(total * 0.7 * (k + rng.uniform(0.1, 0.9)) / 3) for k in range(3)]
    kills = 0
    for target in targets:
        target = max(target, _records(tmp_path) + 3)  # past the last kill's overshoot
        proc = _simulate(tmp_path, "--resume")
        deadline = time.monotonic() + 120
        while proc.poll() is None and _records(tmp_path) < target:
            assert time.monotonic() < deadline, "the run made no progress"
            time.sleep(0.002)
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            kills += 1
        proc.wait(timeout=60)
    assert kills == len(targets)
    proc = _simulate(tmp_path, "--resume")
    assert proc.wait(timeout=120) == 0, proc.stderr.read()
    assert_same_tables(reference, tmp_path)
    for journal in tmp_path.glob("sessions/*/journal.jsonl"):
        kinds = [json.loads(line)["kind"] for line in journal.read_text().splitlines()]
        assert kinds.count("session_started") == 1 and kinds[-1] == "session_completed"


@pytest.mark.slow
def test_sigterm_on_two_workers_flushes_marks_interrupted_and_resumes(tmp_path, reference):
    proc = _simulate(tmp_path, "--workers", "2")
    _wait_for_journal(tmp_path, proc)
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 130
    statuses = {
        json.loads(p.read_text())["status"] for p in tmp_path.glob("sessions/*/session.json")
    }
    assert "interrupted" in statuses and "running" not in statuses
    for folder in tmp_path.glob("sessions/*"):
        records = [json.loads(x) for x in (folder / "journal.jsonl").read_text().splitlines()]
        if records[-1]["kind"] == "session_interrupted":
            assert records[-1]["reason"] == "stopped by the parent process"
            rated = sum(r["kind"] == "rating" for r in records)
            if rated:
                assert pq.read_metadata(folder / "trials.parquet").num_rows == rated
    assert main(["simulate", *ARGS, "--data", str(tmp_path), "--workers", "2", "--resume"]) == 0
    assert_same_tables(reference, tmp_path)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_stop_signals_in_process_stop_at_the_next_tick(tmp_path, sig) -> None:
    """The signal handler only sets the flag; the runner interrupts the session cleanly."""
    from console.run.signals import stop_on_signals

    config = ExperimentConfig().with_overrides(
        {"protocol.generations": 1, "protocol.trial_seconds": 1.0, "evolution.pool_size": 7}
    )
    before = signal.getsignal(sig)

    def send(done: int, total: int) -> None:
        if done == 2:
            os.kill(os.getpid(), sig)

    with stop_on_signals() as stop:
        result = run_session(tmp_path, "P09", "iec", config=config, stop=stop, on_rating=send)
    name = signal.Signals(sig).name
    assert stop.reason == f"signal {name}" and result.status == "interrupted"
    assert result.ratings == 2
    meta = json.loads((result.path / "session.json").read_text())
    assert meta["reason"] == f"signal {name}"
    assert signal.getsignal(sig) is before


@pytest.mark.slow
def test_ctrl_c_during_simulate_exits_130_and_resume_completes(
    tmp_path, capsys, monkeypatch
) -> None:
    """The SIGINT is sent at the first session's third rating (a point of the run's progress,
    not of wall time), so it always lands while a session is under way."""
    import console.run.headless as headless

    args = ["simulate", *ARGS, "--data", str(tmp_path)]
    args[args.index("3")] = "6"  # six generations: long enough to be cut
    real_run_session, sent = headless.run_session, []

    def run_session(*a, on_rating=None, **kw):
        def rated(done: int, total: int) -> None:
            if on_rating is not None:
                on_rating(done, total)
            if done == 3 and not sent:
                sent.append(done)
                os.kill(os.getpid(), signal.SIGINT)

        return real_run_session(*a, on_rating=rated, **kw)

    with monkeypatch.context() as patch:
        patch.setattr(headless, "run_session", run_session)
        code = main(args)
    assert sent and code == 130
    assert "stopped by signal SIGINT, resume with --resume" in " ".join(
        capsys.readouterr().err.split()
    )
    statuses = [
        json.loads(p.read_text())["status"] for p in tmp_path.glob("sessions/*/session.json")
    ]
    assert "interrupted" in statuses
    assert main([*args, "--resume"]) == 0
    assert all(
        json.loads(p.read_text())["status"] == "complete"
        for p in tmp_path.glob("sessions/*/session.json")
    )


@pytest.mark.slow
def test_workers_of_a_killed_simulate_interrupt_their_sessions_and_exit(tmp_path) -> None:
    """SIGKILL leaves the parent no time to stop its workers: they notice it themselves, and
    interrupt their sessions (had they run on, the sessions would end complete)."""
    import psutil

    longer = ["--generations", "6"]  # after ARGS: long enough to be cut
    proc = _simulate(tmp_path, "--workers", "2", *longer)
    _wait_for_journal(tmp_path, proc)
    workers = psutil.Process(proc.pid).children(recursive=True)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    _gone, alive = psutil.wait_procs(workers, timeout=20)
    assert not alive
    statuses = [
        json.loads(p.read_text())["status"] for p in tmp_path.glob("sessions/*/session.json")
    ]
    assert "interrupted" in statuses and "running" not in statuses
    args = ["simulate", *ARGS, *longer, "--data", str(tmp_path), "--workers", "2", "--resume"]
    assert main(args) == 0
