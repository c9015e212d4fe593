"""Small modal screens: the experimenter's pause, the abort confirmation, and the too-small
terminal notice."""

from __future__ import annotations

from dataclasses import dataclass

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.message import Message
from textual.screen import ModalScreen
from textual.widgets import Static

from console.render.terminal_caps import TerminalCaps


class PauseScreen(ModalScreen[None]):
    """Shown while the experimenter has paused the session; the world does not step."""

    def compose(self) -> ComposeResult:
        caps = getattr(self.app, "caps", None) or TerminalCaps()
        with Vertical(classes="dialog"):
            yield Static(caps.glyph("⏸  Paused", "Paused"), classes="dialog-title")
            yield Static("The session is paused; nothing is timed while this is shown.")
            yield Static(
                "Experimenter: ctrl+p resumes, ctrl+x aborts (saved), F1 help",
            )


class ConfirmAbortScreen(ModalScreen[bool]):
    """Asks the experimenter to confirm an abort; everything given so far is already saved."""

    BINDINGS = [
        Binding("y", "answer(True)", "abort", show=False),
        Binding("n", "answer(False)", "keep going", show=False),
        Binding("escape", "answer(False)", show=False),
    ]

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Static("Abort the session?", classes="dialog-title")
            yield Static(
                "Every rating and answer given so far is saved. The session is marked "
                "aborted and can be resumed later from the start screen."
            )
            yield Static("y: abort and save, n or escape: keep going")

    def action_answer(self, answer: bool) -> None:
        self.dismiss(answer)


class TooSmallScreen(ModalScreen[None]):
    """Covers everything while the terminal is smaller than the console needs."""

    @dataclass
    class Enlarged(Message):
        """The terminal is big enough again."""

    def __init__(self, min_cols: int, min_rows: int) -> None:
        super().__init__()
        self.min_cols, self.min_rows = min_cols, min_rows

    def compose(self) -> ComposeResult:
        yield Static("", id="too-small-text")

    def on_mount(self) -> None:
        self._describe()

    def on_resize(self) -> None:
        self.frame()

    def frame(self) -> None:
        """Checked on every resize and every frame (a resize event can be coalesced away)."""
        self._describe()
        if self.app.size.width >= self.min_cols and self.app.size.height >= self.min_rows:
            self.post_message(self.Enlarged())

    def _describe(self) -> None:
        w, h = self.app.size
        texts = self.query("#too-small-text")
        if not texts:
            return
        texts.first(Static).update(
            f"The terminal is {w}x{h}; the console needs at least "
            f"{self.min_cols}x{self.min_rows}.\nPlease enlarge the window. "
            "The session is paused meanwhile."
        )

    @on(Enlarged)
    def _enlarged(self, message: Enlarged) -> None:
        message.stop()
        if self.is_current:
            self.dismiss(None)
