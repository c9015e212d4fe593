"""The start screen: a new session, the next session of a study plan, resuming an interrupted
session, or a demo with a simulated participant.

A new session is checked against the study plan
(`console.plan.study_plan.check_new_session`): a second
session of a participant and condition, or one out of the plan's order, is refused here; the
command line's `run --force` is the experimenter's way round that.

The screen only collects choices and posts them as messages; the app asks the protocol to open
the session, and any refusal (a bad participant id, a config key, a session that exists) comes
back here as one line.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from textual import on
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.screen import Screen
from textual.widgets import Button, Input, OptionList, Select, Static
from textual.widgets.option_list import Option

from console.plan.progress import plan_progress
from console.plan.session_list import SessionListing, list_sessions
from console.plan.study_plan import PLAN
from console.render.terminal_caps import TerminalCaps
from console.store.sessions import COMPLETE
from console.tui.widgets.plan_progress import PlanProgressView, next_line


class StartScreen(Screen[None]):
    """Choose what to run."""

    @dataclass
    class NewSession(Message):
        participant_id: str
        condition: str
        config_path: str | None

    @dataclass
    class NextFromPlan(Message):
        """The participant's next condition by the study plan."""

        participant_id: str
        config_path: str | None

    @dataclass
    class Resume(Message):
        session_dir: Path

    @dataclass
    class Demo(Message):
        pass

    @dataclass
    class ShowSummary(Message):
        """Open a complete session's summary again."""

        session_dir: Path

    def __init__(self, data_dir: Path) -> None:
        super().__init__()
        self.data_dir = data_dir
        self.sessions: list[SessionListing] = list_sessions(data_dir)

    def compose(self) -> ComposeResult:
        caps = getattr(self.app, "caps", None) or TerminalCaps()
        dot = caps.glyph("·", "-")
        # The experimenter sees how the participant's screens will be drawn (detected from the
        # locale and NO_COLOR/TERM, or as --charset/--colour chose).
        colour = "no colour" if not caps.has_colour else f"{caps.colour} colours"
        shown = f"{'UTF-8' if caps.unicode else 'ASCII'}, {colour}"
        with Vertical(id="start"):
            yield Static(
                f"HMHE experiment console {dot} data: {self.data_dir} {dot} {shown}",
                classes="dialog-title",
            )
            yield Static("New session", classes="section")
            with Horizontal(classes="form-row"):
                # Placeholders short enough to show whole at 72 columns (the smallest).
                yield Input(placeholder="participant (P01)", id="participant")
                yield Select(
                    [("HMHE", "hmhe"), ("plain IEC", "iec")],
                    prompt="condition",
                    id="condition",
                )
                yield Input(placeholder="config (optional)", id="config")
            with Horizontal(classes="form-row"):
                yield Button("Start session", id="start-session", variant="primary")
                yield Button("Next from study plan", id="next-from-plan")
                yield Button("Watch a demo", id="demo")
                yield Static(next_line(self.data_dir), id="plan-next", markup=False)
            if (self.data_dir / PLAN).is_file():
                yield Static("Study plan", classes="section")
                yield PlanProgressView(self.data_dir, id="plan-progress")
            yield Static(
                "Sessions: enter resumes one, or shows a complete one's summary",
                classes="section",
            )
            options = [
                Option(
                    f"{s.session_id}  {s.status}  ({s.participant_id}, {s.condition})",
                    id=str(s.path),
                )
                for s in self.sessions
            ]
            yield OptionList(*options, id="sessions")
            if not self.sessions:
                yield Static("none", classes="where")
            yield Static("", id="start-error", classes="error")
        keys = f" {dot} ".join(("tab moves", "enter chooses", "F1 help", "ctrl+q quits"))
        yield Static(keys, classes="key-footer")

    def on_mount(self) -> None:
        # A steady cursor: a blinking one repaints twice a second, traffic on an idle SSH link
        # (and a screenshot that depends on when it was taken).
        for field in self.query(Input):
            field.cursor_blink = False
        caps = getattr(self.app, "caps", None) or TerminalCaps()
        if not caps.unicode:  # Textual draws the Select's arrows as ▼/▲ whatever the charset
            for arrow, ascii_arrow in ((".down-arrow", "v"), (".up-arrow", "^")):
                for widget in self.query(f"#condition {arrow}").results(Static):
                    widget.update(ascii_arrow)
        self.query_one("#participant", Input).focus()

    def show_error(self, message: str) -> None:
        self.query_one("#start-error", Static).update(message)

    @on(Button.Pressed, "#start-session")
    @on(Input.Submitted)
    def _start(self) -> None:
        participant = self._participant()
        condition = self.query_one("#condition", Select).value
        if not participant:
            return
        if condition is Select.BLANK:
            self.show_error("Choose a condition.")
            return
        self.post_message(self.NewSession(participant, str(condition), self._config()))

    @on(Button.Pressed, "#next-from-plan")
    def _next_from_plan(self) -> None:
        """The participant typed in, or with none the one the screen shows as the plan's next
        ("next: P01 hmhe")."""
        typed = self.query_one("#participant", Input).value.strip()
        participant = typed or self._plan_next_participant()
        if participant:
            self.post_message(self.NextFromPlan(participant, self._config()))

    def _plan_next_participant(self) -> str:
        progress = plan_progress(self.data_dir)
        upcoming = progress.next_session if progress is not None else None
        if upcoming is None:
            done = progress is not None
            self.show_error(
                "The study plan is done: enter a participant id." if done else
                "Enter a participant id."
            )  # fmt: skip
            return ""
        return str(upcoming[0])

    def _participant(self) -> str:
        """The participant id typed in; empty (and said so) when there is none."""
        participant = self.query_one("#participant", Input).value.strip()
        if not participant:
            self.show_error("Enter a participant id.")
        return participant

    def _config(self) -> str | None:
        return self.query_one("#config", Input).value.strip() or None

    @on(Button.Pressed, "#demo")
    def _demo(self) -> None:
        self.post_message(self.Demo())

    @on(OptionList.OptionSelected, "#sessions")
    def _resume(self, event: OptionList.OptionSelected) -> None:
        if event.option.id is None:
            return
        path = Path(event.option.id)
        done = any(s.path == path and s.status == COMPLETE for s in self.sessions)
        self.post_message(self.ShowSummary(path) if done else self.Resume(path))
