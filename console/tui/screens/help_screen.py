"""The help screen: the experimenter's keys and the participant's keys.

Its words follow the terminal's charset rule (`console.render.terminal_caps`, the app's `caps`): the
slider's arrows are `left/right` where the terminal shows ASCII only."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Static

from console.render.terminal_caps import TerminalCaps

EXPERIMENTER_KEYS = (
    ("ctrl+p", "pause / resume (nothing is timed while paused)"),
    ("ctrl+x, ctrl+q", "abort, asking first (all given so far is saved)"),
    ("F1", "this help (pauses a running trial)"),
)
PARTICIPANT_KEYS = (
    ("w / s, up / down", "drive forward / back (each press one step)"),
    ("a / d, left / right", "drive sideways left / right"),
    ("q / e", "turn left / right"),
    ("space", "stop"),
    ("f", "make a sound"),
    ("c", "fire the charging gun (hold)"),
    ("enter", "end the trial and rate the robot"),
    ("slider", "{arrows} 0.05 (shift 0.01), 0-9 jump,"),
    ("", "enter confirm"),
    ("gamepad", "left stick drive, right stick turn, A sound,"),
    ("", "B charge, Start rate;"),
    ("", "on a slider the stick moves it, A confirms"),
)


def _table(rows: tuple[tuple[str, str], ...], caps: TerminalCaps | None = None) -> str:
    arrows = (caps or TerminalCaps()).glyph("←/→", "left/right")
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k.ljust(width)}  {v.format(arrows=arrows)}" for k, v in rows)


class HelpScreen(ModalScreen[None]):
    """Lists every key; F1 or escape closes it."""

    BINDINGS = [
        Binding("escape", "close", "close", show=False),
        Binding("f1", "close", show=False, priority=True),
    ]

    def compose(self) -> ComposeResult:
        caps = getattr(self.app, "caps", None)
        with Vertical(classes="dialog help"):
            yield Static(
                "Experimenter (keys a participant will not press by chance)", classes="dialog-title"
            )
            yield Static(_table(EXPERIMENTER_KEYS))
            yield Static("Participant", classes="dialog-title")
            yield Static(_table(PARTICIPANT_KEYS, caps))
            yield Static("F1 or escape closes this help", classes="where")

    def action_close(self) -> None:
        self.dismiss(None)
