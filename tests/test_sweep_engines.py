"""The sweep engines on a small stand-in session (fast and independent of the simulator): every
task runs exactly once on each worker count, an error is a failed result, a session that keeps
killing its workers is reported failed alone; the progress bar. Real sessions, killed workers
and Dask: test_sweep_runs.py."""

from __future__ import annotations

import json
import os
import signal
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from console.sweep import LocalEngine
from console.sweep.grid import SessionPlan
from console.sweep.progress import SweepCounts, SweepProgress
from console.sweep.task import SessionTask, TaskResult, run_task

STEPS = 4


def standin_session(task: SessionTask) -> str:
    """A resumable stand-in: STEPS journal lines, then a result derived from the seed alone.

    Marker files: `DATA/always-die-<session_id>` makes every attempt SIGKILL its worker;
    `DATA/fail-<session_id>` makes the session raise.
    """
    data = Path(task.data_dir)
    folder = data / "sessions" / task.plan.session_id
    folder.mkdir(parents=True, exist_ok=True)
    journal = folder / "journal.jsonl"
    lines = journal.read_text().splitlines() if journal.exists() else []
    meta_path = folder / "session.json"
    plan = task.plan
    meta = {
        "session_id": plan.session_id,
        "participant_id": plan.participant_id,
        "condition": plan.condition,
        "status": "running",
        "pid": os.getpid(),
        "config": task.config,
        "subject": plan.subject,
        "study_seed": plan.study_seed,
    }
    if meta_path.exists():
        if json.loads(meta_path.read_text())["status"] == "complete":
            return "skipped"
    else:
        meta_path.write_text(json.dumps(meta))  # before the journal, as the store does
    outcome = "resumed" if lines else "completed"
    rng = np.random.default_rng(task.plan.seed)
    values = rng.random(STEPS)
    for step in range(len(lines), STEPS):
        if (data / f"always-die-{task.plan.session_id}").exists():
            os.kill(os.getpid(), signal.SIGKILL)
        with journal.open("a") as fh:
            fh.write(json.dumps({"step": step, "value": float(values[step])}) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        time.sleep(0.01)
    if task.plan.subject == "broken" or (data / f"fail-{task.plan.session_id}").exists():
        raise ValueError("this participant cannot be simulated")
    meta_path.write_text(json.dumps({**meta, "status": "complete"}))
    return outcome


def make_tasks(data: Path, n: int, subject: str = "approacher") -> list[SessionTask]:
    return [
        SessionTask(
            data_dir=str(data),
            plan=SessionPlan(
                session_id=f"s{i:02d}",
                participant_id=f"p{i:02d}",
                cell_id="c0",
                condition="hmhe",
                subject=subject,
                replicate=i,
                seed=1000 + i,
            ),
            config={},
            runner=f"{__name__}:standin_session",
        )
        for i in range(n)
    ]


def journals(data: Path) -> dict[str, list[str]]:
    return {
        p.parent.name: p.read_text().splitlines()
        for p in sorted((data / "sessions").glob("*/journal.jsonl"))
    }


def run(engine, tasks) -> tuple[list[TaskResult], list[str]]:
    results: list[TaskResult] = []
    notes: list[str] = []
    engine.run(tasks, results.append, notes.append)
    return results, notes


def test_run_task_reports_an_error_as_a_failed_result(tmp_path: Path) -> None:
    (task,) = make_tasks(tmp_path, 1, subject="broken")
    result = run_task(task)
    assert result.outcome == "failed" and not result.ok
    assert "ValueError: this participant cannot be simulated" in result.error


@pytest.mark.parametrize("workers", [1, 2])
def test_local_pool_runs_every_task_once(tmp_path: Path, workers: int) -> None:
    tasks = make_tasks(tmp_path, 5)
    results, notes = run(LocalEngine(workers), tasks)
    assert sorted(r.session_id for r in results) == [t.plan.session_id for t in tasks]
    assert {r.outcome for r in results} == {"completed"} and notes == []
    assert all(len(lines) == STEPS for lines in journals(tmp_path).values())
    # Two workers really share the work.
    pids = {
        json.loads((tmp_path / "sessions" / t.plan.session_id / "session.json").read_text())["pid"]
        for t in tasks
    }
    assert len(pids) == workers


def test_session_that_keeps_killing_workers_fails_alone(tmp_path: Path) -> None:
    tasks = make_tasks(tmp_path, 3)
    (tmp_path / "always-die-s00").touch()
    results, notes = run(LocalEngine(2, max_attempts=2), tasks)
    by_id = {r.session_id: r for r in results}
    assert by_id["s00"].outcome == "failed" and "died 2 times" in by_id["s00"].error
    assert by_id["s01"].ok and by_id["s02"].ok
    assert len(notes) == 1


def test_probe_tasks_run_no_session(tmp_path: Path) -> None:
    tasks = [replace(t, runner="console.sweep.task:probe") for t in make_tasks(tmp_path, 3)]
    results, _ = run(LocalEngine(2), tasks)
    assert {r.outcome for r in results} == {"skipped"} and not (tmp_path / "sessions").exists()
    missing = replace(tasks[0], data_dir=str(tmp_path / "nowhere"))
    assert "not writable" in run_task(missing).error


def test_progress_bar_shows_done_failed_remaining_and_eta() -> None:
    from rich.console import Console

    screen = Console(record=True, width=120, force_terminal=True)
    counts = SweepCounts(total=6, skipped=2, started_at=time.monotonic() - 10.0)
    with SweepProgress(counts, console=screen) as progress:
        progress.record(TaskResult("a", "completed", 1.0))
        progress.record(TaskResult("b", "failed", 1.0, error="boom"))
        progress.note("failed b: boom")
    text = screen.export_text()
    assert "3/6 done · 1 failed · 2 remaining" in text
    assert "ETA 0:00:10" in text  # two sessions in ~10 s, two to go
    assert "failed b: boom" in text


def test_progress_counts_and_eta() -> None:
    counts = SweepCounts(total=10, skipped=4, started_at=100.0)
    assert counts.eta_seconds(now=101.0) is None
    counts.record(TaskResult("a", "completed", 1.0))
    counts.record(TaskResult("b", "failed", 1.0, error="x"))
    assert (counts.done, counts.failed, counts.remaining) == (5, 1, 4)
    # two sessions ended in 10 s of this run: 4 remaining take 20 s more
    assert counts.eta_seconds(now=110.0) == pytest.approx(20.0)
