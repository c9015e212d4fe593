"""A braille line-plot widget (the drawing is `console.render.plot`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from rich.text import Text
from textual.widget import Widget

from console.render.plot import Series, plot_lines
from console.render.terminal_caps import TerminalCaps


class LinePlot(Widget):
    """A titled plot of one or more series against generation (1, 2, ...)."""

    DEFAULT_CSS = """
    LinePlot { height: 1fr; min-height: 6; }
    """

    def __init__(
        self,
        title: str,
        series: Sequence[Series],
        y_min: float | None = None,
        caps: TerminalCaps | None = None,
        **kw: Any,
    ) -> None:
        """`caps`: what the terminal shows (ASCII, colour; see `plot_lines`)."""
        super().__init__(**kw)
        self.caps = caps or TerminalCaps()
        self.title = title
        self.series = list(series)
        self.y_min = y_min

    def render(self) -> Text:
        width, height = self.size
        out = Text(self.title + "\n", style="bold")
        if not self.series or not any(len(s.y) for s in self.series):
            return out + Text("no generation has finished yet", style="dim")
        lines = plot_lines(self.series, max(10, width), max(3, height - 1), self.y_min, self.caps)
        return out + Text("\n").join(lines)
