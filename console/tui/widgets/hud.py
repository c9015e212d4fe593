"""The trial HUD: a narrow panel beside the arena (what it says: `console.render.hud_text`)."""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.widget import Widget

from console.render.hud_text import HudState, hud_text
from console.render.terminal_caps import TerminalCaps

__all__ = ["Hud", "HudState"]


class Hud(Widget):
    """A narrow panel beside the arena; `update_state(state)` redraws it."""

    DEFAULT_CSS = """
    Hud { width: 28; height: 1fr; padding: 0 1; }
    """

    def __init__(
        self,
        limits: tuple[float, float, float],
        caps: TerminalCaps | None = None,
        show_legend: bool = True,
        **kw: Any,
    ) -> None:
        """`limits`: the drive's largest command on each axis (vx, vy, yaw rate), the arrows'
        scale; `caps`: what the terminal shows; `show_legend`: the map's legend (off when no
        map is shown: the first-person view)."""
        super().__init__(**kw)
        self.limits = limits
        self.show_legend = show_legend
        self.caps = caps or TerminalCaps()
        self.state: HudState | None = None

    def update_state(self, state: HudState) -> None:
        if state != self.state:
            self.state = state
            self.refresh()

    def render(self) -> Text:
        if self.state is None:
            return Text("")
        width = max(8, self.size.width - 2)
        return hud_text(self.state, self.limits, self.caps, width, self.show_legend)
