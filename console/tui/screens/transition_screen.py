"""Between generations: a short pause that reads the same in every condition, then the session
moves on by itself.

What the participant reads must not tell them their condition: nothing about estimation, the pool
or how many robots go on (those differ between HMHE and plain IEC), and the mean and best of their
ratings only when the experimenter asks for feedback (`protocol.feedback`). The last line says
what really comes next: the next robot, the questionnaire, or the end of the session.
"""

from __future__ import annotations

from typing import Any

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.widgets import Static

from console.protocol import QuestionnaireStep, SessionDone
from console.render.transition_text import (
    NEXT_QUESTIONNAIRE,
    NEXT_ROBOT,
    SESSION_END,
    describe_generation,
)
from console.tui.screens.session_screen import SessionScreen


def what_comes_next(step: Any) -> str:
    """The transition's last line, from the protocol's next step."""
    if isinstance(step, QuestionnaireStep):
        return NEXT_QUESTIONNAIRE
    if isinstance(step, SessionDone):
        return SESSION_END
    return NEXT_ROBOT


class TransitionScreen(SessionScreen):
    """Shown for `seconds` (by the app's clock) or until enter; then the session continues."""

    BINDINGS = [Binding("enter", "continue", "continue", show=False)]

    def __init__(self, record: Any, seconds: float) -> None:
        super().__init__()
        self.record = record
        self.seconds = seconds
        self._until: float | None = None
        self._done = False

    def compose(self) -> ComposeResult:
        proto = self.console_app.protocol
        text = describe_generation(self.record, proto.n_generations, proto.config.protocol.feedback)
        with Vertical(id="prompt-box"):
            yield Static(text, classes="question")
            yield Static(what_comes_next(proto.next_step()), classes="where")

    def on_mount(self) -> None:
        self._until = self.console_app.clock() + self.seconds

    def frame(self) -> None:
        if self._until is not None and self.console_app.clock() >= self._until:
            self.action_continue()

    def action_continue(self) -> None:
        if not self._done:
            self._done = True
            self.console_app.show_next()
