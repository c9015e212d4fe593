"""The trial: the participant drives their robot and plays with the program's robot.

The trial is the one trial loop, `console.run.trial_run.TrialRun`, on the session's `World` (the
app keeps one and resets it for each trial), driven by the app's driver (the person's keys and
gamepad, or a demo's simulated participant). The screen runs it at real time through the app's
`WorldPacer`: each frame ticks exactly the steps the clock says are due (see
`console.run.pacing`), so the world's rate never depends on the render rate, and draws each
snapshot in the arena view; the HUD shows the command in force. `enter` ends the trial when the
protocol allows it (`can_end_trial`), and the app moves on to the rating.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.events import Key
from textual.message import Message
from textual.widgets import Static

from console.display import SPLIT_MIN_COLS, DisplayConfig
from console.input.drive import CHARGE_KEY, SOUND_KEY
from console.protocol import TrialStep
from console.render.world_geometry import world_geometry
from console.run.trial_run import TrialRun
from console.tui.screens.session_screen import SessionHost, SessionScreen
from console.tui.widgets.arena_view import ArenaView
from console.tui.widgets.first_person_view import FirstPersonView
from console.tui.widgets.hud import Hud, HudState
from sim.types import Snapshot

PARTICIPANT_KEYS = "w/s fwd/back  a/d side  q/e turn  space stop  f sound  c charge  enter rate"
# The same in the smallest terminal the console runs in (72 columns, less the footer's padding).
PARTICIPANT_KEYS_NARROW = " ".join(PARTICIPANT_KEYS.split())


def participant_keys(width: int) -> str:
    """The key footer's text for a terminal `width` cells wide (the footer pads one each side)."""
    return PARTICIPANT_KEYS if len(PARTICIPANT_KEYS) + 2 <= width else PARTICIPANT_KEYS_NARROW


# How long the "you can rate after ..." note stays, and the least time between two of them.
EARLY_NOTE_S = 2.0
_HUD_COLS = 28  # the HUD's width with its border (console.tcss #hud)


def _display_of(app: SessionHost) -> DisplayConfig:
    display = app.protocol.config.display
    return display if isinstance(display, DisplayConfig) else DisplayConfig()


def early_end_note(min_trial_s: float, elapsed_s: float) -> str:
    """What an Enter before `protocol.min_trial_seconds` tells the participant."""
    wait = max(1, math.ceil(min_trial_s - elapsed_s))
    return f"You can rate this robot after {min_trial_s:g} s of play: in {wait} s."


