"""The local engine: a pool of worker processes on this machine.

Start-up
    Workers are forked from a forkserver (spawn where there is none): pybullet and fork do not
    mix once a physics client is connected, and a server that has connected none is a clean
    place to fork from. The server imports what a session needs (`PRELOAD`: the session runner,
    the simulator, pybullet, the store, HMHE's SciPy) once, so a worker starts in milliseconds
    instead of importing it all again (about a second each, on cores the other workers need).
    The server is started as soon as an engine is made, so its imports run while the command
    checks its arguments and the store.

Work
    Each worker runs one session at a time, so the pool always knows which session a worker
    holds, and lives across tasks. It reports each rating (when the caller wants progress) and
    then the result over its pipe. A worker that dies (killed, out of memory, a crash in C code)
    is replaced and its session given to another worker, which resumes it from the store; a
    session whose worker dies `max_attempts` times is reported failed, like Dask's
    `allowed-failures`. A worker dies with the parent, whatever killed the parent
    (`_watch_parent`).

Stopping
    A stop request (`stop`) asks every busy worker's session to interrupt itself at its next
    tick ("stopped by the parent process"), starts nothing more, and returns once the sessions
    under way have reported. An exception in the caller (Ctrl-C as KeyboardInterrupt) sends
    SIGTERM to the busy workers instead, which interrupts their sessions the same way.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import multiprocessing.connection as mpc
import multiprocessing.forkserver
import signal
import threading
from collections import Counter, deque
from dataclasses import dataclass
from typing import Any, Unpack

from console.errors import ConsoleError
from console.run.signals import StopRequest, stop_on_signals
from console.sweep.engines import OnNote, OnResult, RunOptions, Tasks
from console.sweep.task import SessionTask, TaskContext, TaskResult, run_task

# What the forkserver imports for its workers: everything a session imports when it runs,
# measured with `python -X importtime` over one session (the runner imports most of it lazily,
# so that a command that runs no session does not pay for it).
PRELOAD = (
    "console.sweep.task",
    "console.sweep.session_store",
    "console.run.headless",
    "console.store.from_journal",
    "console.display",
    "sim",
    "sim.world",
    "sim.features",
    "sim.participants",
    "pybullet",
    "hmhe",
    "questionnaires",
    "pandas",
    "pyarrow.compute",
    "pyarrow.dataset",
    "pyarrow.pandas_compat",
)
POLL_S = 0.1  # how often the parent looks at a stop request while the workers run


def _watch_parent(alive: mpc.Connection) -> threading.Event:
    """An event set when the parent dies, whatever killed it (SIGKILL included): the parent
    never writes to `alive`, so it turns readable only when the parent's end closes. A busy
    worker's session watches it and interrupts itself at its next tick (an idle worker sees its
    task pipe close), instead of running on and holding the session's lock against the run
    that follows. A forked worker's parent is the forkserver, so the kernel's parent-death
    signal would watch that one instead."""
    gone = threading.Event()

    def watch() -> None:
        mpc.wait([alive])
        gone.set()

    threading.Thread(target=watch, name="watch-parent", daemon=True).start()
    return gone


def _worker_main(
    conn: mpc.Connection, alive: mpc.Connection, stop_event: Any, progress: bool
) -> None:
    """A pool worker: run tasks one at a time until told to stop (None) or the pipe closes.

    Ctrl-C reaches the whole process group: an idle worker ignores it (the parent stops the
    pool), a busy one interrupts its session cleanly, as it does on SIGTERM or SIGHUP.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent_gone = _watch_parent(alive)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        stop = StopRequest()
        stop.also_watch(stop_event)
        stop.also_watch(parent_gone)
        sid = task.plan.session_id

        def on_rating(done: int, total: int, sid: str = sid) -> None:
            with contextlib.suppress(OSError):
                conn.send(("progress", sid, done, total))

        with stop_on_signals(stop):
            result = run_task(task, TaskContext(on_rating if progress else None, stop))
        try:
            conn.send(("result", result))
        except OSError:
            return  # the parent is gone or stopping the pool; the store has the session


def _default_start_method() -> str:
    return "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"


@dataclass
class _Worker:
    process: Any
    conn: mpc.Connection
    alive: mpc.Connection  # the parent's end of the worker's `_watch_parent` pipe
    task: SessionTask | None = None


