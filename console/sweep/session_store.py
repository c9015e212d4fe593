"""What the sweep asks of the session store and the headless runner, in one place.

A sweep session is an ordinary session of the store, `DATA/sessions/<session_id>/`; its
`session.json` says its status and holds its whole config. The sweep never writes into a
session folder itself: `run_planned_session` hands the session to `console.run.headless`, which
starts it, or resumes it from its journal when the folder already holds an unfinished one.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from console.protocol import STATUS_COMPLETE
from console.store import session_meta as store_session_meta
from console.store import sessions_dir
from console.sweep.task import task_context

COMPLETE = STATUS_COMPLETE


def session_path(data_dir: str | Path, session_id: str) -> Path:
    return sessions_dir(data_dir) / session_id


def session_meta(data_dir: str | Path, session_id: str) -> dict[str, Any] | None:
    """session.json of a session, its status under "status"; None when the store holds none
    (not started, or killed while its folder was being created: the store counts that as no
    session)."""
    return store_session_meta(session_path(data_dir, session_id))


def check_subjects(subjects: tuple[str, ...]) -> None:
    """Every simulated participant must load, before anything runs."""
    from console.run.headless import check_subject

    for subject in subjects:
        check_subject(subject, f"[sweep] subjects: cannot load {subject!r}")


def run_planned_session(task: Any) -> str:
    """Run, resume or skip one sweep session with the headless runner; returns the outcome.

    Signals (SIGINT, SIGTERM, SIGHUP; only catchable in a process's main thread, so in a pool
    worker, not in a Dask worker thread) interrupt the session cleanly: tables flushed, status
    "interrupted", resumed by the next run.
    """
    from console.config import ExperimentConfig
    from console.run.headless import run_session
    from console.run.signals import stop_on_signals

    plan = task.plan
    config = ExperimentConfig.from_dict(task.config)
    with stop_on_signals(task_context().stop) as stop:
        result = run_session(
            task.data_dir,
            plan.participant_id,
            plan.condition,
            plan.subject,
            config,
            plan.study_seed,
            session_id=plan.session_id,
            resume=True,
            stop=stop,
            on_rating=task_context().on_rating,
            meta={"sweep": task.meta},
        )
    if result.status != COMPLETE:
        raise RuntimeError(f"session ended {result.status}")
    if result.skipped:
        return "skipped"
    return "resumed" if result.resumed else "completed"


def run_simulated_session(task: Any) -> tuple[str, Any]:
    """One session of `simulate`: the session `<participant>_<condition>` with the study seed,
    started, or with `task.meta["resume"]` continued or skipped; its `SessionResult` is the
    detail. An interrupted session is a result like any other (the command reports it)."""
    from console.run.headless import run_session

    plan, context = task.plan, task_context()
    result = run_session(
        task.data_dir,
        plan.participant_id,
        plan.condition,
        plan.subject,
        task.config,
        plan.study_seed,
        resume=bool(task.meta.get("resume")),
        stop=context.stop,
        on_rating=context.on_rating,
    )
    if result.skipped:
        return "skipped", result
    if result.status != COMPLETE:
        return "interrupted", result
    return ("resumed" if result.resumed else "completed"), result
