"""Clocks a front end moves itself: simulated time for the headless runner, and for tests.

`FakeClock` is monotonic seconds that advance only when told (`advance(s)`): the headless runner
moves it by one control interval per world tick, a test moves it by hand. `SimulatedWallClock`
gives epoch seconds that move with such a clock, so a simulated session's timestamps span what
its durations say rather than the fraction of a second the CPU took.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from datetime import datetime
from typing import Any


class FakeClock:
    """A clock moved by hand: `clock()` reads it, `clock.advance(s)` moves it."""

    def __init__(self, start: float = 0.0) -> None:
        self.now = start

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += seconds


class SimulatedWallClock:
    """Epoch seconds ORIGIN + CLOCK(): a trial's started_at..ended_at gap is its simulated
    duration (wall_duration_s)."""

    def __init__(self, clock: FakeClock, origin: float) -> None:
        self.clock = clock
        self.origin = origin

    def __call__(self) -> float:
        return self.origin + self.clock()


def wall_origin(meta: Mapping[str, Any] | None) -> float:
    """Now, or for a resumed session the last time it recorded, whichever is later (its
    simulated timestamps may run ahead of the real clock; the timeline must not go back)."""
    origin = time.time()
    for key in ("ended_at", "started_at", "created_at"):
        text = (meta or {}).get(key)
        if text:
            try:
                stamp = datetime.fromisoformat(str(text).replace("Z", "+00:00")).timestamp()
            except ValueError:
                continue
            return max(origin, stamp)
    return origin
