"""Pausing a session in the console: the experimenter's pause, the help, the abort dialog and a
terminal too small to show the arena each pause it (the session's pause is the protocol's,
journalled with its reason) until the last of them ends.

A pause that ends during a trial goes on through the ready screen: the world stands still until
the participant presses space again (the wait is recorded with the resume).
"""

from __future__ import annotations

from textual.app import App

from console.protocol import ExperimentProtocol
from console.run.exit_notes import describe_exit
from console.run.pacing import WorldPacer
from console.tui.screens.dialogs import ConfirmAbortScreen, PauseScreen, TooSmallScreen
from console.tui.screens.help_screen import HelpScreen
from console.tui.screens.ready_screen import ReadyScreen
from console.tui.screens.trial_screen import TrialScreen

# Smaller than this the arena and HUD no longer fit side by side; 80x24 is the design size.
MIN_COLS, MIN_ROWS = 72, 22
PAUSE_EXPERIMENTER = "experimenter"
PAUSE_HELP = "help screen"
PAUSE_TOO_SMALL = "terminal too small"
PAUSE_DIALOG = "abort dialog"


class PausingApp(App[int]):
    """The console's pauses (`console.tui.app.ConsoleApp` is one)."""

    protocol: ExperimentProtocol | None
    pacer: WorldPacer
    exit_note: str

    def __init__(self, min_size: tuple[int, int] = (MIN_COLS, MIN_ROWS)) -> None:
        super().__init__()
        self.min_cols, self.min_rows = min_size
        self._pause_reasons: set[str] = set()
        self._pacer_was_running = False
        self._too_small_shown = False
        self._resume_note: str | None = None  # the experimenter's reason for the next resume

    @property
    def paused_by_experimenter(self) -> bool:
        return PAUSE_EXPERIMENTER in self._pause_reasons

    @property
    def pausing(self) -> bool:
        """Whether anything holds the session paused now."""
        return bool(self._pause_reasons)

    def pause(self, reason: str, journal_reason: str | None = None) -> bool:
        """Pause the session for `reason` (journalled as `journal_reason` when given); False
        when there is nothing to pause."""
        proto = self.protocol
        if proto is None or proto.status != "running":
            return False
        if not self._pause_reasons:
            self._pacer_was_running = not self.pacer.paused
            self.pacer.pause()
            proto.pause(journal_reason or reason)
        self._pause_reasons.add(reason)
        return True

    def resume(self, reason: str, note: str | None = None) -> None:
        """End the pause for `reason` (`note`: why, journalled with the resume)."""
        self._pause_reasons.discard(reason)
        if note:
            self._resume_note = note
        proto = self.protocol
        if self._pause_reasons or proto is None or not proto.paused:
            return
        screen = self.screen
        if isinstance(screen, TrialScreen) and not screen.ended and proto.trial_in_progress:
            # The world stands still until the participant is ready again: the pause ends on
            # the ready screen's space (its wait is recorded with the resume).
            self.push_screen(ReadyScreen(screen.step, "pause", self._resume_after_ready))
            return
        self._resume_now()

    def _resume_after_ready(self, ready_s: float) -> None:
        if isinstance(self.screen, ReadyScreen):
            self.pop_screen()
        self._resume_now(ready_s)

    def _resume_now(self, ready_s: float | None = None) -> None:
        proto = self.protocol
        if self._pause_reasons or proto is None or not proto.paused:
            return
        proto.resume(ready_s=ready_s, note=self._resume_note)
        self._resume_note = None
        if self._pacer_was_running:
            self.pacer.start()

    def action_toggle_pause(self) -> None:
        if self.paused_by_experimenter:
            if not isinstance(self.screen, PauseScreen):
                return  # the help or a dialog is over the pause notice: close that first
            self.pop_screen()
            self.resume(PAUSE_EXPERIMENTER)
            return
        if self.pause(PAUSE_EXPERIMENTER):
            self.push_screen(PauseScreen())

    def action_help(self) -> None:
        if isinstance(self.screen, HelpScreen):
            return
        paused = self.pause(PAUSE_HELP)
        self.push_screen(HelpScreen(), lambda _: self.resume(PAUSE_HELP) if paused else None)

    def action_abort(self) -> None:
        proto = self.protocol
        if proto is None or proto.status != "running":
            self.exit(0)
            return
        if isinstance(self.screen, ConfirmAbortScreen):
            return
        self.pause(PAUSE_DIALOG)

        def answered(abort: bool | None) -> None:
            if abort:
                proto.abort("experimenter")
                # Said once, after the screen is gone (`run_app` prints the exit note).
                self.exit_note = describe_exit(proto)
                self.exit(3)
            else:
                self.resume(PAUSE_DIALOG)

        self.push_screen(ConfirmAbortScreen(), answered)

    def on_resize(self) -> None:
        self._check_size()

    def _check_size(self) -> None:
        if len(self.screen_stack) <= 1:
            return  # the first screen is not up yet; the notice must go on top of it
        w, h = self.size
        small = w < self.min_cols or h < self.min_rows
        if small and not self._too_small_shown:
            self._too_small_shown = True
            paused = self.pause(PAUSE_TOO_SMALL)

            def enlarged(_: None) -> None:
                self._too_small_shown = False
                if paused:
                    self.resume(PAUSE_TOO_SMALL)

            self.push_screen(TooSmallScreen(self.min_cols, self.min_rows), enlarged)
