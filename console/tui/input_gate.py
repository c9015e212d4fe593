"""Which participant keys reach a session screen: held back until it has settled, the dropped
ones journalled; the experimenter's keys always pass."""

from __future__ import annotations

from textual import events
from textual.app import App

from console.live.link import SessionLink
from console.protocol import ExperimentProtocol
from console.tui.screens.session_screen import SessionScreen

# The experimenter's keys (the app's priority bindings): never held back by a screen's settle time.
EXPERIMENTER_KEYS = frozenset({"ctrl+p", "ctrl+x", "ctrl+q", "f1"})


class InputGate(App[int]):
    """The console app's gate for participant input (`console.tui.app.ConsoleApp` is one)."""

    protocol: ExperimentProtocol | None
    link: SessionLink | None

    async def on_event(self, event: events.Event) -> None:
        # A participant's key reaches a session screen only once the screen has settled (see
        # console.input.settle); the experimenter's keys (priority bindings) always do.
        if isinstance(event, events.Key) and not event.is_forwarded:
            self._noticed_input()  # the monitor's "time since the participant's last input"
            if event.key not in EXPERIMENTER_KEYS and not self.admit_participant_input(event.key):
                return
        await super().on_event(event)

    def _noticed_input(self) -> None:
        if self.link is not None:
            self.link.note_input()

    def admit_participant_input(self, what: str) -> bool:
        """Whether a key or gamepad button (`what`) arriving now reaches the current screen;
        a dropped one is journalled as ignored input of the screen's step (each key once per
        appearance of the screen)."""
        screen = self.screen
        if not isinstance(screen, SessionScreen) or screen.admit_key():
            return True
        if screen.settle.first_drop_of(what):
            self.input_ignored(screen.step_id, what, "settle")
        return False

    def input_ignored(self, step_id: str | None, what: str, reason: str) -> None:
        """Journal a participant input that was dropped (the protocol's `ignored_input`)."""
        proto = self.protocol
        if proto is not None and proto.status == "running":
            proto.ignore_input(step_id, what, reason)