class TrialScreen(SessionScreen):
    """One trial of one robot (`step` is the protocol's `TrialStep`)."""

    BINDINGS = [Binding("enter", "end_trial", "rate this robot", show=False)]

    @dataclass
    class Ended(Message):
        """The trial is over (the participant ended it, or the time limit did)."""

        ended_by: str

    def __init__(self, step: TrialStep, ready_s: float | None = None) -> None:
        super().__init__()
        self.step = step
        self.ready_s = ready_s  # how long its ready screen waited (None: it had none)
        self.run: TrialRun | None = None  # None until it started, and again once it ended
        self.snapshot: Snapshot | None = None
        self.ended = False
        self._early_note_at: float | None = None  # trial time of the last early-Enter note
        self._contact_shown_until = float("-inf")
        self._arena: ArenaView | None = None
        self._camera: FirstPersonView | None = None
        self._view = _display_of(self.console_app).view

    def compose(self) -> ComposeResult:
        app = self.console_app
        geometry, style = world_geometry(self.step.world_config)
        self._arena = ArenaView(geometry, style, app.caps, id="arena")
        display = _display_of(app)
        if display.shows_camera:
            self._camera = FirstPersonView(
                self.step.world_config, display, app.caps, style, id="camera"
            )
        with Horizontal(id="trial-body"):
            if self._camera is not None:
                yield self._camera
            if self._view != "first-person":  # first-person: the map is kept but not shown
                yield self._arena
            # The legend explains the map's marks: shown only where the map is.
            yield Hud(
                app.drive_limits_tuple, app.caps, show_legend=self._view == "top-down", id="hud"
            )
        yield Static(participant_keys(app.size.width), id="keys", classes="key-footer")

    def on_mount(self) -> None:
        app = self.console_app
        run = TrialRun.start(
            app.protocol,
            app.world_for(self.step),
            self.step,
            app.driver_for(self.step),
            ready_s=self.ready_s,
        )
        if run is None:  # started already (a stale start): show what is due instead
            self.ended = True
            app.show_next()
            return
        self.run, self.snapshot = run, run.snapshot
        app.drive.release_all()
        assert self._arena is not None  # built by compose
        self._arena.reset()
        app.pacer_for(run.world.control_dt)
        self._arena.show(run.snapshot)
        if self._camera is not None:
            self._camera.reset()
            self._camera.observe(run.snapshot)
            self._camera.redraw(app.clock())
        self._update_hud()
        self._fit_split()

    def frame(self) -> None:
        """Tick the world steps that are due, then redraw (the app calls this every frame)."""
        run, app = self.run, self.console_app
        if self.ended or run is None or app.protocol.paused:
            return
        steps = app.pacer.due()
        for _ in range(steps):
            going_on = run.tick()
            self._observe(run.snapshot)
            if not going_on:
                self._finish(run.ended_by or "time_limit")
                break
        if steps and not self.ended:  # the picture only changes when the world has moved
            assert self._arena is not None
            self._arena.redraw()
            self._update_hud()
        if self._camera is not None and not self.ended:
            self._camera.redraw(app.clock())  # at the camera's own rate

    def _observe(self, snapshot: Snapshot) -> None:
        """A new world step: the views take it in, a touch rumbles the gamepad."""
        self.snapshot = snapshot
        assert self._arena is not None
        self._arena.observe(snapshot)
        if self._camera is not None:
            self._camera.observe(snapshot)
        if snapshot.events.contact:
            if snapshot.t > self._contact_shown_until:
                self.console_app.rumble()  # once per touch, not on every tick of a long contact
            self._contact_shown_until = snapshot.t + 0.5

    def on_resize(self) -> None:
        self.query_one("#keys", Static).update(participant_keys(self.size.width))
        self._fit_split()

    def _fit_split(self) -> None:
        """Split view: the map beside the camera from SPLIT_MIN_COLS columns on, as wide as a
        square arena needs at this height (braille: two columns per row) up to two fifths of
        the room beside the HUD (the camera is what the participant drives by); narrower, the
        camera alone."""
        if self._view != "split" or self._arena is None or not self._arena.is_mounted:
            return
        width, height = self.size
        wide = width >= SPLIT_MIN_COLS
        self._arena.display = wide
        hud = self.query_one(Hud)
        if hud.show_legend != wide:
            hud.show_legend = wide
            hud.refresh()
        if wide:
            self._arena.styles.width = max(20, min(2 * height + 1, 2 * (width - _HUD_COLS) // 5))

    def _update_hud(self) -> None:
        app, snap = self.console_app, self.snapshot
        huds = self.query(Hud)
        if snap is None or not huds:
            return  # not built yet, or being taken down after a switch
        huds.first().update_state(
            HudState(
                generation=self.step.generation + 1,
                n_generations=app.protocol.n_generations,
                trial=self.step.trial + 1,
                n_trials=0 if self.step.practice else self.step.n_trials,  # 0: "Practice"
                # Quantised to what the HUD can show, so it repaints a few times a second
                # rather than every frame (each repaint is the whole panel on the wire).
                elapsed_s=math.floor(snap.t * 4) / 4,
                limit_s=self.step.time_limit_s,
                battery=round(snap.robot.battery, 2),
                command=snap.command if app.demo_drives else app.command_in_force(),
                paused=app.protocol.paused,
                can_rate=app.protocol.can_end_trial,
                contact=snap.t <= self._contact_shown_until,
                input_note=app.input_note(),
            )
        )

    def _finish(self, ended_by: str) -> None:
        if self.ended:
            return
        self.ended = True
        self.console_app.pacer.pause()
        self.run = None  # the app keeps the World for the next trial
        self.post_message(self.Ended(ended_by))

    def on_key(self, event: Key) -> None:
        app = self.console_app
        if app.demo_drives or app.protocol.paused:
            return  # the demo's simulated participant drives
        if app.drive.press(event.key):
            event.stop()
            event.prevent_default()
            self._update_hud()

    def action_end_trial(self) -> None:
        protocol = self.console_app.protocol
        if self.ended or self.run is None:
            return
        if not protocol.can_end_trial:
            # One note at a time (trial time, which stops in a pause): a burst of Enters must
            # not stack copies over the arena.
            now = protocol.trial_time_s
            if self._early_note_at is None or now - self._early_note_at >= EARLY_NOTE_S:
                self._early_note_at = now
                note = early_end_note(self.step.min_trial_s, now)
                self.notify(note, timeout=EARLY_NOTE_S)
        if self.run.end():
            self._finish(self.run.ended_by or "participant")

    @on(Ended)
    def _ended(self, message: Ended) -> None:
        message.stop()
        self.console_app.show_next()

    def gamepad_button(self, role: str) -> None:
        """A gamepad button pressed during the trial (the app maps button numbers to roles)."""
        if role == "end_trial":
            self.action_end_trial()
        else:
            self.console_app.drive.press({"sound": SOUND_KEY, "charge": CHARGE_KEY}.get(role, ""))
