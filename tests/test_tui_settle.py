"""The settle rule on its own: keys inside the window are dropped and restart it; a held key is
reported once per appearance of the screen."""

from __future__ import annotations

from console.input.settle import Settle


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_a_held_key_is_dropped_until_released_and_reported_once_per_appearance() -> None:
    clock = Clock()
    settle = Settle(0.3, clock)
    reports = []
    for _ in range(30):  # auto-repeat every 33 ms for a second
        clock.t += 0.033
        if not settle.admit() and settle.first_drop_of("enter"):
            reports.append(clock.t)
    assert settle.dropped == 30 and len(reports) == 1
    assert not settle.admit()  # still inside the window the last repeat restarted
    clock.t += 0.31
    assert settle.admit()
    settle.restart()  # the screen appears again: the same key is reported again
    assert not settle.admit() and settle.first_drop_of("enter")
    assert settle.first_drop_of("w") and not settle.first_drop_of("w")
