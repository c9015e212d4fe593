"""The settle time: a participant screen takes no key until it has been quiet for a moment.

Keys reach a terminal application in bursts: two presses in one SSH packet, a double press, a held
key's auto-repeat (every 30-50 ms after the first 250-600 ms). A key meant for the screen before
(the Enter that confirmed a rating) then lands on the screen that replaced it. So each screen, from
the moment it appears, drops every key until `seconds` have passed *with no key arriving*: a key
inside the window is dropped and restarts it, so a held key never leaks onto the next screen
however long it is held. Once settled, the screen takes keys normally until it is shown again.

No Textual here: the rule is plain and tested on its own.
"""

from __future__ import annotations

from collections.abc import Callable


class Settle:
    """Whether a screen shown at `restart()` may take a key now (`admit()`)."""

    def __init__(self, seconds: float, clock: Callable[[], float]) -> None:
        self.seconds = float(seconds)
        self._clock = clock
        self._quiet_since = clock()
        self._settled = self.seconds <= 0
        self.dropped = 0  # keys dropped since the last restart
        self._dropped_keys: set[str] = set()

    def restart(self) -> None:
        """The screen (or its content: the next questionnaire item) has just appeared."""
        self._quiet_since = self._clock()
        self._settled = self.seconds <= 0
        self.dropped = 0
        self._dropped_keys.clear()

    @property
    def settled(self) -> bool:
        if not self._settled and self._clock() - self._quiet_since >= self.seconds:
            self._settled = True
        return self._settled

    def admit(self) -> bool:
        """True if a key arriving now counts; False drops it (and restarts the quiet window)."""
        if self.settled:
            return True
        self._quiet_since = self._clock()
        self.dropped += 1
        return False

    def first_drop_of(self, key: str) -> bool:
        """Whether `key` is dropped for the first time since the screen appeared. A held key
        repeats about 30 times a second: the journal keeps one record per key and appearance,
        not one fsync per repeat."""
        if key in self._dropped_keys:
            return False
        self._dropped_keys.add(key)
        return True
