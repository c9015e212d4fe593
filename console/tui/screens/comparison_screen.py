"""A pairwise comparison of a weighted instrument's subscales (NASA-TLX: 15 pairs after its six
ratings), so the weighted TLX is collected, not only the raw.

The two subscales stand side by side; `left`/`right` (or `1`/`2`) choose one, `enter` confirms.
Nothing is chosen at first (no default to anchor on), and `enter` with nothing chosen says so.
The choice goes to the protocol with the step it answers; a stale one is its to drop.
"""

from __future__ import annotations

from typing import Any

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.widgets import Static

from console.tui.screens.session_screen import SessionScreen

COMPARISON_QUESTION = (
    "Which of the two contributed more to the workload of the task you have just finished?"
)
COMPARISON_KEYS = "left/right or 1/2 choose  enter confirm"


class ComparisonScreen(SessionScreen):
    """One pair (`step` is the protocol's ComparisonStep)."""

    BINDINGS = [
        Binding("left,1", "choose(0)", show=False),
        Binding("right,2", "choose(1)", show=False),
        Binding("enter", "confirm", show=False),
    ]

    def __init__(self, step: Any) -> None:
        super().__init__()
        self.step = step
        self.chosen: int | None = None

    def compose(self) -> ComposeResult:
        s = self.step
        dot = self.console_app.caps.glyph("·", "-")
        with Vertical(id="prompt-box"):
            yield Static(
                f"Comparison {s.position + 1} of {s.n_pairs} {dot} after generation "
                f"{s.generation + 1}",
                classes="where",
            )
            yield Static(COMPARISON_QUESTION, classes="question")
            yield Static(self._choices(), id="choices")
            yield Static("", id="hint", classes="error")
        yield Static(COMPARISON_KEYS, classes="key-footer")

    def on_mount(self) -> None:
        self.console_app.demo_plan_comparison(self)

    def _choices(self) -> str:
        marks = [
            ("[x]" if self.chosen == i else "[ ]") + f" {i + 1} {label}"
            for i, label in enumerate(self.step.labels)
        ]
        return "      ".join(marks)

    def action_choose(self, index: int) -> None:
        self.chosen = index
        self.query_one("#choices", Static).update(self._choices())
        self.query_one("#hint", Static).update("")

    def action_confirm(self) -> None:
        if self.chosen is None:
            self.query_one("#hint", Static).update("choose one first (left/right or 1/2)")
            return
        self.console_app.submit_comparison(self.step_id, self.step.pair[self.chosen])

    def gamepad_button(self, role: str) -> None:
        if role == "confirm":
            self.action_confirm()