class LocalEngine:
    """A pool of `workers` processes on this machine."""

    def __init__(
        self, workers: int, *, start_method: str | None = None, max_attempts: int = 3
    ) -> None:
        if workers < 1:
            raise ConsoleError(f"--workers: must be at least 1, got {workers}")
        if max_attempts < 1:
            raise ValueError("max_attempts must be at least 1")
        self._workers = workers
        self.max_attempts = max_attempts
        self.start_method = start_method or _default_start_method()
        self.description = f"local pool, {workers} worker{'s' if workers != 1 else ''}"
        self._ctx: Any = mp.get_context(self.start_method)
        if self.start_method == "forkserver":
            # Only the first server of this process takes the list; it is started now so its
            # imports overlap the caller's own checks (the server runs on while this lives).
            self._ctx.set_forkserver_preload(["__main__", *PRELOAD])
            multiprocessing.forkserver.ensure_running()

    def workers(self) -> int:
        return self._workers

    def _start(self, stop_event: Any, progress: bool) -> _Worker:
        parent, child = self._ctx.Pipe(duplex=True)
        watched, alive = self._ctx.Pipe(duplex=False)
        process = self._ctx.Process(
            target=_worker_main, args=(child, watched, stop_event, progress), daemon=True
        )
        process.start()
        child.close()
        watched.close()
        return _Worker(process=process, conn=parent, alive=alive)

    def run(
        self, tasks: Tasks, on_result: OnResult, on_note: OnNote, **options: Unpack[RunOptions]
    ) -> None:
        _Run(self, tasks, on_result, on_note, options).loop()


class _Run:
    """One `LocalEngine.run`: the pool, the queue of tasks, and who holds which session."""

    def __init__(
        self,
        engine: LocalEngine,
        tasks: Tasks,
        on_result: OnResult,
        on_note: OnNote,
        options: RunOptions,
    ) -> None:
        self.engine = engine
        self.pending: deque[SessionTask] = deque(tasks)
        self.deaths: Counter[str] = Counter()
        self.pool: list[_Worker] = []
        self.on_result, self.on_note = on_result, on_note
        self.on_progress = options.get("on_progress")
        self.stop = options.get("stop")
        self.stop_event = engine._ctx.Event()

    def _start(self) -> _Worker:
        return self.engine._start(self.stop_event, self.on_progress is not None)

    def loop(self) -> None:
        try:
            want = min(self.engine.workers(), len(self.pending))
            self.pool = [self._start() for _ in range(want)]
            while self.pending or any(w.task is not None for w in self.pool):
                self._hand_out()
                by_conn = {w.conn: w for w in self.pool if w.task is not None}
                by_sentinel = {w.process.sentinel: w for w in self.pool}
                timeout = POLL_S if self.stop is not None else None
                ready = mpc.wait([*by_conn, *by_sentinel], timeout=timeout)
                if self.stop and not self.stop_event.is_set():
                    self.stop_event.set()  # each session interrupts itself at its next tick
                    self.pending.clear()
                # Messages first: a worker may finish a task and then die.
                for item in ready:
                    if item in by_conn:
                        self._read(by_conn[item])
                for item in ready:
                    if item in by_sentinel:
                        self._check_alive(by_sentinel[item])
        finally:
            _shutdown(self.pool)

    def _hand_out(self) -> None:
        for worker in self.pool:
            if worker.task is None and self.pending:
                worker.task = self.pending.popleft()
                # A worker that died while idle: its sentinel hands the task back.
                with contextlib.suppress(OSError):
                    worker.conn.send(worker.task)

    def _read(self, worker: _Worker) -> None:
        """Every message the worker has sent: its ratings, then perhaps its result."""
        try:
            while worker.task is not None and worker.conn.poll():
                message = worker.conn.recv()
                if message[0] == "progress":
                    if self.on_progress is not None:
                        self.on_progress(*message[1:])
                else:
                    worker.task = None
                    self.on_result(message[1])
        except (EOFError, OSError):
            return  # died mid-send; its sentinel says so

    def _check_alive(self, worker: _Worker) -> None:
        if worker.process.is_alive():
            return
        self.pool.remove(worker)
        worker.conn.close()
        worker.alive.close()
        lost = worker.task
        if lost is not None:
            sid = lost.plan.session_id
            self.deaths[sid] += 1
            code = worker.process.exitcode
            if self.deaths[sid] < self.engine.max_attempts and not self.stop_event.is_set():
                self.on_note(f"worker died (exit {code}) in {sid}; resuming it elsewhere")
                self.pending.appendleft(lost)
            else:
                error = f"its worker died {self.deaths[sid]} times (last exit {code})"
                self.on_result(TaskResult(sid, "failed", seconds=0.0, error=error, reason=error))
        busy = sum(w.task is not None for w in self.pool)
        if self.pending and len(self.pool) < min(self.engine.workers(), len(self.pending) + busy):
            self.pool.append(self._start())


def _shutdown(pool: list[_Worker]) -> None:
    for worker in pool:
        try:
            if worker.task is None:
                worker.conn.send(None)
            else:
                # Interrupted mid-session: SIGTERM lets the session mark itself interrupted.
                worker.process.terminate()
        except (OSError, ValueError):
            pass
    for worker in pool:
        worker.conn.close()  # an interrupted worker then exits instead of waiting for work
        worker.alive.close()
    for worker in pool:
        worker.process.join(timeout=10)
        if worker.process.is_alive():
            worker.process.kill()
            worker.process.join(timeout=5)
