"""The Dask engine: sessions as tasks of a running Dask distributed cluster.

`dask.distributed.Client(address)`; each session is one task keyed by its session id
(`hmhe-session-<id>`), so the scheduler itself refuses to run one session twice at once. The
scheduler reschedules a task whose worker died; a task that killed too many workers comes back
as `KilledWorker` and is reported failed. Workers need this package installed and the store
folder at the same path (a shared file system); run them with one thread each
(`dask worker tcp://HOST:PORT --nthreads 1 --nworkers N`): a session is one busy Python
thread, so extra threads in one worker add no speed. Ratings are not reported one by one (a
worker thread has no channel back but its result); a stop request cancels what has not ended.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Unpack

from console.errors import ConsoleError
from console.sweep.engines import OnNote, OnResult, RunOptions, Tasks
from console.sweep.task import TaskResult, run_task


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
                self._client = Client(  # type: ignore[no-untyped-call]
                    self.address, timeout="15s", set_as_default=False
                )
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

    def run(
        self, tasks: Tasks, on_result: OnResult, on_note: OnNote, **options: Unpack[RunOptions]
    ) -> None:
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
            for future in as_completed(list(futures), loop=client.loop):  # type: ignore[no-untyped-call]
                if options.get("stop"):
                    return  # the finally cancels the rest
                sid = futures[future]
                try:
                    result = future.result()
                except Exception as exc:  # noqa: BLE001 - KilledWorker, lost scheduler, ...
                    result = TaskResult(
                        session_id=sid,
                        outcome="failed",
                        seconds=0.0,
                        error=f"{type(exc).__name__}: {exc}",
                        reason=f"{type(exc).__name__}: {exc}",
                    )
                future.release()
                on_result(result)
        finally:
            client.cancel(list(futures))

    def close(self) -> None:
        if self._own_client and self._client is not None:
            self._client.close()
            self._client = None
