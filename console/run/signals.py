"""SIGINT, SIGTERM and SIGHUP as a stop request that a front end checks at safe points.

A handler that raised an exception could land in the middle of a journal append or a table
rename; instead the handler only sets a flag, and the front end, between ticks, sees it, calls
`protocol.interrupt(reason)` (which flushes the tables and marks the session interrupted) and
returns. A second signal of the same kind, while the first is being handled, falls back to the
default behaviour (so a wedged process can still be stopped with a second Ctrl-C).

SIGHUP is what a terminal sends when an SSH link drops.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class StopRequest:
    """Set by a stop signal (or by hand with `set`); `reason` names what asked."""

    def __init__(self) -> None:
        self.reason: str | None = None
        self._external: list[object] = []

    def set(self, reason: str) -> None:
        if self.reason is None:
            self.reason = reason

    def also_watch(self, event: object) -> None:
        """Also count as set when `event.is_set()` (a multiprocessing.Event from a parent)."""
        self._external.append(event)

    def __bool__(self) -> bool:
        if self.reason is None:
            for event in self._external:
                if event.is_set():  # type: ignore[attr-defined]
                    self.set("stopped by the parent process")
        return self.reason is not None


@contextmanager
def stop_on_signals(stop: StopRequest | None = None) -> Iterator[StopRequest]:
    """Within the block, SIGINT/SIGTERM/SIGHUP set the returned StopRequest.

    Outside the main thread signals cannot be caught; the request is then only set by hand.
    """
    request = stop if stop is not None else StopRequest()
    if threading.current_thread() is not threading.main_thread():
        yield request
        return
    previous: dict[int, Any] = {}

    def handler(signum: int, frame: FrameType | None) -> None:
        name = signal.Signals(signum).name
        if request.reason is not None and request.reason == f"signal {name}":
            signal.signal(signum, previous.get(signum) or signal.SIG_DFL)
            signal.raise_signal(signum)
            return
        request.set(f"signal {name}")

    for sig in STOP_SIGNALS:
        previous[sig] = signal.signal(sig, handler)
    try:
        yield request
    finally:
        for signum, old in previous.items():
            signal.signal(signum, old)
