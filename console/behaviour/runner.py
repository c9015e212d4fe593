"""Where a behaviour request runs: in this process, or in a separate low-priority one."""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
from collections.abc import Iterator
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from typing import Protocol

from console.behaviour.runs import BehaviourResult, run_request
from console.errors import ConsoleError
from console.protocol.steps import BehaviourRequest

#: The background process's niceness: the live world and the screen come first on a busy core.
BACKGROUND_NICENESS = 10


class BehaviourRunner(Protocol):
    """Runs one request at a time; `result` is None until it is done."""

    def start(self, request: BehaviourRequest) -> None: ...
    def result(self, wait: bool = False) -> BehaviourResult | None: ...
    def close(self) -> None: ...


class InlineRunner:
    """The runs in this process, when the result is asked for (headless sessions: nothing else
    runs meanwhile, and the features are the same as a background process gives)."""

    def __init__(self) -> None:
        self._request: BehaviourRequest | None = None

    def start(self, request: BehaviourRequest) -> None:
        self._request = request

    def result(self, wait: bool = False) -> BehaviourResult | None:
        if self._request is None:
            return None
        request, self._request = self._request, None
        return run_request(request)

    def close(self) -> None:
        self._request = None


@contextlib.contextmanager
def _stdio_to_devnull() -> Iterator[None]:
    """Start helper processes with /dev/null as their stdout and stderr: under Textual,
    `sys.stderr` is the app's capture (no file descriptor, which multiprocessing refuses), and
    nothing a helper prints may reach the participant's screen."""
    saved = sys.stdout, sys.stderr
    with open(os.devnull, "w") as devnull:
        sys.stdout = sys.stderr = devnull
        try:
            yield
        finally:
            sys.stdout, sys.stderr = saved


def _lower_priority() -> None:
    with contextlib.suppress(OSError):  # not permitted here: run at the same priority
        os.nice(BACKGROUND_NICENESS)


class ProcessRunner:
    """The runs in one helper process of its own (its own pybullet client), started on first
    use and kept for the session. Requests and results go through a pipe, in order; `close`
    ends the process at once (a session that ends mid-runs does not wait for them), and the
    process ends by itself when the console's end of the pipe closes."""

    def __init__(self) -> None:
        self._process: BaseProcess | None = None
        self._conn: Connection | None = None
        self._pending = 0  # requests sent whose result has not been read

    def start(self, request: BehaviourRequest) -> None:
        if self._process is None or not self._process.is_alive():
            self.close()
            # forkserver: the helper does not inherit the Textual app's threads and files.
            context = multiprocessing.get_context("forkserver")
            ours, theirs = context.Pipe()
            process = context.Process(target=_serve, args=(theirs,), daemon=True)
            with _stdio_to_devnull():
                process.start()
            theirs.close()
            self._process, self._conn = process, ours
        assert self._conn is not None
        self._conn.send(request)
        self._pending += 1

    def result(self, wait: bool = False) -> BehaviourResult | None:
        conn = self._conn
        if conn is None or not self._pending or (not wait and not conn.poll()):
            return None
        try:
            kind, value = conn.recv()
        except EOFError:
            self.close()
            raise ConsoleError("the background behaviour runs stopped unexpectedly") from None
        self._pending -= 1
        if kind != "ok":
            raise ConsoleError(f"background behaviour runs failed: {value}")
        result: BehaviourResult = value
        return result

    def close(self) -> None:
        if self._process is not None:
            if self._process.is_alive():
                self._process.terminate()
            self._process.join(timeout=2)
        if self._conn is not None:
            self._conn.close()
        self._process, self._conn, self._pending = None, None, 0


def _serve(conn: Connection) -> None:
    """The helper process: run each request that arrives, send back its result, until the
    console's end of the pipe closes."""
    _lower_priority()
    while True:
        try:
            request = conn.recv()
        except (EOFError, OSError):
            return
        try:
            conn.send(("ok", run_request(request)))
        except Exception as exc:  # reported to the console, which says it in one line
            conn.send(("error", f"{type(exc).__name__}: {exc}"))
