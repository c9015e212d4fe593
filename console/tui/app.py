"""The Textual experiment console: one more front end of `console.protocol.ExperimentProtocol`.

The app holds no rule of the experiment. It asks the protocol what comes next (`next_step()`) and
shows the screen for it: a trial, a rating, a questionnaire item, the summary; between
generations a short transition. Everything timed (world stepping, the transition, a demo's
simulated participant) runs from one frame timer and reads one injected clock, so tests move time
by hand (`create_app(..., clock=FakeClock())`, then `app.frame()`).

Experimenter keys are chosen so a participant will not press them by accident: ctrl+p pauses and
resumes, ctrl+x (or ctrl+q) aborts with everything saved, F1 shows the help (`console.tui.pausing`).

SIGTERM and SIGHUP (an SSH link that drops) arrive through `console.run.signals.StopRequest`: the
next frame interrupts the session (tables flushed, status "interrupted") and the app exits.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from textual.binding import Binding
from textual.screen import Screen

from console.behaviour.runner import BehaviourRunner, ProcessRunner
from console.input.drive import DriveLimits, KeyDrive
from console.input.gamepad import GamepadMapping, GamepadReader
from console.live.link import SessionLink
from console.protocol import (
    BehaviourWait,
    ComparisonStep,
    ExperimentProtocol,
    QuestionnaireStep,
    RatingStep,
    TrialStep,
)
from console.render.terminal_caps import TerminalCaps
from console.run.exit_notes import describe_exit, describe_exit_for_experimenter
from console.run.opening import DemoSettings
from console.run.pacing import WorldPacer
from console.run.player import Driver
from console.run.schedule import Schedule
from console.run.signals import StopRequest
from console.run.trial_run import World
from console.run.worlds import WorldFactory, WorldKeeper, build_sim_world
from console.tui.background_runs import BackgroundRuns, transition_record, waiting_record
from console.tui.demo_pilot import DemoPilot
from console.tui.experimenter_desk import ExperimenterDesk
from console.tui.input_gate import InputGate
from console.tui.participant_input import PersonDriver
from console.tui.pausing import MIN_COLS, MIN_ROWS
from console.tui.screens.comparison_screen import ComparisonScreen
from console.tui.screens.questionnaire_screen import QuestionnaireScreen
from console.tui.screens.rating_screen import RatingScreen
from console.tui.screens.ready_screen import ReadyScreen
from console.tui.screens.session_screen import SessionScreen
from console.tui.screens.start_screen import StartScreen
from console.tui.screens.summary_screen import SummaryScreen
from console.tui.screens.transition_screen import TransitionScreen
from console.tui.screens.trial_screen import TrialScreen
from console.tui.session_opening import OpeningApp
from sim.types import HumanCommand, Snapshot

# DemoSettings and the exit notes stay importable from here, where labs' scripts found them.
__all__ = ["ConsoleApp", "DemoSettings", "create_app", "describe_exit"]
__all__ += ["describe_exit_for_experimenter"]

Clock = Callable[[], float]


class ConsoleApp(InputGate, OpeningApp):
    """The console. Build it with `create_app`.

    data_dir: the session store (DATA). protocol: an open session to run now, or None for the
    start screen. demo: open a demo session instead. clock / wall_clock: monotonic and epoch
    seconds (injected for tests). world_factory(world_config, seed): builds the World, one per
    session, reset for each trial. fps: redraws per second (the world steps at its own rate).
    gamepad / mapping: a `GamepadReader` (started here, closed at exit) and what its axes and
    buttons do; its events that arrive while a screen is still being built are dropped, so a
    press that ended a trial never also confirms the rating that follows. transition_s: how long
    the between-generations screen stays at least (None: `protocol.transition_seconds`).
    behaviour_runner: makes the runner of HMHE's background runs (a separate process).
    stop: a `console.run.signals.StopRequest`. min_size:
    below this (cols, rows) the too-small notice covers the screen and pauses the session.
    caps: what the terminal shows (`console.render.terminal_caps.detect_caps`; the command line
    detects it, the default is a UTF-8 colour terminal): ASCII gives the app the `-ascii`
    class, which the stylesheet uses for ASCII borders.
    """

    CSS_PATH = "console.tcss"
    TITLE = "HMHE experiment console"
    ENABLE_COMMAND_PALETTE = False
    BINDINGS = [
        Binding("ctrl+p", "toggle_pause", "pause / resume", priority=True, show=False),
        Binding("ctrl+x", "abort", "abort (saved)", priority=True, show=False),
        Binding("ctrl+q", "abort", "quit", priority=True, show=False),
        Binding("f1", "help", "help", priority=True, show=False),
    ]

    def __init__(
        self,
        *,
        data_dir: Path,
        protocol: ExperimentProtocol | None = None,
        demo: DemoSettings | None = None,
        clock: Clock = time.monotonic,
        wall_clock: Clock = time.time,
        world_factory: WorldFactory = build_sim_world,
        fps: float = 25.0,
        gamepad: GamepadReader | None = None,
        mapping: GamepadMapping | None = None,
        transition_s: float | None = None,
        behaviour_runner: Callable[[], BehaviourRunner] = ProcessRunner,
        stop: StopRequest | None = None,
        min_size: tuple[int, int] = (MIN_COLS, MIN_ROWS),
        caps: TerminalCaps | None = None,
    ) -> None:
        super().__init__(min_size)
        self.caps = caps or TerminalCaps()
        if not self.caps.unicode:
            self.add_class("-ascii")
        self.data_dir = Path(data_dir)
        self.protocol = protocol
        self.demo = demo
        self.clock = clock
        self.wall_clock = wall_clock
        self.worlds = WorldKeeper(world_factory)
        self.fps = fps
        self.gamepad = gamepad
        self.transition_s = transition_s
        self.behaviour_runner = behaviour_runner
        self.stop_request = stop
        self.drive = KeyDrive(clock=clock)
        self.person = PersonDriver(self.drive, gamepad, mapping or GamepadMapping())
        self.pacer = WorldPacer(0.05, clock)
        self.scheduled = Schedule(clock)
        self.pilot: DemoPilot | None = None  # a demo's simulated participant, or None (a person)
        self.desk = ExperimenterDesk(self, self.show_next)
        self._session_screen_pushed = False
        self._last_frame = clock()
        self.exit_note = ""
        self.link: SessionLink | None = None  # the open session's link to the monitor
        self.background: BackgroundRuns | None = None  # the session's behaviour runs

    def on_mount(self) -> None:
        self.set_interval(1.0 / self.fps, self.frame)
        if self.gamepad is not None:
            self.gamepad.start()
        if self.protocol is not None:
            self._session_opened()
        elif self.demo is not None:
            self._open_demo()
        else:
            self.push_screen(StartScreen(self.data_dir))
            self.call_after_refresh(self._check_size)

    def on_unmount(self) -> None:
        self.worlds.close()
        if self.gamepad is not None:
            self.gamepad.close()
            self.gamepad = self.person.gamepad = None
        if self.protocol is not None:
            self.protocol.close()
            if not self.exit_note:
                self.exit_note = describe_exit(self.protocol)
        if self.link is not None:
            self.link.close()
            self.link = None
        if self.background is not None:
            self.background.close()

    def finish(self) -> None:
        """Close the console after the summary."""
        self.exit(0)

    @property
    def transition_seconds(self) -> float:
        """How long the screen between generations stays at least (the config's floor unless
        the app was built with `transition_s`)."""
        if self.transition_s is not None or self.protocol is None:
            return float(self.transition_s or 0.0)
        return float(self.protocol.config.protocol.transition_seconds)

    def _session_opened(self) -> None:
        assert self.protocol is not None
        self.link = SessionLink(self.protocol, self.clock, self.wall_clock)
        self.background = BackgroundRuns(self.protocol, self.clock, self.behaviour_runner)
        world = self.protocol.config.world
        self.drive.limits = DriveLimits(
            max_vx=float(getattr(world, "max_speed", 0.6)),
            max_vy=float(getattr(world, "max_speed", 0.6)),
            max_yaw_rate=float(getattr(world, "max_yaw_rate", 1.2)),
        )
        self.show_next()

    def show_next(self) -> None:
        """Show the screen for the protocol's next step."""
        assert self.protocol is not None
        step = self.protocol.next_step()
        screen: Screen[Any]
        if isinstance(step, TrialStep) and step.ready and not self.protocol.trial_in_progress:
            screen = ReadyScreen(
                step, step.ready, lambda ready_s: self._show(TrialScreen(step, ready_s))
            )
        elif isinstance(step, TrialStep):
            screen = TrialScreen(step)
        elif isinstance(step, RatingStep):
            screen = RatingScreen(step)
        elif isinstance(step, QuestionnaireStep):
            screen = QuestionnaireScreen(step)
        elif isinstance(step, ComparisonStep):
            screen = ComparisonScreen(step)
        elif isinstance(step, BehaviourWait):  # e.g. resumed where a generation's runs were due
            screen = TransitionScreen(waiting_record(self.protocol, step), 0.0)
        else:
            screen = SummaryScreen()
        self._show(screen)

    def _show(self, screen: Screen[Any]) -> None:
        self.scheduled.clear()
        if self._session_screen_pushed:
            self.switch_screen(screen)
        else:
            self._session_screen_pushed = True
            if isinstance(self.screen, StartScreen):
                self.switch_screen(screen)
            else:
                self.push_screen(screen)
                self.call_after_refresh(self._check_size)

    def world_for(self, step: TrialStep) -> World:
        """The world for a trial: one World is kept and reset for every trial of a session."""
        return self.worlds.world_for(step.world_config, step.world_seed)

    def pacer_for(self, control_dt: float) -> WorldPacer:
        if abs(self.pacer.control_dt - control_dt) > 1e-12:
            self.pacer = WorldPacer(control_dt, self.clock)
        self.pacer.restart()
        return self.pacer

    def driver_for(self, step: TrialStep) -> Driver:
        """Who drives this trial: the demo's simulated participant, else the person's input."""
        return self.pilot.player.driver_for(step) if self.pilot is not None else self.person

    @property
    def demo_drives(self) -> bool:
        return self.pilot is not None

    def submit_rating(
        self, step_id: str | None, value: float, slider: list[tuple[float, float, str]]
    ) -> None:
        """The participant confirmed `value` on the rating of step `step_id`; the protocol drops
        it (journalled as ignored input) if that step is no longer the one due."""
        proto = self.protocol
        assert proto is not None
        before = proto.generation
        step = proto.next_step()
        planned = self.pilot.rating_for(step_id) if self.pilot is not None else None
        if not proto.submit_rating(
            value,
            step_id=step_id,
            slider=slider,
            frontend_state=planned.frontend_state if planned else None,
            participant_score=planned.participant_score if planned else None,
        ):
            return
        if self.link is not None and isinstance(step, RatingStep):
            self.link.note_rating(step.generation, step.trial, value)
        record = transition_record(proto, before)
        if record is not None:
            self._show(TransitionScreen(record, self.transition_seconds))
        else:
            self.show_next()

    def submit_answer(
        self,
        step_id: str | None,
        item_id: str,
        score: float,
        slider: list[tuple[float, float, str]],
    ) -> None:
        assert self.protocol is not None
        planned = self.pilot.answer_for(step_id) if self.pilot is not None else None
        state = planned.frontend_state if planned else None
        if self.protocol.submit_answer(
            item_id, score, step_id=step_id, slider=slider, frontend_state=state
        ):
            self._next_item()

    def submit_comparison(self, step_id: str | None, chosen: str) -> None:
        assert self.protocol is not None
        if self.protocol.submit_comparison(chosen, step_id=step_id):
            self.show_next()

    def questionnaire_back(self, step_id: str | None) -> None:
        assert self.protocol is not None
        if self.protocol.questionnaire_back(step_id=step_id):
            self._next_item()

    def _next_item(self) -> None:
        """The questionnaire's next (or previous) item on the same screen, or what follows."""
        assert self.protocol is not None
        step = self.protocol.next_step()
        if isinstance(step, QuestionnaireStep) and isinstance(self.screen, QuestionnaireScreen):
            self.screen.show_item(step)
        else:
            self.show_next()

    def demo_plan(self, screen: SessionScreen) -> None:
        """A demo's simulated participant plans its moves on the screen just shown."""
        if self.pilot is not None:
            self.pilot.plan(screen)

    # What the rating, questionnaire, comparison and ready screens call when they are shown.
    demo_plan_rating = demo_plan_answer = demo_plan_comparison = demo_plan_ready = demo_plan

    def frame(self) -> None:
        """One frame: signals, gamepad, scheduled demo actions, then the screen's own frame."""
        if not self.screen_stack:
            return  # the app is closing: no screen to drive
        now = self.clock()
        dt, self._last_frame = max(0.0, now - self._last_frame), now
        if self.stop_request:
            self._stop_by_signal()
            return
        self._check_size()
        self.person.poll_gamepad(self.screen, dt, self.admit_participant_input, self._noticed_input)
        self._serve_experimenter()
        if self.desk.aborted:
            return  # the experimenter aborted from the monitor: the console is closing
        if self.background is not None:
            self.background.poll()
        if self.protocol is not None and self.protocol.paused:
            return
        if self.scheduled:  # empty but in a demo: no per-frame work then
            self.scheduled.run_due()
        screen_frame = getattr(self.screen, "frame", None)
        if screen_frame is not None and self.screen.is_mounted:
            screen_frame()

    def _serve_experimenter(self) -> None:
        """Publish the session's status for the monitor and do what the experimenter asks."""
        if self.link is None or self.protocol is None:
            return
        snapshot = getattr(self.screen, "snapshot", None) if self.screen_stack else None
        for request in self.link.serve(snapshot if isinstance(snapshot, Snapshot) else None):
            self.desk.act(request)

    def _stop_by_signal(self) -> None:
        reason = getattr(self.stop_request, "reason", None) or "signal"
        if self.protocol is not None and self.protocol.status == "running":
            self.protocol.interrupt(reason)
        self.exit(130 if "INT" in reason else 1)

    @property
    def drive_limits_tuple(self) -> tuple[float, float, float]:
        return self.person.limits_tuple

    def command_in_force(self) -> HumanCommand:
        """What a person's input commands now, whichever device gives it (for the HUD)."""
        return self.person.command_in_force()

    def input_note(self) -> str:
        if self.pilot is not None:
            return f"demo: {self.demo.subject if self.demo else 'simulated'} drives"
        if self.gamepad is None:
            return ""
        return "gamepad connected" if self.gamepad.connected else "gamepad NOT connected"

    def rumble(self) -> None:
        if self.gamepad is not None:
            self.gamepad.rumble()


def create_app(**options: Any) -> ConsoleApp:
    """The console app; the options are `ConsoleApp`'s (all by keyword).

    With `protocol` (an open `ExperimentProtocol`) it goes straight into that session; with
    `demo` (a `DemoSettings`) it opens a demo session; otherwise it shows the start screen.
    `clock` drives every timed thing (pass a `FakeClock` in tests and call `app.frame()`); a
    protocol passed in should run on the same clock. `world_factory(world_config, seed)` makes
    the World (default `sim.World`).
    """
    options.setdefault("data_dir", Path("data"))
    options["data_dir"] = Path(options["data_dir"])
    return ConsoleApp(**options)
