"""What runs the sessions of a sweep or of `simulate`: the `Engine` protocol, and the engine
that runs them in this process.

An engine takes the whole list of tasks and calls back with one `TaskResult` per task as it
finishes, in whatever order the work ends; nothing a task writes depends on the engine, the
worker or the order (see `console.sweep.grid` for how ids and seeds are derived). Engines:

- `InlineEngine`: one session after another in this process (`simulate --workers 1`): no
  worker to start, and the caller's own signal handling stops the session under way;
- `console.sweep.local_pool.LocalEngine`: a pool of worker processes on this machine;
- `console.sweep.dask_engine.DaskEngine`: a Dask distributed cluster.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol, TypedDict, Unpack

from console.run.signals import StopRequest
from console.sweep.task import SessionTask, TaskContext, TaskResult, run_task

OnResult = Callable[[TaskResult], None]
OnNote = Callable[[str], None]
OnProgress = Callable[[str, int, int], None]  # session id, ratings done, ratings in all
Tasks = Sequence[SessionTask]


class RunOptions(TypedDict, total=False):
    """What a caller may add to a run (see `Engine`)."""

    on_progress: OnProgress | None
    stop: StopRequest | None


class Engine(Protocol):
    """What the sweep and `simulate` need from an engine.

    `on_progress`, when given, hears of every rating (engines that cannot report them call it
    never). `stop`, when it becomes true, stops the run: nothing more is started, the sessions
    under way interrupt themselves at their next tick and report, and `run` returns.
    """

    description: str

    def workers(self) -> int: ...

    def run(
        self, tasks: Tasks, on_result: OnResult, on_note: OnNote, **options: Unpack[RunOptions]
    ) -> None: ...


class InlineEngine:
    """The tasks one after another in this process."""

    description = "this process"

    def workers(self) -> int:
        return 1

    def run(
        self, tasks: Tasks, on_result: OnResult, on_note: OnNote, **options: Unpack[RunOptions]
    ) -> None:
        on_progress = options.get("on_progress")
        request = options.get("stop")
        if request is None:  # not `or`: an unset request is false
            request = StopRequest()
        for task in tasks:
            if request:
                return
            on_rating = None
            if on_progress is not None:

                def on_rating(done: int, total: int, sid: str = task.plan.session_id) -> None:
                    on_progress(sid, done, total)

            on_result(run_task(task, TaskContext(on_rating, request)))
