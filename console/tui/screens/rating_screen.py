"""The rating: the participant scores the robot they just played with, 0..1, on an unset slider.

The rating goes to the protocol the moment it is confirmed, with the step it answers and the
slider's history (the protocol journals and fsyncs it before `submit_rating` returns, and measures
the response time from the end of the trial, pauses excluded). A second confirm on the same screen
(a double press, a key burst) is the protocol's to drop as stale input: the screen never decides.
"""

from __future__ import annotations

from typing import Any

from textual import on
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static

from console.tui.screens.session_screen import SliderScreen
from console.tui.widgets.slider import FloatSlider

RATING_PROMPT = "How much did you like this robot's behaviour?"
RATING_KEYS = "left/right move (shift: fine)  0-9 home end jump  enter confirm"


class RatingScreen(SliderScreen):
    """Rate the trial that just ended (`step` is the protocol's `RatingStep`)."""

    def __init__(self, step: Any) -> None:
        super().__init__()
        self.step = step

    def compose(self) -> ComposeResult:
        s = self.step
        app = self.console_app
        ended = "time is up" if s.ended_by == "time_limit" else "you ended the trial"
        dot = app.caps.glyph("·", "-")
        with Vertical(id="prompt-box"):
            yield Static(
                f"Generation {s.generation + 1}/{app.protocol.n_generations} {dot} "
                f"robot {s.trial + 1} of {s.n_trials} {dot} {ended}",
                classes="where",
            )
            yield Static(RATING_PROMPT, classes="question")
            yield FloatSlider(
                0.0,
                1.0,
                low_label="0 not at all",
                high_label="1 very much",
                start_seed=self.start_seed(),
                id="rating",
            )
        yield Static(RATING_KEYS, classes="key-footer")

    def on_mount(self) -> None:
        self.reset_history()
        self.query_one(FloatSlider).focus()
        self.console_app.demo_plan_rating(self)

    @on(FloatSlider.Confirmed)
    def _confirmed(self, message: FloatSlider.Confirmed) -> None:
        message.stop()
        self.console_app.submit_rating(self.step_id, message.value, self.slider_log)
