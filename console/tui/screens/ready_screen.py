"""The ready screen: the participant starts the next trial with `space`, when they are ready.

It comes before the session's first trial, the first after a resume, after a pause and after a
questionnaire (and before every trial with `protocol.ready_between_trials`): times when the
participant may be looking away, or the experimenter still at the keyboard. The time it waits is
recorded with the trial's start (or with the resume of a pause within a trial) and never counts
as trial time: the trial begins on `space`. Its words are the same in every condition.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.widgets import Static

from console.tui.screens.session_screen import SessionScreen

READY_TEXT = {
    "session_start": "Welcome. You will drive your robot, play with another robot, and then say "
    "how much you liked its behaviour. Take your time to get settled.",
    "resume": "The session goes on where it stopped.",
    "pause": "The session goes on.",
    "questionnaire": "Thank you for your answers. The next robot is ready.",
    "practice": "That was the practice. The first robot of the experiment is ready.",
    "between_trials": "The next robot is ready.",
}
READY_KEYS = "space start"


class ReadyScreen(SessionScreen):
    """Wait for `space`, then call `on_start(seconds waited)`; `step` is the trial's TrialStep."""

    BINDINGS = [Binding("space", "start", "start", show=False)]

    def __init__(self, step: Any, reason: str, on_start: Callable[[float], None]) -> None:
        super().__init__()
        self.step = step
        self.reason = reason
        self.on_start = on_start
        self._shown_at = 0.0
        self._started = False

    def compose(self) -> ComposeResult:
        s = self.step
        n_generations = self.console_app.protocol.n_generations
        dot = self.console_app.caps.glyph("·", "-")
        with Vertical(id="prompt-box"):
            yield Static(
                f"Generation {s.generation + 1}/{n_generations} {dot} "
                f"robot {s.trial + 1} of {s.n_trials}",
                classes="where",
            )
            text = READY_TEXT.get(self.reason, READY_TEXT["pause"])
            if s.practice:
                text += (
                    f" First a practice round of {s.time_limit_s:g} s, to learn the keys: "
                    "this robot is not rated."
                )
            yield Static(text, classes="question")
            yield Static("When you are ready, press space to start.")
        yield Static(READY_KEYS, classes="key-footer")

    def on_mount(self) -> None:
        self._shown_at = self.console_app.clock()
        self.console_app.demo_plan_ready(self)

    def action_start(self) -> None:
        if self._started:
            return
        self._started = True
        self.on_start(max(0.0, self.console_app.clock() - self._shown_at))

    def gamepad_button(self, role: str) -> None:
        if role == "confirm":
            self.action_start()
