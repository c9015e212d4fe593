"""The Textual experiment console: one more front end of `console.protocol.ExperimentProtocol`.

The app holds no rule of the experiment. It asks the protocol what comes next (`next_step()`) and
shows the screen for it: a trial, a rating, a questionnaire item, the summary; between
generations a short transition. Everything timed (world stepping, the transition, a demo's
simulated participant) runs from one frame timer and reads one injected clock, so tests move time
by hand (`create_app(..., clock=FakeClock())`, then `app.frame()`).

Experimenter keys are chosen so a participant will not press them by accident: ctrl+p pauses and
resumes, ctrl+x (or ctrl+q) aborts with everything saved, F1 shows the help. Opening the help or
shrinking the terminal below its minimum also pauses a session (and its end resumes it), since
the participant cannot see the arena meanwhile; each pause is the protocol's, journalled with its
reason.

SIGTERM and SIGHUP (an SSH link that drops) arrive through `console.run.signals.StopRequest`: the
next
frame interrupts the session (tables flushed, status "interrupted") and the app exits.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from textual import events, on
from textual.app import App
from textual.binding import Binding
from textual.screen import Screen

from console.errors import ConsoleError
from console.input.drive import CHARGE_KEY, DriveLimits, KeyDrive
from console.input.gamepad import GamepadMapping, GamepadReader, human_command
from console.render.terminal_caps import TerminalCaps
from console.run.pacing import WorldPacer
from console.tui.screens.comparison_screen import ComparisonScreen
from console.tui.screens.dialogs import ConfirmAbortScreen, PauseScreen, TooSmallScreen
from console.tui.screens.help_screen import HelpScreen
from console.tui.screens.questionnaire_screen import QuestionnaireScreen
from console.tui.screens.rating_screen import RatingScreen
from console.tui.screens.ready_screen import ReadyScreen
from console.tui.screens.session_screen import SessionScreen
from console.tui.screens.start_screen import StartScreen
from console.tui.screens.summary_screen import SummaryScreen
from console.tui.screens.transition_screen import TransitionScreen
from console.tui.screens.trial_screen import TrialScreen
from console.tui.widgets.slider import FloatSlider
from sim.types import HumanCommand, Snapshot

Clock = Callable[[], float]
WorldFactory = Callable[[Any, int], Any]

# Smaller than this the arena and HUD no longer fit side by side; 80x24 is the design size.
MIN_COLS, MIN_ROWS = 72, 22
PAUSE_EXPERIMENTER = "experimenter"
PAUSE_HELP = "help screen"
PAUSE_TOO_SMALL = "terminal too small"
PAUSE_DIALOG = "abort dialog"
# The experimenter's keys (the app's priority bindings): never held back by a screen's settle time.
EXPERIMENTER_KEYS = frozenset({"ctrl+p", "ctrl+x", "ctrl+q", "f1"})
# What opening a session from the console can fail with: shown as one line, never a traceback.
OPEN_ERRORS = (ConsoleError, OSError, ValueError)


@dataclass
class DemoSettings:
    """A demo session: a simulated participant drives and rates while you watch.

    Demo sessions are stored under DATA/demo (not DATA/sessions), so they never mix with a
    study's data. The short defaults show every screen in a few minutes.
    """

    subject: str = "socialite"
    condition: str = "hmhe"
    seed: int = 1
    overrides: dict[str, Any] = field(
        default_factory=lambda: {
            "protocol.generations": 3,
            "protocol.trial_seconds": 20.0,
            "evolution.pool_size": 14,
            "questionnaire.every": 2,
        }
    )
    think_s: float = 1.2  # how long the simulated participant "considers" each answer


def default_world_factory(world_config: Any, seed: int) -> Any:
    import sim

    return sim.World(world_config, seed)


class ConsoleApp(App[int]):
    """The console. Build it with `create_app`.

    data_dir: the session store (DATA). protocol: an open session to run now, or None for the
    start screen. demo: open a demo session instead. clock / wall_clock: monotonic and epoch
    seconds (injected for tests). world_factory(world_config, seed): builds the World, one per
    session, reset for each trial. fps: redraws per second (the world steps at its own rate).
    gamepad / mapping: a `GamepadReader` (started here, closed at exit) and what its axes and
    buttons do; its events that arrive while a screen is still being built are dropped, so a
    press that ended a trial never also confirms the rating that follows. transition_s: how long
    the between-generations screen stays. stop: a `console.run.signals.StopRequest`. min_size:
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
        protocol: Any = None,
        demo: DemoSettings | None = None,
        clock: Clock = time.monotonic,
        wall_clock: Clock = time.time,
        world_factory: WorldFactory = default_world_factory,
        fps: float = 25.0,
        gamepad: GamepadReader | None = None,
        mapping: GamepadMapping | None = None,
        transition_s: float = 4.0,
        stop: Any = None,
        min_size: tuple[int, int] = (MIN_COLS, MIN_ROWS),
        caps: TerminalCaps | None = None,
    ) -> None:
        super().__init__()
        self.caps = caps or TerminalCaps()
        if not self.caps.unicode:
            self.add_class("-ascii")
        self.data_dir = Path(data_dir)
        self.protocol: Any = protocol
        self.demo = demo
        self.clock = clock
        self.wall_clock = wall_clock
        self.world_factory_raw = world_factory
        self.fps = fps
        self.gamepad = gamepad
        self.mapping = mapping or GamepadMapping()
        self.transition_s = transition_s
        self.stop_request = stop
        self.min_cols, self.min_rows = min_size
        self.drive = KeyDrive(clock=clock)
        self.pacer = WorldPacer(0.05, clock)
        self.participant: Any = None  # a simulated participant (demo) or None (a person)
        self._world: Any = None
        self._world_key: Any = None
        self._pause_reasons: set[str] = set()
        self._pacer_was_running = False
        self._too_small_shown = False
        self._session_screen_pushed = False
        self._scheduled: list[tuple[float, Callable[[], None]]] = []
        self._demo_answers: dict[str, float] = {}
        self._last_frame = clock()
        self.exit_note = ""
        self.link: Any = None  # console.live.link.SessionLink of the open session
        self._remote_abort = False
        self._resume_note: str | None = None  # the experimenter's reason for the next resume

    # --- lifecycle ---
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
        self._close_session()

    def _close_session(self) -> None:
        if self._world is not None:
            self._world.close()
            self._world = None
        if self.gamepad is not None:
            self.gamepad.close()
            self.gamepad = None
        if self.protocol is not None:
            proto = self.protocol
            proto.close()
            if not self.exit_note:
                self.exit_note = describe_exit(proto)
        if self.link is not None:
            self.link.close()
            self.link = None

    def finish(self) -> None:
        """Close the console after the summary."""
        self.exit(0)

    # --- the session ---
    def _session_opened(self) -> None:
        from console.live.link import SessionLink

        self.link = SessionLink(self.protocol, self.clock, self.wall_clock)
        world = self.protocol.config.world
        self.drive.limits = DriveLimits(
            max_vx=float(getattr(world, "max_speed", 0.6)),
            max_vy=float(getattr(world, "max_speed", 0.6)),
            max_yaw_rate=float(getattr(world, "max_yaw_rate", 1.2)),
        )
        self.show_next()

    def show_next(self) -> None:
        """Show the screen for the protocol's next step."""
        from console.protocol import ComparisonStep, QuestionnaireStep, RatingStep, TrialStep

        proto = self.protocol
        step = proto.next_step()
        screen: Screen
        if isinstance(step, TrialStep) and step.ready and not proto.trial_in_progress:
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
        else:
            screen = SummaryScreen()
        self._show(screen)

    def _show(self, screen: Screen) -> None:
        self._scheduled.clear()
        if self._session_screen_pushed:
            self.switch_screen(screen)
        else:
            self._session_screen_pushed = True
            if isinstance(self.screen, StartScreen):
                self.switch_screen(screen)
            else:
                self.push_screen(screen)
                self.call_after_refresh(self._check_size)

    def world_factory(self, world_config: Any, seed: int) -> Any:
        """The world for a trial: one World is kept and reset for every trial of a session."""
        if self._world is None or self._world_key is not world_config:
            if self._world is not None:
                self._world.close()
            self._world = self.world_factory_raw(world_config, seed)
            self._world_key = world_config
        return self._world

    def pacer_for(self, control_dt: float) -> WorldPacer:
        if abs(self.pacer.control_dt - control_dt) > 1e-12:
            self.pacer = WorldPacer(control_dt, self.clock)
        self.pacer.restart()
        return self.pacer

    def submit_rating(
        self, step_id: str | None, value: float, slider: list[tuple[float, float, str]]
    ) -> None:
        """The participant confirmed `value` on the rating of step `step_id`; the protocol drops
        it (journalled as ignored input) if that step is no longer the one due."""
        proto = self.protocol
        before = proto.generation
        step = proto.next_step()
        if not proto.submit_rating(
            value, step_id=step_id, slider=slider, frontend_state=self._frontend_state()
        ):
            return
        if self.link is not None:
            self.link.note_rating(step.generation, step.trial, value)
        if proto.generation != before and proto.history:
            self._show(TransitionScreen(proto.history[-1], self.transition_s))
        else:
            self.show_next()

    def submit_answer(
        self,
        step_id: str | None,
        item_id: str,
        score: float,
        slider: list[tuple[float, float, str]],
    ) -> None:
        if not self.protocol.submit_answer(
            item_id, score, step_id=step_id, slider=slider, frontend_state=self._frontend_state()
        ):
            return
        self._next_item()

    def submit_comparison(self, step_id: str | None, chosen: str) -> None:
        if self.protocol.submit_comparison(chosen, step_id=step_id):
            self.show_next()

    def questionnaire_back(self, step_id: str | None) -> None:
        if self.protocol.questionnaire_back(step_id=step_id):
            self._next_item()

    def _next_item(self) -> None:
        """The questionnaire's next (or previous) item on the same screen, or what follows."""
        from console.protocol import QuestionnaireStep

        step = self.protocol.next_step()
        if isinstance(step, QuestionnaireStep) and isinstance(self.screen, QuestionnaireScreen):
            self.screen.show_item(step)
        else:
            self.show_next()

    def _frontend_state(self) -> Any:
        return self.participant.state_dict() if self.participant is not None else None

    # --- start screen messages ---
    @on(StartScreen.NewSession)
    def _new_session(self, message: StartScreen.NewSession) -> None:
        self._create_session(message.participant_id, message.condition, message.config_path)

    @on(StartScreen.NextFromPlan)
    def _next_from_plan(self, message: StartScreen.NextFromPlan) -> None:
        from console.plan.study_plan import next_condition

        try:
            condition = next_condition(self.data_dir, message.participant_id)
        except OPEN_ERRORS as exc:
            self._start_error(str(exc))
            return
        if condition is None:
            self._start_error(f"{message.participant_id} has done every condition of the plan")
            return
        self._create_session(message.participant_id, condition, message.config_path)

    def _create_session(self, participant_id: str, condition: str, config_path: str | None):
        from console.config import load_config
        from console.plan.study_plan import check_new_session
        from console.protocol import ExperimentProtocol

        def create() -> Any:
            check_new_session(self.data_dir, participant_id, condition)
            return ExperimentProtocol.create(
                self.data_dir,
                participant_id,
                condition,
                load_config(config_path),
                clock=self.clock,
                wall_clock=self.wall_clock,
            )

        self._open_session(create)

    @on(StartScreen.Resume)
    def _resume_session(self, message: StartScreen.Resume) -> None:
        from console.protocol import ExperimentProtocol

        self._open_session(
            lambda: ExperimentProtocol.reopen(
                message.session_dir, clock=self.clock, wall_clock=self.wall_clock
            )
        )

    @on(StartScreen.ShowSummary)
    def _show_summary(self, message: StartScreen.ShowSummary) -> None:
        """A complete session's summary again, over the start screen (q or enter closes it)."""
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

    def _open_session(self, open_protocol: Callable[[], Any]) -> None:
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
        from console.config import load_config
        from console.protocol import ExperimentProtocol
        from sim.participants import load_participant

        demo = self.demo
        assert demo is not None

        def create() -> Any:
            # Kept even if the participant fails to load, so the session is closed at exit.
            self.protocol = ExperimentProtocol.create(
                self.data_dir / "demo",
                "demo",
                demo.condition,
                load_config(None, demo.overrides),
                demo.seed,
                subject=demo.subject,
                clock=self.clock,
                wall_clock=self.wall_clock,
            )
            self.participant = load_participant(demo.subject, demo.seed)
            return self.protocol

        self._open_session(create)

    # --- participant keys: the settle time ---
    async def on_event(self, event: events.Event) -> None:
        # A participant's key reaches a session screen only once the screen has settled (see
        # console.input.settle); the experimenter's keys (priority bindings) always do.
        if isinstance(event, events.Key) and not event.is_forwarded and self.link is not None:
            self.link.note_input()  # the monitor's "time since the participant's last input"
        if (
            isinstance(event, events.Key)
            and not event.is_forwarded
            and event.key not in EXPERIMENTER_KEYS
            and not self.admit_participant_input(event.key)
        ):
            return
        await super().on_event(event)

    def admit_participant_input(self, what: str) -> bool:
        """Whether a key or gamepad button (`what`) arriving now reaches the current screen;
        a dropped one is journalled as ignored input of the screen's step (each key once per
        appearance of the screen)."""
        screen = self.screen
        if not isinstance(screen, SessionScreen) or screen.admit_key():
            return True
        if screen.settle.first_drop_of(what):
            self.input_ignored(screen.step_id, what, "settle")
        return False

    def input_ignored(self, step_id: str | None, what: str, reason: str) -> None:
        """Journal a participant input that was dropped (the protocol's `ignored_input`)."""
        proto = self.protocol
        if proto is not None and proto.status == "running":
            proto.ignore_input(step_id, what, reason)

    # --- the frame loop ---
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
        self._poll_gamepad(dt)
        self._serve_experimenter()
        if self._remote_abort:
            return  # the experimenter aborted from the monitor: the console is closing
        if self.protocol is not None and self.protocol.paused:
            return
        if self._scheduled:  # empty but in a demo: no per-frame work then
            due = [action for at, action in self._scheduled if at <= now]
            self._scheduled = [(at, action) for at, action in self._scheduled if at > now]
            for action in due:
                action()
        screen_frame = getattr(self.screen, "frame", None)
        if screen_frame is not None and self.screen.is_mounted:
            screen_frame()

    def _serve_experimenter(self) -> None:
        """Publish the session's status for the monitor and do what the experimenter asks."""
        link = self.link
        if link is None or self.protocol is None:
            return
        snapshot = getattr(self.screen, "snapshot", None) if self.screen_stack else None
        for request in link.serve(snapshot if isinstance(snapshot, Snapshot) else None):
            self._experimenter_action(request)

    def _experimenter_action(self, request: Any) -> None:
        """One action from the monitor's channel (`console.live.channel`), answered in one
        line. The reason the experimenter typed goes into the journal with the pause or abort."""
        proto = self.protocol
        if proto.status != "running":
            request.reply(False, f"the session is {proto.status}")
            return
        why = f"monitor: {request.reason or 'no reason given'}"
        if request.action == "pause":
            if PAUSE_EXPERIMENTER in self._pause_reasons:
                request.reply(False, "already paused")
                return
            self.pause(PAUSE_EXPERIMENTER, why)
            self.push_screen(PauseScreen())
            request.reply(True, "paused")
        elif request.action == "resume":
            if PAUSE_EXPERIMENTER not in self._pause_reasons:
                request.reply(False, "not paused by the experimenter")
            elif not isinstance(self.screen, PauseScreen):
                request.reply(False, "a dialog is open at the console; close it there first")
            else:
                self.pop_screen()
                self.resume(PAUSE_EXPERIMENTER, why)
                if proto.paused:  # in a trial: it goes on when the participant is ready
                    request.reply(True, "resumed: the participant's ready screen is up")
                else:
                    request.reply(True, "resumed")
        elif request.action == "abort":
            proto.abort(why)
            self._remote_abort = True
            self.exit_note = describe_exit(proto)
            request.reply(True, describe_exit_for_experimenter(proto))
            self.exit(3)  # `run_app` prints the neutral exit note once the screen is gone
        elif request.action == "retract":
            self._retract(request, why)
        else:
            request.reply(False, f"{request.action} is not available in this session")

    def _retract(self, request: Any, why: str) -> None:
        """Retract the last confirmed rating; the participant is shown its rating screen again."""
        from console.protocol import RefusedAction

        if self._pause_reasons:
            request.reply(False, "the console is paused: resume it first")
            return
        try:
            step = self.protocol.retract_rating(why)
        except RefusedAction as exc:
            request.reply(False, str(exc))
            return
        self.show_next()  # a trial in progress is dropped with its screen; it is run again later
        request.reply(True, f"rating of trial {step.trial + 1} retracted: it is rated again")

    def schedule(self, delay_s: float, action: Callable[[], None]) -> None:
        """Run `action` from the frame loop once `delay_s` has passed on the app's clock."""
        self._scheduled.append((self.clock() + delay_s, action))

    def _stop_by_signal(self) -> None:
        reason = getattr(self.stop_request, "reason", None) or "signal"
        if self.protocol is not None and self.protocol.status == "running":
            self.protocol.interrupt(reason)
        self.exit(130 if "INT" in reason else 1)

    # --- driving ---
    @property
    def drive_limits_tuple(self) -> tuple[float, float, float]:
        lim = self.drive.limits
        return (lim.max_vx, lim.max_vy, lim.max_yaw_rate)

    def command_for(self, snapshot: Snapshot | None) -> HumanCommand:
        """The participant's command for the next control tick."""
        if self.participant is not None and snapshot is not None:
            return self.participant.command(snapshot)
        return self._with_stick(self.drive.command())

    def command_in_force(self) -> HumanCommand:
        """What a person's input commands now, whichever device gives it (for the HUD): the
        rule of `command_for`, without using up a pending sound."""
        return self._with_stick(self.drive.peek())

    def _with_stick(self, cmd: HumanCommand) -> HumanCommand:
        pad = self.gamepad
        if pad is not None and pad.connected:
            stick = human_command(pad.axes(), self.mapping, self.drive_limits_tuple)
            # A deflected stick wins; centred sticks leave the keyboard's setpoints in force.
            if (stick.vx, stick.vy, stick.yaw_rate) != (0.0, 0.0, 0.0):
                return HumanCommand(stick.vx, stick.vy, stick.yaw_rate, cmd.sound, cmd.charge)
        return cmd

    def participant_wants_to_rate(self, snapshot: Snapshot | None) -> bool:
        if self.participant is None or snapshot is None:
            return False
        return bool(self.participant.wants_to_rate(snapshot))

    def input_note(self) -> str:
        if self.participant is not None:
            return f"demo: {self.demo.subject if self.demo else 'simulated'} drives"
        if self.gamepad is None:
            return ""
        return "gamepad connected" if self.gamepad.connected else "gamepad NOT connected"

    def rumble(self) -> None:
        if self.gamepad is not None:
            self.gamepad.rumble()

    def _poll_gamepad(self, dt: float) -> None:
        pad = self.gamepad
        if pad is None:
            return
        m = self.mapping
        screen = self.screen
        pad_events = pad.events()
        if pad_events and self.link is not None:
            self.link.note_input()
        if not screen.is_mounted:
            return  # a screen still being built: its events are dropped, not misdelivered
        for event in pad_events:
            if event.kind != "button" or event.value < 0.5:
                continue
            if not self.admit_participant_input(f"gamepad button {event.number}"):
                continue
            if isinstance(screen, TrialScreen):
                roles = {
                    m.button_sound: "sound",
                    m.button_charge: "charge",
                    m.button_end_trial: "end_trial",
                }
                role = roles.get(event.number)
            else:
                role = "confirm" if event.number in (m.button_confirm, m.button_end_trial) else None
            handler = getattr(screen, "gamepad_button", None)
            if role is not None and handler is not None:
                handler(role)
        if pad.state.buttons.get(m.button_charge) and isinstance(screen, TrialScreen):
            self.drive.press(CHARGE_KEY)  # a held trigger keeps the gun on
        axis_handler = getattr(screen, "gamepad_axis", None)
        value = pad.axes().get(m.axis_slider, 0.0)
        if axis_handler is not None and abs(value) > m.deadzone:
            axis_handler(value * 0.5, dt)  # full deflection crosses the scale in 2 s

    # --- demo participant ---
    def demo_plan_rating(self, screen: RatingScreen) -> None:
        if self.participant is None or self.demo is None:
            return
        value = float(self.participant.rate(screen.step.features))
        self._demo_answer(screen, value, self.demo.think_s)

    def demo_plan_answer(self, screen: QuestionnaireScreen) -> None:
        if self.participant is None or self.demo is None:
            return
        step = screen.step
        if step.position == 0 or step.item.id not in self._demo_answers:
            answers = self.participant.answer(list(step.items))
            self._demo_answers = {
                str(i.id): float(a) for i, a in zip(step.items, answers, strict=True)
            }
        item = step.item
        fraction = (self._demo_answers[str(item.id)] - item.min) / (item.max - item.min)
        self._demo_answer(screen, fraction, self.demo.think_s / 2)

    def demo_plan_comparison(self, screen: ComparisonScreen) -> None:
        """The simulated participant of a demo chooses the subscale it rated higher."""
        if self.participant is None or self.demo is None:
            return
        a, b = screen.step.pair
        answers = screen.step.answers
        index = 0 if answers.get(a, 0.0) >= answers.get(b, 0.0) else 1
        self.schedule(self.demo.think_s / 2, lambda: screen.action_choose(index))
        self.schedule(self.demo.think_s, screen.action_confirm)

    def demo_plan_ready(self, screen: ReadyScreen) -> None:
        """The simulated participant of a demo starts the trial after a moment."""
        if self.participant is not None and self.demo is not None:
            self.schedule(self.demo.think_s, screen.action_start)

    def _demo_answer(self, screen: Screen, fraction: float, think_s: float) -> None:
        """The simulated participant moves the screen's slider to `fraction` after `think_s`,
        and confirms after as long again."""
        slider = screen.query_one(FloatSlider)
        self.schedule(think_s, lambda: slider.set_fraction(fraction))
        self.schedule(2 * think_s, slider.action_confirm)

    # --- pausing ---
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
        if PAUSE_EXPERIMENTER in self._pause_reasons:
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
        if self.protocol is None or self.protocol.status != "running":
            self.exit(0)
            return
        if isinstance(self.screen, ConfirmAbortScreen):
            return
        self.pause(PAUSE_DIALOG)

        def answered(abort: bool | None) -> None:
            if abort:
                self.protocol.abort("experimenter")
                # Said once, after the screen is gone (`run_app` prints the exit note).
                self.exit_note = describe_exit(self.protocol)
                self.exit(3)
            else:
                self.resume(PAUSE_DIALOG)

        self.push_screen(ConfirmAbortScreen(), answered)

    # --- terminal size ---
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


def describe_exit(protocol: Any) -> str:
    """The line the participant's terminal shows when the console closes.

    It reads the same in every condition: no session id or folder, since both name the
    condition (`P07_hmhe_...`), and not even the command's name, which is one condition's. The
    experimenter finds the session on the start screen's session list (enter resumes it), or
    runs `hmhe-console resume DATA/sessions/FOLDER`, the newest folder of the participant;
    `hmhe-console study show` lists each participant's progress. The monitor gets the full line
    (`describe_exit_for_experimenter`)."""
    if protocol.status == "complete":
        return "Session complete; everything is saved. Thank you."
    return f"Session saved ({protocol.status}); the experimenter resumes it on the start screen."


def describe_exit_for_experimenter(protocol: Any) -> str:
    """One line on where the session stands and how to go on, naming the session: for the
    experimenter's channel only (it names the condition)."""
    status = protocol.status
    where = protocol.session_dir
    if status == "complete":
        return f"session {protocol.session_id} complete; data in {where}"
    return (
        f"session {protocol.session_id} saved ({status}); "
        f"continue with: hmhe-console resume {where}"
    )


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
