"""A float slider whose marker starts unset, for ratings (0..1) and questionnaire items (0..100).

No fixed anchor: nothing is drawn on the bar until the participant acts, and `enter` is refused
(with a visible hint and a `Refused` message) until they have. A digit, `home`/`end` or a mouse
click places the marker directly, so a participant who knows their answer never passes through
any other point.

The first arrow press from "not set" places the marker at a random point of the scale, drawn on
the fine grid from `start_seed`; later presses move it from there. Why random and not the middle:
a marker that always starts at the midpoint anchors every answer towards it (answers adjusted from
an anchor stop short of where they would land), and since every answer shares that one anchor the
compression cannot be told apart from what the participant meant. A random start turns the anchor
into noise that is independent of the robot and the condition, and the start is recorded (the
slider's history: `Changed.key` is "start" for it), so its pull can be estimated and removed. The
seed comes from the session and the prompt, so a replayed session draws the same starts.

Keys: `left`/`right` move by `step` (0.05 of the scale), with `shift` by `fine_step` (0.01),
`home`/`end` go to the ends, digits `0`-`9` jump to 0.0-0.9 of the scale, `enter` confirms.
Every change is posted as `Changed(value, key)`, so a screen can keep the whole history.
"""

from __future__ import annotations

from dataclasses import dataclass

from rich.text import Text
from textual import events
from textual.binding import Binding
from textual.message import Message
from textual.reactive import reactive
from textual.widget import Widget

from console.render.slider_track import bar_span, random_start, slider_text, snap_value


class FloatSlider(Widget, can_focus=True):
    """A horizontal slider over [low, high]; `value` is None until set."""

    DEFAULT_CSS = """
    FloatSlider { height: 2; width: 1fr; min-width: 24; }
    FloatSlider:focus { background: $boost; }
    """

    BINDINGS = [
        Binding("left", "move(-1, False)", "lower", show=False),
        Binding("right", "move(1, False)", "higher", show=False),
        Binding("shift+left", "move(-1, True)", "lower (fine)", show=False),
        Binding("shift+right", "move(1, True)", "higher (fine)", show=False),
        Binding("home", "jump(0.0, 'home')", show=False),
        Binding("end", "jump(1.0, 'end')", show=False),
        Binding("enter", "confirm", "confirm", show=False),
        *(Binding(str(d), f"jump({d / 10}, '{d}')", show=False) for d in range(10)),
    ]

    value: reactive[float | None] = reactive(None)
    hint: reactive[str] = reactive("")

    @dataclass
    class Changed(Message):
        slider: FloatSlider
        value: float
        key: str  # what moved it: a key name, "start" (the random first place), "click", "axis"

    @dataclass
    class Confirmed(Message):
        slider: FloatSlider
        value: float

    @dataclass
    class Refused(Message):
        """Enter was pressed with the marker unset."""

        slider: FloatSlider

    def __init__(
        self,
        low: float = 0.0,
        high: float = 1.0,
        *,
        step: float = 0.05,
        fine_step: float = 0.01,
        decimals: int = 2,
        low_label: str = "",
        high_label: str = "",
        start_seed: int | None = None,
        name: str | None = None,
        id: str | None = None,
        classes: str | None = None,
    ) -> None:
        super().__init__(name=name, id=id, classes=classes)
        if high <= low:
            raise ValueError("high must exceed low")
        self.low, self.high = low, high
        self.step, self.fine_step = step, fine_step
        self.decimals = decimals
        self.low_label = low_label or f"{low:g}"
        self.high_label = high_label or f"{high:g}"
        self.start_seed = start_seed

    def _fraction(self) -> float | None:
        v = self.value
        return None if v is None else (v - self.low) / (self.high - self.low)

    def set_fraction(self, fraction: float, key: str = "") -> None:
        """Place the marker at a fraction of the scale (0..1), rounded to the fine step."""
        value = snap_value(fraction, self.low, self.high, self.fine_step, self.decimals)
        self.hint = ""
        if value != self.value:
            self.value = value
            self.post_message(self.Changed(self, value, key))

    def nudge(self, fraction_delta: float) -> None:
        """Move by a fraction of the scale (a gamepad axis does this); unset starts at random."""
        current = self._fraction()
        if current is None:
            self.set_fraction(self.random_start(), "start")
        else:
            self.set_fraction(current + fraction_delta, "axis")

    def random_start(self) -> float:
        """Where the first move from "not set" places the marker (see the module's docs)."""
        return random_start(self.low, self.high, self.fine_step, self.start_seed)

    def clear(self, start_seed: int | None = None) -> None:
        """Unset the marker for a new prompt (with the seed of its random start)."""
        self.value = None
        self.hint = ""
        self.start_seed = start_seed

    def action_move(self, direction: int, fine: bool) -> None:
        current = self._fraction()
        if current is None:
            self.set_fraction(self.random_start(), "start")
            return
        step = (self.fine_step if fine else self.step) / (self.high - self.low)
        key = ("shift+" if fine else "") + ("right" if direction > 0 else "left")
        self.set_fraction(current + direction * step, key)

    def action_jump(self, fraction: float, key: str = "") -> None:
        self.set_fraction(fraction, key)

    def action_confirm(self) -> None:
        if self.value is None:
            self.hint = "move the marker first (arrow keys, 0-9, home/end)"
            self.post_message(self.Refused(self))
            return
        self.post_message(self.Confirmed(self, self.value))

    def _bar_span(self) -> tuple[int, int]:
        """First and last cell of the track within the widget."""
        return bar_span(self.size.width, self.low_label, self.high_label)

    def on_click(self, event: events.Click) -> None:
        left, right = self._bar_span()
        if left <= event.x <= right:
            self.set_fraction((event.x - left) / (right - left), "click")

    def render(self) -> Text:
        # The terminal's charset rule (render.terminal_caps): ASCII where UTF-8 is not shown.
        caps = getattr(self.app, "caps", None)
        return slider_text(
            self.size.width,
            (self.low_label, self.high_label),
            self._fraction(),
            (self.hint, self.value, self.decimals),
            unicode=caps is None or caps.unicode,
        )
