"""One sweep task: one simulated session, run on a worker (a local process or a Dask worker).

The task carries everything it needs (the fully resolved config as a plain dict, the session's
ids and seed, the store folder), so a worker needs neither the spec nor the base config file, only
the package and a path to the store. The task decides at run time, from the store itself,
whether to start the session, resume it, or leave it (already complete): a task that is run again
after its worker was killed continues the session it left and never writes it twice.
"""

from __future__ import annotations

import importlib
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from console.sweep.grid import SessionPlan

# The function that runs one session; "module:function", so a stand-in can replace it in tests.
DEFAULT_RUNNER = "console.sweep.session_store:run_planned_session"


@dataclass(frozen=True)
class SessionTask:
    data_dir: str
    plan: SessionPlan
    config: dict[str, Any]
    runner: str = DEFAULT_RUNNER
    # Anything else the sweep shares with the runner (the sweep's name and the cell's overrides).
    meta: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class TaskResult:
    session_id: str
    outcome: str  # "completed" | "resumed" | "skipped" | "failed"
    seconds: float  # wall time on the worker
    error: str = ""
    worker: str = ""
    cpu_seconds: float = 0.0  # CPU time of the worker's thread (the session is one thread)

    @property
    def ok(self) -> bool:
        return self.outcome != "failed"


def load_runner(path: str) -> Callable[[SessionTask], str]:
    module, _, name = path.partition(":")
    if not module or not name:
        raise ValueError(f"runner {path!r} is not 'module:function'")
    return getattr(importlib.import_module(module), name)


def run_task(task: SessionTask) -> TaskResult:
    """Run one session; any error becomes a failed result, so one bad session never stops the
    sweep (a worker that dies is the engine's to notice)."""
    import os
    import socket

    worker = f"{socket.gethostname()}:{os.getpid()}"
    start = time.perf_counter()
    cpu = time.thread_time()
    try:
        outcome = load_runner(task.runner)(task)
    except Exception as exc:  # noqa: BLE001 - reported with its traceback, never swallowed
        detail = "".join(traceback.format_exception_only(type(exc), exc)).strip()
        return TaskResult(
            session_id=task.plan.session_id,
            outcome="failed",
            seconds=time.perf_counter() - start,
            error=f"{detail}\n{traceback.format_exc()}",
            worker=worker,
            cpu_seconds=time.thread_time() - cpu,
        )
    return TaskResult(
        session_id=task.plan.session_id,
        outcome=outcome,
        seconds=time.perf_counter() - start,
        worker=worker,
        cpu_seconds=time.thread_time() - cpu,
    )


def probe(task: SessionTask) -> str:
    """A task that runs no session: checks that the worker imports this package and can write to
    the store folder. Used to measure an engine's own cost per task, and to check a cluster."""
    import os

    if not os.access(task.data_dir, os.W_OK):
        raise OSError(f"{task.data_dir} is not writable from this worker")
    return "skipped"
