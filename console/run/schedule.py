"""Actions due at a time on an injected clock, run from a front end's frame loop (a demo's
simulated participant moving a slider, then confirming)."""

from __future__ import annotations

from collections.abc import Callable

Action = Callable[[], None]


class Schedule:
    """`after(delay_s, action)`; `run_due()` runs the actions whose time has come."""

    def __init__(self, clock: Callable[[], float]) -> None:
        self.clock = clock
        self._due: list[tuple[float, Action]] = []

    def __bool__(self) -> bool:
        return bool(self._due)

    def after(self, delay_s: float, action: Action) -> None:
        self._due.append((self.clock() + delay_s, action))

    def clear(self) -> None:
        self._due.clear()

    def run_due(self) -> None:
        now = self.clock()
        due = [action for at, action in self._due if at <= now]
        self._due = [(at, action) for at, action in self._due if at > now]
        for action in due:
            action()
