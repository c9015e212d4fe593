"""The monitor's confirmation of an experimenter action: what will happen, and why (typed)."""

from __future__ import annotations

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Static

WHAT = {
    "pause": "Pause the session (the participant sees the pause notice).",
    "resume": "Resume the session.",
    "abort": "Abort the session with everything saved (it can be resumed later).",
    "retract": "Retract the last confirmed rating: the participant rates that trial again.",
}


class ActionDialog(ModalScreen[str | None]):
    """Confirm ACTION on SESSION: enter with a reason confirms (the reason is journalled),
    escape cancels. Dismisses with the reason, or None."""

    BINDINGS = [Binding("escape", "cancel", "cancel", show=False)]

    def __init__(self, action: str, session_id: str) -> None:
        super().__init__()
        self.action_name = action
        self.session_id = session_id

    def compose(self) -> ComposeResult:
        with Vertical(id="action-dialog"):
            yield Static(f"{self.action_name} {self.session_id}?", classes="dialog-title")
            yield Static(WHAT[self.action_name])
            yield Input(placeholder="reason (journalled with the action)", id="reason")
            yield Static("enter confirms, escape cancels", classes="key-footer")

    def on_mount(self) -> None:
        self.query_one("#reason", Input).focus()

    @on(Input.Submitted, "#reason")
    def _confirm(self, event: Input.Submitted) -> None:
        reason = event.value.strip()
        if not reason:
            self.query_one("#reason", Input).placeholder = "a reason is required"
            return
        self.dismiss(reason)

    def action_cancel(self) -> None:
        self.dismiss(None)
