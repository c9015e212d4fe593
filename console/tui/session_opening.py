"""Opening a session from the console: what the start screen asks for (a new session, the
study plan's next, a resume, a stored summary, a demo), each opened by `console.run.opening`;
why one could not be opened is shown on the start screen in one line."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from textual import on

from console.protocol import ExperimentProtocol
from console.run.opening import (
    OPEN_ERRORS,
    DemoSettings,
    demo_player,
    demo_session,
    new_session,
    planned_condition,
    reopen_session,
)
from console.run.schedule import Schedule
from console.tui.demo_pilot import DemoPilot
from console.tui.pausing import PausingApp
from console.tui.screens.start_screen import StartScreen
from console.tui.screens.summary_screen import SummaryScreen

Clock = Callable[[], float]


class OpeningApp(PausingApp):
    """The console's start-screen requests (`console.tui.app.ConsoleApp` is one)."""

    data_dir: Path
    demo: DemoSettings | None
    pilot: DemoPilot | None
    scheduled: Schedule
    clock: Clock
    wall_clock: Clock

    def _session_opened(self) -> None:
        raise NotImplementedError  # the app runs the session it opened

    @on(StartScreen.NewSession)
    def _new_session(self, message: StartScreen.NewSession) -> None:
        self._create_session(message.participant_id, message.condition, message.config_path)

    @on(StartScreen.NextFromPlan)
    def _next_from_plan(self, message: StartScreen.NextFromPlan) -> None:
        try:
            condition = planned_condition(self.data_dir, message.participant_id)
        except OPEN_ERRORS as exc:
            self._start_error(str(exc))
            return
        self._create_session(message.participant_id, condition, message.config_path)

    def _create_session(self, participant_id: str, condition: str, config: str | None) -> None:
        self._open_session(
            lambda: new_session(
                self.data_dir, participant_id, condition, config, self.clock, self.wall_clock
            )
        )

    @on(StartScreen.Resume)
    def _resume_session(self, message: StartScreen.Resume) -> None:
        self._open_session(lambda: reopen_session(message.session_dir, self.clock, self.wall_clock))

    @on(StartScreen.ShowSummary)
    def _show_summary(self, message: StartScreen.ShowSummary) -> None:
        """A complete session's summary again, over the start screen (q or enter closes it)."""
        # Here, not at the top: the analysis package takes seconds to import (its figures).
        from console.analysis.session_summary import SessionSummary

        try:
            summary = SessionSummary.from_folder(message.session_dir)
        except OPEN_ERRORS as exc:
            self._start_error(str(exc))
            return
        self.push_screen(SummaryScreen(summary))

    @on(StartScreen.Demo)
    def _demo_requested(self) -> None:
        self.demo = self.demo or DemoSettings()
        self._open_demo()

    def _open_session(self, open_protocol: Callable[[], ExperimentProtocol]) -> None:
        """Run the session `open_protocol()` creates or reopens; why it could not goes to the
        start screen (or ends the console, if it was not started from there)."""
        try:
            protocol = open_protocol()
        except OPEN_ERRORS as exc:
            self._start_error(str(exc))
            return
        self.protocol = protocol
        self._session_opened()

    def _start_error(self, text: str) -> None:
        if isinstance(self.screen, StartScreen):
            self.screen.show_error(text.splitlines()[0] if text else "could not open the session")
        else:
            self.exit(2, message=text)

    def _open_demo(self) -> None:
        demo = self.demo
        assert demo is not None

        def create() -> ExperimentProtocol:
            # Kept even if the participant fails to load, so the session is closed at exit.
            self.protocol = demo_session(self.data_dir, demo, self.clock, self.wall_clock)
            self.pilot = DemoPilot(demo_player(demo), self.scheduled, demo.think_s)
            return self.protocol

        self._open_session(create)
