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
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field
from typing import Any

from console.errors import ConsoleError
from console.run.signals import StopRequest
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
    outcome: str  # "completed" | "resumed" | "skipped" | "interrupted" | "failed"
    seconds: float  # wall time on the worker
    error: str = ""  # the error and its traceback
    worker: str = ""
    cpu_seconds: float = 0.0  # CPU time of the worker's thread (the session is one thread)
    detail: Any = None  # what the runner returned beside its outcome (simulate's SessionResult)
    reason: str = ""  # the error in one line: a ConsoleError's message, else "Type: message"
    fatal: bool = False  # the store cannot be written: every further session would fail too

    @property
    def ok(self) -> bool:
        return self.outcome != "failed"


OnRating = Callable[[int, int], None]


@dataclass(frozen=True)
class TaskContext:
    """What the engine lends a task while it runs: where to report each rating (done, total),
    and the request that stops the session at its next tick."""

    on_rating: OnRating | None = None
    stop: StopRequest = field(default_factory=StopRequest)


# Set by `run_task` for the runner's call; a runner reads it with `task_context()`, so runners
# keep the one-argument signature that Dask and the tests call.
_context: ContextVar[TaskContext | None] = ContextVar("sweep_task_context", default=None)


def task_context() -> TaskContext:
    """The context of the task running in this thread (a fresh one outside any task)."""
    return _context.get() or TaskContext()


@contextmanager
def _lent(context: TaskContext | None) -> Iterator[None]:
    token = _context.set(context)
    try:
        yield
    finally:
        _context.reset(token)


# A runner returns the outcome, or (outcome, detail) to hand the caller more.
Runner = Callable[[SessionTask], "str | tuple[str, Any]"]


def load_runner(path: str) -> Runner:
    module, _, name = path.partition(":")
    if not module or not name:
        raise ValueError(f"runner {path!r} is not 'module:function'")
    runner: Runner = getattr(importlib.import_module(module), name)
    return runner


def run_task(task: SessionTask, context: TaskContext | None = None) -> TaskResult:
    """Run one session with `context` lent to its runner; any error becomes a failed result,
    so one bad session never stops the others (a worker that dies is the engine's to notice)."""
    import os
    import socket

    worker = f"{socket.gethostname()}:{os.getpid()}"
    start = time.perf_counter()
    cpu = time.thread_time()
    try:
        with _lent(context):
            returned = load_runner(task.runner)(task)
    except Exception as exc:  # noqa: BLE001 - reported with its traceback, never swallowed
        # Here, not at the top: the store's package is heavy, and a pool's parent imports this
        # module before its workers' server has loaded it (see `local_pool`).
        from console.store import StoreError

        detail = "".join(traceback.format_exception_only(type(exc), exc)).strip()
        return TaskResult(
            session_id=task.plan.session_id,
            outcome="failed",
            seconds=time.perf_counter() - start,
            error=f"{detail}\n{traceback.format_exc()}",
            worker=worker,
            cpu_seconds=time.thread_time() - cpu,
            reason=str(exc) if isinstance(exc, ConsoleError) else f"{type(exc).__name__}: {exc}",
            fatal=isinstance(exc, StoreError),
        )
    outcome, extra = returned if isinstance(returned, tuple) else (returned, None)
    return TaskResult(
        session_id=task.plan.session_id,
        outcome=outcome,
        seconds=time.perf_counter() - start,
        worker=worker,
        cpu_seconds=time.thread_time() - cpu,
        detail=extra,
    )


def probe(task: SessionTask) -> str:
    """A task that runs no session: checks that the worker imports this package and can write to
    the store folder. Used to measure an engine's own cost per task, and to check a cluster."""
    import os

    if not os.access(task.data_dir, os.W_OK):
        raise OSError(f"{task.data_dir} is not writable from this worker")
    return "skipped"
