"""The questionnaire: the instrument's items one at a time, each a 0-100 slider that starts unset.

One item per page keeps each item legible at 80x24 and matches the protocol, which asks items in
order and stores each answer (with its response time and slider history) the moment it is
confirmed. Every item is required: a page cannot be left without an answer. `backspace` goes back
to the previous item until the questionnaire closes; the new answer counts and the replaced one is
kept. A progress bar counts the items.
"""

from __future__ import annotations

from typing import Any

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.widgets import ProgressBar, Static

from console.tui.screens.session_screen import SliderScreen
from console.tui.widgets.slider import FloatSlider

QUESTIONNAIRE_KEYS = "left/right move  0-9 home end jump  enter next  backspace previous"


class QuestionnaireScreen(SliderScreen):
    """One administration of the instrument (`step` is the protocol's `QuestionnaireStep`)."""

    BINDINGS = [Binding("backspace", "back", "previous item", show=False)]

    def __init__(self, step: Any) -> None:
        super().__init__()
        self.step = step

    def compose(self) -> ComposeResult:
        with Vertical(id="prompt-box"):
            yield Static("", id="q-where", classes="where")
            if self.console_app.caps.unicode:  # its bar has no ASCII form: "Item k of n" counts
                yield ProgressBar(total=self.step.n_items, show_eta=False, id="q-progress")
            yield Static("", id="q-instructions", classes="instructions")
            yield Static("", id="q-text", classes="question")
            yield FloatSlider(0, 100, step=5, fine_step=1, decimals=0, id="answer")
        yield Static(QUESTIONNAIRE_KEYS, classes="key-footer")

    def on_mount(self) -> None:
        self.show_item(self.step)

    def show_item(self, step: Any) -> None:
        """Show `step.item` with a fresh slider: unset, or at the answer the item had when
        the participant went back to it."""
        self.step = step
        item = step.item
        instrument = step.instrument
        name = getattr(instrument, "title", None) or getattr(instrument, "id", "questionnaire")
        dot = self.console_app.caps.glyph("·", "-")
        self.query_one("#q-where", Static).update(
            f"Item {step.position + 1} of {step.n_items} {dot} {name} {dot} "
            f"after generation {step.generation + 1}"
        )
        for bar in self.query(ProgressBar):
            bar.update(total=step.n_items, progress=step.position)
        instructions = " ".join(str(getattr(instrument, "instructions", "")).split())
        self.query_one("#q-instructions", Static).update(instructions)
        self.query_one("#q-text", Static).update(str(item.text))
        slider = self.query_one(FloatSlider)
        slider.low, slider.high = float(item.min), float(item.max)
        # The item's own granularity (Haga: 1, NASA-TLX: 5) is the fine step and the grid every
        # answer lands on; the plain step is 5 % of the scale, or the grain if that is coarser.
        span = slider.high - slider.low
        grain = float(getattr(item, "step", None) or span / 100)
        slider.fine_step, slider.step = grain, max(grain, span * 0.05)
        slider.decimals = 0 if float(grain).is_integer() else 2
        slider.low_label, slider.high_label = _labels(item)
        slider.clear(self.start_seed())
        if getattr(step, "given", None) is not None:
            slider.value = float(step.given)  # gone back to: its answer, to nudge or confirm
        slider.focus()
        self.reset_history()
        self.settle.restart()  # a new item is a new prompt: keys meant for the last one wait
        self.console_app.demo_plan_answer(self)

    def action_back(self) -> None:
        """Back to the previous item, to answer it again (the protocol keeps both answers)."""
        self.console_app.questionnaire_back(self.step_id)

    @on(FloatSlider.Confirmed)
    def _confirmed(self, message: FloatSlider.Confirmed) -> None:
        message.stop()
        self.console_app.submit_answer(
            self.step_id, self.step.item.id, message.value, self.slider_log
        )


def _labels(item: Any) -> tuple[str, str]:
    """The item's anchor labels when the instrument gives them, else the scale's ends."""
    low, high = f"{float(item.min):g}", f"{float(item.max):g}"
    labels = getattr(item, "labels", None)
    if isinstance(labels, dict | tuple | list) and len(labels) >= 2:
        values = list(labels.values()) if isinstance(labels, dict) else list(labels)
        return f"{low} {values[0]}".strip(), f"{high} {values[-1]}".strip()
    return low, high
