"""Where a behaviour request runs: in this process, or in a separate low-priority one."""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
from collections.abc import Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Protocol

from console.behaviour.runs import BehaviourResult, run_request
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
    """The runs in one worker process of its own (its own pybullet client), started on first
    use and kept for the session; `close` stops it."""

    def __init__(self) -> None:
        self._pool: ProcessPoolExecutor | None = None
        self._future: Future[BehaviourResult] | None = None

    def start(self, request: BehaviourRequest) -> None:
        with _stdio_to_devnull():  # the processes start here, on the first submit
            if self._pool is None:
                # forkserver: the worker does not inherit the Textual app's threads and files.
                context = multiprocessing.get_context("forkserver")
                self._pool = ProcessPoolExecutor(1, mp_context=context, initializer=_lower_priority)
            self._future = self._pool.submit(run_request, request)

    def result(self, wait: bool = False) -> BehaviourResult | None:
        future = self._future
        if future is None or (not wait and not future.done()):
            return None
        self._future = None
        return future.result()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None
        self._future = None
