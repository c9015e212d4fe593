"""Engines that run sweep tasks: a local process pool, or a Dask distributed cluster.

Both take the whole list of tasks and call back with one `TaskResult` per task as it finishes,
in whatever order the work ends; nothing a task writes depends on the engine, the worker or the
order (see `console.sweep.grid` for how ids and seeds are derived).

Local pool
    W worker processes started with forkserver (spawn where there is none): pybullet and fork do
    not mix, and a worker forked from a clean server is cheap. Each worker runs one session at a
    time, so the pool always knows which session a worker held. A worker that dies (killed, out of
    memory, a crash in C code) is replaced and its session is given to another worker, which
    resumes it from the store; a session whose worker dies `max_attempts` times is reported
    failed, like Dask's `allowed-failures`.

Dask
    `dask.distributed.Client(address)`; each session is one task keyed by its session id
    (`hmhe-session-<id>`), so the scheduler itself refuses to run one session twice at once. The
    scheduler reschedules a task whose worker died; a task that killed too many workers comes back
    as `KilledWorker` and is reported failed. Workers need this package installed and the store
    folder at the same path (a shared file system); run them with one thread each
    (`dask worker tcp://HOST:PORT --nthreads 1 --nworkers N`): a session is one busy Python
    thread, so extra threads in one worker add no speed.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import multiprocessing.connection as mpc
import signal
from collections import Counter, deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from console.errors import ConsoleError
from console.sweep.task import SessionTask, TaskResult, run_task

OnResult = Callable[[TaskResult], None]
OnNote = Callable[[str], None]


class Engine(Protocol):
    """What the sweep needs from an engine."""

    description: str

    def workers(self) -> int: ...

    def run(self, tasks: Sequence[SessionTask], on_result: OnResult, on_note: OnNote) -> None: ...


def _worker_main(conn: mpc.Connection) -> None:
    """A pool worker: run tasks one at a time until told to stop (None) or the pipe closes.

    Ctrl-C reaches the whole process group: an idle worker ignores it (the parent stops the
    pool), a busy one interrupts its session cleanly (the session's own signal handling).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        result = run_task(task)
        try:
            conn.send(result)
        except OSError:
            return  # the parent is gone or stopping the pool; the store has the session


def _worker_check(data_dir: str, subjects: Sequence[str]) -> str:
    """Run on each Dask worker: '' when it can run sessions of these simulated participants into
    `data_dir`, else why not."""
    import importlib
    import os

    importlib.import_module("console.run.headless")
    if not os.path.isdir(data_dir) or not os.access(data_dir, os.W_OK):
        return f"the store {data_dir} is not a writable folder here (a shared file system?)"
    from sim.participants import load_participant

    for subject in subjects:
        try:
            load_participant(subject, 0)
        except Exception as exc:  # noqa: BLE001 - reported, in one line
            return f"cannot load the simulated participant {subject!r} here: {exc}"
    return ""


@dataclass
class _Worker:
    process: Any
    conn: mpc.Connection
    task: SessionTask | None = None


def _default_start_method() -> str:
    return "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"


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

    def workers(self) -> int:
        return self._workers

    def _start(self, ctx: Any) -> _Worker:
        parent, child = ctx.Pipe(duplex=True)
        process = ctx.Process(target=_worker_main, args=(child,), daemon=True)
        process.start()
        child.close()
        return _Worker(process=process, conn=parent)

    def run(self, tasks: Sequence[SessionTask], on_result: OnResult, on_note: OnNote) -> None:
        ctx = mp.get_context(self.start_method)
        pending: deque[SessionTask] = deque(tasks)
        deaths: Counter[str] = Counter()
        pool: list[_Worker] = []
        try:
            pool = [self._start(ctx) for _ in range(min(self._workers, len(pending)))]
            while pending or any(w.task is not None for w in pool):
                for worker in pool:
                    if worker.task is None and pending:
                        worker.task = pending.popleft()
                        # A worker that died while idle: its sentinel hands the task back below.
                        with contextlib.suppress(OSError):
                            worker.conn.send(worker.task)
                by_conn = {w.conn: w for w in pool if w.task is not None}
                by_sentinel = {w.process.sentinel: w for w in pool}
                ready = mpc.wait([*by_conn, *by_sentinel])
                # Results first: a worker may finish a task and then die.
                for item in ready:
                    worker = by_conn.get(item)  # type: ignore[call-overload]
                    if worker is None or worker.task is None:
                        continue
                    try:
                        result = worker.conn.recv()
                    except (EOFError, OSError):
                        continue  # died mid-send; its sentinel says so below
                    worker.task = None
                    on_result(result)
                for item in ready:
                    worker = by_sentinel.get(item)  # type: ignore[call-overload]
                    if worker is None or worker.process.is_alive():
                        continue
                    pool.remove(worker)
                    worker.conn.close()
                    lost = worker.task
                    if lost is not None:
                        sid = lost.plan.session_id
                        deaths[sid] += 1
                        code = worker.process.exitcode
                        if deaths[sid] < self.max_attempts:
                            on_note(f"worker died (exit {code}) in {sid}; resuming it elsewhere")
                            pending.appendleft(lost)
                        else:
                            on_result(
                                TaskResult(
                                    session_id=sid,
                                    outcome="failed",
                                    seconds=0.0,
                                    error=f"its worker died {deaths[sid]} times (last exit {code})",
                                )
                            )
                    busy = sum(w.task is not None for w in pool)
                    if pending and len(pool) < min(self._workers, len(pending) + busy):
                        pool.append(self._start(ctx))
        finally:
            self._shutdown(pool)

    @staticmethod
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
        for worker in pool:
            worker.process.join(timeout=10)
            if worker.process.is_alive():
                worker.process.kill()
                worker.process.join(timeout=5)


class DaskEngine:
    """Tasks on a running Dask distributed cluster (`tcp://HOST:PORT`), or an existing client."""

    def __init__(self, address: str | None = None, *, client: Any = None) -> None:
        if (address is None) == (client is None):
            raise ValueError("give a scheduler address or a client")
        self.address = address
        self._client = client
        self._own_client = client is None
        self.description = f"Dask scheduler {address or client.scheduler.address}"

    def _connect(self) -> Any:
        if self._client is None:
            try:
                from distributed import Client
            except ImportError:
                raise ConsoleError(
                    "--scheduler needs dask.distributed: pip install 'hmhe-console[cluster]'"
                ) from None
            try:
                self._client = Client(self.address, timeout="15s", set_as_default=False)
            except (OSError, TimeoutError, ValueError) as exc:
                raise ConsoleError(
                    f"--scheduler: cannot reach a Dask scheduler at {self.address}: {exc}"
                ) from None
        return self._client

    def workers(self) -> int:
        info = self._connect().scheduler_info()
        return sum(w.get("nthreads", 1) for w in info.get("workers", {}).values())

    def preflight(self, data_dir: str, subjects: Sequence[str] = ()) -> None:
        """Every worker imports the session runner, loads the simulated participants and can
        write the store, or a ConsoleError (before any session is sent, so a misconfigured
        cluster fails once, not once per session)."""
        client = self._connect()
        try:
            client.wait_for_workers(1, timeout=30)
        except (TimeoutError, OSError):
            raise ConsoleError(f"no Dask workers at {self.description} after 30 s") from None
        try:
            problems = client.run(_worker_check, data_dir, list(subjects))
        except Exception as exc:  # noqa: BLE001 - whatever a worker raised, in one line
            raise ConsoleError(
                f"a Dask worker cannot run sessions: {type(exc).__name__}: {exc}"
            ) from None
        bad = {worker: p for worker, p in problems.items() if p}
        if bad:
            worker, problem = next(iter(bad.items()))
            raise ConsoleError(f"Dask worker {worker}: {problem} ({len(bad)} worker(s) so)")

    def run(self, tasks: Sequence[SessionTask], on_result: OnResult, on_note: OnNote) -> None:
        from distributed import as_completed

        client = self._connect()
        if tasks:
            self.preflight(tasks[0].data_dir, sorted({t.plan.subject for t in tasks}))
        futures = {
            client.submit(run_task, task, key=f"hmhe-session-{task.plan.session_id}", pure=False): (
                task.plan.session_id
            )
            for task in tasks
        }
        try:
            for future in as_completed(list(futures), loop=client.loop):
                sid = futures[future]
                try:
                    result = future.result()
                except Exception as exc:  # noqa: BLE001 - KilledWorker, lost scheduler, ...
                    result = TaskResult(
                        session_id=sid,
                        outcome="failed",
                        seconds=0.0,
                        error=f"{type(exc).__name__}: {exc}",
                    )
                future.release()
                on_result(result)
        finally:
            client.cancel(list(futures))

    def close(self) -> None:
        if self._own_client and self._client is not None:
            self._client.close()
            self._client = None
