"""The experimenter's requests from the monitor (`console.live.channel`), done at the console:
pause, resume, abort and retract, each answered in one line. The reason the experimenter typed
goes into the journal with the pause or abort."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from console.protocol import RefusedAction
from console.run.exit_notes import describe_exit, describe_exit_for_experimenter
from console.tui.pausing import PAUSE_EXPERIMENTER, PausingApp
from console.tui.screens.dialogs import PauseScreen


class ExperimenterDesk:
    """Does what the experimenter asks of `app`'s session; `show_next` shows the step due."""

    def __init__(self, app: PausingApp, show_next: Callable[[], None]) -> None:
        self.app = app
        self.show_next = show_next
        self.aborted = False  # the experimenter aborted: the console is closing

    def act(self, request: Any) -> None:
        """One request (`console.live.channel.Request`), answered with `request.reply`."""
        proto = self.app.protocol
        assert proto is not None  # requests come only through an open session's link
        if proto.status != "running":
            request.reply(False, f"the session is {proto.status}")
            return
        why = f"monitor: {request.reason or 'no reason given'}"
        if request.action == "pause":
            self._pause(request, why)
        elif request.action == "resume":
            self._resume(request, why)
        elif request.action == "abort":
            proto.abort(why)
            self.aborted = True
            self.app.exit_note = describe_exit(proto)
            request.reply(True, describe_exit_for_experimenter(proto))
            self.app.exit(3)  # `run_app` prints the neutral exit note once the screen is gone
        elif request.action == "retract":
            self._retract(request, why)
        else:
            request.reply(False, f"{request.action} is not available in this session")

    def _pause(self, request: Any, why: str) -> None:
        app = self.app
        if app.paused_by_experimenter:
            request.reply(False, "already paused")
            return
        app.pause(PAUSE_EXPERIMENTER, why)
        app.push_screen(PauseScreen())
        request.reply(True, "paused")

    def _resume(self, request: Any, why: str) -> None:
        app = self.app
        if not app.paused_by_experimenter:
            request.reply(False, "not paused by the experimenter")
        elif not isinstance(app.screen, PauseScreen):
            request.reply(False, "a dialog is open at the console; close it there first")
        else:
            app.pop_screen()
            app.resume(PAUSE_EXPERIMENTER, why)
            if app.protocol is not None and app.protocol.paused:
                # in a trial: it goes on when the participant is ready
                request.reply(True, "resumed: the participant's ready screen is up")
            else:
                request.reply(True, "resumed")

    def _retract(self, request: Any, why: str) -> None:
        """Retract the last confirmed rating; the participant is shown its rating screen again."""
        if self.app.pausing:
            request.reply(False, "the console is paused: resume it first")
            return
        assert self.app.protocol is not None
        try:
            step = self.app.protocol.retract_rating(why)
        except RefusedAction as exc:
            request.reply(False, str(exc))
            return
        self.show_next()  # a trial in progress is dropped with its screen; it is run again later
        request.reply(True, f"rating of trial {step.trial + 1} retracted: it is rated again")
