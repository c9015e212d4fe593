"""Real-time pacing of the world, independent of the render rate.

The world advances on its own fixed control step (`control_dt`, 50 ms at 20 Hz); the screen
redraws at 20-30 fps. Each frame asks `WorldPacer.due()` how many world steps real time now owes
and runs exactly those, so simulated time tracks the wall clock whatever the frame rate, and a
slow frame is caught up on the next one instead of slowing the world.

Catch-up is capped (`max_catch_up_s`, 0.25 s by default): after a stall longer than that (the
machine swapped, the laptop slept) the world does not fast-forward through seconds the
participant never saw; the excess is dropped and counted in `dropped_s` so it can be logged.
Pausing stops the accounting, so paused time is never owed.

The clock is injected (`time.monotonic` by default): tests pass a `console.run.clocks.FakeClock`
and decide exactly when each step happens.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable


class WorldPacer:
    """How many fixed world steps are due, from an injectable monotonic clock."""

    def __init__(
        self,
        control_dt: float,
        clock: Callable[[], float] = time.monotonic,
        max_catch_up_s: float = 0.25,
    ) -> None:
        if control_dt <= 0:
            raise ValueError(f"control_dt must be positive, not {control_dt}")
        self.control_dt = control_dt
        self.clock = clock
        self.max_steps = max(1, math.floor(max_catch_up_s / control_dt + 1e-9))
        self.dropped_s = 0.0
        self.steps_taken = 0
        self._owed = 0.0
        self._last: float | None = None
        self.paused = True

    def restart(self) -> None:
        """A new trial: nothing owed, counting from now."""
        self._owed = 0.0
        self.start()

    def start(self) -> None:
        """Begin (or resume) counting from now; time owed before a pause is kept."""
        self._last = self.clock()
        self.paused = False

    def pause(self) -> None:
        """Stop counting; time until `start()` is not owed to the world."""
        self.collect()
        self.paused = True

    def collect(self) -> None:
        """Take the time since the last call into the debt (done by `due()` too)."""
        if self.paused or self._last is None:
            return
        now = self.clock()
        self._owed += max(0.0, now - self._last)
        self._last = now

    def due(self) -> int:
        """Steps to run now (at most the cap); the debt they pay is taken off."""
        self.collect()
        steps = math.floor(self._owed / self.control_dt + 1e-9)
        if steps > self.max_steps:
            self.dropped_s += (steps - self.max_steps) * self.control_dt
            self._owed -= (steps - self.max_steps) * self.control_dt
            steps = self.max_steps
        self._owed -= steps * self.control_dt
        self.steps_taken += steps
        return steps
