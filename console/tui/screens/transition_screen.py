"""Between generations: a pause that reads the same and lasts the same in every condition, then
the session moves on by itself.

It lasts `protocol.transition_seconds` (a floor the experimenter sets), and longer only while the
protocol waits for HMHE's background runs (`BehaviourWait`); no key shortens it, so a participant
cannot learn the condition from how soon the next robot comes.

What the participant reads must not tell them their condition: nothing about estimation, the pool
or how many robots go on (those differ between HMHE and plain IEC), and the mean and best of their
ratings only when the experimenter asks for feedback (`protocol.feedback`). The last line says
what really comes next: the next robot, the questionnaire, or the end of the session.
"""

from __future__ import annotations

from typing import Any

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static

from console.protocol import BehaviourWait, QuestionnaireStep, SessionDone
from console.render.transition_text import (
    NEXT_QUESTIONNAIRE,
    NEXT_ROBOT,
    SESSION_END,
    describe_generation,
)
from console.tui.screens.session_screen import SessionScreen


def what_comes_next(step: Any, config: Any = None) -> str:
    """The transition's last line, from the protocol's next step (and, while a generation's
    end waits for background runs, from the schedule in `config`)."""
    if isinstance(step, BehaviourWait) and step.ending and config is not None:
        n = config.protocol.generations
        if config.questionnaire.due_after(step.generation, n):
            return NEXT_QUESTIONNAIRE
        if step.generation + 1 >= n:
            return SESSION_END
    if isinstance(step, QuestionnaireStep):
        return NEXT_QUESTIONNAIRE
    if isinstance(step, SessionDone):
        return SESSION_END
    return NEXT_ROBOT


class TransitionScreen(SessionScreen):
    """Shown for `seconds` (by the app's clock) and until no background run is awaited; then
    the session continues."""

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
            yield Static(what_comes_next(proto.next_step(), proto.config), classes="where")

    def on_mount(self) -> None:
        self._until = self.console_app.clock() + self.seconds

    def frame(self) -> None:
        if self._until is None or self.console_app.clock() < self._until:
            return
        if not isinstance(self.console_app.protocol.next_step(), BehaviourWait):
            self.action_continue()

    def action_continue(self) -> None:
        if not self._done:
            self._done = True
            self.console_app.show_next()
